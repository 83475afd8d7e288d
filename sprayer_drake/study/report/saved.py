"""A study's output folder read back: its definition (``study.json``) and
its saved runs."""

from __future__ import annotations

from pathlib import Path

from sprayer_drake.core.errors import InputError
from sprayer_drake.results.store import SavedRun, read_json
from sprayer_drake.study.comparisons import infer_comparisons


def load_saved(out_dir: str | Path) -> tuple[dict, list[SavedRun]]:
    """The study definition and the saved runs of ``OUT``.

    Without ``study.json``, the runs are the folders under ``OUT/runs``
    and the comparisons are inferred. InputError if there is no run."""
    out = Path(out_dir)
    if not out.is_dir():
        raise InputError("folder does not exist", source=str(out))
    study = read_json(out / "study.json")
    runs_dir = out / "runs"
    if study is not None:
        entries = [
            (r["id"], r.get("scenario") or {}) for r in study.get("runs", [])
        ]
    else:
        entries = (
            [(d.name, {}) for d in sorted(runs_dir.iterdir()) if d.is_dir()]
            if runs_dir.is_dir()
            else []
        )
    runs = []
    for run_id, scenario in entries:
        runs.append(SavedRun.read(run_id, runs_dir / run_id, scenario))
    if not any(r.status in ("ok", "failed") for r in runs):
        raise InputError(
            f"no runs found (expected {runs_dir}/<id>/"
            "metrics.json or failed.json; run a study first)",
            source=str(out),
        )
    if study is None:
        study = {
            "name": out.name,
            "description": "",
            "source": None,
            "defaults": {},
            "paper": {},
            "runs": [{"id": r.id, "scenario_given": {}} for r in runs],
        }
        study["comparisons"] = [
            {"baseline": c.baseline, "variant": c.variant}
            for c in infer_comparisons(
                [(r.id, r.scenario) for r in runs if r.scenario]
            )
        ]
        study["comparisons_inferred"] = True
    return study, runs
