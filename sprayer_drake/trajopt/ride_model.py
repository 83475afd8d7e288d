"""The reduced ride model of a scenario's machine.

The model itself lives with the machine (:mod:`sprayer_drake.machine.
ride_model`), where the active suspension builds it too; this module
names it for the trajectory optimisation and builds it from a scenario.
"""

from sprayer_drake.machine.ride_model import (  # noqa: F401 (re-exported)
    RideModel,
    TireGeometry,
    build_ride_model,
    calibrate_tire,
    ride_model_from_plant,
    sprung_and_unsprung_bodies,
    tire_geometry,
)
from sprayer_drake.machine.tires import tire_template
from sprayer_drake.scenario.config import Scenario


def ride_model_from_scenario(scenario: Scenario) -> RideModel:
    """The ride model of the scenario's machine (its SDF, its plant, its
    speed and tire mesh)."""
    return build_ride_model(
        scenario.plant,
        scenario.model_url,
        scenario.speed_m_s,
        tire_template(scenario.tire).rig_resolution_hint_m(),
    )
