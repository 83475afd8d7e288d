"""Scenario: every choice of one run, as typed dataclasses loaded from YAML.

A scenario file holds any subset of the fields below; the rest keep their
defaults. Units are SI and carried in the field names. Loading goes through
Drake's :func:`pydrake.common.yaml.yaml_load_typed` (which also reads the
:class:`MultibodyPlantConfig`), after a walk over the YAML that turns unknown
keys and wrong types into a one-line :class:`InputError` naming file and field.

Example (``scenarios/flat_settle.yaml``)::

    suspension: baseline
    terrain: flat
    duration_s: 5.0
    plant:
      time_step: 0.002
"""

import dataclasses
import math
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict

import yaml
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig

from sprayer_drake.errors import InputError
from sprayer_drake.terrain_library import (
    ASSUMED_ACCELERATION_M_S2,
    INITIALISATION_S,
)

SUSPENSIONS = ("baseline", "optimized", "trajopt_replay")
TRAJOPT_SOLVERS = ("clarabel", "osqp")
CONTACT_MODELS = ("hydroelastic", "point")
CONTACT_APPROXIMATIONS = ("sap", "lagged", "similar", "tamsi")


@dataclass
class AirSpringConfig:
    """Nonlinear air spring and damper acting along each strut.

    Gas law (see :mod:`sprayer_drake.air_spring`): polytropic gas in a volume
    ``V(s) = V0 + A0*s + A1*s**2/2`` over an effective area
    ``A(s) = A0 + A1*s`` (s = stroke, positive = extension). The absolute
    charge pressure at nominal stroke is derived from the static corner load,
    so the spring carries the machine at nominal stroke by construction.
    """

    effective_area_m2: float = 0.05
    """A0, effective area at nominal stroke [m^2]."""
    effective_area_gradient_m: float = -0.05
    """A1 = dA/ds [m^2/m]: a rolling-lobe piston's area grows in compression."""
    gas_volume_nominal_m3: float = 0.020
    """V0, gas volume (bellows + reservoir) at nominal stroke [m^3]."""
    polytropic_exponent: float = 1.3
    """n in p*V^n = const [-]; 1 = isothermal, 1.4 = adiabatic air."""
    atmospheric_pressure_Pa: float = 101325.0
    """Ambient absolute pressure [Pa]."""
    damping_compression_N_s_m: float = 8000.0
    """Damper coefficient while the strut compresses [N/(m/s)]."""
    damping_rebound_N_s_m: float = 16000.0
    """Damper coefficient while the strut extends [N/(m/s)]."""


@dataclass
class HardStopConfig:
    """Compression (air-spring bump stop) and extension (spindle) hard stops."""

    travel_m: float = 0.1016
    """Stops engage at stroke = +/- travel [m] (paper: +/-101.6 mm)."""
    stiffness_N_m: float = 1.0e7
    """Contact stiffness once engaged [N/m]."""
    damping_N_s_m: float = 3.0e4
    """Contact damping once engaged [N/(m/s)]; a stop only pushes."""


@dataclass
class DriveConfig:
    """Hydrostatic four-wheel drive: speed profile, speed and yaw control.

    Speed profile: stationary (held) until ``start_s``, then a ramp at
    ``acceleration_m_s2`` to the scenario's ``speed_m_s``. Straight-line
    keeping by differential torque (right vs left wheels), the only yaw
    input a machine without steered corners has.
    """

    start_s: float = INITIALISATION_S
    """End of the stationary initialisation [s] (paper: 5 s)."""
    acceleration_m_s2: float = ASSUMED_ACCELERATION_M_S2
    """Launch acceleration [m/s^2] (the terrains are placed with it)."""
    speed_kp_N_s_m: float = 1.5e5
    """Proportional gain, traction force per speed error [N/(m/s)]."""
    speed_ki_N_m: float = 1.0e5
    """Integral gain, traction force per integrated speed error [N/m]."""
    heading_kp_N_m_rad: float = 1.5e5
    """Yaw moment per heading error [N*m/rad]."""
    yaw_rate_kd_N_m_s_rad: float = 2.4e5
    """Yaw moment per yaw rate [N*m/(rad/s)]."""
    lateral_gain_rad_m: float = 0.1
    """Heading correction per lateral offset from the path y = 0 [rad/m]."""
    wheel_torque_limit_N_m: float = 2.0e4
    """Per-wheel motor torque limit [N*m]."""
    power_limit_W: float = 2.0e5
    """Traction power limit at the wheels [W] (258 kW engine, ~80 %)."""
    update_period_s: float = 0.01
    """Drive controller period [s] (100 Hz)."""


@dataclass
class SensorConfig:
    """Ultrasonic boom-height sensors."""

    sample_period_s: float = 0.02
    """Measurement period [s] (50 Hz)."""
    latency_s: float = 0.02
    """Measurement latency [s], a whole number of sample periods (>= the
    7.4 ms acoustic round trip at 1.27 m, plus processing)."""
    noise_std_m: float = 0.0
    """Gaussian measurement noise [m] (0: off, reproducible runs)."""
    noise_seed: int = 0
    """Seed of the noise generator."""
    initialisation_s: float = INITIALISATION_S
    """Readings are valid (the controller acts) from this time on [s]
    (paper: the sensors initialise during the first 5 s)."""
    positions_y_m: Dict[str, float] = field(default_factory=dict)
    """Optional lateral positions [m] (world y at the design pose) of the
    named sensors, replacing the SDF's: L_* on the left wing, R_* on the
    right wing, center on the suspended centerframe."""


@dataclass
class PidGains:
    """A PID loop on boom height error [m] giving a cylinder velocity."""

    kp_1_s: float
    """Proportional gain [1/s]: (m/s) of height rate per m of error."""
    ki_1_s2: float
    """Integral gain [1/s^2]."""
    kd: float
    """Derivative gain [-]: (m/s) per (m/s) of error rate."""
    derivative_filter_s: float = 0.05
    """Time constant of the derivative's low-pass filter [s]."""
    antiwindup_1_s: float = 5.0
    """Back-calculation gain of the anti-windup [1/s]."""


@dataclass
class BoomControllerConfig:
    """Boom-height control: centre lift and left/right tilt loops driving
    the hydraulic cylinders through proportional valves."""

    lift: PidGains = field(default_factory=lambda: PidGains(
        kp_1_s=2.0, ki_1_s2=0.5, kd=0.3))
    tilt: PidGains = field(default_factory=lambda: PidGains(
        kp_1_s=1.5, ki_1_s2=0.4, kd=0.1))
    """The symmetric wing loop (both tips together, relative to centre)."""
    roll: PidGains = field(default_factory=lambda: PidGains(
        kp_1_s=0.0, ki_1_s2=0.0, kd=0.0))
    """The anti-symmetric loop levelling the boom against the pendulum; off
    by default: on the single ramp kp = 0.3 /s, ki = 0.05 /s^2 raised the
    right outer sensor's height SD from 973 to 1374 mm (docs/control.md)."""
    lift_speed_limit_m_s: float = 0.35
    """Lift cylinder speed at full valve opening [m/s] (pump flow limit)."""
    tilt_rate_limit_rad_s: float = 0.20
    """Tilt rate at full valve opening [rad/s] (3.4 m/s at the tip)."""
    valve_time_constant_s: float = 0.04
    """Proportional valve first-order lag [s] (4 Hz bandwidth)."""
    update_period_s: float = 0.01
    """Controller period [s] (100 Hz)."""


@dataclass
class OptimizationConfig:
    """The paper's optimization subsystem (its Table 1), used when
    ``suspension: optimized``: a prismatic joint from each chassis corner
    frame down to a simplified optimization tire, holding them
    ``equilibrium_m`` apart with a stiff, damped spring (a PD-controlled
    joint actuator, implicit in SAP)."""

    stiffness_N_m: float = 1.0e8
    """Spring stiffness of the prismatic joint [N/m] (paper, Table 1)."""
    damping_N_s_m: float = 1.0e6
    """Damping coefficient [N/(m/s)] (paper, Table 1)."""
    equilibrium_m: float = 1.614
    """Equilibrium position: corner frame to the optimization tire's bottom
    [m] (paper, Table 1: 1614 mm)."""
    initial_m: float = 1.614
    """Initial position of the joint at t = 0 [m] (paper, Table 1)."""
    effort_limit_N: float = 1.0e7
    """Largest force the joint may carry [N] (no limit in the paper: set far
    above any load)."""


@dataclass
class ResolutionConfig:
    """Contact-mesh resolution of the tires, for convergence studies
    (see docs/performance.md). 0 keeps the SDF's value."""

    tire_hint_m: float = 0.0
    """``mesh_resolution_hint`` of the four regular tires [m]
    (0: sdf/corner.sdf's)."""
    optimization_tire_hint_m: float = 0.0
    """``mesh_resolution_hint`` of the optimization tires [m]
    (0: sdf/optimization_tire.sdf's)."""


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


def default_plant_config() -> MultibodyPlantConfig:
    """The plant settings justified in docs/simulation.md."""
    return MultibodyPlantConfig(
        time_step=0.002,
        contact_model="hydroelastic",
        discrete_contact_approximation="sap",
        use_sampled_output_ports=True,
    )


@dataclass
class Scenario:
    """One run of the sprayer model."""

    suspension: str = "baseline"
    """'baseline' (air springs, dampers, hard stops) or 'optimized' (the
    paper's optimization subsystem: air springs and hard stops off, a
    free-floating cylinder, the sprung static load re-introduced at the
    rims, see :class:`OptimizationConfig`) or 'trajopt_replay' (the struts
    are active cylinders replaying the forces the trajectory optimisation
    computed for this run, see :class:`TrajoptConfig`)."""
    speed_m_s: float = 4.47
    """Set travel speed after the launch [m/s] (paper: 4.47 or 5.36)."""
    boom_control: bool = True
    """Boom height control on (paper: on in every test)."""
    boom_target_height_m: float = 1.27
    """Boom height control target above the terrain [m] (paper: 1270 mm)."""
    terrain: str = "flat"
    """Terrain spec, see :func:`sprayer_drake.terrain.load_terrain`."""
    duration_s: float = 5.0
    """Simulated time [s]."""
    model_url: str = "package://sprayer/sprayer.sdf"
    """The SDFormat model (package:// URL or file path)."""
    initial_x_m: float = 0.0
    """x of the chassis frame at t = 0 [m]."""
    plant: MultibodyPlantConfig = field(default_factory=default_plant_config)
    """Drake MultibodyPlant settings (time step, contact model, ...)."""
    air_spring: AirSpringConfig = field(default_factory=AirSpringConfig)
    hard_stop: HardStopConfig = field(default_factory=HardStopConfig)
    optimization: OptimizationConfig = field(
        default_factory=OptimizationConfig)
    drive: DriveConfig = field(default_factory=DriveConfig)
    sensors: SensorConfig = field(default_factory=SensorConfig)
    boom_controller: BoomControllerConfig = field(
        default_factory=BoomControllerConfig)
    resolution: ResolutionConfig = field(default_factory=ResolutionConfig)
    trajopt: TrajoptConfig = field(default_factory=TrajoptConfig)
    """Trajectory optimisation (used by ``suspension: trajopt_replay``)."""
    log_period_s: float = 0.002
    """RunLog sample period [s]; a whole multiple of plant.time_step."""
    metrics_start_s: float = 5.0
    """Metrics use samples from this time on (end of initialisation) [s]."""


# --------------------------------------------------------------------------
# Loading and validation
# --------------------------------------------------------------------------

def _schema_fields(schema: Any) -> dict[str, Any]:
    """Field name -> type for a dataclass or a pydrake struct."""
    if dataclasses.is_dataclass(schema):
        return {f.name: f.type for f in dataclasses.fields(schema)}
    if hasattr(schema, "__fields__"):
        return {f.name: f.type for f in schema.__fields__}
    raise TypeError(f"not a schema: {schema!r}")


def _is_schema(tp: Any) -> bool:
    return dataclasses.is_dataclass(tp) or hasattr(tp, "__fields__")


def as_number(value: Any) -> float | None:
    """A YAML number, including 1e6-style strings (YAML 1.1 reads ``1e6``
    without a dot as a string); None if it is not one."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return None
    return None


def _check_tree(data: Any, schema: Any, where: str, source: str) -> None:
    """Unknown keys and wrong types -> InputError naming the dotted field.

    Numbers are normalised to float in place."""
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping of fields, got {data!r}",
                         source=source, field=where or None)
    known = _schema_fields(schema)
    for key, value in data.items():
        dotted = f"{where}.{key}" if where else str(key)
        if key not in known:
            raise InputError(
                f"unknown field (known: {', '.join(sorted(known))})",
                source=source, field=dotted)
        tp = known[key]
        if _is_schema(tp):
            _check_tree(value, tp, dotted, source)
        elif tp is float:
            number = as_number(value)
            if number is None:
                raise InputError(f"expected a number, got {value!r}",
                                 source=source, field=dotted)
            data[key] = number
        elif tp is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise InputError(f"expected a whole number, got {value!r}",
                                 source=source, field=dotted)
        elif typing.get_origin(tp) is dict:
            if not isinstance(value, dict):
                raise InputError(f"expected a mapping, got {value!r}",
                                 source=source, field=dotted)
            for name, item in value.items():
                number = as_number(item)
                if number is None:
                    raise InputError(f"expected a number, got {item!r}",
                                     source=source, field=f"{dotted}.{name}")
                value[name] = number
        elif tp is bool:
            if not isinstance(value, bool):
                raise InputError(f"expected true or false, got {value!r}",
                                 source=source, field=dotted)
        elif tp is str:
            if not isinstance(value, str):
                raise InputError(f"expected a string, got {value!r}",
                                 source=source, field=dotted)


def scenario_from_dict(data: dict, source: str = "<scenario>") -> Scenario:
    """Build and validate a Scenario from a (partial) mapping."""
    _check_tree(data, Scenario, "", source)
    text = yaml.safe_dump(data) if data else "{}\n"
    scenario = yaml_load_typed(schema=Scenario, data=text, defaults=Scenario())
    validate_scenario(scenario, source)
    return scenario


def load_scenario(path: str | Path | None = None,
                  overrides: dict | None = None) -> Scenario:
    """Load a scenario YAML (or the defaults), apply ``overrides``, validate.

    ``overrides`` maps top-level or dotted field names to values, as the CLI
    passes them (``{"duration_s": 30, "plant.time_step": 0.001}``).
    """
    source = str(path) if path is not None else "<defaults>"
    data: dict = {}
    if path is not None:
        path = Path(path)
        if not path.is_file():
            raise InputError("scenario file does not exist", source=source)
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as exc:
            first = str(exc).splitlines()[0]
            raise InputError(f"not valid YAML ({first})", source=source)
    overrides = overrides or {}
    for dotted, value in overrides.items():
        node = data
        *parents, leaf = dotted.split(".")
        for name in parents:
            node = node.setdefault(name, {})
        node[leaf] = value
    try:
        return scenario_from_dict(data, source)
    except InputError as exc:
        if exc.field in overrides:
            raise InputError(exc.detail, source="command line",
                             field=exc.field) from None
        raise


def _require(condition: bool, message: str, source: str, name: str) -> None:
    if not condition:
        raise InputError(message, source=source, field=name)


def _positive(value: float) -> bool:
    return math.isfinite(value) and value > 0.0


def _non_negative(value: float) -> bool:
    return math.isfinite(value) and value >= 0.0


def validate_scenario(s: Scenario, source: str = "<scenario>") -> None:
    """Physical and structural checks; raises InputError on the first fault."""
    _require(s.suspension in SUSPENSIONS,
             f"must be one of {', '.join(SUSPENSIONS)}, got '{s.suspension}'",
             source, "suspension")
    from sprayer_drake.model import resolve_url_or_error
    from sprayer_drake.terrain import validate_terrain_spec

    try:
        validate_terrain_spec(s.terrain)
        resolve_url_or_error(s.model_url)
    except InputError as exc:
        where = f" ({exc.source})" if exc.source else ""
        raise InputError(exc.detail + where, source=source,
                         field=exc.field) from None
    _require(_positive(s.duration_s),
             f"must be a positive number of seconds, got {s.duration_s}",
             source, "duration_s")
    _require(math.isfinite(s.initial_x_m), "must be finite", source,
             "initial_x_m")
    _require(_non_negative(s.metrics_start_s),
             f"must be >= 0 s, got {s.metrics_start_s}", source,
             "metrics_start_s")

    p = s.plant
    _require(_positive(p.time_step),
             f"must be > 0 s (a discrete plant), got {p.time_step}",
             source, "plant.time_step")
    _require(p.contact_model in CONTACT_MODELS,
             f"must be one of {', '.join(CONTACT_MODELS)}, got "
             f"'{p.contact_model}' (terrain contact must not fall back to "
             "point contact on a mesh's convex hull)",
             source, "plant.contact_model")
    _require(p.discrete_contact_approximation in CONTACT_APPROXIMATIONS,
             f"must be one of {', '.join(CONTACT_APPROXIMATIONS)}, got "
             f"'{p.discrete_contact_approximation}'",
             source, "plant.discrete_contact_approximation")
    _require(p.use_sampled_output_ports,
             "must stay true (Python systems read sampled plant outputs, "
             "which avoids algebraic loops)", source,
             "plant.use_sampled_output_ports")

    ratio = s.log_period_s / p.time_step if _positive(s.log_period_s) else 0
    _require(_positive(s.log_period_s) and ratio >= 1 - 1e-9
             and abs(ratio - round(ratio)) < 1e-6,
             f"must be a whole multiple of plant.time_step ({p.time_step} s),"
             f" got {s.log_period_s}", source, "log_period_s")

    a = s.air_spring
    for name in ("effective_area_m2", "gas_volume_nominal_m3",
                 "atmospheric_pressure_Pa"):
        value = getattr(a, name)
        _require(_positive(value), f"must be > 0, got {value}", source,
                 f"air_spring.{name}")
    _require(1.0 <= a.polytropic_exponent <= 1.67,
             "must lie in [1, 1.67] (isothermal .. monatomic adiabatic), got "
             f"{a.polytropic_exponent}", source,
             "air_spring.polytropic_exponent")
    _require(math.isfinite(a.effective_area_gradient_m), "must be finite",
             source, "air_spring.effective_area_gradient_m")
    for name in ("damping_compression_N_s_m", "damping_rebound_N_s_m"):
        value = getattr(a, name)
        _require(_non_negative(value),
                 f"must be >= 0 (a damper dissipates), got {value}",
                 source, f"air_spring.{name}")

    _require(_positive(s.speed_m_s) and s.speed_m_s <= 15.0,
             f"must be a set speed in (0, 15] m/s, got {s.speed_m_s}",
             source, "speed_m_s")
    _require(0.3 <= s.boom_target_height_m <= 3.0,
             "must lie in [0.3, 3.0] m (booms above ground, within lift "
             f"range), got {s.boom_target_height_m}", source,
             "boom_target_height_m")
    o = s.optimization
    for name in ("stiffness_N_m", "equilibrium_m", "initial_m",
                 "effort_limit_N"):
        value = getattr(o, name)
        _require(_positive(value), f"must be > 0, got {value}", source,
                 f"optimization.{name}")
    _require(_non_negative(o.damping_N_s_m),
             f"must be >= 0 N/(m/s), got {o.damping_N_s_m}", source,
             "optimization.damping_N_s_m")
    for name in ("tire_hint_m", "optimization_tire_hint_m"):
        value = getattr(s.resolution, name)
        _require(_non_negative(value) and value <= 1.0,
                 f"must lie in [0, 1] m (0: the SDF's), got {value}",
                 source, f"resolution.{name}")
    _validate_drive(s.drive, source)
    _validate_sensors(s.sensors, s.plant.time_step, source)
    _validate_boom_controller(s.boom_controller, source)
    _validate_trajopt(s.trajopt, source)

    h = s.hard_stop
    _require(_positive(h.travel_m), f"must be > 0 m, got {h.travel_m}",
             source, "hard_stop.travel_m")
    _require(_positive(h.stiffness_N_m),
             f"must be > 0 N/m (a stiffness), got {h.stiffness_N_m}",
             source, "hard_stop.stiffness_N_m")
    _require(_non_negative(h.damping_N_s_m),
             f"must be >= 0 N/(m/s), got {h.damping_N_s_m}", source,
             "hard_stop.damping_N_s_m")
    # The area must stay positive over the whole travel (plus margin).
    area_at_stops = [a.effective_area_m2 + a.effective_area_gradient_m * d
                     for d in (-2 * h.travel_m, 2 * h.travel_m)]
    _require(min(area_at_stops) > 0,
             "makes the effective area non-positive within twice the hard-"
             "stop travel", source, "air_spring.effective_area_gradient_m")


def _validate_trajopt(t: TrajoptConfig, source: str) -> None:
    _require(_positive(t.knot_period_s) and t.knot_period_s <= 0.01 + 1e-12,
             f"must lie in (0, 0.01] s, got {t.knot_period_s}", source,
             "trajopt.knot_period_s")
    for name in ("height_scale_m", "force_scale_N", "force_rate_scale_N_s"):
        value = getattr(t, name)
        _require(_positive(value), f"must be > 0, got {value}", source,
                 f"trajopt.{name}")
    for name in ("force_weight", "force_rate_weight",
                 "cab_acceleration_weight", "replay_stroke_kp_N_m",
                 "replay_stroke_kd_N_s_m"):
        value = getattr(t, name)
        _require(_non_negative(value), f"must be >= 0, got {value}", source,
                 f"trajopt.{name}")
    _require(t.solver in TRAJOPT_SOLVERS,
             f"must be one of {', '.join(TRAJOPT_SOLVERS)}, got "
             f"'{t.solver}'", source, "trajopt.solver")
    lim = t.limits
    for name in ("stroke_m", "force_max_N", "stroke_rate_m_s"):
        value = getattr(lim, name)
        _require(_non_negative(value),
                 f"must be >= 0 (0 = no limit), got {value}", source,
                 f"trajopt.limits.{name}")
    _require(_non_negative(lim.tire_load_min_N),
             f"must be >= 0 N, got {lim.tire_load_min_N}", source,
             "trajopt.limits.tire_load_min_N")
    _require(math.isfinite(lim.force_min_N) and lim.force_min_N <= 0.0,
             f"must be <= 0 N (a pull limit; 0 = no limit), got "
             f"{lim.force_min_N}", source, "trajopt.limits.force_min_N")


def _validate_drive(d: DriveConfig, source: str) -> None:
    _require(_non_negative(d.start_s), f"must be >= 0 s, got {d.start_s}",
             source, "drive.start_s")
    for name in ("acceleration_m_s2", "wheel_torque_limit_N_m",
                 "power_limit_W", "update_period_s"):
        value = getattr(d, name)
        _require(_positive(value), f"must be > 0, got {value}", source,
                 f"drive.{name}")
    for name in ("speed_kp_N_s_m", "speed_ki_N_m", "heading_kp_N_m_rad",
                 "yaw_rate_kd_N_m_s_rad", "lateral_gain_rad_m"):
        value = getattr(d, name)
        _require(_non_negative(value),
                 f"must be >= 0 (a negative gain destabilises), got {value}",
                 source, f"drive.{name}")


def _validate_sensors(c: SensorConfig, time_step: float, source: str) -> None:
    _require(_positive(c.sample_period_s),
             f"must be > 0 s, got {c.sample_period_s}", source,
             "sensors.sample_period_s")
    ratio = c.latency_s / c.sample_period_s if _positive(
        c.sample_period_s) else -1
    _require(_non_negative(c.latency_s) and abs(ratio - round(ratio)) < 1e-6,
             f"must be >= 0 and a whole number of sample periods "
             f"({c.sample_period_s} s), got {c.latency_s}", source,
             "sensors.latency_s")
    _require(_non_negative(c.noise_std_m),
             f"must be >= 0 m, got {c.noise_std_m}", source,
             "sensors.noise_std_m")
    _require(_non_negative(c.initialisation_s),
             f"must be >= 0 s, got {c.initialisation_s}", source,
             "sensors.initialisation_s")
    _require(c.noise_seed >= 0, f"must be >= 0, got {c.noise_seed}", source,
             "sensors.noise_seed")
    from sprayer_drake.model import BOOM_SENSORS
    for name, y in c.positions_y_m.items():
        _require(name in BOOM_SENSORS,
                 f"unknown sensor (known: {', '.join(BOOM_SENSORS)})",
                 source, f"sensors.positions_y_m.{name}")
        _require(math.isfinite(y), "must be finite", source,
                 f"sensors.positions_y_m.{name}")


def _validate_boom_controller(b: BoomControllerConfig, source: str) -> None:
    for loop in ("lift", "tilt", "roll"):
        gains = getattr(b, loop)
        for name in ("kp_1_s", "ki_1_s2", "kd", "antiwindup_1_s"):
            value = getattr(gains, name)
            _require(_non_negative(value),
                     f"must be >= 0 (a negative gain makes the loop push the "
                     f"boom away from the target), got {value}", source,
                     f"boom_controller.{loop}.{name}")
        _require(_positive(gains.derivative_filter_s),
                 f"must be > 0 s, got {gains.derivative_filter_s}", source,
                 f"boom_controller.{loop}.derivative_filter_s")
    for name in ("lift_speed_limit_m_s", "tilt_rate_limit_rad_s",
                 "valve_time_constant_s", "update_period_s"):
        value = getattr(b, name)
        _require(_positive(value), f"must be > 0, got {value}", source,
                 f"boom_controller.{name}")
