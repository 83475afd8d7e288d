"""Active cylinders that replay an optimised force plan in the full model.

::

    chassis x ──► plan_schedule ──► plan forces, stroke, stroke rate ──┐
                  (the plan at the distance travelled)                 │
    strut_state (measured stroke, stroke rate) ──────────────────────┤ mux
                                                                       ▼
           strut_force = F_plan + kp (s_plan - s) + kd (sdot_plan - sdot)
           force_breakdown = (feedforward, feedback, 0)

The plan is scheduled by the distance the chassis has travelled, not by the
clock: the drive lags the nominal launch by about 0.1 m, and at 5.36 m/s on
a 17.5 % terrace slope a clock-scheduled plan would meet the ground
~19 ms (~20 mm) early. During the stationary start the clock is used.

A plan made under a stroke limit is replayed with end stops at that
travel (the scenario's hard-stop stiffness and damping): the hardware the
plan was made for has them.

The light stroke feedback keeps the open-loop plan from drifting: the
cylinders alone have no stiffness, so any difference between the reduced
model and the full one (boom dynamics, the hydroelastic tires'
nonlinearity, lateral load) would otherwise integrate into the stroke. Its
share of the force is logged (``cylinder_feedback_force_C_N``) and
reported.
"""

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    Adder,
    MatrixGain,
    Multiplexer,
    Saturation,
)

from sprayer_drake.core.naming import CORNERS

TRAJOPT_SOLVERS = ("clarabel", "osqp")


@dataclass
class TrajoptLimits:
    """What a real active suspension can do (the constrained variant), and
    the tires' contact.

    A limit of 0 is no limit. Every limit is hard: if the terrain needs more
    than a limit allows, the optimisation reports that limit as infeasible.
    """

    stroke_m: float = 0.0
    """Cylinder stroke limit, |stroke| <= this [m] (e.g. 0.1016, 0.1524)."""
    force_max_N: float = 0.0
    """Largest cylinder push force [N]."""
    force_min_N: float = 0.0
    """Smallest cylinder force [N] when ``pushes_only`` is false and this is
    negative a pull limit; with ``pushes_only`` the floor is 0."""
    pushes_only: bool = False
    """A single-acting cylinder: force >= 0 [-]."""
    stroke_rate_m_s: float = 0.0
    """Cylinder velocity limit, |d stroke/dt| <= this [m/s] (valve flow)."""
    tire_contact: bool = True
    """Keep every tire load >= ``tire_load_min_N`` [-]. Not an actuator
    limit but physics: the linear tire model would otherwise pull the wheel
    down onto the ground. Off only to study the unconstrained ride-model
    optimum."""
    tire_load_min_N: float = 4000.0
    """Smallest tire load a plan may use [N]: ~10 % of the static load, so
    no plan balances the machine on lifting wheels (a replay could not
    follow it, nor could a real machine steer or brake)."""


@dataclass
class TrajoptConfig:
    """The trajectory optimisation of ideal cylinder forces
    (:mod:`sprayer_drake.trajopt`) and its replay in the full model.

    Cost per knot: (corner height error / height_scale_m)^2 summed over the
    corners, + force_weight * (force deviation / force_scale_N)^2
    + force_rate_weight * (force change per second / force_rate_scale_N_s)^2
    + cab_acceleration_weight * (seat acceleration / 1 m/s^2)^2 (x, y, z).
    """

    knot_period_s: float = 0.01
    """Knot spacing [s] (<= 10 ms; see docs/trajopt.md)."""
    height_scale_m: float = 0.001
    """Corner height error that costs 1 [m]."""
    force_weight: float = 1.0e-3
    """Weight of the force deviation from static [-]."""
    force_scale_N: float = 1.0e4
    """Force deviation that costs ``force_weight`` [N]."""
    force_rate_weight: float = 1.0e-2
    """Weight of the force rate [-]."""
    force_rate_scale_N_s: float = 1.0e5
    """Force rate that costs ``force_rate_weight`` [N/s]."""
    cab_acceleration_weight: float = 0.0
    """Weight of the seat's acceleration, all three axes (1 m/s^2 costs
    this) [-]; 0 = the paper's objective (terrain following only)."""
    solver: str = "clarabel"
    """QP solver: clarabel (interior point) or osqp (first order)."""
    limits: TrajoptLimits = field(default_factory=TrajoptLimits)
    replay_stroke_kp_N_m: float = 1.0e5
    """Replay feedback: force per stroke error from the plan [N/m]."""
    replay_stroke_kd_N_s_m: float = 2.6e4
    """Replay feedback: force per stroke-rate error [N/(m/s)]."""


BREAKDOWN_NAMES = (
    "cylinder_feedforward_force",
    "cylinder_feedback_force",
    "hard_stop_force",
)
"""RunLog column stems of the three force_breakdown blocks."""


class PlanSchedule(LeafSystem):
    """The plan at the chassis' distance travelled.

    Input ``chassis_x`` (1) [m]: world x of the chassis frame.
    Output ``plan`` (12): cylinder forces [N] (held over each knot
    interval, as the optimiser assumed), then planned strokes [m] and stroke
    rates [m/s] (interpolated), FL, FR, RL, RR.

    ``plan_x_m`` is the nominal distance travelled at each knot (non-
    decreasing); ``start_s`` the end of the stationary start.
    """

    def __init__(
        self, plan: pd.DataFrame, plan_x_m: np.ndarray, start_s: float
    ):
        super().__init__()
        self._t = plan["time_s"].to_numpy()
        self._forces = np.column_stack(
            [plan[f"cylinder_force_{c}_N"] for c in CORNERS]
        )
        self._ref = np.column_stack(
            [1e-3 * plan[f"stroke_{c}_mm"] for c in CORNERS]
            + [1e-3 * plan[f"stroke_rate_{c}_mm_s"] for c in CORNERS]
        )
        moving = self._t > start_s
        self._x0 = float(plan_x_m[0])
        self._moving_x = np.asarray(plan_x_m, float)[moving] - self._x0
        self._moving_t = self._t[moving]
        self._start_s = start_s
        self._x_port = self.DeclareVectorInputPort("chassis_x", 1)
        self.DeclareVectorOutputPort("plan", 12, self._calc)

    def plan_time_s(self, t: float, x: float) -> float:
        """The plan's time for clock ``t`` and chassis x ``x``: the clock
        until the launch, then the knot time whose nominal distance is the
        distance travelled (never earlier than the launch)."""
        if t <= self._start_s:
            return t
        travelled = x - self._x0
        return max(
            self._start_s,
            float(np.interp(travelled, self._moving_x, self._moving_t)),
        )

    def _calc(self, context, output: BasicVector):
        tp = self.plan_time_s(
            context.get_time(), float(self._x_port.Eval(context)[0])
        )
        t = self._t
        k = int(
            np.clip(np.searchsorted(t, tp, side="right") - 1, 0, len(t) - 1)
        )
        # the references interpolated linearly between knots k and k + 1,
        # all eight at once (np.interp's formula; this runs every step)
        i = min(k, len(t) - 2)
        dt = min(max(tp - t[i], 0.0), t[i + 1] - t[i])
        ref = (
            self._ref[i]
            + (self._ref[i + 1] - self._ref[i]) / (t[i + 1] - t[i]) * dt
        )
        output.SetFromVector(np.concatenate([self._forces[k], ref]))


def _limited(builder: DiagramBuilder, force, lo: float, hi: float):
    """``force`` (4) [N] through a Saturation at [lo, hi]."""
    saturation = builder.AddNamedSystem(
        "cylinder_force_limit", Saturation(np.full(4, lo), np.full(4, hi))
    )
    builder.Connect(force.get_output_port(), saturation.get_input_port())
    return saturation


def build_cylinder_replay(
    plan: pd.DataFrame,
    plan_x_m: np.ndarray,
    start_s: float,
    chassis_x_index: int,
    n_state: int,
    kp_N_m: float,
    kd_N_s_m: float,
    end_stops=None,
    force_range_N: tuple[float, float] | None = None,
):
    """The ``active_cylinders`` diagram: inputs ``strut_state`` (8) and
    ``plant_state`` (n_state; x of the chassis at ``chassis_x_index``),
    outputs ``strut_force`` (4) and ``force_breakdown`` (12: feedforward,
    feedback, end stops) [N].

    ``end_stops``, a
    :class:`~sprayer_drake.suspension.air_spring.ChassisSuspension` with
    only its hard stops on, adds the cylinders' end stops (a plan made
    for a stroke limit is replayed on hardware with that travel).

    ``force_range_N`` (lowest, highest) [N], the plan's force limits, holds
    the whole cylinder force, feedback included, inside them (Drake's
    ``Saturation``); the feedback block is then what the limit left of it.
    """
    builder = DiagramBuilder()
    pick = np.zeros((1, n_state))
    pick[0, chassis_x_index] = 1.0
    chassis_x = builder.AddNamedSystem("chassis_x", MatrixGain(pick))
    schedule = builder.AddNamedSystem(
        "plan_schedule", PlanSchedule(plan, plan_x_m, start_s)
    )
    builder.Connect(chassis_x.get_output_port(), schedule.get_input_port())
    mux = builder.AddNamedSystem("cylinder_mux", Multiplexer([12, 8]))
    builder.Connect(schedule.get_output_port(), mux.get_input_port(0))
    K = np.hstack([kp_N_m * np.eye(4), kd_N_s_m * np.eye(4)])
    I, Z = np.eye(4), np.zeros((4, 8))
    total = np.hstack([I, K, -K])
    breakdown = np.vstack(
        [
            np.hstack([I, Z, Z]),
            np.hstack([np.zeros((4, 4)), K, -K]),
            np.zeros((4, 20)),
        ]
    )
    force = builder.AddNamedSystem("cylinder_force", MatrixGain(total))
    builder.Connect(mux.get_output_port(), force.get_input_port())
    if force_range_N is None:
        parts = builder.AddNamedSystem(
            "cylinder_force_breakdown", MatrixGain(breakdown)
        )
        builder.Connect(mux.get_output_port(), parts.get_input_port())
    else:
        lo, hi = force_range_N
        force = _limited(builder, force, lo, hi)
        limited = builder.AddNamedSystem(
            "cylinder_limited_mux", Multiplexer([12, 4])
        )
        builder.Connect(schedule.get_output_port(), limited.get_input_port(0))
        builder.Connect(force.get_output_port(), limited.get_input_port(1))
        parts = builder.AddNamedSystem(
            "cylinder_force_breakdown",
            MatrixGain(
                np.vstack(
                    [
                        np.hstack([I, np.zeros((4, 12))]),
                        np.hstack([-I, np.zeros((4, 8)), I]),
                        np.zeros((4, 16)),
                    ]
                )
            ),
        )
        builder.Connect(limited.get_output_port(), parts.get_input_port())
    builder.ExportInput(mux.get_input_port(1), "strut_state")
    builder.ExportInput(chassis_x.get_input_port(), "plant_state")
    if end_stops is None:
        builder.ExportOutput(force.get_output_port(), "strut_force")
        builder.ExportOutput(parts.get_output_port(), "force_breakdown")
    else:
        stops = builder.AddNamedSystem("cylinder_end_stops", end_stops)
        builder.ConnectInput("strut_state", stops.GetInputPort("strut_state"))
        total_sum = builder.AddNamedSystem("cylinder_force_sum", Adder(2, 4))
        parts_sum = builder.AddNamedSystem(
            "cylinder_breakdown_sum", Adder(2, 12)
        )
        builder.Connect(force.get_output_port(), total_sum.get_input_port(0))
        builder.Connect(
            stops.GetOutputPort("strut_force"), total_sum.get_input_port(1)
        )
        builder.Connect(parts.get_output_port(), parts_sum.get_input_port(0))
        builder.Connect(
            stops.GetOutputPort("force_breakdown"), parts_sum.get_input_port(1)
        )
        builder.ExportOutput(total_sum.get_output_port(), "strut_force")
        builder.ExportOutput(parts_sum.get_output_port(), "force_breakdown")
    diagram = builder.Build()
    diagram.set_name("active_cylinders")
    return diagram
