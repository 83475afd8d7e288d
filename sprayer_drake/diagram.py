"""Build the Drake diagram of one scenario, in one place.

::

    plant.state ──► strut_state_selector ──► chassis_suspension
                                                 │ strut_force (4)
                                                 ▼
                  strut_actuation_map ──► actuation_sum ──► plant.actuation
                  boom_cylinder_preload ──┘
    boom_cylinder_hold (locked lift/tilt cylinders) ──► plant.desired_state
    plant.contact_results ──► tire_loads ──► tire_load_logger
    plant.body_poses ──► boom_height_geometry ──► boom_height_logger
    plant.state ──► state_logger;  chassis_suspension ──► strut_force_logger

All force laws run in small named systems; the loggers sample at the
scenario's ``log_period_s`` and pull the Python systems only then.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Diagram, DiagramBuilder, InputPort
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    MatrixGain,
    VectorLogSink,
)

from sprayer_drake.air_spring import CORNERS, AirSpringLaw, ChassisSuspension
from sprayer_drake.model import (
    SprayerModel,
    StaticLoads,
    add_sprayer,
    compute_static_loads,
)
from sprayer_drake.scenario import Scenario
from sprayer_drake.sensors import BoomHeightGeometry
from sprayer_drake.terrain import GridTerrain, load_terrain
from sprayer_drake.tire_loads import TireLoads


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
    deliberately_free_inputs: list[str] = field(default_factory=list)
    """Input ports left unconnected on purpose, as ``system/port``."""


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
    """
    names = ["applied_generalized_force", "applied_spatial_force"]
    for i in range(plant.num_model_instances()):
        instance = ModelInstanceIndex(i)
        names.append(plant.get_actuation_input_port(instance).get_name())
        if instance != model.instance:
            names.append(
                plant.get_desired_state_input_port(instance).get_name())
    return sorted(f"plant/{n}" for n in names)


def build_diagram(scenario: Scenario) -> SprayerDiagram:
    """Build the sprayer diagram for ``scenario``.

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
    plant.Finalize()
    _stand_on_terrain(plant, model, terrain)

    static_loads = compute_static_loads(
        plant, plant.CreateDefaultContext(), model)

    suspension = builder.AddNamedSystem("chassis_suspension", ChassisSuspension(
        AirSpringLaw(scenario.air_spring, static_loads.strut_load_N),
        scenario.hard_stop))
    selector = builder.AddNamedSystem(
        "strut_state_selector", MatrixGain(_strut_state_selector(plant, model)))
    strut_map = builder.AddNamedSystem(
        "strut_actuation_map", MatrixGain(_strut_actuation_map(plant, model)))
    builder.Connect(plant.get_state_output_port(), selector.get_input_port())
    builder.Connect(selector.get_output_port(),
                    suspension.GetInputPort("strut_state"))
    builder.Connect(suspension.GetOutputPort("strut_force"),
                    strut_map.get_input_port())

    # Boom lift and tilt cylinders: hydraulically locked at their nominal
    # positions. The PD gains in the SDF are the oil-column stiffness; the
    # preload is the static force the locked oil already carries, so the
    # booms sit at nominal instead of sagging by weight / stiffness.
    desired = plant.get_desired_state_input_port(model.instance)
    hold = builder.AddNamedSystem(
        "boom_cylinder_hold", ConstantVectorSource(np.zeros(desired.size())))
    builder.Connect(hold.get_output_port(), desired)
    preload = builder.AddNamedSystem(
        "boom_cylinder_preload",
        ConstantVectorSource(_boom_cylinder_preload(plant, model)))
    actuation = builder.AddNamedSystem(
        "actuation_sum", Adder(2, plant.num_actuated_dofs()))
    builder.Connect(strut_map.get_output_port(), actuation.get_input_port(0))
    builder.Connect(preload.get_output_port(), actuation.get_input_port(1))
    builder.Connect(actuation.get_output_port(),
                    plant.get_actuation_input_port())

    tire_loads = builder.AddNamedSystem("tire_loads", TireLoads(
        [model.corners[c].tire_geometries for c in CORNERS],
        [model.corners[c].wheel for c in CORNERS]))
    builder.Connect(plant.get_contact_results_output_port(),
                    tire_loads.GetInputPort("contact_results"))
    boom = builder.AddNamedSystem("boom_height_geometry", BoomHeightGeometry(
        plant, model.sensor_frames, terrain))
    builder.Connect(plant.get_body_poses_output_port(),
                    boom.GetInputPort("body_poses"))

    period = scenario.log_period_s
    loggers = {}
    for name, port in (
            ("state_logger", plant.get_state_output_port()),
            ("strut_force_logger", suspension.GetOutputPort("force_breakdown")),
            ("tire_load_logger", tire_loads.GetOutputPort("tire_fz")),
            ("boom_height_logger", boom.GetOutputPort("boom_height"))):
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
        deliberately_free_inputs=_plant_ports_left_free(plant, model))
