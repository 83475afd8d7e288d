"""Trajectory-optimisation cross-check of the paper's prismatic method:
ideal cylinder forces from a reduced ride model (parameters from the same
plant) with Drake's MathematicalProgram, and their replay in the full model.

- :mod:`.ride_model`: the seven-degree-of-freedom ride model and its
  parameters from the MultibodyPlant;
- :mod:`.road`: the terrain under the tires and corners along the path;
- :mod:`.problem`: the QP (costs, limits, infeasibility diagnosis).

The replay of a solved plan in the full model is a suspension variant
(:mod:`sprayer_drake.suspension.cylinder_replay`).
"""

from sprayer_drake.trajopt.problem import (
    CylinderForceProblem,
    TrajoptInfeasible,
    TrajoptResult,
    optimise_cylinder_forces,
)
from sprayer_drake.trajopt.ride_model import (
    RideModel,
    ride_model_from_scenario,
)

__all__ = [
    "CylinderForceProblem",
    "RideModel",
    "TrajoptInfeasible",
    "TrajoptResult",
    "optimise_cylinder_forces",
    "ride_model_from_scenario",
]
