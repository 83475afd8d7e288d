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
from pydrake.systems.analysis import SimulatorConfig

from sprayer_drake.boom.breakaway import (  # noqa: F401 (re-exported)
    BreakawayConfig,
)
from sprayer_drake.boom.control import (  # noqa: F401 (re-exported)
    SETPOINT_HOLDS,
    BoomControllerConfig,
    PidGains,
)
from sprayer_drake.boom.ground_contact import (  # noqa: F401 (re-exported)
    BoomContactConfig,
)
from sprayer_drake.boom.sensors import (  # noqa: F401 (re-exported)
    SensorConfig,
)
from sprayer_drake.machine.drive import (  # noqa: F401 (re-exported)
    DriveConfig,
)
from sprayer_drake.machine.model import (  # noqa: F401 (re-exported)
    default_plant_config,
)
from sprayer_drake.machine.tires import (  # noqa: F401 (re-exported)
    HydroelasticTireConfig,
    TireConfig,
)
from sprayer_drake.suspension.active_control import (  # noqa: F401 (re-exported)
    ACTIVE_CONTROLLERS,
    ActiveControlConfig,
)
from sprayer_drake.suspension.actuator import (  # noqa: F401 (re-exported)
    ActuatorConfig,
)
from sprayer_drake.suspension.air_spring import (  # noqa: F401 (re-exported)
    AirSpringConfig,
    HardStopConfig,
)
from sprayer_drake.suspension.cylinder_replay import (  # noqa: F401 (re-exported)
    TRAJOPT_SOLVERS,
    TrajoptConfig,
    TrajoptLimits,
)
from sprayer_drake.suspension.optimization import (  # noqa: F401 (re-exported)
    OptimizationConfig,
)
from sprayer_drake.terrain.aggressive_config import AggressiveFieldConfig

CONTACT_MODELS = ("hydroelastic", "point")
CONTACT_APPROXIMATIONS = ("sap", "lagged", "similar")
"""The discrete contact approximations Drake 1.58 has (1.57 removed
TAMSI)."""


@dataclass
class ActiveSuspensionConfig:
    """``suspension: active``: a hydraulic cylinder at each strut."""

    actuator: ActuatorConfig = field(default_factory=ActuatorConfig)
    control: ActiveControlConfig = field(default_factory=ActiveControlConfig)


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
    simulator: SimulatorConfig = field(default_factory=SimulatorConfig)
    """Drake Simulator settings (``integration_scheme``, ``accuracy``,
    ``max_step_size``, ``use_error_control``, ``target_realtime_rate``),
    applied with ``ApplySimulatorConfig``. The discrete plant (the
    default, ``plant.time_step`` > 0) advances by its own steps, whatever
    the integrator; ``integration_scheme: cenic`` with ``plant.time_step:
    0`` integrates the continuous plant with CENIC (docs/simulation.md)."""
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
    tire: TireConfig = field(default_factory=HydroelasticTireConfig)
    """The regular tires' template (``machine/tires``: ``{model:
    hydroelastic, ...}``; default the SDF's compliant-hydroelastic tire).
    The optimization tires' is ``optimization.tire``."""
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
