"""Running a study: every run in worker processes (or on Dask), resumable,
each worker writing its own run folder, then ``metrics.csv`` and the
report::

    OUT/study.json                 the resolved study (written first)
    OUT/runs/<id>/...              each run (sprayer_drake.results.store)
    OUT/metrics.csv                one row per run id (sorted)
    OUT/report.html, report.md, figures/   (sprayer_drake.study.report)

A run whose resolved scenario and code version match a run in the run
cache (:mod:`sprayer_drake.results.cache`) is copied from it, not
simulated; a run simulated here and finished is stored there. Calibration
evaluates through :func:`run_study` too, so both reuse the same entries.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.files import writable_folder
from sprayer_drake.core.lock import locked_output_folder
from sprayer_drake.core.paths import CACHE_ENV, cache_root
from sprayer_drake.results.cache import RunCache, open_cache, run_key
from sprayer_drake.results.outputs import write_json, write_metrics_csv
from sprayer_drake.results.store import (
    RUN_FILES,
    SavedRun,
    clear_run,
    run_dir,
    run_is_finished,
)
from sprayer_drake.scenario.config import Scenario
from sprayer_drake.scenario.load import resolved_scenario
from sprayer_drake.study.backends import (
    EXECUTORS,
    WorkerLost,
    WorkerPool,
    make_backend,
)
from sprayer_drake.study.cluster import SchedulerAddress
from sprayer_drake.study.factorial import confirmation_runs
from sprayer_drake.study.progress import Progress
from sprayer_drake.study.report import write_report
from sprayer_drake.study.spec import Study, StudyRun, add_factorial_runs
from sprayer_drake.study.worker import Task, write_failed
from sprayer_drake.suspension.variants import variant_class


@dataclass
class RunOutcome:
    """What happened to one run in :func:`run_study`."""

    id: str
    status: str
    """'done' (ran now), 'resumed' (finished before in OUT; skipped),
    'cached' (copied from the run cache, not simulated), 'failed'."""
    wall_time_s: float | None = None
    error: str | None = None
    note: str = ""


@dataclass
class StudyResult:
    out_dir: Path
    outcomes: dict[str, RunOutcome]
    elapsed_s: float = 0.0

    @property
    def failed(self) -> list[str]:
        return [i for i, o in self.outcomes.items() if o.status == "failed"]

    @property
    def exit_code(self) -> int:
        return 1 if self.failed else 0

    def count(self, status: str) -> int:
        return sum(o.status == status for o in self.outcomes.values())


def run_study(
    study: Study,
    out_dir: str | Path,
    workers: int | None = None,
    resume: bool = False,
    progress: bool | str = True,
    report: bool = True,
    executor: str = "local",
    scheduler: SchedulerAddress | str | None = None,
    overwrite: bool = False,
    max_run_wall_s: float | None = None,
    cache: RunCache | bool | str | Path | None = True,
    pool: WorkerPool | None = None,
    confirm: bool = True,
) -> StudyResult:
    """Run every run of ``study`` in worker processes; write OUT (see the
    module docstring). A failing run is recorded in its ``failed.json`` and
    the others go on. With ``resume``, runs already finished in OUT (for the
    same scenario) are kept and not rerun. ``workers`` defaults to one per
    core. ``progress``: True for tqdm bars on stderr (overall, and one per
    running run in simulated time), ``"lines"`` for one line per finished
    run, False for silence. ``report=False`` skips the report.

    ``executor``: ``"local"`` (a process pool on this machine) or
    ``"dask"`` (a ``distributed.LocalCluster`` of ``workers`` one-thread
    worker processes, or the existing cluster at ``scheduler``,
    ``tcp://HOST:PORT`` or a :class:`~sprayer_drake.study.cluster.
    SchedulerAddress` with TLS certificates, whose workers must see OUT at
    the same path).
    Either way each worker writes its run folder itself (atomically), and a
    run whose worker died is retried once, then recorded as failed.

    Without ``resume`` or ``overwrite``, an OUT that holds finished runs of
    this study is refused (InputError): they would be thrown away.
    ``max_run_wall_s`` (default: the study's ``max_run_wall_s``) stops a
    run after that much wall time and records it as failed; a worker that
    does not answer for a minute past it is killed.

    ``cache``: the run cache (:func:`~sprayer_drake.results.cache.
    open_cache`: True for the default folder, False for none, a folder):
    a run it holds for the same resolved scenario and code is copied into
    OUT (status 'cached', its run.json saying so under ``cache``), and a
    run finished here is stored in it; a failed run never is.

    ``pool``: run on these workers (its executor, workers and scheduler
    replace the arguments) and leave them running for the caller's next
    study; an interrupted study ends them all the same.

    A study with a ``factorial`` (:mod:`.factorial`) runs in two phases on
    the same workers: its screening runs, then the reference runs their
    metrics ask for (``confirm=False``: the screen alone)."""
    if confirm and study.factorial is not None:
        return _run_factorial(
            study,
            Path(out_dir),
            pool,
            workers=workers,
            resume=resume,
            progress=progress,
            report=report,
            executor=executor,
            scheduler=scheduler,
            overwrite=overwrite,
            max_run_wall_s=max_run_wall_s,
            cache=cache,
        )
    started = time.perf_counter()
    if pool is not None:
        executor, workers, scheduler = (
            pool.executor,
            pool.workers,
            pool.scheduler,
        )
    out = Path(out_dir)
    budget = _check_options(
        study, out, workers, executor, scheduler, max_run_wall_s
    )
    cache = open_cache(cache)
    with locked_output_folder(out, f"study {study.name}"):
        return _run_locked(
            study,
            out,
            workers,
            resume,
            overwrite,
            progress,
            report,
            executor,
            scheduler,
            budget,
            cache,
            started,
            pool,
        )


def _run_factorial(study: Study, out: Path, pool, **options) -> StudyResult:
    """:func:`run_study` of a study with a factorial: the screen (as the
    options say), then, resuming, the study with the confirmations the
    screen's metrics choose; one pool for both."""
    started = time.perf_counter()
    factorial = study.factorial
    assert factorial is not None
    report = options.pop("report")
    with contextlib.ExitStack() as stack:
        if pool is None:
            pool = stack.enter_context(
                WorkerPool(
                    options["executor"],
                    options["workers"],
                    options["scheduler"],
                )
            )
        screen = run_study(
            study, out, report=False, pool=pool, confirm=False, **options
        )

        def metric_of(run_id: str, name: str) -> float | None:
            return SavedRun.read(run_id, run_dir(out, run_id)).metric(name)

        full = dataclasses.replace(study, runs=list(study.runs))
        seen = {r.id.casefold(): ("the screen", r.id) for r in full.runs}
        add_factorial_runs(
            factorial,
            confirmation_runs(factorial, metric_of),
            study.defaults,
            full.runs,
            seen,
            study.source,
        )
        options.update(resume=True, overwrite=False)
        result = run_study(
            full, out, report=report, pool=pool, confirm=False, **options
        )
    outcomes = {**result.outcomes, **screen.outcomes}
    return StudyResult(
        out,
        {r.id: outcomes[r.id] for r in full.runs},
        time.perf_counter() - started,
    )


def _run_locked(
    study: Study,
    out: Path,
    workers: int | None,
    resume: bool,
    overwrite: bool,
    progress: bool | str,
    report: bool,
    executor: str,
    scheduler: SchedulerAddress | str | None,
    budget: float | None,
    cache,
    started: float,
    pool: WorkerPool | None,
) -> StudyResult:
    """:func:`run_study` once OUT's lock is held."""
    if not resume and not overwrite:
        _refuse_finished_runs(study, out)
    outcomes, todo, keys, cached = _plan_runs(study, out, resume, cache)
    # the backend first: a scheduler that cannot be reached is bad input,
    # and nothing is written yet
    backend = _backend(
        executor, workers, scheduler, len(todo) - len(cached), pool
    )
    try:
        (out / "runs").mkdir(parents=True, exist_ok=True)
        write_json(out / "study.json", study.to_dict())
        tasks = _prepare_folders(
            study, out, todo, cached, keys, cache, budget, outcomes
        )
        if tasks and backend is None:
            backend = _backend(executor, workers, scheduler, len(tasks), pool)
    except BaseException:
        if pool is not None:
            pool.abort()
        elif backend is not None:
            backend.abort()
        raise
    _say_reused(study, outcomes, progress)
    if tasks:
        keep = _cache_keeper(study, cache, outcomes)
        costs = _longest_first(study, tasks)
        try:
            _run_tasks(study, tasks, backend, outcomes, progress, costs, keep)
        except BaseException:
            if pool is not None:
                pool.abort()  # (its backend was ended already)
            raise
        if pool is None:
            backend.close()
    write_metrics_csv(study.run_ids, out)
    if report:
        write_report(out)
    return StudyResult(
        out,
        {r.id: outcomes[r.id] for r in study.runs},
        time.perf_counter() - started,
    )


def _longest_first(study: Study, tasks: list[Task]) -> dict[str, float]:
    """Sort ``tasks`` longest first (the optimized configuration costs
    about twice the baseline per simulated second), so the pool ends
    together (the results do not depend on the order); their costs."""
    cost = {r.id: run_cost(r.scenario) for r in study.runs}
    tasks.sort(key=lambda task: -cost[task.run_id])
    return {t.run_id: cost[t.run_id] for t in tasks}


def _check_options(
    study: Study,
    out: Path,
    workers: int | None,
    executor: str,
    scheduler: SchedulerAddress | str | None,
    max_run_wall_s: float | None,
) -> float | None:
    """InputError for a bad option or an unwritable folder; the run's
    wall-time budget [s] (None: none)."""
    if executor not in EXECUTORS:
        raise InputError(
            f"must be one of {', '.join(EXECUTORS)}, got {executor!r}",
            field="executor",
        )
    if scheduler is not None and executor != "dask":
        raise InputError(
            "needs the dask executor (--executor dask)", field="scheduler"
        )
    writable_folder(out, source=str(out), field="out")
    writable_folder(cache_root(), source=CACHE_ENV, field="terrain mesh cache")
    if workers is not None and workers < 1:
        raise InputError(f"must be >= 1, got {workers}", field="workers")
    budget = (
        max_run_wall_s if max_run_wall_s is not None else study.max_run_wall_s
    )
    if budget is not None and not budget > 0:
        raise InputError(
            f"must be > 0 s, got {budget}", field="max_run_wall_s"
        )
    return budget


def _refuse_finished_runs(study: Study, out: Path) -> None:
    """InputError if OUT holds finished runs of this study (without
    --resume or --overwrite they would be thrown away)."""
    finished = [
        r.id for r in study.runs if run_is_finished(run_dir(out, r.id))
    ]
    if finished:
        raise InputError(
            f"holds {len(finished)} finished run(s) of this study ("
            f"{_listed(finished)}): continue with --resume, or "
            "--overwrite to run them again",
            source=str(out),
        )


def _plan_runs(study: Study, out: Path, resume: bool, cache):
    """Which runs are kept from OUT (``--resume``), which the cache holds,
    which must run: (outcomes so far, [(run, note)] to do, cache keys,
    ids the cache holds)."""
    outcomes: dict[str, RunOutcome] = {}
    todo: list[tuple[StudyRun, str]] = []
    keys: dict[str, str] = {}
    cached: set[str] = set()
    for run in study.runs:
        folder = run_dir(out, run.id)
        scenario = resolved_scenario(run.scenario)
        if resume and run_is_finished(folder, scenario):
            saved = json.loads((folder / "run.json").read_text())
            outcomes[run.id] = RunOutcome(
                run.id, "resumed", saved.get("wall_time_s")
            )
            continue
        note = ""
        if resume and run_is_finished(folder):
            note = "redone: the saved run had a different scenario"
        elif resume and any((folder / name).exists() for name in RUN_FILES):
            note = "redone: the saved run was incomplete or damaged"
        if cache is not None:
            keys[run.id] = run_key(scenario)
            if cache.lookup(keys[run.id], scenario, study.replay):
                cached.add(run.id)
        todo.append((run, note))
    return outcomes, todo, keys, cached


def _prepare_folders(study, out, todo, cached, keys, cache, budget, outcomes):
    """Clear each run's folder, copy in what the cache holds; the tasks
    left to simulate."""
    tasks: list[Task] = []
    for run, note in todo:
        folder = run_dir(out, run.id)
        folder.mkdir(parents=True, exist_ok=True)
        clear_run(folder)
        if run.id in cached:
            info = cache.restore(
                keys[run.id],
                resolved_scenario(run.scenario),
                folder,
                run.id,
                study.name,
                study.replay,
            )
            if info is not None:
                outcomes[run.id] = RunOutcome(
                    run.id, "cached", info.get("wall_time_s"), note=note
                )
                continue
            clear_run(folder)  # damaged since the lookup: run it
        outcomes[run.id] = RunOutcome(run.id, "pending", note=note)
        tasks.append(
            Task(
                run.id,
                run.scenario_input,
                study.source,
                str(folder),
                study.name,
                study.replay,
                max_wall_s=budget,
                cache_key=keys.get(run.id),
            )
        )
    return tasks


def _say_reused(study: Study, outcomes, progress) -> None:
    reused = [i for i, o in outcomes.items() if o.status == "cached"]
    if reused and progress:
        print(
            f"study {study.name}: {len(reused)} of {len(study.runs)} runs "
            f"reused from the run cache ({_listed(reused)})",
            file=sys.stderr,
            flush=True,
        )


def _cache_keeper(study: Study, cache, outcomes):
    """What stores a finished run in the cache (a cache that cannot take
    it costs a rerun later, never this study)."""

    def keep(task: Task) -> None:
        if cache is not None and task.cache_key is not None:
            try:
                cache.store(
                    task.cache_key,
                    resolved_scenario(study.run(task.run_id).scenario),
                    Path(task.folder),
                    {
                        "study": study.name,
                        "run_id": task.run_id,
                        "folder": str(Path(task.folder).resolve()),
                    },
                )
            except OSError as exc:
                outcomes[
                    task.run_id
                ].note = f"not stored in the run cache ({exc})"

    return keep


def _backend(
    executor: str,
    workers: int | None,
    scheduler: SchedulerAddress | str | None,
    n_tasks: int,
    pool: WorkerPool | None,
):
    """Where ``n_tasks`` runs go (None for none): the pool's workers, or a
    backend of this study's own."""
    if not n_tasks:
        return None
    if pool is not None:
        return pool.backend()
    return make_backend(executor, workers, scheduler, n_tasks)


def _listed(ids: list[str], most: int = 3) -> str:
    return ", ".join(ids[:most]) + (", ..." if len(ids) > most else "")


def run_cost(scenario: Scenario) -> float:
    """Relative cost of a run: simulated seconds times its suspension
    variant's ``cost_factor`` (the optimized configuration costs about
    twice the baseline per second)."""
    return scenario.duration_s * variant_class(scenario.suspension).cost_factor


MAX_ATTEMPTS = 2
"""A run whose worker dies is tried once more, then recorded as failed."""
HANG_GRACE_S = 60.0
"""A run past its wall-time budget stops itself at its next check (every
0.5 s of simulated time); one that has not answered this much later hangs,
and its worker is killed [s]."""
SPAWN_ALLOWANCE_S = 120.0
"""Time a worker may take to start a run it was handed (a new process
imports Drake) before the hang check counts [s]."""


def _run_tasks(
    study: Study,
    tasks: list[Task],
    backend,
    outcomes: dict[str, RunOutcome],
    progress: bool | str,
    costs: dict[str, float],
    keep=None,
) -> None:
    """Run ``tasks`` on ``backend`` with at most one per worker in flight
    (so nothing sits in a queue when the study is interrupted, and the
    progress knows what is running). The worker writes the run folder; here
    only failures are recorded, and lost runs are resubmitted once;
    ``keep(task)`` is called for each run done."""
    workers = backend.workers
    bars = Progress(progress, len(tasks), workers, study.name, costs)

    started: dict[str, float] = {}

    def drain():
        for event in backend.events_now():
            if event[0] == "start":
                started.setdefault(event[1], time.monotonic())
                bars.start(event[1], event[2])
            elif event[0] == "progress":
                bars.advance(event[1], event[2])

    def record(task: Task, result: dict) -> None:
        run = study.run(task.run_id)
        outcome = outcomes[task.run_id]
        outcome.wall_time_s = result.get("wall_time_s")
        if result["status"] == "done":
            outcome.status = "done"
            message = f"{task.run_id}: done ({outcome.wall_time_s:.1f} s)"
            if task.attempt > 1:
                message += f" on attempt {task.attempt}"
            if keep is not None:
                keep(task)
        else:
            outcome.status = "failed"
            outcome.error = result["error"]
            write_failed(study.name, run, Path(task.folder), result)
            message = f"{task.run_id}: FAILED: {outcome.error}"
        bars.finish(task.run_id, message, ok=outcome.status == "done")

    waiting = list(tasks)
    in_flight: dict = {}
    submitted: dict = {}
    try:
        while waiting or in_flight:
            while waiting and len(in_flight) < workers:
                task = waiting.pop(0)
                future = backend.submit(task)
                in_flight[future] = task
                submitted[future] = time.monotonic()
                started.pop(task.run_id, None)
                bars.submitted(task.run_id)
            time.sleep(0.05)
            drain()
            for future in [f for f in in_flight if not f.done()]:
                task = in_flight[future]
                # from the run's start (its worker is up), else from its
                # submission with time for a worker process to start
                begun = started.get(
                    task.run_id, submitted[future] + SPAWN_ALLOWANCE_S
                )
                if task.max_wall_s is not None and (
                    time.monotonic() - begun > task.max_wall_s + HANG_GRACE_S
                ):
                    # the worker did not stop the run itself: it hangs
                    backend.kill(future)
                    in_flight.pop(future)
                    record(
                        task,
                        {
                            "status": "failed",
                            "error_type": "WallTimeBudget",
                            "attempt": task.attempt,
                            "error": f"no answer {HANG_GRACE_S:g} s past its "
                            f"wall-time budget of {task.max_wall_s:g} "
                            "s: its worker was killed",
                        },
                    )
            for future in [f for f in in_flight if f.done()]:
                task = in_flight.pop(future)
                try:
                    result = backend.result(future)
                except WorkerLost as exc:
                    if task.attempt < MAX_ATTEMPTS:
                        retry = dataclasses.replace(
                            task, attempt=task.attempt + 1
                        )
                        waiting.insert(0, retry)
                        bars.retry(
                            task.run_id, f"{task.run_id}: {exc}; retrying"
                        )
                        continue
                    result = {
                        "status": "failed",
                        "error_type": "WorkerLost",
                        "attempt": task.attempt,
                        "error": f"{exc}, on each of {task.attempt} "
                        "attempts; rerun with --resume",
                    }
                record(task, result)
        drain()
    except BaseException:
        backend.abort()
        bars.close()
        raise
    bars.close()
