"""Build the Drake diagram of one scenario, in one place.

::

    plant.state ──► strut_state_selector ──► chassis_suspension
                                                 │ strut_force (4)
                                                 ▼
                  strut_actuation_map ──► actuation_sum ──► plant.actuation
    plant.state ──► chassis_motion ──► drive_controller ──► wheel_torque_map ─┘
                  boom_cylinder_preload ──────────────────────────────────┘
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
(:mod:`sprayer_drake.runlog`) instead of a Python call per logged step.
"""

import dataclasses
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import (
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    ProximityProperties,
    Role,
    RoleAssign,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import BodyIndex, ModelInstanceIndex
from pydrake.systems.framework import Diagram, DiagramBuilder, InputPort
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    MatrixGain,
    Multiplexer,
    VectorLogSink,
)

from sprayer_drake.air_spring import CORNERS, AirSpringLaw, ChassisSuspension
from sprayer_drake.model import (
    SprayerModel,
    StaticLoads,
    add_sprayer,
    baseline_static_loads,
    compute_static_loads,
)
from sprayer_drake.optimization_subsystem import add_optimization_subsystem
from sprayer_drake.scenario import Scenario
from sprayer_drake.boom_control import BoomHeightController, CylinderGeometry
from sprayer_drake.drive import ChassisMotion, DriveController
from sprayer_drake.sensors import (
    BoomHeightGeometry,
    UltrasonicSensors,
    sensor_mounts,
)
from sprayer_drake.terrain import GridTerrain, load_terrain
from sprayer_drake.tire_loads import TireLoads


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
    suspension: ChassisSuspension
    loggers: dict[str, VectorLogSink]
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
    force_breakdown_names: tuple = ("air_spring_force", "damper_force",
                                    "hard_stop_force")
    """RunLog column stems of the suspension's three force_breakdown blocks
    (None: a block that is not logged)."""
    trajopt: object = None
    """The TrajoptResult replayed (``suspension: trajopt_replay``)."""


def _strut_state_selector(plant: MultibodyPlant,
                          model: SprayerModel) -> np.ndarray:
    """(8, nx) matrix picking strut positions then velocities from x."""
    nq = plant.num_positions()
    S = np.zeros((8, plant.num_multibody_states()))
    for i, joint in enumerate(model.strut_joints):
        S[i, joint.position_start()] = 1.0
        S[4 + i, nq + joint.velocity_start()] = 1.0
    return S


def _strut_actuation_map(plant: MultibodyPlant,
                         model: SprayerModel) -> np.ndarray:
    """(n_actuators, 4) matrix placing strut forces into the actuation u."""
    B = np.zeros((plant.num_actuated_dofs(), 4))
    for i, c in enumerate(CORNERS):
        B[model.corners[c].strut_actuator.input_start(), i] = 1.0
    return B


def _wheel_actuation_map(plant: MultibodyPlant,
                         model: SprayerModel) -> np.ndarray:
    """(n_actuators, 4) matrix placing wheel torques into the actuation u."""
    B = np.zeros((plant.num_actuated_dofs(), 4))
    for i, c in enumerate(CORNERS):
        instance = model.corners[c].wheel.model_instance()
        actuator = plant.GetJointActuatorByName("wheel_joint", instance)
        B[actuator.input_start(), i] = 1.0
    return B


def _add_drive(builder, plant, model, scenario, static_loads):
    motion = builder.AddNamedSystem("chassis_motion",
                                    ChassisMotion(plant, model.chassis))
    builder.Connect(plant.get_state_output_port(),
                    motion.GetInputPort("plant_state"))
    wheels = model.strut_positions_xy(plant, plant.CreateDefaultContext())
    track = float(np.mean(wheels[[0, 2], 1] - wheels[[1, 3], 1]))
    drive = builder.AddNamedSystem("drive_controller", DriveController(
        scenario.drive, scenario.speed_m_s, static_loads.total_mass_kg,
        track))
    builder.Connect(motion.GetOutputPort("chassis_motion"),
                    drive.GetInputPort("chassis_motion"))
    return drive


def _pd_joint_order(plant: MultibodyPlant, model: SprayerModel):
    """Loop names of the instance's PD-controlled actuators, in the order of
    its desired-state port (actuator index order)."""
    names = {"boom_lift": "lift", "boom_tilt_left": "tilt_left",
             "boom_tilt_right": "tilt_right"}
    actuators = sorted(
        (plant.get_joint_actuator(i) for i in
         plant.GetJointActuatorIndices(model.instance)
         if plant.get_joint_actuator(i).has_controller()),
        key=lambda a: int(a.index()))
    return [names[a.joint().name()] for a in actuators]


def _add_boom_cylinders(builder, plant, model, scenario, mounts, sensors):
    """The boom-height controller, or (boom_control off) a hold at the
    design position; either feeds the PD cylinders' desired state."""
    desired = plant.get_desired_state_input_port(model.instance)
    if not scenario.boom_control:
        hold = builder.AddNamedSystem(
            "boom_cylinder_hold", ConstantVectorSource(np.zeros(desired.size())))
        builder.Connect(hold.get_output_port(), desired)
        return hold
    context = plant.CreateDefaultContext()
    y_sensor = {}
    for m in mounts:
        X_WB = plant.get_body(BodyIndex(m.body_index)).EvalPoseInWorld(context)
        y_sensor[m.name] = (X_WB @ RigidTransform(m.p_BS)).translation()[1]
    geometry = {}
    for cylinder, joint_name, sensor in (
            ("lift", "boom_lift", None),
            ("tilt_left", "boom_tilt_left", "L_outer"),
            ("tilt_right", "boom_tilt_right", "R_outer")):
        joint = plant.GetJointByName(joint_name, model.instance)
        lever = 1.0
        if sensor is not None:
            hinge_y = joint.child_body().EvalPoseInWorld(context) \
                .translation()[1]
            lever = abs(y_sensor[sensor] - hinge_y)
        geometry[cylinder] = CylinderGeometry(
            joint.position_lower_limits()[0],
            joint.position_upper_limits()[0], lever)
    controller = builder.AddNamedSystem(
        "boom_height_controller", BoomHeightController(
            scenario.boom_controller, [m.name for m in mounts], geometry,
            scenario.boom_target_height_m, _pd_joint_order(plant, model)))
    builder.Connect(sensors.GetOutputPort("measured_height"),
                    controller.GetInputPort("measured_height"))
    builder.Connect(sensors.GetOutputPort("valid"),
                    controller.GetInputPort("valid"))
    builder.Connect(controller.GetOutputPort("cylinder_desired_state"),
                    desired)
    return controller


def _boom_cylinder_preload(plant: MultibodyPlant,
                           model: SprayerModel) -> np.ndarray:
    """(n_actuators,) static actuation that holds the PD-controlled boom
    joints against gravity at the design pose [N or N*m]."""
    context = plant.CreateDefaultContext()
    tau_gravity = plant.CalcGravityGeneralizedForces(context)
    u = np.zeros(plant.num_actuated_dofs())
    for index in plant.GetJointActuatorIndices(model.instance):
        actuator = plant.get_joint_actuator(index)
        if actuator.has_controller():
            u[actuator.input_start()] = -tau_gravity[
                actuator.joint().velocity_start()]
    return u


def set_resolution_hint(plant: MultibodyPlant, scene_graph: SceneGraph,
                        geometries, hint_m: float) -> None:
    """Replace the hydroelastic ``resolution_hint`` of compliant geometries
    (before any context exists); ``hint_m`` 0 leaves them as parsed."""
    if hint_m <= 0.0:
        return
    inspector = scene_graph.model_inspector()
    for geometry in geometries:
        props = ProximityProperties(inspector.GetProximityProperties(geometry))
        props.UpdateProperty("hydroelastic", "resolution_hint", hint_m)
        scene_graph.AssignRole(plant.get_source_id(), geometry, props,
                               RoleAssign.kReplace)


def _stand_on_terrain(plant: MultibodyPlant, model: SprayerModel,
                      terrain: GridTerrain) -> None:
    """Raise the default pose by the mean terrain height under the wheels,
    so the machine starts standing on the terrain, level; the 5 s
    initialisation settles it onto uneven ground."""
    wheels = model.strut_positions_xy(plant, plant.CreateDefaultContext())
    dz = float(np.mean(terrain.height(wheels[:, 0], wheels[:, 1])))
    X_WC = plant.GetDefaultFloatingBaseBodyPose(model.chassis)
    X_WC.set_translation(X_WC.translation() + [0.0, 0.0, dz])
    plant.SetDefaultFloatingBaseBodyPose(model.chassis, X_WC)


def _add_cylinder_replay(builder, plant, model, scenario: Scenario,
                         terrain: GridTerrain, static_loads: StaticLoads):
    """Solve the scenario's cylinder-force QP and add the active cylinders
    that replay it; returns (the cylinders, the TrajoptResult)."""
    from sprayer_drake.trajopt.problem import CylinderForceProblem
    from sprayer_drake.trajopt.replay_cylinders import build_cylinder_replay

    problem = CylinderForceProblem(scenario, terrain=terrain)
    result = problem.solve()
    x_index = model.chassis.floating_positions_start() + 4
    end_stops = None
    travel = scenario.trajopt.limits.stroke_m
    if travel > 0:
        end_stops = ChassisSuspension(
            AirSpringLaw(scenario.air_spring, static_loads.strut_load_N),
            dataclasses.replace(scenario.hard_stop, travel_m=travel),
            air_spring_enabled=False, hard_stops_enabled=True)
    cylinders = builder.AddSystem(build_cylinder_replay(
        result.plan, problem.road.x_m[0::2] + (
            plant.GetDefaultFloatingBaseBodyPose(model.chassis)
            .translation()[0] - scenario.initial_x_m),
        scenario.drive.start_s, x_index, plant.num_multibody_states(),
        scenario.trajopt.replay_stroke_kp_N_m,
        scenario.trajopt.replay_stroke_kd_N_s_m, end_stops))
    builder.Connect(plant.get_state_output_port(),
                    cylinders.GetInputPort("plant_state"))
    return cylinders, result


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
    return sorted(f"{p.get_system().get_name()}/{p.get_name()}"
                  for p in _free_input_ports(diagram))


def _plant_ports_left_free(plant: MultibodyPlant,
                           model: SprayerModel) -> list[str]:
    """Plant inputs that stay free by design.

    - applied generalized / spatial forces: no external loads on the machine;
    - per-instance actuation ports: the full actuation port is used instead;
    - desired-state ports of instances without PD-controlled actuators
      (world, default, the corners): they have nothing to control.

    The plant's other inputs (the full actuation, the sprayer's and the
    optimization tires' desired states) are all driven.
    """
    names = ["applied_generalized_force", "applied_spatial_force"]
    for i in range(plant.num_model_instances()):
        instance = ModelInstanceIndex(i)
        names.append(plant.get_actuation_input_port(instance).get_name())
        if not any(plant.get_joint_actuator(a).has_controller()
                   for a in plant.GetJointActuatorIndices(instance)):
            names.append(
                plant.get_desired_state_input_port(instance).get_name())
    return sorted(f"plant/{n}" for n in names)


def build_diagram(scenario: Scenario, meshcat=None) -> SprayerDiagram:
    """Build the sprayer diagram for ``scenario``.

    With a ``pydrake.geometry.Meshcat``, a ``meshcat_visualizer`` shows the
    machine, the terrain and (optimized) the optimization tires, live in a
    notebook or recorded for a replay (:func:`sprayer_drake.simulate.simulate`).

    The plant holds the terrain and the SDF model (placed at
    ``initial_x_m`` on the terrain); the air springs carry the static strut
    loads computed from the plant's own mass properties.
    """
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.plant, builder)
    plant.set_name("plant")
    scene_graph.set_name("scene_graph")

    terrain = load_terrain(scenario.terrain)
    terrain.register(plant)
    model = add_sprayer(plant, scenario.model_url,
                        RigidTransform([scenario.initial_x_m, 0.0, 0.0]))
    optimized = scenario.suspension == "optimized"
    optimization = {}
    if optimized:
        static_loads = baseline_static_loads(scenario.model_url)
        optimization = add_optimization_subsystem(
            plant, model, scenario.optimization, static_loads.strut_load_N,
            -plant.gravity_field().gravity_vector()[2])
    set_resolution_hint(plant, scene_graph, [
        g for c in CORNERS for g in model.corners[c].tire_geometries],
        scenario.resolution.tire_hint_m)
    set_resolution_hint(plant, scene_graph, [
        g for corner in optimization.values() for g in corner.tire_geometries],
        scenario.resolution.optimization_tire_hint_m)
    plant.Finalize()
    _stand_on_terrain(plant, model, terrain)
    if not optimized:
        static_loads = compute_static_loads(
            plant, plant.CreateDefaultContext(), model)

    trajopt, breakdown_names = None, SprayerDiagram.force_breakdown_names
    if scenario.suspension == "trajopt_replay":
        suspension, trajopt = _add_cylinder_replay(
            builder, plant, model, scenario, terrain, static_loads)
        from sprayer_drake.trajopt.replay_cylinders import BREAKDOWN_NAMES
        breakdown_names = BREAKDOWN_NAMES
    else:
        # The paper's optimized configuration disables the air spring force
        # and the hard stops: the strut becomes a free-floating cylinder.
        suspension = builder.AddNamedSystem(
            "chassis_suspension", ChassisSuspension(
                AirSpringLaw(scenario.air_spring, static_loads.strut_load_N),
                scenario.hard_stop, air_spring_enabled=not optimized,
                hard_stops_enabled=not optimized))
    for c, corner in optimization.items():
        equilibrium = builder.AddNamedSystem(
            f"optimization_equilibrium_{c}", ConstantVectorSource(
                [scenario.optimization.equilibrium_m, 0.0]))
        builder.Connect(equilibrium.get_output_port(),
                        plant.get_desired_state_input_port(
                            corner.joint.model_instance()))
    selector = builder.AddNamedSystem(
        "strut_state_selector", MatrixGain(_strut_state_selector(plant, model)))
    strut_map = builder.AddNamedSystem(
        "strut_actuation_map", MatrixGain(_strut_actuation_map(plant, model)))
    builder.Connect(plant.get_state_output_port(), selector.get_input_port())
    builder.Connect(selector.get_output_port(),
                    suspension.GetInputPort("strut_state"))
    builder.Connect(suspension.GetOutputPort("strut_force"),
                    strut_map.get_input_port())

    # Boom lift and tilt cylinders: the PD gains in the SDF are the oil
    # column's stiffness and damping; the preload is the static force the
    # oil carries at the design pose, so the booms sit at nominal instead of
    # sagging by weight / stiffness.
    preload = builder.AddNamedSystem(
        "boom_cylinder_preload",
        ConstantVectorSource(_boom_cylinder_preload(plant, model)))

    drive = _add_drive(builder, plant, model, scenario, static_loads)
    wheel_map = builder.AddNamedSystem(
        "wheel_torque_map", MatrixGain(_wheel_actuation_map(plant, model)))
    builder.Connect(drive.GetOutputPort("wheel_torque"),
                    wheel_map.get_input_port())

    actuation = builder.AddNamedSystem(
        "actuation_sum", Adder(3, plant.num_actuated_dofs()))
    builder.Connect(strut_map.get_output_port(), actuation.get_input_port(0))
    builder.Connect(wheel_map.get_output_port(), actuation.get_input_port(1))
    builder.Connect(preload.get_output_port(), actuation.get_input_port(2))
    builder.Connect(actuation.get_output_port(),
                    plant.get_actuation_input_port())

    tires = [(model.corners[c].tire_geometries, model.corners[c].wheel)
             for c in CORNERS]
    tires += [(optimization[c].tire_geometries, optimization[c].tire)
              for c in CORNERS if c in optimization]
    tire_loads = builder.AddNamedSystem("tire_loads", TireLoads(
        [g for g, _ in tires], [b for _, b in tires]))
    builder.Connect(plant.get_contact_results_output_port(),
                    tire_loads.GetInputPort("contact_results"))

    mounts = sensor_mounts(plant, model, scenario.sensors.positions_y_m)
    boom = builder.AddNamedSystem("boom_height_geometry",
                                  BoomHeightGeometry(mounts, terrain))
    builder.Connect(plant.get_body_poses_output_port(),
                    boom.GetInputPort("body_poses"))
    sensors = builder.AddNamedSystem("ultrasonic_sensors", UltrasonicSensors(
        len(mounts), scenario.sensors))
    builder.Connect(boom.GetOutputPort("boom_height"),
                    sensors.GetInputPort("true_height"))
    cylinders = _add_boom_cylinders(builder, plant, model, scenario, mounts,
                                    sensors)

    controls = builder.AddNamedSystem("control_mux", Multiplexer(
        [4, 1, len(mounts), 1, 6]))
    for i, port in enumerate((
            drive.GetOutputPort("wheel_torque"),
            drive.GetOutputPort("speed_reference"),
            sensors.GetOutputPort("measured_height"),
            sensors.GetOutputPort("valid"),
            cylinders.get_output_port(0))):
        builder.Connect(port, controls.get_input_port(i))

    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(
            builder, scene_graph, meshcat, MeshcatVisualizerParams(
                role=Role.kIllustration, publish_period=REPLAY_PERIOD_S))
        visualizer.set_name("meshcat_visualizer")

    period = scenario.log_period_s
    loggers = {}
    logged = [("state_logger", plant.get_state_output_port()),
              ("tire_load_logger", tire_loads.GetOutputPort("tire_fz")),
              ("control_logger", controls.get_output_port()),
              ("actuation_logger", plant.get_net_actuation_output_port())]
    if not isinstance(suspension, ChassisSuspension):
        # the replay's forces follow its plan in time, not the state alone:
        # log them (the air-spring law is recomputed by the RunLog)
        logged.append(("strut_force_logger",
                       suspension.GetOutputPort("force_breakdown")))
    for name, port in logged:
        logger = builder.AddNamedSystem(name, VectorLogSink(port.size(),
                                                            period))
        builder.Connect(port, logger.get_input_port())
        loggers[name] = logger

    diagram = builder.Build()
    diagram.set_name("sprayer")
    return SprayerDiagram(
        scenario=scenario, diagram=diagram, plant=plant,
        scene_graph=scene_graph, model=model, terrain=terrain,
        static_loads=static_loads, suspension=suspension, loggers=loggers,
        boom_geometry=boom,
        optimization=optimization, visualizer=visualizer,
        total_mass_kg=plant.CalcTotalMass(plant.CreateDefaultContext()),
        sensor_names=tuple(m.name for m in mounts),
        cylinder_order=tuple(_pd_joint_order(plant, model)),
        deliberately_free_inputs=_plant_ports_left_free(plant, model),
        force_breakdown_names=breakdown_names, trajopt=trajopt)
