"""The paper's optimization subsystem ("Optimization Subsystem Model with
Prismatic Joint", Adams, Darr & Shah 2023), built for
``suspension: optimized`` from the same SDF package and code path as the
baseline. Per corner:

- a simplified optimization tire (``sdf/optimization_tire.sdf``) on the
  terrain under the chassis mainframe corner (inboard of the wheel);
- a vertical prismatic joint from the chassis corner frame (base B) down to
  the tire's follower frame F, with spring stiffness 1e8 N/m, damping
  1e6 N/(m/s), equilibrium and initial position 1614 mm (Table 1). The
  spring and damper are a PD-controlled joint actuator with a constant
  desired state (1614 mm, 0 m/s), which SAP treats implicitly, so the
  1e8 N/m spring on a 25 kg tire is stable at the baseline's 2 ms step;
- the optimization tire is the regular tire at half its diameter, with
  its load-deflection; the follower frame is the bottom of the statically
  deflected tire, so the corners stand at 1614 mm;
- the sprung-mass static load the strut no longer carries, re-introduced
  as a ballast welded to the spindle at the wheel centre ("near the rim"),
  so the regular tire carries its baseline static load.

The other two changes of the paper (air spring force and hard stops
disabled, the strut a free-floating cylinder that keeps its damper by
default) are switches of
:class:`sprayer_drake.suspension.air_spring.ChassisSuspension`; the
variant that puts them together is
:class:`sprayer_drake.suspension.variants.OptimizedSuspension`.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    JointActuator,
    PdControllerGains,
    PrismaticJoint,
    RigidBody,
    SpatialInertia,
    UnitInertia,
)

from sprayer_drake.core.naming import CORNERS
from sprayer_drake.core.paths import add_sprayer_package
from sprayer_drake.machine.model import SprayerModel
from sprayer_drake.machine.tires import HydroelasticTireConfig, TireConfig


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
    cylinder_damper: bool = True
    """Whether the free-floating cylinder keeps the strut's damper
    (``air_spring.damping_*``). The paper disables the air spring force
    and the hard stops and never says the damper went; and the slight roll
    and pitch it shows on the ramp, "the vertical inertial effect of the
    suspension system", need a force along the strut, which without the
    damper is exactly zero (docs/optimization.md, "The free-floating
    cylinder keeps its damper"). ``false`` makes the cylinder carry
    nothing at all."""
    tire: TireConfig = field(default_factory=HydroelasticTireConfig)
    """The optimization tires' template (``machine/tires``; default the
    SDF's compliant-hydroelastic tire, ``sdf/optimization_tire.sdf``)."""


OPTIMIZATION_TIRE_URL = "package://sprayer/optimization_tire.sdf"
BALLAST_RADIUS_M = 0.6
"""The ballast is a ring at the rim radius (46 in rim) for its inertia [m]."""


@dataclass
class OptimizationCorner:
    """Handles of one corner's optimization subsystem."""

    joint: PrismaticJoint
    actuator: JointActuator
    tire: RigidBody
    ballast: RigidBody
    ballast_mass_kg: float
    tire_geometries: tuple


def add_optimization_subsystem(
    plant: MultibodyPlant,
    model: SprayerModel,
    config: OptimizationConfig,
    strut_load_N: np.ndarray,
    gravity_m_s2: float,
) -> dict[str, OptimizationCorner]:
    """Add the four optimization subsystems to ``plant`` (not finalized).

    ``strut_load_N`` (4,) are the baseline's static strut loads: the weight
    each corner's ballast re-introduces on the unsprung side.
    """
    corners = {}
    for i, c in enumerate(CORNERS):
        parser = Parser(plant, model_name_prefix=f"optimization_{c}")
        add_sprayer_package(parser.package_map())
        (instance,) = parser.AddModels(url=OPTIMIZATION_TIRE_URL)
        follower = plant.GetFrameByName("follower", instance)
        joint = plant.AddJoint(
            PrismaticJoint(
                f"optimization_{c}",
                model.corners[c].corner_frame,
                follower,
                [0.0, 0.0, -1.0],
            )
        )
        joint.set_default_translation(config.initial_m)
        actuator = plant.AddJointActuator(
            f"optimization_{c}", joint, config.effort_limit_N
        )
        actuator.set_controller_gains(
            PdControllerGains(p=config.stiffness_N_m, d=config.damping_N_s_m)
        )
        spindle = model.corners[c].spindle
        mass = float(strut_load_N[i]) / gravity_m_s2
        ballast = plant.AddRigidBody(
            "rim_ballast",
            spindle.model_instance(),
            SpatialInertia(
                mass,
                [0.0, 0.0, 0.0],
                UnitInertia.AxiallySymmetric(
                    BALLAST_RADIUS_M**2,
                    0.5 * BALLAST_RADIUS_M**2,
                    [0.0, 1.0, 0.0],
                ),
            ),
        )
        plant.WeldFrames(spindle.body_frame(), ballast.body_frame())
        tire = plant.GetBodyByName("wheel", instance)
        corners[c] = OptimizationCorner(
            joint=joint,
            actuator=actuator,
            tire=tire,
            ballast=ballast,
            ballast_mass_kg=mass,
            tire_geometries=tuple(plant.GetCollisionGeometriesForBody(tire)),
        )
    return corners
