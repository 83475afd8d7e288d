"""The worker side of a study: run one task (build, simulate, measure, save
its folder) and report progress to the study's process.

A worker never raises for a failing run: :func:`execute` returns the error,
and the runner records it (:func:`write_failed`). Progress events go back
through a multiprocessing queue (local workers, :func:`init_worker`) or as
Dask worker events (topic :data:`PROGRESS_TOPIC`).
"""

from __future__ import annotations

import copy
import os
import signal
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.core.errors import SimulationFailed
from sprayer_drake.core.files import atomic_write_bytes
from sprayer_drake.results.outputs import write_json, write_run_outputs
from sprayer_drake.results.provenance import versions
from sprayer_drake.results.store import FAILED_FILE, REPLAY_FILE, clear_run
from sprayer_drake.scenario.load import resolved_scenario, scenario_from_dict
from sprayer_drake.sim.replay import replay_meshcat
from sprayer_drake.sim.simulate import simulate

if TYPE_CHECKING:  # (the study's spec imports its report's figures)
    from sprayer_drake.study.spec import StudyRun

_EVENTS = None


def init_worker(events) -> None:
    """A local worker process's initializer: where its progress goes, and
    Ctrl-C (SIGINT to the terminal's process group) is the study's process's
    to handle, not the worker's. The study ends its workers itself
    (:meth:`~sprayer_drake.study.backends.LocalBackend.abort`); a worker
    that took the interrupt too would die or report it as its run's result,
    and the study would see a lost worker and start another. (Here, not in
    :mod:`.backends`: a spawned worker imports only what it unpickles, and
    that module imports Dask.)"""
    global _EVENTS
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _EVENTS = events


def _send(event: tuple) -> None:
    if _EVENTS is not None:
        try:
            _EVENTS.put_nowait(event)
        except Exception:  # progress is never worth failing a run
            pass


@dataclass(frozen=True)
class Task:
    """One run handed to a worker: its validated scenario mapping and the
    folder it writes."""

    run_id: str
    scenario_input: dict
    source: str
    folder: str
    study_name: str
    replay: bool = False
    attempt: int = 1
    """1 for the first try, 2 for the retry after a worker died."""
    dask_events: bool = False
    """Send progress events as Dask worker events (topic
    :data:`PROGRESS_TOPIC`) instead of through a multiprocessing queue."""
    max_wall_s: float | None = None
    """The run's wall-time budget [s] (None: none)."""
    cache_key: str | None = None
    """The run's key in the run cache (recorded in run.json; None: no
    cache)."""


PROGRESS_TOPIC = "sprayer_drake_progress"


class _DaskEvents:
    """``put_nowait`` for :func:`_send` inside a Dask worker: the event goes
    to the client as a worker event (``Worker.log_event``)."""

    def __init__(self):
        from distributed import get_worker

        self.worker = get_worker()

    def put_nowait(self, event: tuple) -> None:
        self.worker.log_event(PROGRESS_TOPIC, list(event))


KILL_ONCE_ENV = "SPRAYER_DRAKE_KILL_ONCE"
"""Fault injection for the tests: ``RUN_ID:MARKER`` makes the worker that
starts run RUN_ID kill itself (SIGKILL) if the file MARKER does not exist
yet (it creates it first), i.e. once."""


def _maybe_kill_self(run_id: str) -> None:
    spec = os.environ.get(KILL_ONCE_ENV, "")
    target, _, marker = spec.partition(":")
    if not spec or target != run_id or not marker:
        return
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return
    os.close(fd)
    os.kill(os.getpid(), signal.SIGKILL)


HANG_ENV = "SPRAYER_DRAKE_HANG"
"""Fault injection for the tests: the worker that starts run ``RUN_ID``
(the variable's value) sleeps for an hour instead (a run that hangs)."""


def _maybe_hang(run_id: str) -> None:
    if os.environ.get(HANG_ENV) == run_id:
        time.sleep(3600)


def execute(task: Task) -> dict:
    """Worker: build, simulate, measure and save one run. Never raises for
    a failing run: returns its error instead."""
    start = time.perf_counter()
    if task.dask_events:
        global _EVENTS
        try:
            _EVENTS = _DaskEvents()
        except Exception:  # progress is never worth failing a run
            _EVENTS = None
    try:
        scenario = scenario_from_dict(
            copy.deepcopy(task.scenario_input), task.source
        )
        _send(("start", task.run_id, scenario.duration_s))
        _maybe_kill_self(task.run_id)
        _maybe_hang(task.run_id)
        meshcat = None
        if task.replay:
            meshcat = replay_meshcat(scenario)
        frames = {}
        log = simulate(
            scenario,
            lambda t, d: _send(("progress", task.run_id, t, d)),
            meshcat=meshcat,
            frames=frames,
            max_wall_s=task.max_wall_s,
        )
        metrics = compute_metrics(log, scenario.metrics_start_s)
        info = versions()
        info.update(log.attrs)
        info.update(
            {
                "run_id": task.run_id,
                "study": task.study_name,
                "attempt": task.attempt,
                "worker_pid": os.getpid(),
                "total_wall_time_s": time.perf_counter() - start,
            }
        )
        if task.cache_key is not None:
            info["cache"] = {"hit": False, "key": task.cache_key}
        if meshcat is not None:  # before the outputs that mark it done
            atomic_write_bytes(
                Path(task.folder) / REPLAY_FILE, meshcat.StaticHtml().encode()
            )
        write_run_outputs(Path(task.folder), log, metrics, info, frames)
        return {"status": "done", "wall_time_s": info["wall_time_s"]}
    except Exception as exc:
        return {
            "status": "failed",
            "error": str(exc).strip().splitlines()[0]
            if str(exc).strip()
            else type(exc).__name__,
            "error_type": type(exc).__name__,
            "time_s": getattr(exc, "time_s", None),
            "attempt": task.attempt,
            "traceback": None
            if isinstance(exc, SimulationFailed)
            else traceback.format_exc(),
            "total_wall_time_s": time.perf_counter() - start,
        }


def write_failed(
    study_name: str, run: StudyRun, folder: Path, result: dict
) -> None:
    """Record a failed run in ``folder/failed.json`` (what it left
    removed)."""
    clear_run(folder)
    record = {
        "run_id": run.id,
        "study": study_name,
        "status": "failed",
        "scenario": resolved_scenario(run.scenario),
    }
    record.update({k: v for k, v in result.items() if k != "status"})
    record.update(versions())
    write_json(folder / FAILED_FILE, record)
