"""sprayer_drake: suspension and boom-stability studies of a self-propelled
sprayer on Drake.

The flow is one-directional (docs/architecture.md):
``Scenario`` -> :func:`build_diagram` -> :func:`simulate` -> RunLog
(pandas DataFrame) -> :func:`compute_metrics`.
"""

from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.core.errors import InputError, SimulationFailed
from sprayer_drake.scenario.config import Scenario
from sprayer_drake.scenario.load import load_scenario
from sprayer_drake.sim.diagram import SprayerDiagram, build_diagram
from sprayer_drake.sim.simulate import simulate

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
