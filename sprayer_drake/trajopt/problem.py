"""Ideal cylinder forces by trajectory optimisation (a convex QP written
with Drake's MathematicalProgram).

Direct transcription of the ride model (:mod:`.ride_model`): the state at
every knot and the cylinder force deviations between knots are decision
variables; the exact zero-order-hold discretisation of the linear dynamics
links them (equality constraints); the road is a known input. The cost is
the paper's objective, each chassis corner 1614 mm above the ground beneath
it, plus small force and force-rate terms (and optionally the seat's
acceleration, three axes). Limits of a real active suspension (stroke, force,
velocity, tire contact) are linear inequalities.

Units inside the QP: states in mm and mrad (and per second), forces in kN,
so that every variable of interest is of order 1-1000 for the solver.
"""

import contextlib
import logging
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import scipy.sparse as sp
from pydrake.solvers import (
    ClarabelSolver,
    MathematicalProgram,
    OsqpSolver,
    SolverOptions,
)

from sprayer_drake.analysis.metrics import corner_height_rms_mm
from sprayer_drake.core.errors import InputError
from sprayer_drake.core.linear_systems import discretise
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.core.protocol import CORNER_HEIGHT_TARGET_MM
from sprayer_drake.scenario.config import Scenario, TrajoptConfig
from sprayer_drake.scenario.terrain import scenario_terrain
from sprayer_drake.terrain.grid import GridTerrain
from sprayer_drake.trajopt.ride_model import (
    RideModel,
    ride_model_from_scenario,
)
from sprayer_drake.trajopt.road import RoadInputs, road_inputs

KN = 1.0e3
"""Force unit of the QP's decision variables [N]."""
MM = 1.0e-3
"""State unit of the QP's decision variables: mm, mrad, mm/s, mrad/s."""
NX, NU, NW = 14, 4, 9


class TrajoptInfeasible(InputError):
    """The limits leave no trajectory; names the limit and what it needs."""


@dataclass
class TrajoptResult:
    """The optimal plan on the knots and how it was found."""

    plan: pd.DataFrame
    """time_s; per corner cylinder_force_C_N, stroke_C_mm,
    stroke_rate_C_mm_s, corner_height_C_mm, tire_fz_C_N, road_C_mm;
    chassis_roll_deg, chassis_pitch_deg, heave_mm, cab_acc_{x,y,z}_m_s2
    (the seat point, small angles, gravity not included)."""
    knot_period_s: float
    solver: str
    build_s: float
    """Time to write the program [s]."""
    solve_s: float
    """Solver wall time [s]."""
    n_variables: int
    cost: dict = field(default_factory=dict)
    """Cost terms at the optimum (height, force, force_rate, cab)."""
    limits: dict = field(default_factory=dict)
    """The limits applied (name -> value)."""
    knot_x_m: np.ndarray | None = None
    """World x of the chassis frame at each knot on the nominal path [m]
    (the replay schedules the plan by the distance travelled)."""

    def summary(self) -> dict:
        """JSON-ready facts of the solve (for run.json and reports)."""
        return {
            "knot_period_s": self.knot_period_s,
            "solver": self.solver,
            "build_s": self.build_s,
            "solve_s": self.solve_s,
            "n_variables": self.n_variables,
            "cost": dict(self.cost),
            "limits": dict(self.limits),
            "corner_height_rms_mm": self.corner_height_rms_mm(),
        }

    def corner_height_rms_mm(
        self, nominal_mm: float = CORNER_HEIGHT_TARGET_MM
    ) -> float:
        """RMS of every corner's height error over the plan [mm]."""
        return corner_height_rms_mm(self.plan, target_mm=nominal_mm)


@contextlib.contextmanager
def _quiet_solver():
    """Hold back Drake's INFO lines about a failed solve: the failure is
    reported as one clear message instead."""
    logger = logging.getLogger("drake")
    level = logger.level
    logger.setLevel(max(level, logging.WARNING))
    try:
        yield
    finally:
        logger.setLevel(level)


class CylinderForceProblem:
    """The QP of one scenario; :meth:`solve` returns a :class:`TrajoptResult`.

    ``ride`` and ``terrain`` default to the scenario's own (plant and
    terrain spec); tests pass synthetic ones.
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        ride: RideModel | None = None,
        terrain: GridTerrain | None = None,
        road: RoadInputs | None = None,
    ):
        self.scenario = scenario
        self.config: TrajoptConfig = scenario.trajopt
        self.ride = ride or ride_model_from_scenario(scenario)
        dt = self.config.knot_period_s
        self.n = max(1, int(round(scenario.duration_s / dt)))
        self.dt = scenario.duration_s / self.n
        self.t = np.arange(self.n + 1) * self.dt
        if road is None:
            terrain = terrain or scenario_terrain(scenario)
            self.road = self._road(terrain)
        else:
            self.road = road
        self.terrain_name = scenario.terrain

    # ----- inputs ---------------------------------------------------------
    def _road(self, terrain: GridTerrain) -> RoadInputs:
        s, r = self.scenario, self.ride
        # The knots and the midpoints between them (the disturbance is held
        # at its midpoint value over each interval).
        t = np.arange(2 * self.n + 1) * (0.5 * self.dt)
        return road_inputs(
            terrain,
            t,
            initial_x_m=s.initial_x_m,
            strut_xy_m=r.strut_xy_m,
            corner_xy_m=r.corner_xy_m,
            tire_radius_m=r.tire_radius_m,
            tire_width_m=r.tire_width_m,
            speed_m_s=s.speed_m_s,
            start_s=s.drive.start_s,
            acceleration_m_s2=s.drive.acceleration_m_s2,
        )

    def _reference_level_m(self) -> float:
        """Ground level of the design pose: the mean ground under the wheels
        at t = 0 (as build_diagram stands the machine on the terrain)."""
        return float(np.mean(self.road.tire_road_m[0]))

    def disturbance(self) -> np.ndarray:
        """(N, 9) road deviation, its rate and the drive's pitch moment over
        each interval (midpoint values)."""
        level = self._reference_level_m()
        road = self.road.tire_road_m - level
        mid = road[1::2]
        rate = (road[2::2] - road[0:-1:2]) / self.dt
        moment = self.ride.drive_pitch_moment_N_m(
            self.road.acceleration_m_s2[1::2],
            self.road.speed_m_s[1::2],
            self.road.grade[1::2],
        )
        return np.column_stack([mid, rate, moment])

    def corner_targets(self) -> np.ndarray:
        """(N+1, 4) corner heave that puts each corner at the nominal
        height above the ground beneath it [m]."""
        level = self._reference_level_m()
        nominal = self.scenario.optimization.equilibrium_m
        ground = self.road.corner_ground_m[0::2] - level
        return ground + nominal - self.ride.corner_height_m[None, :]

    # ----- the program ----------------------------------------------------
    def _dynamics(self):
        """Discrete dynamics in the QP's units (states MM, forces KN)."""
        A, B, E = self.ride.state_space()
        Ad, Bd, Ed = discretise(A, B, E, self.dt)
        return Ad, Bd * KN / MM, Ed / MM

    def build(self, without: frozenset | set = frozenset()):
        """Write the MathematicalProgram, leaving out the limits named in
        ``without`` (the feasibility diagnosis)."""
        c, n, dt = self.config, self.n, self.dt
        prog = MathematicalProgram()
        X = prog.NewContinuousVariables(n + 1, NX, "x")
        U = prog.NewContinuousVariables(n, NU, "u")
        Ad, Bd, Ed = self._dynamics()
        w = self.disturbance()

        # x0 = static equilibrium; x_{k+1} = Ad x_k + Bd u_k + Ed w_k.
        prog.AddBoundingBoxConstraint(np.zeros(NX), np.zeros(NX), X[0])
        # One sparse block row per interval over all variables
        # (x_0..x_N, then u_0..u_{N-1}).
        I, J, V = [], [], []
        Ad_coo, Bd_coo = sp.coo_matrix(Ad), sp.coo_matrix(Bd)
        for k in range(n):
            r0 = k * NX
            I.extend(r0 + np.arange(NX))
            J.extend((k + 1) * NX + np.arange(NX))
            V.extend(np.ones(NX))
            I.extend(r0 + Ad_coo.row)
            J.extend(k * NX + Ad_coo.col)
            V.extend(-Ad_coo.data)
            I.extend(r0 + Bd_coo.row)
            J.extend((n + 1) * NX + k * NU + Bd_coo.col)
            V.extend(-Bd_coo.data)
        all_vars = np.concatenate([X.ravel(), U.ravel()])
        Aeq = sp.csc_matrix((V, (I, J)), shape=(n * NX, len(all_vars)))
        beq = (w @ Ed.T).ravel()
        prog.AddLinearEqualityConstraint(Aeq, beq, all_vars)

        # Cost: corner heights, force, force rate, seat acceleration.
        Cc = self.ride.corner_heave_matrix  # (4, 3)
        target = self.corner_targets()
        Ch = Cc * MM / c.height_scale_m  # error / scale per state MM
        Qh = 2.0 * Ch.T @ Ch
        for k in range(1, n + 1):
            tk = target[k] / c.height_scale_m
            prog.AddQuadraticCost(
                Qh, -2.0 * Ch.T @ tk, float(tk @ tk), X[k, :3], is_convex=True
            )
        wf = c.force_weight * (KN / c.force_scale_N) ** 2
        wr = c.force_rate_weight * (KN / (dt * c.force_rate_scale_N_s)) ** 2
        D = np.hstack([-np.eye(NU), np.eye(NU)])
        Qr = 2.0 * wr * D.T @ D
        for k in range(n):
            prog.AddQuadraticCost(
                2.0 * wf * np.eye(NU), np.zeros(NU), U[k], is_convex=True
            )
            if k == 0:
                prog.AddQuadraticCost(
                    2.0 * wr * np.eye(NU), np.zeros(NU), U[0], is_convex=True
                )
            else:
                prog.AddQuadraticCost(
                    Qr,
                    np.zeros(2 * NU),
                    np.concatenate([U[k - 1], U[k]]),
                    is_convex=True,
                )
        if c.cab_acceleration_weight > 0:
            # seat acceleration (x, y, z) over an interval from the rates of
            # (z, phi, theta) at its two ends [m/s^2]
            S = self.ride.seat_acceleration_matrix() * MM / dt
            a = np.hstack([-S, S])
            Qa = 2.0 * c.cab_acceleration_weight * a.T @ a
            for k in range(n):
                prog.AddQuadraticCost(
                    Qa,
                    np.zeros(6),
                    np.concatenate([X[k, 7:10], X[k + 1, 7:10]]),
                    is_convex=True,
                )
        limits = self._add_limits(prog, X, U, w, without)
        return prog, X, U, limits

    def _limit_rows(self):
        """Each limit set in the config as (name, value, matrix, lower,
        upper, on): ``on`` is 'q' (positions of x_1..x_N), 'v' (their
        rates), 'u' (the forces) or 'tire' (built in :meth:`_add_limits`)."""
        lim, r = self.config.limits, self.ride
        T = r.stroke_matrix()
        out = []
        if lim.stroke_m > 0:
            out.append(
                (
                    "stroke_m",
                    lim.stroke_m,
                    T[:, :7],
                    -lim.stroke_m,
                    lim.stroke_m,
                    "q",
                )
            )
        if lim.stroke_rate_m_s > 0:
            out.append(
                (
                    "stroke_rate_m_s",
                    lim.stroke_rate_m_s,
                    T[:, :7],
                    -lim.stroke_rate_m_s,
                    lim.stroke_rate_m_s,
                    "v",
                )
            )
        F0 = r.strut_static_load_N
        lo = np.full(NU, -np.inf)
        hi = np.full(NU, np.inf)
        if lim.force_max_N > 0:
            hi = (lim.force_max_N - F0) / KN
        if lim.pushes_only:
            lo = -F0 / KN
        elif lim.force_min_N < 0:
            lo = (lim.force_min_N - F0) / KN
        if np.isfinite(lo).any() or np.isfinite(hi).any():
            name = (
                "force_max_N"
                if lim.force_max_N > 0
                else ("pushes_only" if lim.pushes_only else "force_min_N")
            )
            value = (
                lim.force_max_N
                if lim.force_max_N > 0
                else (0.0 if lim.pushes_only else lim.force_min_N)
            )
            out.append((name, value, np.eye(NU), lo, hi, "u"))
        if lim.tire_contact:
            out.append(
                ("tire_contact", lim.tire_load_min_N, None, None, None, "tire")
            )
        return out

    def _add_limits(self, prog, X, U, w, without: set):
        applied = {}
        n = self.n
        k_t, c_t = self.ride.tire.stiffness_N_m, self.ride.tire.damping_N_s_m
        Ft0 = self._static_tire_load_N()
        for name, value, M, lo, hi, on in self._limit_rows():
            if name in without:
                continue
            applied[name] = value
            if on == "tire":
                # tire load at knot k+1 >= the floor, road at the knot
                level = self._reference_level_m()
                road = self.road.tire_road_m[2::2] - level
                rate = w[:, 4:8]
                Mq = np.zeros((NU, NX))
                Mq[:, 3:7] = -k_t * np.eye(4)
                Mq[:, 10:14] = -c_t * np.eye(4)
                rhs = value - (Ft0[None, :] + k_t * road + c_t * rate)
                rows = [
                    (Mq * MM / KN, rhs[k] / KN, np.inf, X[k + 1])
                    for k in range(n)
                ]
                self._add_block(prog, rows)
                continue
            lo = np.broadcast_to(np.asarray(lo, float), (NU,))
            hi = np.broadcast_to(np.asarray(hi, float), (NU,))
            if on == "u":
                rows = [(M, lo, hi, U[k]) for k in range(n)]
            else:  # rows in mm (mm/s) on states in mm: order 1-100
                cols = slice(0, 7) if on == "q" else slice(7, 14)
                rows = [
                    (M, lo / MM, hi / MM, X[k + 1, cols]) for k in range(n)
                ]
            self._add_block(prog, rows)
        return applied

    @staticmethod
    def _add_block(prog, rows):
        """Add ``lo <= M v <= hi`` for each (M, lo, hi, v) of one limit, as
        one sparse constraint."""
        A = sp.block_diag(
            [sp.csc_matrix(M) for M, _, _, _ in rows], format="csc"
        )
        lo = np.concatenate(
            [np.broadcast_to(l, (M.shape[0],)) for M, l, _, _ in rows]
        )
        hi = np.concatenate(
            [np.broadcast_to(h, (M.shape[0],)) for M, _, h, _ in rows]
        )
        prog.AddLinearConstraint(
            A, lo, hi, np.concatenate([v for _, _, _, v in rows])
        )

    def _static_tire_load_N(self) -> np.ndarray:
        r = self.ride
        return r.strut_static_load_N + r.unsprung_mass_kg * r.gravity_m_s2

    # ----- solving --------------------------------------------------------
    def _solver(self):
        if self.config.solver == "osqp":
            solver, options = OsqpSolver(), SolverOptions()
            for key, value in (
                ("eps_abs", 1e-7),
                ("eps_rel", 1e-7),
                ("max_iter", 200000),
                ("polish", 1),
            ):
                options.SetOption(solver.solver_id(), key, value)
            return solver, options
        return ClarabelSolver(), SolverOptions()

    def solve(self) -> TrajoptResult:
        t0 = time.perf_counter()
        prog, X, U, limits = self.build()
        build_s = time.perf_counter() - t0
        solver, options = self._solver()
        t1 = time.perf_counter()
        with _quiet_solver():
            result = solver.Solve(prog, None, options)
        solve_s = time.perf_counter() - t1
        if not result.is_success():
            if limits:
                self._diagnose(result)
            raise RuntimeError(
                f"trajectory optimisation failed "
                f"({result.get_solution_result().name}) on "
                f"{self.terrain_name}"
            )
        x = MM * result.GetSolution(X)
        u = result.GetSolution(U)
        return self._result(
            x,
            u,
            limits,
            result,
            build_s,
            solve_s,
            prog.num_vars(),
            solver.solver_id().name(),
        )

    def _diagnose(self, failed):
        """The limits were infeasible. For each limit in turn, solve again
        without it (the others held) and name every limit whose removal
        restores a trajectory, with how far that trajectory goes past it."""
        status = failed.get_solution_result().name
        solver, options = self._solver()
        names = self._limit_names()
        needs = []
        for name in names:
            prog, X, U, _ = self.build(without={name})
            with _quiet_solver():  # failures here are expected
                result = solver.Solve(prog, None, options)
            if result.is_success():
                x = MM * result.GetSolution(X)
                needs.append(self._need_text(name, x, result.GetSolution(U)))
        if not needs:
            raise TrajoptInfeasible(
                f"infeasible on {self.terrain_name}: the limits "
                f"{', '.join(names)} together leave no trajectory, and so "
                f"does each set of all but one ({status})",
                field="trajopt.limits",
            )
        others = " (with the other limits held)" if len(names) > 1 else ""
        raise TrajoptInfeasible(
            f"infeasible on {self.terrain_name}: {'; or '.join(needs)}"
            f"{others}",
            field="trajopt.limits",
        )

    def _limit_names(self) -> list[str]:
        return [row[0] for row in self._limit_rows()]

    def _need_text(self, name, x, u):
        """'<limit> = <value> is too tight: without it ... up to <use>'."""
        lim = self.config.limits
        T = self.ride.stroke_matrix()
        if name == "stroke_m":
            use = np.max(np.abs(x[1:] @ T.T))
            return (
                f"stroke_m = {lim.stroke_m * 1e3:.1f} mm is too small "
                f"(without it the plan strokes up to {use * 1e3:.1f} mm)"
            )
        if name == "stroke_rate_m_s":
            use = np.max(np.abs(x[1:, 7:] @ T[:, :7].T))
            return (
                f"stroke_rate_m_s = {lim.stroke_rate_m_s:.3f} m/s is too "
                f"small (without it the plan moves at up to {use:.3f} "
                "m/s)"
            )
        if name == "tire_contact":
            return (
                f"tire_contact (every tire >= {lim.tire_load_min_N:.0f} "
                "N) cannot hold (without it a tire would carry less, or "
                "pull on the ground)"
            )
        F = self.ride.strut_static_load_N + KN * u
        value = {
            "force_max_N": lim.force_max_N,
            "force_min_N": lim.force_min_N,
            "pushes_only": 0.0,
        }[name]
        return (
            f"{name} = {value:.0f} N is too tight (without it the "
            f"forces span {F.min():.0f} to {F.max():.0f} N)"
        )

    # ----- the result -----------------------------------------------------
    def _result(
        self, x, u, limits, result, build_s, solve_s, n_vars, solver_name
    ) -> TrajoptResult:
        r, c = self.ride, self.config
        T = r.stroke_matrix()
        level = self._reference_level_m()
        # Forces are held over each interval: report u_k at knot k and
        # repeat the last one at the final knot.
        F = r.strut_static_load_N + KN * np.vstack([u, u[-1:]])
        stroke = x @ T.T
        stroke_rate = x[:, 7:] @ T[:, :7].T
        corner = (
            x[:, :3] @ r.corner_heave_matrix.T
            + r.corner_height_m[None, :]
            - (self.road.corner_ground_m[0::2] - level)
        )
        road = self.road.tire_road_m[0::2] - level
        # the road rate of the interval ending at each knot, as the
        # dynamics and the tire-contact limit use it
        road_rate = np.vstack([np.zeros((1, NU)), self.disturbance()[:, 4:8]])
        tire = (
            self._static_tire_load_N()[None, :]
            + r.tire.stiffness_N_m * (road - x[:, 3:7])
            + r.tire.damping_N_s_m * (road_rate - x[:, 10:14])
        )
        seat_a = (
            np.gradient(x[:, 7:10], self.dt, axis=0)
            @ r.seat_acceleration_matrix().T
        )
        cols = {"time_s": self.t}
        for i, name in enumerate(CORNERS):
            cols[f"cylinder_force_{name}_N"] = F[:, i]
            cols[f"stroke_{name}_mm"] = 1e3 * stroke[:, i]
            cols[f"stroke_rate_{name}_mm_s"] = 1e3 * stroke_rate[:, i]
            cols[f"corner_height_{name}_mm"] = 1e3 * corner[:, i]
            cols[f"tire_fz_{name}_N"] = tire[:, i]
            cols[f"road_{name}_mm"] = 1e3 * road[:, i]
        cols["heave_mm"] = 1e3 * x[:, 0]
        cols["chassis_roll_deg"] = np.degrees(x[:, 1])
        cols["chassis_pitch_deg"] = np.degrees(x[:, 2])
        for i, axis in enumerate("xyz"):
            cols[f"cab_acc_{axis}_m_s2"] = seat_a[:, i]
        plan = pd.DataFrame(cols)
        err = corner - self.scenario.optimization.equilibrium_m
        cost = {
            "height": float(np.sum(err[1:] ** 2) / c.height_scale_m**2),
            "force": float(
                c.force_weight * np.sum((KN * u / c.force_scale_N) ** 2)
            ),
            "force_rate": float(
                c.force_rate_weight
                * np.sum(
                    (
                        KN
                        * np.diff(np.vstack([np.zeros((1, NU)), u]), axis=0)
                        / (self.dt * c.force_rate_scale_N_s)
                    )
                    ** 2
                )
            ),
            "total": float(result.get_optimal_cost()),
        }
        return TrajoptResult(
            plan=plan,
            knot_period_s=self.dt,
            solver=solver_name,
            build_s=build_s,
            solve_s=solve_s,
            n_variables=n_vars,
            cost=cost,
            limits=limits,
            knot_x_m=self.road.x_m[0::2],
        )


def optimise_cylinder_forces(scenario: Scenario, **kwargs) -> TrajoptResult:
    """Solve the cylinder-force QP of ``scenario`` (its terrain, speed,
    duration, machine and ``trajopt`` settings); ``kwargs`` go to
    :class:`CylinderForceProblem` (``terrain``, ``ride``, ``road``).

    Raises :class:`TrajoptInfeasible` (an InputError naming the limit) if
    the limits leave no trajectory."""
    return CylinderForceProblem(scenario, **kwargs).solve()
