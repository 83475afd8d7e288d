"""Scenarios: the typed configs of one run (:mod:`.config`), loaded from
YAML (:mod:`.load`) and checked (:mod:`.validate`)."""

from sprayer_drake.scenario.config import (
    AirSpringConfig,
    BoomControllerConfig,
    DriveConfig,
    HardStopConfig,
    OptimizationConfig,
    PidGains,
    Scenario,
    SensorConfig,
    TrajoptConfig,
    TrajoptLimits,
    default_plant_config,
)
from sprayer_drake.scenario.load import load_scenario, scenario_from_dict

__all__ = [
    "AirSpringConfig",
    "BoomControllerConfig",
    "DriveConfig",
    "HardStopConfig",
    "OptimizationConfig",
    "PidGains",
    "Scenario",
    "SensorConfig",
    "TrajoptConfig",
    "TrajoptLimits",
    "default_plant_config",
    "load_scenario",
    "scenario_from_dict",
]
