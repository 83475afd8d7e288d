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
- the optimization tire is the regular tire at a reduced radius
  (``leg_radius_m``, half its diameter by default), with its
  load-deflection times ``leg_stiffness_factor``
  (:mod:`.optimization_leg`); each corner's follower frame is the bottom
  of its statically deflected tire, so the corners stand at 1614 mm;
- the sprung-mass static load the strut no longer carries, re-introduced
  as a ballast welded to the spindle at the wheel centre ("near the rim"),
  so the regular tire carries its baseline static load.

The other two changes of the paper (air spring force and hard stops
disabled, the strut a free-floating cylinder that carries no force by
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
from sprayer_drake.machine.model import SprayerModel
from sprayer_drake.machine.tires import HydroelasticTireConfig, TireConfig
from sprayer_drake.suspension.optimization_leg import (
    LEG_MASS_KG,
    LegWheel,
    measured_static_deflection_m,
)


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
    cylinder_damper: bool = False
    """Whether the free-floating cylinder keeps the strut's damper
    (``air_spring.damping_*``). Default no: the paper's strut has one
    force element, the air spring model's "nonlinear, dynamic amount of
    force" (P:L30), whose output it disables and replaces by a
    free-floating cylinder "to allow the suspension system to
    'free-float'" (P:L36), "free to move" (P:L34)
    (docs/optimization.md, "The three open choices"). ``true`` keeps the
    strut's damper in the cylinder, as issue 31 had it."""
    leg_radius_m: float = 0.4655
    """Free radius of the optimization tire [m], in [0.05, 0.931] (the
    regular tire's); its section stays the regular 0.38 m. Default the
    regular tire at half its diameter: a copy whose "geometric size
    properties are substantially reduced" (P:L32), a reduction the paper
    says "has no major implications or ramifications" (P:L33). This is
    the smallest wheel measured to keep the regular tire's
    load-deflection over the loads a run reaches (within 8 % to 96 kN);
    the 0.2 m wheel softens by 15 % at twice the corner load, and without
    the damper the machine rolls over on it on the identified field
    (docs/optimization.md, "The three open choices")."""
    leg_stiffness_factor: float = 1.0
    """The optimization tire's load at any deflection over the regular
    tire's [-] (> 0): 1, "a copy of the regular tires" that "still
    experiences deflection, as any regular tire does" (P:L32, P:L45)."""
    tire: TireConfig = field(default_factory=HydroelasticTireConfig)
    """The optimization tires' template (``machine/tires``; default the
    SDF's compliant-hydroelastic tire, ``sdf/optimization_tire.sdf``)."""


BALLAST_RADIUS_M = 0.6
"""The ballast is a ring at the rim radius (46 in rim) for its inertia [m]."""


def leg_wheel(config: OptimizationConfig) -> LegWheel:
    """The optimization tire that ``config`` chooses."""
    return LegWheel(config.leg_radius_m, config.leg_stiffness_factor)


@dataclass
class OptimizationCorner:
    """Handles of one corner's optimization subsystem."""

    joint: PrismaticJoint
    actuator: JointActuator
    tire: RigidBody
    ballast: RigidBody
    ballast_mass_kg: float
    tire_geometries: tuple
    standing_load_N: float
    """The tire's static load: the strut's and the leg's weight [N]."""
    standing_deflection_m: float
    """The tire's static deflection under that load [m]."""


def add_optimization_subsystem(
    plant: MultibodyPlant,
    model: SprayerModel,
    config: OptimizationConfig,
    strut_load_N: np.ndarray,
    gravity_m_s2: float,
) -> dict[str, OptimizationCorner]:
    """Add the four optimization subsystems to ``plant`` (not finalized).

    ``strut_load_N`` (4,) are the baseline's static strut loads: the weight
    each corner's ballast re-introduces on the unsprung side, and what its
    leg carries (with its own weight), which sets its follower frame.
    """
    leg = leg_wheel(config)
    corners = {}
    for i, c in enumerate(CORNERS):
        parser = Parser(plant, model_name_prefix=f"optimization_{c}")
        standing_N = round(float(strut_load_N[i]) + LEG_MASS_KG * gravity_m_s2)
        standing_m = measured_static_deflection_m(leg, standing_N)
        (instance,) = parser.AddModelsFromString(leg.sdf(standing_m), "sdf")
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
            standing_load_N=standing_N,
            standing_deflection_m=standing_m,
        )
    return corners
