"""The booms' part of the diagram: the true heights and the ultrasonic
sensors, the height controller (or, with ``boom_control`` off, the
cylinders held at the design position) and the static preload the boom
cylinders carry.

The boom lift and tilt cylinders are PD-controlled joint actuators whose
gains in the SDF are the oil column's stiffness and damping; the preload is
the static force the oil carries at the design pose, so the booms sit at
nominal instead of sagging by weight / stiffness.
"""

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from sprayer_drake.boom.control import (
    BoomControllerConfig,
    BoomHeightController,
    CylinderGeometry,
)
from sprayer_drake.boom.ground_contact import (
    BoomContactConfig,
    BoomGroundContact,
    contact_points,
    show_contact_points,
)
from sprayer_drake.boom.sensors import (
    BoomHeightGeometry,
    SensorConfig,
    SensorMount,
    UltrasonicSensors,
    sensor_mounts,
)
from sprayer_drake.machine.model import SprayerModel
from sprayer_drake.terrain.grid import GridTerrain

PD_JOINT_LOOPS = {
    "boom_lift": "lift",
    "boom_tilt_left": "tilt_left",
    "boom_tilt_right": "tilt_right",
}
"""The PD-controlled boom joints and the controller loop of each."""


@dataclass
class BoomSystems:
    """What :func:`add_boom_control` added."""

    mounts: list[SensorMount]
    geometry: BoomHeightGeometry
    """The true boom heights (the RunLog evaluates it on the logged state)."""
    sensors: UltrasonicSensors
    cylinders: object
    """The height controller, or (boom_control off) the hold; output 0 is
    the cylinders' desired state (6: positions then rates)."""
    cylinder_order: tuple[str, ...]
    """Cylinder loops in the order of the plant's desired-state port."""


def pd_joint_order(plant: MultibodyPlant, model: SprayerModel) -> list[str]:
    """Loop names of the instance's PD-controlled actuators, in the order of
    its desired-state port (actuator index order)."""
    actuators = sorted(
        (
            plant.get_joint_actuator(i)
            for i in plant.GetJointActuatorIndices(model.instance)
            if plant.get_joint_actuator(i).has_controller()
        ),
        key=lambda a: int(a.index()),
    )
    return [PD_JOINT_LOOPS[a.joint().name()] for a in actuators]


def boom_cylinder_preload(
    plant: MultibodyPlant, model: SprayerModel
) -> np.ndarray:
    """(n_actuators,) static actuation that holds the PD-controlled boom
    joints against gravity at the design pose [N or N*m]."""
    context = plant.CreateDefaultContext()
    tau_gravity = plant.CalcGravityGeneralizedForces(context)
    u = np.zeros(plant.num_actuated_dofs())
    for index in plant.GetJointActuatorIndices(model.instance):
        actuator = plant.get_joint_actuator(index)
        if actuator.has_controller():
            u[actuator.input_start()] = -tau_gravity[
                actuator.joint().velocity_start()
            ]
    return u


def _cylinder_geometry(plant, model, mounts) -> dict[str, CylinderGeometry]:
    """Each cylinder's joint range and, for a tilt, the outer sensor's lever
    from its hinge at the design pose [m]."""
    context = plant.CreateDefaultContext()
    y_sensor = {}
    for m in mounts:
        X_WB = plant.get_body(BodyIndex(m.body_index)).EvalPoseInWorld(context)
        y_sensor[m.name] = (X_WB @ RigidTransform(m.p_BS)).translation()[1]
    geometry = {}
    for cylinder, joint_name, sensor in (
        ("lift", "boom_lift", None),
        ("tilt_left", "boom_tilt_left", "L_outer"),
        ("tilt_right", "boom_tilt_right", "R_outer"),
    ):
        joint = plant.GetJointByName(joint_name, model.instance)
        lever = 1.0
        if sensor is not None:
            hinge_y = (
                joint.child_body().EvalPoseInWorld(context).translation()[1]
            )
            lever = abs(y_sensor[sensor] - hinge_y)
        geometry[cylinder] = CylinderGeometry(
            joint.position_lower_limits()[0],
            joint.position_upper_limits()[0],
            lever,
        )
    return geometry


def add_boom_control(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    model: SprayerModel,
    terrain: GridTerrain,
    sensor_config: SensorConfig,
    controller: BoomControllerConfig | None,
    target_height_m: float,
    desired_velocity_sign: float = 1.0,
) -> BoomSystems:
    """Add the boom-height sensing and control to ``builder`` and connect
    them to the (finalized) plant: body poses -> ``boom_height_geometry`` ->
    ``ultrasonic_sensors`` -> ``boom_height_controller`` (``controller``,
    holding the booms ``target_height_m`` [m] above the terrain) -> the boom
    cylinders' desired state (``boom_cylinder_hold`` with ``controller``
    None: control off, the cylinders locked). ``desired_velocity_sign``
    -1 works around CENIC's sign of the desired velocity
    (:class:`BoomHeightController`)."""
    mounts = sensor_mounts(plant, model, sensor_config.positions_y_m)
    geometry = builder.AddNamedSystem(
        "boom_height_geometry", BoomHeightGeometry(mounts, terrain)
    )
    builder.Connect(
        plant.get_body_poses_output_port(), geometry.GetInputPort("body_poses")
    )
    sensors = builder.AddNamedSystem(
        "ultrasonic_sensors", UltrasonicSensors(len(mounts), sensor_config)
    )
    builder.Connect(
        geometry.GetOutputPort("boom_height"),
        sensors.GetInputPort("true_height"),
    )

    order = tuple(pd_joint_order(plant, model))
    desired = plant.get_desired_state_input_port(model.instance)
    if controller is None:
        cylinders = builder.AddNamedSystem(
            "boom_cylinder_hold",
            ConstantVectorSource(np.zeros(desired.size())),
        )
        builder.Connect(cylinders.get_output_port(), desired)
    else:
        cylinders = builder.AddNamedSystem(
            "boom_height_controller",
            BoomHeightController(
                controller,
                [m.name for m in mounts],
                _cylinder_geometry(plant, model, mounts),
                target_height_m,
                order,
                desired_velocity_sign,
            ),
        )
        builder.Connect(
            sensors.GetOutputPort("measured_height"),
            cylinders.GetInputPort("measured_height"),
        )
        builder.Connect(
            sensors.GetOutputPort("valid"), cylinders.GetInputPort("valid")
        )
        builder.Connect(
            cylinders.GetOutputPort("cylinder_desired_state"), desired
        )
    return BoomSystems(mounts, geometry, sensors, cylinders, order)


def add_boom_ground_contact(
    builder: DiagramBuilder,
    plant: MultibodyPlant,
    scene_graph,
    model: SprayerModel,
    mounts: list[SensorMount],
    terrain: GridTerrain,
    config: BoomContactConfig,
) -> BoomGroundContact:
    """Add ``boom_ground_contact`` (body poses and velocities -> its
    ``spatial_forces``, which the caller applies to the plant) and a red
    marker at each contact point."""
    points = contact_points(model, mounts)
    show_contact_points(plant, scene_graph, points)
    contact = builder.AddNamedSystem(
        "boom_ground_contact", BoomGroundContact(points, terrain, config)
    )
    builder.Connect(
        plant.get_body_poses_output_port(), contact.GetInputPort("body_poses")
    )
    builder.Connect(
        plant.get_body_spatial_velocities_output_port(),
        contact.GetInputPort("body_spatial_velocities"),
    )
    return contact
