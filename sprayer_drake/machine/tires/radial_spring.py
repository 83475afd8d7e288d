"""``tire: {model: radial_spring}``: a fast enveloping ride tire, computed
by one Python system per tire group, its law one compiled call per step
(:mod:`.radial_spring_law`), instead of Drake's hydroelastic contact.

The vertical law is the radial-spring tire (Davis 1974, "A radial-spring
terrain-enveloping tire model", Vehicle System Dynamics 3; the ride
model family of Badalamenti & Doyle 1988): each tire is a fan of radial
springs in the wheel's plane (``spokes`` over ±``arc_deg`` from straight
down), repeated on ``tracks`` lines across its section. A spring whose
tip is below the terrain's exact ``height(x, y)`` (the surface the
hydroelastic tire meets: the same triangulated grid) is compressed by the
depth over the cosine of its angle, and pushes the wheel centre back along
itself with ``k d^n``. So a tire straddling a step or a ridge is pushed
up and back, as a real tire envelops an obstacle, and a tire over a
twisting field is loaded unevenly across its section. The springs'
exponent ``n`` and stiffness are fitted per tire radius to the
hydroelastic tire's flat-ground load-deflection (``load_N`` against
``deflection_m``, measured on the static rig, :func:`~sprayer_drake.
machine.tire_rig.load_deflection`); the fit is within 6 %, so each
evaluation then scales the fan's load to the measured curve exactly, at
the flat-ground deflection that gives the same fan load: the springs
give the load's distribution over the patch and its direction, the
measurement its size. Each spring is damped as the hydroelastic tire is
in SAP, by its relaxation time times its local stiffness.

The tangential law is a regularised Coulomb friction at the contact
centre (the spring forces' centroid): the slip velocity of the wheel's
material point there, ``v_s``, is resisted with ``-c v_s`` up to the
friction limit ``mu F_n``. ``c`` is set per tire and direction so that
the explicit force stays stable at the plant's step: ``c = slip_damping_
factor / (dt * g)``, with ``g`` the plant's mobility at the contact point
in that direction (``J M^-1 J^T`` at the standing pose), summed over its
couplings to every tire of the machine (a Gershgorin bound: the tires
push one chassis, so the explicit forces of all of them together must be
stable, not each alone). Along the rolling direction the wheel's spin
inertia dominates ``g`` (regular tire: 195 kg of effective mass, so at
the default factor a slip stiffness ``C = c v`` of 12-14 times the rated
load per unit slip at the paper's 4.5-5.4 m/s, stiffer than the 5-10 of
agricultural radials, toward the hydroelastic reference's stiction);
across it, the chassis's sideways and roll motion does. No lateral
relaxation length. A constant rolling resistance
``rolling_resistance`` x ``F_n`` opposes the rolling direction (the
hydroelastic tire's grows in proportion to speed, 0.75 % at 1 m/s to
4.6 % at 5.36 m/s, from its contact dissipation: docs/trajopt.md; the
default is its value at the paper's speeds).

The tire's collision geometry loses its proximity role (SAP computes no
tire contact at all); its shape, pose and the wheel's inertia give the
radius, width and spin inertia. docs/performance.md, "A fast tire tier",
compares it with the hydroelastic reference.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import Cylinder, Role
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce, SpatialVelocity
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import BodyIndex, JacobianWrtVariable
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from sprayer_drake.core.errors import InputError
from sprayer_drake.machine.tires.base import (
    TireConfig,
    TireOutputs,
    TireSite,
    TireTemplate,
    register,
)

REGULAR_LOAD_N = (16e3, 24e3, 31333.0, 33168.0, 40e3, 64e3, 96e3)
"""Loads of the regular tire's measured load-deflection [N]."""
REGULAR_DEFLECTION_M = (0.0324, 0.0422, 0.0503, 0.0523, 0.0600, 0.0870, 0.1264)
"""The hydroelastic regular tire's static deflection at those loads [m]
(static rig, SDF mesh hint 0.2 m; docs/optimization.md, "The optimization
tire")."""


@dataclass
class RadialSpringTireConfig(TireConfig):
    """The radial-spring ride tire (module docstring)."""

    model: str = "radial_spring"
    load_N: list[float] = field(default_factory=lambda: list(REGULAR_LOAD_N))
    """Loads of the load-deflection the fan is fitted to [N]."""
    deflection_m: list[float] = field(
        default_factory=lambda: list(REGULAR_DEFLECTION_M)
    )
    """Static deflection at each of ``load_N`` [m] (the hydroelastic
    regular tire's; the optimization tire was built to have the same)."""
    spokes: int = 15
    """Radial springs per track [-], spread evenly over ±``arc_deg``."""
    arc_deg: float = 40.0
    """Half-angle of the fan from straight down [deg]: the whole contact
    patch lies within it up to a deflection of R (1 - cos arc), 218 mm on
    the regular tire and 109 mm on the half-size optimization tire."""
    tracks: int = 3
    """Lines of springs across the section [-] (at -1/3, 0, +1/3 of the
    width for three)."""
    relaxation_time_s: float = 0.005
    """Damping of each spring: this times its local stiffness [s] (the
    hydroelastic tire's SAP relaxation time)."""
    step_damping: bool = False
    """Add the plant's step to the relaxation time: the damping the
    reference's implicit contact step adds to every contact mode (about
    omega dt / 2, backward Euler), which a force computed explicitly from
    the step's start lacks (symplectic Euler adds none). Off by default,
    as the tier was validated; on, it halves the tier's excess comfort
    on undamped optimization legs (docs/performance.md, "The fast tier on
    undamped legs")."""
    friction: float = 0.8
    """Tire-terrain friction coefficient [-] (the SDF's)."""
    slip_damping_factor: float = 1.0
    """The slip damping in units of ``1 / (dt g)`` [-], with ``g`` the
    plant's mobility at the tire's contact point along (or across) the
    rolling direction summed over its couplings to every tire's contact
    (:func:`contact_mobility`). The eigenvalues of ``dt G C`` of all the
    tires together are then at most this factor: the explicit forces are
    stable below 2, and 1 stops the stiffest coupled slip in one step,
    the nearest a viscous law gets to the hydroelastic tire's stiction
    with a margin of 2 (docs/performance.md, "A fast tire tier")."""
    rolling_resistance: float = 0.04
    """Rolling-resistance coefficient [-]: the hydroelastic reference's at
    the paper's 4.47-5.36 m/s (3.9-4.6 %, docs/trajopt.md), held constant
    (a radial's on firm ground hardly depends on speed; the hydroelastic
    tire's is proportional to it, from its contact dissipation)."""


def fan_directions(spokes: int, arc_deg: float) -> np.ndarray:
    """The springs' angles from straight down [rad], (spokes,)."""
    return np.radians(np.linspace(-arc_deg, arc_deg, spokes))


def flat_ground_load(
    deflection_m, radius_m: float, theta: np.ndarray, k: float, n: float
) -> np.ndarray:
    """Vertical load of one track of springs [N] pressed ``deflection_m``
    into flat ground (each spring's tip R cos(theta) below the centre)."""
    d = np.asarray(deflection_m, dtype=float)[..., None]
    depth = np.maximum(0.0, d - radius_m * (1.0 - np.cos(theta)))
    radial = depth / np.cos(theta)
    return (k * radial**n * np.cos(theta)).sum(axis=-1)


def fit_springs(
    load_N, deflection_m, radius_m: float, theta: np.ndarray
) -> tuple[float, float]:
    """``k`` [N/m^n] and ``n`` [-] of one track's springs so that its flat
    ground load matches ``load_N`` at ``deflection_m`` (least squares in
    log load; ``n`` on a grid, ``k`` in closed form for each)."""
    F = np.asarray(load_N, dtype=float)
    best = (math.inf, 0.0, 0.0)
    for n in np.linspace(0.5, 2.5, 401):
        unit = flat_ground_load(deflection_m, radius_m, theta, 1.0, n)
        if np.any(unit <= 0.0):
            continue
        log_k = float(np.mean(np.log(F) - np.log(unit)))
        error = float(np.sum((np.log(F) - np.log(unit) - log_k) ** 2))
        if error < best[0]:
            best = (error, math.exp(log_k), float(n))
    if not math.isfinite(best[0]):
        raise InputError(
            "the load-deflection cannot be fitted: a deflection is beyond "
            "the fan's reach",
            field="tire.deflection_m",
        )
    return best[1], best[2]


ARC_DEG_MAX = 80.0
"""Largest fan half-angle [deg]."""
SLIP_DAMPING_FACTOR_MAX = 1.5
"""Largest ``slip_damping_factor`` accepted [-] (unstable at 2; the bound
is the standing pose's, so a margin is kept for the poses a run visits)."""
ROW_WIDTH = 10
"""Columns of a tire's row (:meth:`RadialSpringTires.evaluate`)."""
DEFLECTION_TABLE_M = np.linspace(0.0, 0.3, 601)
"""Flat-ground deflections of the lookup tables [m]."""
FAN_LOAD_GRID_N = np.logspace(1.0, 6.5, 1101)
"""Fan loads of the scale lookup [N] (10 N to 3.2 MN, 0.5 % apart)."""
SCALE_GRID = np.array(
    [
        FAN_LOAD_GRID_N[0],
        np.log(FAN_LOAD_GRID_N[0]),
        np.log(FAN_LOAD_GRID_N[1]) - np.log(FAN_LOAD_GRID_N[0]),
        len(FAN_LOAD_GRID_N),
    ]
)
"""That grid as the compiled law reads it: its first load [N], its log,
the log step and the number of loads."""


def measured_load(deflection_m, load_N, table_deflection_m) -> np.ndarray:
    """The measured load-deflection at ``deflection_m`` [N]: log-log
    interpolation, extended as the end segments' power laws; 0 at 0."""
    d = np.asarray(deflection_m, dtype=float)
    log_d, log_F = np.log(table_deflection_m), np.log(load_N)
    slope_lo = (log_F[1] - log_F[0]) / (log_d[1] - log_d[0])
    slope_hi = (log_F[-1] - log_F[-2]) / (log_d[-1] - log_d[-2])
    with np.errstate(divide="ignore"):
        x = np.log(np.maximum(d, 1e-12))
    inside = np.interp(x, log_d, log_F)
    below = log_F[0] + slope_lo * (x - log_d[0])
    above = log_F[-1] + slope_hi * (x - log_d[-1])
    y = np.where(x < log_d[0], below, np.where(x > log_d[-1], above, inside))
    return np.where(d > 0.0, np.exp(y), 0.0)


def contact_mobility(plant, context, bodies, terrain) -> np.ndarray:
    """The plant's mobility ``J M^-1 J^T`` [1/kg] at the ground point
    beneath each of ``bodies``' origins, along world x and y, in
    ``context``: (2n, 2n), rows and columns ordered (body 0 x, body 0 y,
    body 1 x, ...). Its (i, j) entry is the velocity change at contact i
    per unit impulse at contact j."""
    rows: list[np.ndarray] = []
    for body in bodies:
        X_WB = plant.EvalBodyPoseInWorld(context, body)
        p_W = X_WB.translation().copy()
        p_W[2] = float(terrain.height(p_W[0], p_W[1]))
        J = plant.CalcJacobianTranslationalVelocity(
            context,
            JacobianWrtVariable.kV,
            body.body_frame(),
            X_WB.inverse().multiply(p_W),
            plant.world_frame(),
            plant.world_frame(),
        )
        rows.extend((J[0], J[1]))
    J = np.array(rows)
    M = plant.CalcMassMatrix(context)
    return J @ np.linalg.solve(M, J.T)


def stable_slip_damping(
    plant, bodies, machine_bodies, terrain, factor: float, step_s: float
) -> np.ndarray:
    """Slip damping [N s/m] (n, 2: along, across the rolling direction) of
    the tires on ``bodies`` that keeps the explicit friction forces of
    every tire on ``machine_bodies`` stable at the step ``step_s`` [s]
    together: ``factor / (step_s * g_i)``, with ``g_i`` the row sum of the
    absolute mobility at the standing pose (:func:`contact_mobility`).
    ``G`` is symmetric, so each column of ``step_s G C`` sums to at most
    ``factor`` in absolute value and, by Gershgorin, so do its
    eigenvalues.
    The machine stands heading +x, so world x and y are the tires' along
    and across directions there."""
    machine = list(machine_bodies)
    G = contact_mobility(plant, plant.CreateDefaultContext(), machine, terrain)
    bound = np.abs(G).sum(axis=1).reshape(len(machine), 2)
    index = {int(b.index()): k for k, b in enumerate(machine)}
    own = np.array([bound[index[int(b.index())]] for b in bodies])
    return factor / (step_s * own)


@dataclass
class TireGeometry:
    """What the template reads of one tire at configure time."""

    body: Any
    p_BC: np.ndarray
    """Tire centre in the wheel body's frame [m]."""
    axle_B: np.ndarray
    """Unit axle direction in the wheel body's frame."""
    radius_m: float
    width_m: float


class RadialSpringTires(LeafSystem):
    """The radial-spring tires of one tire group, all in one evaluation.

    Input ports ``body_poses`` and ``body_spatial_velocities`` (the
    plant's, world frame). Output ports ``spatial_forces`` (a list of
    ``ExternallyAppliedSpatialForce``, one per tire in contact, applied
    at its contact centre) and ``tire_fz`` (n) [N]: the upward force of
    the terrain on each tire.
    """

    def __init__(
        self,
        tires: list[TireGeometry],
        config: RadialSpringTireConfig,
        terrain,
        slip_damping_N_s_m: np.ndarray,
        step_s: float = 0.0,
    ):
        """``slip_damping_N_s_m`` (n, 2): each tire's slip damping along
        and across its rolling direction [N s/m]
        (:func:`stable_slip_damping`); ``step_s``: the plant's step [s],
        added to the relaxation time with ``config.step_damping``."""
        super().__init__()
        c = config
        self._bodies = [int(t.body.index()) for t in tires]
        theta = fan_directions(c.spokes, c.arc_deg)
        fits = [
            fit_springs(c.load_N, c.deflection_m, t.radius_m, theta)
            for t in tires
        ]
        # flat-ground tables per tire: the fan's own load, and the measured
        # load, at each deflection (the fan's springs give the shape of
        # the load over the patch, the measurement its size)
        fan_table = np.array(
            [
                flat_ground_load(DEFLECTION_TABLE_M, t.radius_m, theta, k, n)
                for t, (k, n) in zip(tires, fits)
            ]
        )
        measured_table = measured_load(
            DEFLECTION_TABLE_M,
            np.asarray(c.load_N, dtype=float),
            np.asarray(c.deflection_m, dtype=float),
        )
        # per tire, the factor from a fan load to the measured load at the
        # flat-ground deflection of that fan load, on one log grid of fan
        # loads: one lookup per tire and step
        equivalent = np.array(
            [
                np.interp(FAN_LOAD_GRID_N, table, DEFLECTION_TABLE_M)
                for table in fan_table
            ]
        )
        scale_table = (
            np.interp(equivalent, DEFLECTION_TABLE_M, measured_table)
            / FAN_LOAD_GRID_N
        )
        # the centres of ``tracks`` equal strips across the section
        strips = (np.arange(c.tracks) + 0.5) / c.tracks - 0.5
        track = strips[None, :] * np.array([t.width_m for t in tires])[:, None]
        self._slip_damping = np.asarray(slip_damping_N_s_m, dtype=float)
        # numba is imported with the first radial-spring tire, not with
        # the package (a hydroelastic run never needs it)
        from sprayer_drake.machine.tires.radial_spring_law import (
            radial_spring_rows,
        )

        self._law: Callable[..., np.ndarray] = radial_spring_rows
        # the law's arguments after the wheels' state, in its order
        self._law_constants = tuple(
            np.ascontiguousarray(a, dtype=float)
            for a in (
                [t.p_BC for t in tires],
                [t.axle_B for t in tires],
                [t.radius_m for t in tires],
                track,
                np.cos(theta),
                np.sin(theta),
                # each track carries its share of the load
                [k / c.tracks for k, _ in fits],
                [n for _, n in fits],
                (
                    c.relaxation_time_s + (step_s if c.step_damping else 0.0),
                    c.friction,
                    c.rolling_resistance,
                ),
                self._slip_damping,
                scale_table.ravel(),
                SCALE_GRID,
                *terrain.lookup_arrays,
            )
        )
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", Value([RigidTransform()])
        )
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", Value([SpatialVelocity()])
        )
        # one evaluation per context, shared by both outputs (a logger at
        # every step would otherwise pull the whole law a second time)
        self._rows = self.DeclareCacheEntry(
            "tire forces",
            ValueProducer(
                allocate=lambda: Value(np.zeros((len(tires), ROW_WIDTH))),
                calc=self._calc_rows,
            ),
            {
                self._poses.ticket(),
                self._velocities.ticket(),
            },
        )
        self._applied = []
        for b in self._bodies:
            applied = ExternallyAppliedSpatialForce()
            applied.body_index = BodyIndex(b)
            applied.p_BoBq_B = np.zeros(3)
            self._applied.append(applied)
        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: Value([ExternallyAppliedSpatialForce()]),
            self._calc_forces,
        )
        self.DeclareVectorOutputPort("tire_fz", len(tires), self._calc_fz)

    def evaluate(self, X: np.ndarray, V: np.ndarray) -> np.ndarray:
        """Per tire (rows): contact centre (3, world) [m], force on the
        wheel there (3, world) [N], the upward load [N] and the force's
        moment about the wheel body's origin (3, world) [N m], for wheel
        body poses ``X`` (n, 3, 4) and spatial velocities ``V`` (n, 6:
        angular, translational, world). A tire out of contact has a row
        of zeros.

        The law is compiled (:mod:`.radial_spring_law`): it runs at every
        step of the plant."""
        out = np.empty((len(self._bodies), ROW_WIDTH))
        return self._law(
            np.ascontiguousarray(X, dtype=float),
            np.ascontiguousarray(V, dtype=float),
            *self._law_constants,
            out,
        )

    def _calc_rows(self, context, value) -> None:
        poses: Any = self._poses.Eval(context)
        velocities: Any = self._velocities.Eval(context)
        X = np.array([poses[b].GetAsMatrix34() for b in self._bodies])
        V = np.array([velocities[b].get_coeffs() for b in self._bodies])
        value.set_value(self.evaluate(X, V))

    def _evaluate(self, context) -> np.ndarray:
        rows: Any = self._rows.Eval(context)
        return rows

    def _calc_forces(self, context, output) -> None:
        # applied at each wheel body's origin, with the moment about it
        # (the same force system as at the contact centre, without a pose
        # inverse per tire and step); the objects are made once
        rows = self._evaluate(context)
        forces = []
        for applied, row in zip(self._applied, rows):
            if row[6] <= 0.0 and not row[3:6].any():
                continue
            applied.F_Bq_W = SpatialForce(row[7:10], row[3:6])
            forces.append(applied)
        output.set_value(forces)

    def _calc_fz(self, context, output: BasicVector) -> None:
        output.SetFromVector(self._evaluate(context)[:, 6])


@register
class RadialSpringTire(TireTemplate):
    """The radial-spring ride tire; one Python system for the group."""

    config_type = RadialSpringTireConfig
    config: RadialSpringTireConfig

    def for_leg(
        self,
        radius_m,
        stiffness_factor,
        standing_load_N,
        standing_deflection_m,
    ):
        """The config's load-deflection with its loads times the factor and
        its deflections scaled to the measured standing deflection (the
        meshed hydroelastic leg deflects up to 8 % less than the regular
        tire's curve says at its load: so the corners stand where the
        reference's do); the fan widened where it would not reach twice
        the standing deflection (the 0.2 m leg: 60.5 deg; the regular and
        the half-diameter wheels keep the 40)."""
        c = self.config
        loads = [stiffness_factor * f for f in c.load_N]
        curve_m = float(
            measured_load(
                standing_load_N,
                np.asarray(c.deflection_m, dtype=float),
                np.asarray(loads),
            )
        )
        shrink = standing_deflection_m / curve_m
        reach = min(1.0, 2.0 * standing_deflection_m / radius_m)
        arc_deg = max(c.arc_deg, math.degrees(math.acos(1.0 - reach)))
        return type(self)(
            replace(
                c,
                load_N=loads,
                deflection_m=[shrink * d for d in c.deflection_m],
                arc_deg=min(arc_deg, ARC_DEG_MAX),
            )
        )

    @classmethod
    def validate(cls, config: TireConfig, source: str, where: str) -> None:
        assert isinstance(config, RadialSpringTireConfig)

        def fail(message: str, name: str) -> None:
            raise InputError(message, source=source, field=f"{where}.{name}")

        c = config
        if len(c.load_N) != len(c.deflection_m) or len(c.load_N) < 2:
            fail(
                "needs as many deflections as loads, at least two "
                f"(got {len(c.load_N)} loads, {len(c.deflection_m)} "
                "deflections)",
                "deflection_m",
            )
        for name in ("load_N", "deflection_m"):
            values = getattr(c, name)
            if not all(math.isfinite(v) and v > 0 for v in values):
                fail("every value must be > 0", name)
            if list(values) != sorted(values) or len(set(values)) != len(
                values
            ):
                fail("must increase", name)
        if not 3 <= c.spokes <= 101:
            fail(f"must lie in [3, 101], got {c.spokes}", "spokes")
        if not 1 <= c.tracks <= 11:
            fail(f"must lie in [1, 11], got {c.tracks}", "tracks")
        if not (math.isfinite(c.arc_deg) and 5.0 <= c.arc_deg <= ARC_DEG_MAX):
            fail(
                f"must lie in [5, {ARC_DEG_MAX:g}] deg, got {c.arc_deg}",
                "arc_deg",
            )
        for name, top in (
            ("relaxation_time_s", 0.1),
            ("friction", 3.0),
            ("rolling_resistance", 0.2),
        ):
            value = getattr(c, name)
            if not (math.isfinite(value) and 0.0 <= value <= top):
                fail(f"must lie in [0, {top}], got {value}", name)
        if not (
            math.isfinite(c.slip_damping_factor)
            and 0.0 < c.slip_damping_factor <= SLIP_DAMPING_FACTOR_MAX
        ):
            fail(
                f"must lie in (0, {SLIP_DAMPING_FACTOR_MAX}] (the explicit "
                f"forces are unstable at 2), got {c.slip_damping_factor}",
                "slip_damping_factor",
            )

    def configure(self, plant, scene_graph, sites: list[TireSite]) -> None:
        inspector = scene_graph.model_inspector()
        self._tires: list[TireGeometry] = []
        for site in sites:
            cylinders = [
                g
                for g in site.geometries
                if isinstance(inspector.GetShape(g), Cylinder)
            ]
            if len(cylinders) != 1:
                raise InputError(
                    "the radial-spring tire replaces one cylinder tire "
                    f"geometry per wheel, found {len(cylinders)}",
                    field="tire.model",
                )
            (g,) = cylinders
            shape = inspector.GetShape(g)
            X_BG = inspector.GetPoseInFrame(g)
            axle_B = X_BG.rotation().matrix()[:, 2]
            self._tires.append(
                TireGeometry(
                    body=site.body,
                    p_BC=X_BG.translation(),
                    axle_B=axle_B,
                    radius_m=shape.radius(),
                    width_m=shape.length(),
                )
            )
            for geometry in site.geometries:
                scene_graph.RemoveRole(
                    plant.get_source_id(), geometry, Role.kProximity
                )

    def add_to_diagram(
        self, builder, plant, sites, terrain, name, machine_sites=None
    ):
        step = plant.time_step() if plant.time_step() > 0 else 0.002
        damping = stable_slip_damping(
            plant,
            [t.body for t in self._tires],
            [s.body for s in (machine_sites or sites)],
            terrain,
            self.config.slip_damping_factor,
            step,
        )
        tires = builder.AddNamedSystem(
            name,
            RadialSpringTires(
                self._tires, self.config, terrain, damping, step
            ),
        )
        builder.Connect(
            plant.get_body_poses_output_port(),
            tires.GetInputPort("body_poses"),
        )
        builder.Connect(
            plant.get_body_spatial_velocities_output_port(),
            tires.GetInputPort("body_spatial_velocities"),
        )
        return TireOutputs(
            vertical_load=tires.GetOutputPort("tire_fz"),
            spatial_forces=tires.GetOutputPort("spatial_forces"),
        )
