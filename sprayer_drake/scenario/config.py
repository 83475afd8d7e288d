"""Scenario: every choice of one run, as typed dataclasses.

Configs import almost nothing (the code that applies each one imports it):
loading and validation live in :mod:`.load` and :mod:`.validate`. Units
are SI and carried in the field names.

Example (``scenarios/flat_settle.yaml``)::

    suspension: baseline
    terrain: flat
    duration_s: 5.0
    plant:
      time_step: 0.002
"""

from dataclasses import dataclass, field

from pydrake.multibody.plant import MultibodyPlantConfig

from sprayer_drake.core.protocol import (
    ASSUMED_ACCELERATION_M_S2,
    INITIALISATION_S,
)
from sprayer_drake.terrain.aggressive_config import AggressiveFieldConfig

SUSPENSIONS = ("baseline", "optimized", "trajopt_replay", "active")
ACTIVE_CONTROLLERS = ("skyhook", "groundhook", "hybrid", "lqr", "preview_lqr")
TRAJOPT_SOLVERS = ("clarabel", "osqp")
CONTACT_MODELS = ("hydroelastic", "point")
CONTACT_APPROXIMATIONS = ("sap", "lagged", "similar", "tamsi")


@dataclass
class AirSpringConfig:
    """Nonlinear air spring and damper acting along each strut.

    Gas law (see :mod:`sprayer_drake.suspension.air_spring`): polytropic
    gas in a volume ``V(s) = V0 + A0*s + A1*s**2/2`` over an effective area
    ``A(s) = A0 + A1*s`` (s = stroke, positive = extension). The absolute
    charge pressure at nominal stroke is derived from the static corner load,
    so the spring carries the machine at nominal stroke by construction.
    """

    effective_area_m2: float = 0.05
    """A0, effective area at nominal stroke [m^2]."""
    effective_area_gradient_m: float = -0.05
    """A1 = dA/ds [m^2/m]: a rolling-lobe piston's area grows in
    compression."""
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
    """Compression (air-spring bump stop) and extension (spindle) hard
    stops."""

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
    positions_y_m: dict[str, float] = field(default_factory=dict)
    """Optional lateral positions [m] (world y at the design pose) of the
    named sensors, replacing the SDF's: L_* on the left wing, R_* on the
    right wing, center on the suspended centerframe."""


@dataclass
class BoomContactConfig:
    """The booms' contact with the ground (docs/parameters.md, "Boom
    ground contact"): a compliant, damped normal force and regularised
    Coulomb friction at each boom contact point, against the terrain's own
    height across the full width."""

    stiffness_N_m: float = 5.0e6
    """Normal stiffness per contact point [N/m]: soil and boom structure
    in series."""
    damping_N_s_m: float = 3.0e4
    """Normal damping per contact point [N/(m/s)] (acts only while in
    contact, never pulls)."""
    friction: float = 0.5
    """Soil-steel Coulomb friction coefficient [-]."""
    slip_regularisation_m_s: float = 0.5
    """Slip speed below which friction ramps linearly to zero [m/s]."""


@dataclass
class BreakawayConfig:
    """The outer boom sections' breakaway hinges: each outer section rests
    against a stop, held by a preloaded spring; above the break-out torque
    about the (vertical) hinge it swings rearward and the spring, damped,
    returns it (docs/parameters.md, "Breakaway")."""

    enabled: bool = True
    """Hinges free (true) or the outer sections locked on their stops
    (false)."""
    breakout_torque_N_m: float = 4000.0
    """Spring preload at the stop: the torque the section needs to leave
    it [N*m]."""
    stiffness_N_m_rad: float = 2000.0
    """Spring rate beyond the stop [N*m/rad]."""
    damping_N_m_s_rad: float = 3000.0
    """Hinge damping [N*m/(rad/s)]."""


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

    lift: PidGains = field(
        default_factory=lambda: PidGains(kp_1_s=2.0, ki_1_s2=0.5, kd=0.3)
    )
    tilt: PidGains = field(
        default_factory=lambda: PidGains(kp_1_s=1.5, ki_1_s2=0.4, kd=0.1)
    )
    """The symmetric wing loop (both tips together, relative to centre)."""
    roll: PidGains = field(
        default_factory=lambda: PidGains(kp_1_s=0.0, ki_1_s2=0.0, kd=0.0)
    )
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
    setpoint_hold: str = "first_order"
    """How the cylinder position set-point moves between controller updates:
    ``first_order`` ramps it at the delivered valve rate (the oil column
    sees a continuous target, as a valve-driven cylinder does);
    ``zero_order`` holds it, stepping every update (a 100 Hz sawtooth of
    force on the 1e7 N/m oil column; docs/control.md)."""


SETPOINT_HOLDS = ("first_order", "zero_order")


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


@dataclass
class ActuatorConfig:
    """The double-acting hydraulic cylinder of each strut of the active
    suspension, in parallel with the air spring (docs/active.md): the air
    spring carries the static load, the cylinder the dynamic force.

    Force path: command -> transport delay (whole control periods) ->
    valve and pressure loop (first order, ``bandwidth_Hz``) -> the limits
    (force, stroke end, flow, pump power) on the total cylinder force.
    Defaults and their sources: docs/parameters.md."""

    bandwidth_Hz: float = 5.0
    """-3 dB bandwidth of the valve and pressure loop [Hz]."""
    delay_s: float = 0.02
    """Transport delay (sensing, bus, valve) [s]; a whole number of
    ``control_period_s``."""
    control_period_s: float = 0.01
    """Controller period [s] (100 Hz); a whole multiple of the plant's
    time step."""
    bore_m: float = 0.063
    """Piston diameter [m] (ISO 3320 series)."""
    rod_m: float = 0.036
    """Rod diameter [m]: the pull side works on the annulus."""
    supply_pressure_Pa: float = 2.1e7
    """Largest working pressure [Pa] (210 bar): force limit = this x the
    side's area."""
    flow_max_m3_s: float = 1.0e-3
    """Valve flow limit per cylinder [m^3/s] (60 L/min): the cylinder
    delivers no work faster than flow / area."""
    pump_power_max_W: float = 3.0e4
    """Hydraulic power the pump can deliver to the four cylinders
    together [W]."""
    stroke_m: float = 0.1016
    """Cylinder stroke either side of nominal [m]: it never pushes further
    into an end (the hard stops carry the rest)."""
    cushion_m: float = 0.01
    """End cushion [m]: over this last part of the stroke the force that
    pushes into the end fades to 0."""


@dataclass
class ActiveControlConfig:
    """The active suspension's controller (docs/active.md), one of
    ACTIVE_CONTROLLERS, with the gains of each."""

    controller: str = "lqr"
    """skyhook, groundhook, hybrid, lqr or preview_lqr."""
    semi_active: bool = False
    """Clip the force to what a variable damper can give (F * stroke rate
    <= 0)."""
    skyhook_N_s_m: float = 3.2e4
    """Skyhook: force per absolute vertical velocity of the strut's top
    [N/(m/s)]."""
    groundhook_N_s_m: float = 1.5e4
    """Groundhook: force per absolute vertical velocity of the wheel
    [N/(m/s)]."""
    hybrid_skyhook_share: float = 0.7
    """Hybrid: the skyhook's share alpha (1 - alpha groundhook) [-]."""
    lqr_corner_height_m: float = 0.005
    """LQR: a corner-height error of this costs 1 [m]."""
    lqr_tire_deflection_m: float = 0.01
    """LQR: a tire-deflection change of this costs 1 [m]."""
    lqr_acceleration_m_s2: float = 10.0
    """LQR: a seat acceleration (heave, roll and pitch at the struts) of
    this costs 1 [m/s^2]."""
    lqr_force_N: float = 2.0e4
    """LQR: a cylinder force of this costs 1 [N]."""
    preview_horizon_s: float = 0.5
    """Preview LQR: how far ahead the road enters the control [s]; a whole
    number of control periods."""
    preview_range_m: float = 3.0
    """Look-ahead terrain sensor: how far ahead of the front axle it sees
    the ground [m] (0: only under the front wheels)."""
    preview_latency_s: float = 0.02
    """Look-ahead sensor latency [s]: it sees ``speed x latency`` less far."""
    preview_noise_m: float = 0.005
    """Look-ahead sensor height noise, standard deviation [m] (a fixed
    field along the ground: the rear wheels meet what the sensor saw)."""
    preview_noise_seed: int = 0


@dataclass
class ActiveSuspensionConfig:
    """``suspension: active``: a hydraulic cylinder at each strut."""

    actuator: ActuatorConfig = field(default_factory=ActuatorConfig)
    control: ActiveControlConfig = field(default_factory=ActiveControlConfig)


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
    computed for this run, see :class:`TrajoptConfig`) or 'active'
    (hydraulic cylinders beside the air springs under a controller, see
    :class:`ActiveSuspensionConfig`)."""
    speed_m_s: float = 4.47
    """Set travel speed after the launch [m/s] (paper: 4.47 or 5.36)."""
    boom_control: bool = True
    """Boom height control on (paper: on in every test)."""
    boom_target_height_m: float = 1.27
    """Boom height control target above the terrain [m] (paper: 1270 mm)."""
    boom_ground_contact: bool = True
    """The booms touch the ground (a boom cannot pass below it); false: no
    boom contact, as in the paper's model (docs/parameters.md)."""
    boom_contact: BoomContactConfig = field(default_factory=BoomContactConfig)
    breakaway: BreakawayConfig = field(default_factory=BreakawayConfig)
    terrain: str = "flat"
    """Terrain spec, see :func:`sprayer_drake.terrain.load_terrain`."""
    aggressive_terrain: AggressiveFieldConfig = field(
        default_factory=AggressiveFieldConfig
    )
    """The aggressive field's parameters, used when ``terrain`` is
    ``aggressive`` (or ``aggressive:dx=..:dy=..``); default: the designed
    field (docs/terrain.md)."""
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
        default_factory=OptimizationConfig
    )
    drive: DriveConfig = field(default_factory=DriveConfig)
    sensors: SensorConfig = field(default_factory=SensorConfig)
    boom_controller: BoomControllerConfig = field(
        default_factory=BoomControllerConfig
    )
    resolution: ResolutionConfig = field(default_factory=ResolutionConfig)
    trajopt: TrajoptConfig = field(default_factory=TrajoptConfig)
    """Trajectory optimisation (used by ``suspension: trajopt_replay``)."""
    active: ActiveSuspensionConfig = field(
        default_factory=ActiveSuspensionConfig
    )
    """The active suspension (used by ``suspension: active``)."""
    log_period_s: float = 0.002
    """RunLog sample period [s]; a whole multiple of plant.time_step."""
    metrics_start_s: float = 5.0
    """Metrics use samples from this time on (end of initialisation) [s]."""
