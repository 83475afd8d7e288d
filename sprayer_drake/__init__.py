"""sprayer_drake: suspension and boom-stability studies of a self-propelled
sprayer on Drake.

The flow is one-directional (docs/architecture.md):
``Scenario`` -> :func:`build_diagram` -> :func:`simulate` -> RunLog
(pandas DataFrame) -> :func:`compute_metrics`.
"""

from typing import TYPE_CHECKING

_EXPORTS = {
    "InputError": "sprayer_drake.core.errors",
    "SimulationFailed": "sprayer_drake.core.errors",
    "Scenario": "sprayer_drake.scenario.config",
    "load_scenario": "sprayer_drake.scenario.load",
    "SprayerDiagram": "sprayer_drake.sim.diagram",
    "build_diagram": "sprayer_drake.sim.diagram",
    "simulate": "sprayer_drake.sim.simulate",
    "compute_metrics": "sprayer_drake.analysis.metrics",
}
"""The package's front door, imported on first use (PEP 562): importing
``sprayer_drake`` or one of its modules does not load Drake by itself, so
the command line can catch a Ctrl-C while its modules import
(:mod:`sprayer_drake.cli.launch`)."""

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

if TYPE_CHECKING:
    from sprayer_drake.analysis.metrics import compute_metrics
    from sprayer_drake.core.errors import InputError, SimulationFailed
    from sprayer_drake.scenario.config import Scenario
    from sprayer_drake.scenario.load import load_scenario
    from sprayer_drake.sim.diagram import SprayerDiagram, build_diagram
    from sprayer_drake.sim.simulate import simulate


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(
            f"module 'sprayer_drake' has no attribute {name!r}"
        )
    import importlib

    value = getattr(importlib.import_module(_EXPORTS[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
