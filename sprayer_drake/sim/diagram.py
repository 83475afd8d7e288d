"""Build the Drake diagram of one scenario, in one place.

::

    plant.state ──► strut_state_selector ──► the suspension variant's
                                             force system (chassis_suspension,
                                             or active_cylinders)
                                                 │ strut_force (4)
                                                 ▼
                  strut_actuation_map ──► actuation_sum ──► plant.actuation
    plant.state ──► chassis_motion ──► drive_controller ──► wheel_torque_map ─┘
                  boom_cylinder_preload ──────────────────────────────────┘
    plant.body_poses, body_spatial_velocities ──► boom_ground_contact
        ──► plant.applied_spatial_force (boom_ground_contact on)
    plant.body_poses ──► boom_height_geometry ──► ultrasonic_sensors
        ──► boom_height_controller ──► plant.desired_state (lift, tilts)
        (boom_control off: boom_cylinder_hold, the cylinders locked)
    plant.contact_results ──► tire_loads ──► tire_load_logger
    loggers: state, tire_load, control (control_mux), actuation;
    the trajopt replay also strut_force (its forces follow the plan in time)

All force laws run in small named systems; the loggers sample at the
scenario's ``log_period_s`` and pull the Python systems only then. The
strut force breakdown and the true boom heights are functions of the
logged state alone, so the RunLog computes them afterwards
(:mod:`sprayer_drake.sim.runlog`) instead of a Python call per logged step.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import (
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Role,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    ExternallyAppliedSpatialForceMultiplexer,
    MultibodyPlant,
)
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import (
    Diagram,
    DiagramBuilder,
    InputPort,
    OutputPort,
)
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    MatrixGain,
    Multiplexer,
    VectorLogSink,
)

from sprayer_drake.boom.assembly import (
    add_boom_control,
    add_boom_ground_contact,
    boom_cylinder_preload,
)
from sprayer_drake.boom.breakaway import add_breakaway
from sprayer_drake.boom.sensors import BoomHeightGeometry
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.machine.drive import ChassisMotion, DriveController
from sprayer_drake.machine.model import SprayerModel, StaticLoads, add_sprayer
from sprayer_drake.machine.tires import TireSite, TireTemplate, tire_template
from sprayer_drake.scenario.config import Scenario
from sprayer_drake.scenario.terrain import scenario_terrain
from sprayer_drake.scenario.validate import is_continuous
from sprayer_drake.suspension.variants import (
    SuspensionVariant,
    suspension_variant,
)
from sprayer_drake.terrain.grid import GridTerrain
from sprayer_drake.trajopt.problem import TrajoptResult

REPLAY_PERIOD_S = 1.0 / 30.0
"""Meshcat frame period, live and in replays [s]."""


@dataclass
class SprayerDiagram:
    """The built diagram and the pieces a caller needs."""

    scenario: Scenario
    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    model: SprayerModel
    terrain: GridTerrain
    static_loads: StaticLoads
    suspension: object
    """The force system on the struts (its ports: SuspensionVariant)."""
    loggers: dict[str, VectorLogSink]
    variant: SuspensionVariant = None
    """The suspension configuration that built ``suspension``."""
    boom_geometry: BoomHeightGeometry = None
    """The true boom heights (the RunLog evaluates it on the logged state)."""
    visualizer: object = None
    """The MeshcatVisualizer, when built with a Meshcat."""
    total_mass_kg: float = 0.0
    """Mass of everything in the plant [kg] (optimized: with the ballast)."""
    optimization: dict = field(default_factory=dict)
    """Corner -> OptimizationCorner in the optimized configuration."""
    sensor_names: tuple[str, ...] = ()
    """Boom-height sensors, in the order of the height ports and logs."""
    cylinder_order: tuple[str, ...] = ()
    """Boom cylinder loops (lift, tilt_left, tilt_right) in the order of the
    plant's desired-state port and of the logged desired state."""
    deliberately_free_inputs: list[str] = field(default_factory=list)
    """Input ports left unconnected on purpose, as ``system/port``."""
    force_breakdown_names: tuple = SuspensionVariant.breakdown_names
    """RunLog column stems of the suspension's three force_breakdown blocks
    (None: a block that is not logged)."""
    trajopt: object = None
    """The TrajoptResult replayed (``suspension: trajopt_replay``)."""
    boom_contact: object = None
    """The BoomGroundContact (``boom_ground_contact``; the RunLog evaluates
    its force law on the logged state)."""
    breakaway_joints: dict = field(default_factory=dict)
    """The breakaway hinges by side prefix ('L', 'R')."""
    tire_load: OutputPort | None = None
    """The vertical load on every tire [N], regular tires (FL, FR, RL, RR)
    first, then the variant's own (the tire templates' outputs)."""


def _strut_state_selector(
    plant: MultibodyPlant, model: SprayerModel
) -> np.ndarray:
    """(8, nx) matrix picking strut positions then velocities from x."""
    nq = plant.num_positions()
    S = np.zeros((8, plant.num_multibody_states()))
    for i, joint in enumerate(model.strut_joints):
        S[i, joint.position_start()] = 1.0
        S[4 + i, nq + joint.velocity_start()] = 1.0
    return S


def _strut_actuation_map(
    plant: MultibodyPlant, model: SprayerModel
) -> np.ndarray:
    """(n_actuators, 4) matrix placing strut forces into the actuation u."""
    B = np.zeros((plant.num_actuated_dofs(), 4))
    for i, c in enumerate(CORNERS):
        B[model.corners[c].strut_actuator.input_start(), i] = 1.0
    return B


def _wheel_actuation_map(
    plant: MultibodyPlant, model: SprayerModel
) -> np.ndarray:
    """(n_actuators, 4) matrix placing wheel torques into the actuation u."""
    B = np.zeros((plant.num_actuated_dofs(), 4))
    for i, c in enumerate(CORNERS):
        instance = model.corners[c].wheel.model_instance()
        actuator = plant.GetJointActuatorByName("wheel_joint", instance)
        B[actuator.input_start(), i] = 1.0
    return B


def _add_drive(builder, plant, model, scenario, static_loads):
    motion = builder.AddNamedSystem(
        "chassis_motion", ChassisMotion(plant, model.chassis)
    )
    builder.Connect(
        plant.get_state_output_port(), motion.GetInputPort("plant_state")
    )
    wheels = model.strut_positions_xy(plant, plant.CreateDefaultContext())
    track = float(np.mean(wheels[[0, 2], 1] - wheels[[1, 3], 1]))
    drive = builder.AddNamedSystem(
        "drive_controller",
        DriveController(
            scenario.drive,
            scenario.speed_m_s,
            static_loads.total_mass_kg,
            track,
            float(np.mean(model.wheel_centre_heights_m(plant))),
        ),
    )
    builder.Connect(
        motion.GetOutputPort("chassis_motion"),
        drive.GetInputPort("chassis_motion"),
    )
    return drive


def _stand_on_terrain(
    plant: MultibodyPlant, model: SprayerModel, terrain: GridTerrain
) -> None:
    """Raise the default pose by the mean terrain height under the wheels,
    so the machine starts standing on the terrain, level; the 5 s
    initialisation settles it onto uneven ground."""
    wheels = model.strut_positions_xy(plant, plant.CreateDefaultContext())
    dz = float(np.mean(terrain.height(wheels[:, 0], wheels[:, 1])))
    X_WC = plant.GetDefaultFloatingBaseBodyPose(model.chassis)
    X_WC.set_translation(X_WC.translation() + [0.0, 0.0, dz])
    plant.SetDefaultFloatingBaseBodyPose(model.chassis, X_WC)


def _free_input_ports(diagram: Diagram) -> list[InputPort]:
    connected = set(diagram.connection_map().keys())
    free = []
    for system in diagram.GetSystems():
        for i in range(system.num_input_ports()):
            port = system.get_input_port(i)
            if (system, port.get_index()) not in connected:
                free.append(port)
    return free


def free_input_names(diagram: Diagram) -> list[str]:
    """``system/port`` of every subsystem input that nothing feeds."""
    return sorted(
        f"{p.get_system().get_name()}/{p.get_name()}"
        for p in _free_input_ports(diagram)
    )


def _plant_ports_left_free(
    plant: MultibodyPlant, model: SprayerModel, spatial_forces: bool
) -> list[str]:
    """Plant inputs that stay free by design.

    - applied generalized forces, surface speeds (no surface here moves),
      and spatial forces unless a system
      applies some (the booms' ground contact, a tire template): no other
      external loads on the machine;
    - per-instance actuation ports: the full actuation port is used instead;
    - desired-state ports of instances without PD-controlled actuators
      (world, default, the corners): they have nothing to control.

    The plant's other inputs (the full actuation, the sprayer's and the
    optimization tires' desired states) are all driven.
    """
    names = ["applied_generalized_force"]
    if plant.HasInputPort("surface_speeds"):
        # Drake 1.56+: conveyor-like surface speeds; nothing here moves
        names.append("surface_speeds")
    if not spatial_forces:
        names.append("applied_spatial_force")
    for i in range(plant.num_model_instances()):
        instance = ModelInstanceIndex(i)
        names.append(plant.get_actuation_input_port(instance).get_name())
        if not any(
            plant.get_joint_actuator(a).has_controller()
            for a in plant.GetJointActuatorIndices(instance)
        ):
            names.append(
                plant.get_desired_state_input_port(instance).get_name()
            )
    return sorted(f"plant/{n}" for n in names)


TireGroup = tuple[TireTemplate, list[TireSite], str]
"""One group of tires: its template, its sites and its system's name."""


def _tire_groups(
    scenario: Scenario, model: SprayerModel, variant: SuspensionVariant
) -> list[TireGroup]:
    """The diagram's tire groups, the regular tires first."""
    regular = [
        TireSite(model.corners[c].tire_geometries, model.corners[c].wheel)
        for c in CORNERS
    ]
    groups = [(tire_template(scenario.tire), regular, "tire_loads")]
    extra = [TireSite(g, b) for g, b in variant.extra_tires]
    if extra:
        groups.append(
            (variant.extra_tire_template(), extra, "optimization_tire_loads")
        )
    return groups


def _add_plant(builder, scenario, terrain, variant):
    """The plant with the terrain, the machine, the variant's parts and
    the breakaway hinges, its tires configured, finalized and standing on
    the terrain."""
    plant, scene_graph = AddMultibodyPlant(scenario.plant, builder)
    plant.set_name("plant")
    scene_graph.set_name("scene_graph")
    terrain.register(plant)
    model = add_sprayer(
        plant,
        scenario.model_url,
        RigidTransform([scenario.initial_x_m, 0.0, 0.0]),
    )
    variant.add_to_plant(plant, model)
    breakaway = add_breakaway(plant, model, scenario.breakaway)
    tires = _tire_groups(scenario, model, variant)
    for template, sites, _ in tires:
        template.configure(plant, scene_graph, sites)
    plant.Finalize()
    _stand_on_terrain(plant, model, terrain)
    return plant, scene_graph, model, breakaway, tires


def _add_strut_forces(builder, plant, model, variant, static_loads, terrain):
    """The variant's force system on the struts, fed the strut state;
    returns it and the map of its forces into the plant's actuation."""
    suspension = variant.add_strut_forces(
        builder, plant, model, static_loads, terrain
    )
    variant.connect(builder, plant, suspension)
    selector = builder.AddNamedSystem(
        "strut_state_selector", MatrixGain(_strut_state_selector(plant, model))
    )
    strut_map = builder.AddNamedSystem(
        "strut_actuation_map", MatrixGain(_strut_actuation_map(plant, model))
    )
    builder.Connect(plant.get_state_output_port(), selector.get_input_port())
    builder.Connect(
        selector.get_output_port(), suspension.GetInputPort("strut_state")
    )
    builder.Connect(
        suspension.GetOutputPort("strut_force"), strut_map.get_input_port()
    )
    return suspension, strut_map


def _add_actuation(builder, plant, model, strut_map, drive) -> None:
    """Strut forces + wheel torques + the boom cylinders' preload ->
    the plant's actuation."""
    preload = builder.AddNamedSystem(
        "boom_cylinder_preload",
        ConstantVectorSource(boom_cylinder_preload(plant, model)),
    )
    wheel_map = builder.AddNamedSystem(
        "wheel_torque_map", MatrixGain(_wheel_actuation_map(plant, model))
    )
    builder.Connect(
        drive.GetOutputPort("wheel_torque"), wheel_map.get_input_port()
    )
    actuation = builder.AddNamedSystem(
        "actuation_sum", Adder(3, plant.num_actuated_dofs())
    )
    builder.Connect(strut_map.get_output_port(), actuation.get_input_port(0))
    builder.Connect(wheel_map.get_output_port(), actuation.get_input_port(1))
    builder.Connect(preload.get_output_port(), actuation.get_input_port(2))
    builder.Connect(
        actuation.get_output_port(), plant.get_actuation_input_port()
    )


def _add_tires(builder, plant, tires: list[TireGroup], terrain):
    """Each tire group's systems; returns the port of every tire's
    vertical load [N] (regular tires first) and the spatial-force ports
    the templates apply."""
    every_site = [site for _, sites, _ in tires for site in sites]
    outputs = [
        template.add_to_diagram(
            builder, plant, sites, terrain, name, machine_sites=every_site
        )
        for template, sites, name in tires
    ]
    load = outputs[0].vertical_load
    if len(outputs) > 1:
        mux = builder.AddNamedSystem(
            "tire_load_mux",
            Multiplexer([o.vertical_load.size() for o in outputs]),
        )
        for i, o in enumerate(outputs):
            builder.Connect(o.vertical_load, mux.get_input_port(i))
        load = mux.get_output_port()
    forces = [o.spatial_forces for o in outputs if o.spatial_forces]
    return load, forces


def _apply_spatial_forces(builder, plant, ports) -> None:
    """Every system's spatial forces (tires, boom contact) -> the plant's
    applied spatial forces; the port stays free when there are none."""
    if not ports:
        return
    if len(ports) == 1:
        builder.Connect(ports[0], plant.get_applied_spatial_force_input_port())
        return
    mux = builder.AddNamedSystem(
        "spatial_force_mux",
        ExternallyAppliedSpatialForceMultiplexer(len(ports)),
    )
    for i, port in enumerate(ports):
        builder.Connect(port, mux.get_input_port(i))
    builder.Connect(
        mux.get_output_port(), plant.get_applied_spatial_force_input_port()
    )


def _add_boom(builder, plant, scene_graph, model, scenario, terrain):
    """Boom sensing and control, and (``boom_ground_contact``) the booms'
    ground contact."""
    boom = add_boom_control(
        builder,
        plant,
        model,
        terrain,
        scenario.sensors,
        scenario.boom_controller if scenario.boom_control else None,
        scenario.boom_target_height_m,
        desired_velocity_sign(scenario),
    )
    ground = None
    if scenario.boom_ground_contact:
        ground = add_boom_ground_contact(
            builder,
            plant,
            scene_graph,
            model,
            boom.mounts,
            terrain,
            scenario.boom_contact,
        )
    return boom, ground


def desired_velocity_sign(scenario: Scenario) -> float:
    """-1 under CENIC, else +1: the sign the boom controller gives the
    desired velocities it sends its PD-controlled cylinders. CENIC's
    linearization of a PD actuator applies -Kp (q - q_d) - Kd (v + v_d),
    v_d with the wrong sign (Drake 1.51 to 1.58 at least:
    ``icf_external_systems_linearizer.cc``; docs/performance.md,
    "CENIC"); sending -v_d undoes it, and the RunLog logs +v_d."""
    return -1.0 if is_continuous(scenario) else 1.0


def _add_control_mux(builder, drive, boom):
    """Drive and boom control outputs in one vector, for one logger."""
    controls = builder.AddNamedSystem(
        "control_mux", Multiplexer([4, 1, len(boom.mounts), 1, 6])
    )
    for i, port in enumerate(
        (
            drive.GetOutputPort("wheel_torque"),
            drive.GetOutputPort("speed_reference"),
            boom.sensors.GetOutputPort("measured_height"),
            boom.sensors.GetOutputPort("valid"),
            boom.cylinders.get_output_port(0),
        )
    ):
        builder.Connect(port, controls.get_input_port(i))
    return controls


def _add_visualizer(builder, scene_graph, meshcat):
    if meshcat is None:
        return None
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder,
        scene_graph,
        meshcat,
        MeshcatVisualizerParams(
            role=Role.kIllustration, publish_period=REPLAY_PERIOD_S
        ),
    )
    visualizer.set_name("meshcat_visualizer")
    return visualizer


def _logged_ports(plant, tire_load, controls, variant, suspension):
    """(logger name, port): what the RunLog is made of."""
    logged = [
        ("state_logger", plant.get_state_output_port()),
        ("tire_load_logger", tire_load),
        ("control_logger", controls.get_output_port()),
        ("actuation_logger", plant.get_net_actuation_output_port()),
    ]
    if variant.logs_force_breakdown:
        # forces that are not a function of the logged state alone (a plan
        # followed in time): log them (the air-spring law is recomputed by
        # the RunLog)
        logged.append(
            ("strut_force_logger", suspension.GetOutputPort("force_breakdown"))
        )
    return logged


def _add_loggers(builder, period_s: float, logged) -> dict:
    """A VectorLogSink sampling every ``period_s`` [s] on each (name,
    port) of ``logged``."""
    loggers = {}
    for name, port in logged:
        logger = builder.AddNamedSystem(
            name, VectorLogSink(port.size(), period_s)
        )
        builder.Connect(port, logger.get_input_port())
        loggers[name] = logger
    return loggers


def build_diagram(
    scenario: Scenario,
    meshcat=None,
    *,
    plan: TrajoptResult | None = None,
    terrain: GridTerrain | None = None,
) -> SprayerDiagram:
    """Build the sprayer diagram for ``scenario``; return it with the
    handles a caller needs (:class:`SprayerDiagram`).

    The plant holds the terrain and the SDF model (placed at
    ``initial_x_m`` [m] on the terrain); the scenario's suspension variant
    (:mod:`sprayer_drake.suspension.variants`) adds its parts, and its tire
    templates (:mod:`sprayer_drake.machine.tires`) theirs; the air springs
    carry the static strut loads computed from the plant's own mass
    properties.

    ``meshcat`` (a ``pydrake.geometry.Meshcat``) shows the run live or
    records it for a replay; ``plan`` is the solved cylinder-force plan a
    variant that ``needs_plan`` replays (``simulate`` solves it itself);
    ``terrain`` the scenario's terrain, if already loaded.

    Raises ``InputError`` for a bad model or terrain file, ``ValueError``
    for a variant that needs a plan and has none."""
    variant = suspension_variant(scenario, plan)
    builder = DiagramBuilder()
    terrain = terrain or scenario_terrain(scenario)
    plant, scene_graph, model, breakaway, tires = _add_plant(
        builder, scenario, terrain, variant
    )
    static_loads = variant.static_loads(plant, model)
    suspension, strut_map = _add_strut_forces(
        builder, plant, model, variant, static_loads, terrain
    )
    drive = _add_drive(builder, plant, model, scenario, static_loads)
    _add_actuation(builder, plant, model, strut_map, drive)
    tire_load, tire_forces = _add_tires(builder, plant, tires, terrain)
    boom, ground = _add_boom(
        builder, plant, scene_graph, model, scenario, terrain
    )
    spatial = tire_forces + (
        [ground.GetOutputPort("spatial_forces")] if ground else []
    )
    _apply_spatial_forces(builder, plant, spatial)
    controls = _add_control_mux(builder, drive, boom)
    visualizer = _add_visualizer(builder, scene_graph, meshcat)
    loggers = _add_loggers(
        builder,
        scenario.log_period_s,
        _logged_ports(plant, tire_load, controls, variant, suspension),
    )
    diagram = builder.Build()
    diagram.set_name("sprayer")
    return SprayerDiagram(
        scenario=scenario,
        diagram=diagram,
        plant=plant,
        scene_graph=scene_graph,
        model=model,
        terrain=terrain,
        static_loads=static_loads,
        suspension=suspension,
        loggers=loggers,
        variant=variant,
        boom_geometry=boom.geometry,
        optimization=variant.optimization,
        visualizer=visualizer,
        total_mass_kg=plant.CalcTotalMass(plant.CreateDefaultContext()),
        sensor_names=tuple(m.name for m in boom.mounts),
        cylinder_order=boom.cylinder_order,
        deliberately_free_inputs=_plant_ports_left_free(
            plant, model, bool(spatial)
        ),
        boom_contact=ground,
        breakaway_joints=breakaway,
        force_breakdown_names=variant.breakdown_names,
        trajopt=plan,
        tire_load=tire_load,
    )
