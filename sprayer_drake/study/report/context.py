"""What every report section reads and adds to: the study, its saved runs,
the document being written, the discussion's sentences and the tally of
agreements with the paper."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from sprayer_drake.analysis.figures import stroke_coverage
from sprayer_drake.core.document import Document
from sprayer_drake.results.store import SavedRun
from sprayer_drake.study.comparisons import Comparison


@dataclass
class Tally:
    """How many published values and changes agree with ours."""

    agree_sign: int = 0
    total_sign: int = 0
    close_values: int = 0
    total_values: int = 0


@dataclass
class ReportContext:
    out: Path
    study: dict
    runs: list[SavedRun]
    doc: Document = field(default_factory=Document)
    discussion: list[str] = field(default_factory=list)
    tally: Tally = field(default_factory=Tally)

    @property
    def by_id(self) -> dict[str, SavedRun]:
        return {r.id: r for r in self.runs}

    @property
    def paper_values(self) -> dict:
        """Published values, run id -> metric -> value."""
        return self.study.get("paper") or {}

    @property
    def comparisons(self) -> list[Comparison]:
        """The study's comparisons whose two runs are saved."""
        by_id = self.by_id
        return [
            Comparison(c["baseline"], c["variant"])
            for c in self.study.get("comparisons") or []
            if c["baseline"] in by_id and c["variant"] in by_id
        ]

    def paper(self, run_id: str, metric: str) -> float | None:
        """The paper's value of ``metric`` for ``run_id``, if published."""
        value = (self.paper_values.get(run_id) or {}).get(metric)
        return float(value) if value is not None else None


def twin_pairs(runs, rest, first, second) -> list[tuple]:
    """(a, b) runs with ``first(a)`` and ``second(b)`` whose scenarios are
    otherwise the same (``rest(a) == rest(b)``: ``rest`` drops the fields
    the pair may differ in), in the study's order."""
    return [
        (a, b)
        for a in runs
        if first(a)
        for b in runs
        if b is not a and second(b) and rest(b) == rest(a)
    ]


def why_missing(run: SavedRun, metric: str) -> str:
    """Why ``run`` has no value of ``metric``, in words."""
    if run.status == "failed":
        return f"{run.id} failed"
    if run.status == "missing":
        return f"{run.id} has not been run"
    return f"{run.id} has no metric {metric}"


def fr_coverage(run: SavedRun, limit: float) -> float | None:
    """Share of the metrics window with |FR stroke| <= ``limit`` mm [%]."""
    log = run.log()
    if log is None or "stroke_FR_mm" not in log.columns:
        return None
    return float(stroke_coverage(log, [limit], run.start_s, ("FR",))[0])
