"""Running a calibration: every evaluation is a study run (local worker
processes or Dask, the study runner's resume and retry); the search asks
and tells Optuna (:mod:`.search`), the polish refines its best point
(:mod:`.refine`), the central differences at the final best are the
sensitivities (:mod:`.sensitivity`), and with ``fidelity`` the best
screened evaluations run again on the reference tire (:mod:`.confirm`).

::

    DIR/optuna.db                  the search's trials (resume)
    DIR/evaluations/runs/<label>/  every evaluation's run folder
    DIR/history.csv, best_*.yaml, calibration.json, report.{html,md},
    DIR/figures/                   (sprayer_drake.calibration.outputs)
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from sprayer_drake.calibration.confirm import best_confirmed, confirm
from sprayer_drake.calibration.objective import Evaluation, score
from sprayer_drake.calibration.outputs import write_outputs
from sprayer_drake.calibration.refine import polish
from sprayer_drake.calibration.result import CalibrationResult
from sprayer_drake.calibration.search import (
    open_study,
    quiet_optuna,
    search,
)
from sprayer_drake.calibration.sensitivity import sensitivity
from sprayer_drake.calibration.spec import Calibration
from sprayer_drake.core.errors import InputError
from sprayer_drake.core.lock import locked_output_folder
from sprayer_drake.results.cache import RunCache, open_cache
from sprayer_drake.results.store import SavedRun, run_dir
from sprayer_drake.study.backends import WorkerPool
from sprayer_drake.study.cluster import SchedulerAddress
from sprayer_drake.study.runner import run_study
from sprayer_drake.study.spec import study_from_dict


class Evaluator:
    """Runs batches of evaluations through the study runner (and so
    through its run cache: an evaluation of a point evaluated before, here
    or in another calibration, is copied, not simulated)."""

    def __init__(
        self,
        calibration: Calibration,
        out: Path,
        pool: WorkerPool,
        progress: bool | str,
        cache: RunCache | None = None,
    ):
        self.calibration = calibration
        self.folder = out / "evaluations"
        self.pool = pool
        """The workers every batch runs on (kept between batches)."""
        self.progress = progress
        self.cache = cache
        self.done: list[Evaluation] = []
        self.simulated = self.reused = 0

    def __call__(self, batch: list[Evaluation], confirm: bool = False) -> None:
        """Run ``batch`` (on the screen's tire with ``fidelity``, unless
        ``confirm``) and score every evaluation in place."""
        c = self.calibration
        study = study_from_dict(
            {
                "name": f"{c.name}_evaluations",
                "runs": [
                    {
                        "id": e.label,
                        "scenario": c.scenario_mapping(e.values, confirm),
                    }
                    for e in batch
                ],
            },
            c.source,
        )
        result = run_study(
            study,
            self.folder,
            resume=True,
            progress=self.progress,
            report=False,
            max_run_wall_s=c.max_run_wall_s,
            cache=self.cache,
            pool=self.pool,
        )
        self.simulated += result.count("done") + len(result.failed)
        self.reused += result.count("cached")
        for e in batch:
            e.tier = c.tier(confirm)
            saved = SavedRun.read(e.label, run_dir(self.folder, e.label))
            outcome = result.outcomes[e.label]
            e.wall_time_s = outcome.wall_time_s or math.nan
            if saved.status == "ok" and saved.metrics is not None:
                e.status, e.metrics = "ok", saved.metrics
                log = saved.log() if c.series is not None else None
            else:
                e.status = "failed"
                e.error = outcome.error or (saved.failure or {}).get(
                    "error", "no result"
                )
                log = None
            score(c, e, log)
            self.done.append(e)


def run_calibration(
    calibration: Calibration,
    out: str | Path,
    workers: int | None = None,
    executor: str = "local",
    scheduler: SchedulerAddress | str | None = None,
    resume: bool = False,
    progress: bool | str = "lines",
    cache: RunCache | bool | str | Path | None = True,
) -> CalibrationResult:
    """Search, then the sensitivities at the optimum, then the outputs.

    Without ``resume``, an output folder that already holds a calibration
    is refused (InputError): its evaluations would be thrown away.
    ``cache``: the run cache every evaluation goes through (as for
    :func:`~sprayer_drake.study.runner.run_study`)."""
    started = time.perf_counter()
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", source=str(out))
    cache = open_cache(cache)  # before anything is written
    with locked_output_folder(out, f"calibration {calibration.name}"):
        return _calibrate(
            calibration,
            out,
            workers,
            executor,
            scheduler,
            resume,
            progress,
            cache,
            started,
        )


def _calibrate(
    calibration: Calibration,
    out: Path,
    workers: int | None,
    executor: str,
    scheduler: SchedulerAddress | str | None,
    resume: bool,
    progress: bool | str,
    cache: RunCache | None,
    started: float,
) -> CalibrationResult:
    """:func:`run_calibration` once OUT's lock is held."""
    if not resume and (out / "optuna.db").exists():
        raise InputError(
            "holds a calibration already (continue it with "
            "--resume, or choose another --out)",
            source=str(out),
        )
    with WorkerPool(executor, workers, scheduler) as pool:
        result = _search_and_confirm(
            calibration,
            out,
            Evaluator(calibration, out, pool, progress, cache),
            resume,
            started,
        )
    write_outputs(calibration, result)
    return result


def _search_and_confirm(
    calibration: Calibration,
    out: Path,
    evaluator: Evaluator,
    resume: bool,
    started: float,
) -> CalibrationResult:
    """Every evaluation of the calibration, on the evaluator's workers."""

    def report(done: int, total: int) -> None:
        best = min(
            (e for e in evaluator.done if e.status == "ok"),
            key=lambda e: e.objective,
            default=None,
        )
        best_text = (
            f"best J = {best.objective:.4g} ({best.label})"
            if best
            else "no successful evaluation yet"
        )
        print(
            f"calibration {calibration.name}: {done}/{total} trials, "
            f"{best_text}",
            file=sys.stderr,
            flush=True,
        )

    with quiet_optuna():
        study = open_study(calibration, out, resume)
        search(calibration, study, evaluator, report)
    # a resumed calibration told its earlier trials before this process:
    # evaluate them again from their saved runs (nothing is simulated)
    evaluations = _all_trials(calibration, study, evaluator)
    ok = [e for e in evaluations if e.status == "ok"]
    if not ok:
        raise RuntimeError(
            f"every evaluation failed; see {out / 'evaluations' / 'runs'}"
        )
    searched = min(ok, key=lambda e: (e.objective, e.label))
    best, polished, prefix = polish(calibration, searched, evaluator)
    sens = sensitivity(calibration, best, polished, prefix)
    screened = evaluations + polished
    pairs: list = []
    if calibration.fidelity is not None:
        pairs = confirm(calibration, screened, evaluator)
        best = best_confirmed(pairs) or best
    return CalibrationResult(
        out,
        screened + [c for _, c in pairs],
        best,
        sens,
        time.perf_counter() - started,
        evaluator.simulated,
        evaluator.reused,
        confirmed=pairs,
    )


def _all_trials(
    calibration: Calibration, study, evaluator: Evaluator
) -> list[Evaluation]:
    """Every told trial as an Evaluation, in trial order (those this
    process did not run rebuilt from their run folders)."""
    import optuna

    mine = {e.label: e for e in evaluator.done}
    todo = []
    out = []
    for t in study.get_trials(deepcopy=False):
        if t.state != optuna.trial.TrialState.COMPLETE:
            continue
        label = f"trial_{t.number:04d}"
        e = mine.get(label)
        if e is None:
            e = Evaluation(label, dict(t.params))
            todo.append(e)
        out.append(e)
    if todo:
        evaluator(todo)  # finished runs: read back, not rerun
    return out
