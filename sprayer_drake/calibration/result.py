"""What a finished calibration holds."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from sprayer_drake.calibration.objective import Evaluation
from sprayer_drake.calibration.sensitivity import Sensitivity


@dataclass
class CalibrationResult:
    out: Path
    evaluations: list[Evaluation]
    """Search trials in trial order, then the polish and the sensitivity
    probes, then the confirmations (``fidelity``)."""
    best: Evaluation
    sensitivity: Sensitivity | None
    elapsed_s: float
    """Wall time of this process [s] (a resumed calibration: since the
    resume)."""
    simulated: int = 0
    """Evaluations this process simulated."""
    reused: int = 0
    """Evaluations this process copied from the run cache instead."""
    confirmed: list[tuple[Evaluation, Evaluation]] = field(
        default_factory=list
    )
    """With ``fidelity``: (screened, its confirmation on the reference
    tire), in screened rank order; ``best`` is the best confirmation."""

    @property
    def failed(self) -> int:
        return sum(e.status != "ok" for e in self.evaluations)
