"""sprayer_drake: suspension and boom-stability studies of a self-propelled
sprayer on Drake.

The flow is one-directional (see README.md):
``Scenario`` -> :func:`build_diagram` -> :func:`simulate` -> RunLog
(pandas DataFrame) -> :func:`compute_metrics`.
"""

from sprayer_drake.errors import InputError, SimulationFailed
from sprayer_drake.scenario import Scenario, load_scenario
from sprayer_drake.diagram import SprayerDiagram, build_diagram
from sprayer_drake.simulate import simulate
from sprayer_drake.metrics import compute_metrics

__all__ = [
    "InputError",
    "SimulationFailed",
    "Scenario",
    "load_scenario",
    "SprayerDiagram",
    "build_diagram",
    "simulate",
    "compute_metrics",
]
