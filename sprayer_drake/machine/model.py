"""The sprayer multibody model: parse the SDFormat model into a plant and
collect the handles the rest of the package needs.

Everything about the machine's geometry and masses lives in ``sdf/``; this
module only reads it. Derived quantities (total mass, static corner loads)
are computed from the plant, never retyped.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import GeometryId
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import (
    Frame,
    JointActuator,
    ModelInstanceIndex,
    PrismaticJoint,
    RigidBody,
)
from pydrake.systems.framework import Context

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.naming import BOOM_SENSORS, CORNERS
from sprayer_drake.core.paths import add_sprayer_package, resolve_model_url


def default_plant_config() -> MultibodyPlantConfig:
    """The plant settings justified in docs/simulation.md."""
    return MultibodyPlantConfig(
        time_step=0.002,
        contact_model="hydroelastic",
        discrete_contact_approximation="sap",
        use_sampled_output_ports=True,
    )


@dataclass
class Corner:
    """One suspension corner's handles."""

    name: str
    strut: PrismaticJoint
    strut_actuator: JointActuator
    spindle: RigidBody
    wheel: RigidBody
    corner_frame: Frame
    """Chassis-mainframe corner frame (where 1614 mm is held)."""
    tire_geometries: tuple[GeometryId, ...]


@dataclass
class SprayerModel:
    """Handles into a plant that holds the sprayer."""

    instance: ModelInstanceIndex
    chassis: RigidBody
    cab: RigidBody
    seat: Frame
    corners: dict[str, Corner]
    sensor_frames: dict[str, Frame]
    contact_frames: dict[str, Frame] = field(default_factory=dict)
    """The SDF's extra boom ground-contact points, ``boom_contact_<P>``
    frames, by ``P`` (the sensor points are contact points too)."""
    chassis_design_height_m: float = 0.0
    """Chassis frame above the ground at the design pose [m] (the SDF's
    model frame is the ground under mid-wheelbase)."""

    @property
    def strut_joints(self) -> list[PrismaticJoint]:
        return [self.corners[c].strut for c in CORNERS]

    def unsprung_mass_kg(self, plant: MultibodyPlant) -> np.ndarray:
        """Mass below each strut (spindle + wheel) [kg], shape (4,)."""
        return np.array(
            [
                self.corners[c].spindle.default_mass()
                + self.corners[c].wheel.default_mass()
                for c in CORNERS
            ]
        )

    def wheel_centre_heights_m(self, plant: MultibodyPlant) -> np.ndarray:
        """Wheel-centre height above the ground at the design pose [m],
        shape (4,): each tire's loaded radius (sdf/sprayer.sdf)."""
        context = plant.CreateDefaultContext()
        X_WC = plant.EvalBodyPoseInWorld(context, self.chassis)
        return (
            np.array(
                [
                    (
                        X_WC.inverse()
                        @ plant.EvalBodyPoseInWorld(
                            context, self.corners[c].wheel
                        )
                    ).translation()[2]
                    for c in CORNERS
                ]
            )
            + self.chassis_design_height_m
        )

    def strut_positions_xy(
        self, plant: MultibodyPlant, context: Context
    ) -> np.ndarray:
        """World (x, y) of each strut / wheel centre [m], shape (4, 2)."""
        return np.array(
            [
                plant.EvalBodyPoseInWorld(
                    context, self.corners[c].wheel
                ).translation()[:2]
                for c in CORNERS
            ]
        )


def add_sprayer(
    plant: MultibodyPlant,
    model_url: str,
    X_WModel: RigidTransform | None = None,
) -> SprayerModel:
    """Parse the sprayer SDF into ``plant`` (not yet finalized).

    ``X_WModel`` places the model frame (ground under mid-wheelbase at the
    design pose); the chassis' default free-body pose follows it.
    """
    path = resolve_model_url(model_url)
    parser = Parser(plant)
    add_sprayer_package(parser.package_map())
    try:
        if model_url.startswith("package://"):
            instances = parser.AddModels(url=model_url)
        else:
            instances = parser.AddModels(file_name=str(path))
    except (RuntimeError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0]
        raise InputError(
            f"cannot parse model ({first})",
            source=model_url,
            field="model_url",
        ) from None
    top = [i for i in instances if "::" not in plant.GetModelInstanceName(i)]
    if len(top) != 1:
        raise InputError(
            "expected exactly one top-level model",
            source=model_url,
            field="model_url",
        )
    model = _collect_handles(plant, top[0])
    X_MC = plant.GetDefaultFloatingBaseBodyPose(model.chassis)
    model.chassis_design_height_m = float(X_MC.translation()[2])
    X_WC = (X_WModel or RigidTransform()) @ X_MC
    plant.SetDefaultFloatingBaseBodyPose(model.chassis, X_WC)
    return model


CONTACT_PREFIX = "boom_contact_"
"""SDF frames named ``boom_contact_<P>`` are boom ground-contact points."""


def _frames_named(
    plant: MultibodyPlant, instance: ModelInstanceIndex, prefix: str
) -> dict[str, Frame]:
    """The instance's frames whose name starts with ``prefix``, by the rest
    of the name."""
    frames = (plant.get_frame(i) for i in plant.GetFrameIndices(instance))
    return {
        f.name()[len(prefix) :]: f
        for f in frames
        if f.name().startswith(prefix)
    }


def _collect_handles(
    plant: MultibodyPlant, instance: ModelInstanceIndex
) -> SprayerModel:
    name = plant.GetModelInstanceName(instance)
    try:
        corners = {}
        for c in CORNERS:
            corner_instance = plant.GetModelInstanceByName(f"{name}::{c}")
            strut = plant.GetJointByName(f"strut_{c}", corner_instance)
            wheel = plant.GetBodyByName("wheel", corner_instance)
            corners[c] = Corner(
                name=c,
                strut=strut,
                strut_actuator=plant.GetJointActuatorByName(
                    f"strut_{c}", corner_instance
                ),
                spindle=plant.GetBodyByName("spindle", corner_instance),
                wheel=wheel,
                corner_frame=plant.GetFrameByName(f"corner_{c}", instance),
                tire_geometries=tuple(
                    plant.GetCollisionGeometriesForBody(wheel)
                ),
            )
        sensors = {
            s: plant.GetFrameByName(f"sensor_{s}", instance)
            for s in BOOM_SENSORS
        }
        return SprayerModel(
            instance=instance,
            chassis=plant.GetBodyByName("chassis", instance),
            cab=plant.GetBodyByName("cab", instance),
            seat=plant.GetFrameByName("seat", instance),
            corners=corners,
            sensor_frames=sensors,
            contact_frames=_frames_named(plant, instance, CONTACT_PREFIX),
        )
    except RuntimeError as exc:
        first = str(exc).strip().splitlines()[0]
        raise InputError(
            f"model lacks a required element ({first})",
            source=name,
            field="model_url",
        ) from None


def static_tire_loads_N(
    positions_xy: np.ndarray, cg_xy: np.ndarray, weight_N: float
) -> np.ndarray:
    """Vertical tire loads of a rigid machine on four level supports [N].

    Force and the two tipping moments balance; a four-point support is
    statically indeterminate by one (the diagonal "warp"), which is set to
    zero: the minimum-norm solution, exact for a machine whose supports are
    a rectangle. ``positions_xy`` is (4, 2) [m], ``cg_xy`` (2,) [m].
    """
    x, y = positions_xy[:, 0], positions_xy[:, 1]
    A = np.vstack([np.ones(4), x, y])
    b = weight_N * np.array([1.0, cg_xy[0], cg_xy[1]])
    loads, *_ = np.linalg.lstsq(A, b, rcond=None)
    return loads


@dataclass(frozen=True)
class StaticLoads:
    """Static loads of the machine on flat ground."""

    total_mass_kg: float
    tire_load_N: np.ndarray
    """Vertical load on each tire FL, FR, RL, RR [N]."""
    strut_load_N: np.ndarray
    """Force each strut carries at rest [N] (tire load - unsprung weight)."""


def compute_static_loads(
    plant: MultibodyPlant, context: Context, model: SprayerModel
) -> StaticLoads:
    """Static tire and strut loads from the plant's mass properties."""
    g = -plant.gravity_field().gravity_vector()[2]
    total = plant.CalcTotalMass(context)
    cg = plant.CalcCenterOfMassPositionInWorld(context)
    tire = static_tire_loads_N(
        model.strut_positions_xy(plant, context), cg[:2], total * g
    )
    strut = tire - model.unsprung_mass_kg(plant) * g
    return StaticLoads(
        total_mass_kg=total, tire_load_N=tire, strut_load_N=strut
    )


def baseline_static_loads(model_url: str) -> StaticLoads:
    """Static loads of the SDF machine alone (no optimization subsystem),
    from a plant built just for this."""
    plant = MultibodyPlant(0.0)
    model = add_sprayer(plant, model_url)
    plant.Finalize()
    return compute_static_loads(plant, plant.CreateDefaultContext(), model)
