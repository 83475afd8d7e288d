"""Breakaway outer boom sections.

Each wing's outer section (sdf/sprayer.sdf, ``boom_<side>_outer``) hangs on
a vertical hinge, ``boom_breakaway_<side>``, whose positive angle swings it
rearward. The joint's lower limit (0) is the stop it rests against; a
linear spring whose nominal angle lies behind the stop,
``-breakout_torque / stiffness``, presses it there with the break-out
torque. A rearward torque above that lifts it off the stop; beyond, the
spring's torque grows by ``stiffness`` per radian and, with the hinge's
damping, swings it back. All of it is Drake's own (joint limit, revolute
spring, joint damping), so SAP treats the stop and the damping implicitly.

With breakaway off the hinge's limits close on the stop (0, 0), so SAP
holds the section there as rigidly as it holds any stop (the parsed
model's joint springs forbid removing the joint for a weld); the wings'
mass properties are the same either way (the SDF's split adds up to the
whole wing).
"""

from dataclasses import dataclass

from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RevoluteJoint, RevoluteSpring

from sprayer_drake.machine.model import SprayerModel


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


SIDES = {"left": "L", "right": "R"}
"""Wing side -> the sensor-name prefix of that side."""


def breakaway_joints(
    plant: MultibodyPlant, model: SprayerModel
) -> dict[str, RevoluteJoint]:
    """The model's breakaway hinges by side prefix ('L', 'R'); a model
    without them (or with them welded) has none."""
    joints = {}
    for side, prefix in SIDES.items():
        name = f"boom_breakaway_{side}"
        if plant.HasJointNamed(name, model.instance):
            joint = plant.GetJointByName(name, model.instance)
            if isinstance(joint, RevoluteJoint):
                joints[prefix] = joint
    return joints


def add_breakaway(
    plant: MultibodyPlant, model: SprayerModel, config: BreakawayConfig
) -> dict[str, RevoluteJoint]:
    """Give each breakaway hinge its spring and damping, or lock the
    sections on their stops when ``config.enabled`` is false. Call before
    ``Finalize``; returns the hinges by side prefix."""
    joints = breakaway_joints(plant, model)
    for joint in joints.values():
        if not config.enabled:
            # the stop closes on both sides: SAP holds the section at 0
            joint.set_position_limits([0.0], [0.0])
            continue
        joint.set_default_damping(config.damping_N_m_s_rad)
        plant.AddForceElement(
            RevoluteSpring(
                joint,
                -config.breakout_torque_N_m / config.stiffness_N_m_rad,
                config.stiffness_N_m_rad,
            )
        )
    return joints
