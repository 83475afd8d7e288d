"""What a finished calibration holds."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from sprayer_drake.calibration.objective import Evaluation
from sprayer_drake.calibration.sensitivity import Sensitivity


@dataclass
class CalibrationResult:
    out: Path
    evaluations: list[Evaluation]
    """Search trials in trial order, then the sensitivity probes."""
    best: Evaluation
    sensitivity: Sensitivity | None
    elapsed_s: float
    """Wall time of this process [s] (a resumed calibration: since the
    resume)."""
    simulated: int = 0
    """Evaluations this process simulated."""
    reused: int = 0
    """Evaluations this process copied from the run cache instead."""

    @property
    def failed(self) -> int:
        return sum(e.status != "ok" for e in self.evaluations)
