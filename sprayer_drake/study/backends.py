"""Where a study's runs go: worker processes on this machine
(:class:`LocalBackend`) or a Dask cluster (:class:`DaskBackend`). Both
submit :class:`~sprayer_drake.study.worker.Task` s, return each result, and
report a worker that died as :class:`WorkerLost`."""

from __future__ import annotations

import dataclasses
import logging
import multiprocessing
import os
import queue as queue_module
import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool, _process_worker

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.settings import (
    runs_per_worker as runs_per_worker_setting,
)
from sprayer_drake.study.cluster import SchedulerAddress
from sprayer_drake.study.worker import (
    PROGRESS_TOPIC,
    Task,
    execute,
    init_worker,
)

EXECUTORS = ("local", "dask")


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


class WorkerLost(Exception):
    """The process running a task died (or the cluster lost it)."""


def _is_local_worker(process) -> bool:
    """Whether ``process`` is a pool worker started by a LocalBackend (a
    ``concurrent.futures`` worker with :func:`~sprayer_drake.study.worker.
    init_worker`)."""
    args = getattr(process, "_args", ())
    return (
        getattr(process, "_target", None) is _process_worker
        and len(args) > 2
        and args[2] is init_worker
    )


class LocalBackend:
    """Worker processes on this machine: one single-process
    ``concurrent.futures`` pool per worker slot (spawned), so a worker that
    dies breaks only its own pool and loses only its run; the slot gets a
    new pool. Progress events come back through a multiprocessing queue.
    The workers ignore SIGINT: an interrupted study ends them itself. A
    worker is replaced by a fresh process after ``runs_per_worker`` runs
    (default: the ``SPRAYER_DRAKE_RUNS_PER_WORKER`` setting), which bounds
    the memory Drake's bindings keep from finished runs."""

    def __init__(self, workers: int, runs_per_worker: int | None = None):
        self.workers = workers
        self.runs_per_worker = runs_per_worker or runs_per_worker_setting()
        self.context = multiprocessing.get_context("spawn")
        self.events = self.context.Queue()
        self.pools: list[ProcessPoolExecutor | None] = [None] * workers
        self.slots: dict = {}  # future -> slot

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(
            max_workers=1,
            mp_context=self.context,
            initializer=init_worker,
            initargs=(self.events,),
            max_tasks_per_child=self.runs_per_worker,
        )

    def _replace(self, slot: int) -> None:
        pool = self.pools[slot]
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)
        self.pools[slot] = self._new_pool()

    def submit(self, task: Task):
        busy = set(self.slots.values())
        slot = next(i for i in range(self.workers) if i not in busy)
        if self.pools[slot] is None:
            self.pools[slot] = self._new_pool()
        try:
            future = self.pools[slot].submit(execute, task)
        except BrokenProcessPool:
            self._replace(slot)
            future = self.pools[slot].submit(execute, task)
        self.slots[future] = slot
        return future

    def result(self, future) -> dict:
        slot = self.slots.pop(future)
        try:
            return future.result()
        except Exception as exc:  # the worker process itself died
            self._replace(slot)
            raise WorkerLost(
                "its worker process died" + (f" ({exc})" if str(exc) else "")
            ) from None

    def events_now(self):
        while True:
            try:
                yield self.events.get_nowait()
            except (queue_module.Empty, OSError, ValueError):
                return

    def close(self) -> None:
        for pool in self.pools:
            if pool is not None:
                pool.shutdown(wait=True)
        self.events.close()
        self.events.join_thread()

    def abort(self) -> None:
        """End every worker now (the study was interrupted), whatever state
        the interrupt left the pools in."""
        for pool in self.pools:
            if pool is not None:
                stop_pool(pool)
        # and any of ours no pool lists: a replaced pool's, or one whose
        # start the interrupt cut short
        end_local_workers()

    def kill(self, future) -> None:
        """End the worker running ``future`` (it hangs); its slot gets a
        new pool."""
        slot = self.slots.pop(future)
        stop_pool(self.pools[slot])
        self.pools[slot] = None


SCHEDULER_TIMEOUT_S = 10.0
"""How long to try to reach a ``--scheduler`` before giving up [s]."""


class DaskBackend:
    """Dask ``distributed``: a LocalCluster of one-thread worker processes,
    or an existing scheduler. The scheduler re-runs a task whose worker
    died ``allowed-failures`` times before it gives up (KilledWorker); our
    LocalCluster sets that to 0 so that, as with the local pool, the study
    retries the run once itself (and counts the attempt). An existing
    cluster keeps its own setting (dask's default: 3) and the study's one
    retry comes on top."""

    def __init__(
        self, workers: int | None, scheduler: SchedulerAddress | str | None
    ):
        # Dask is imported by the backend that uses it (0.5 s), not by
        # every command that might
        import dask
        from distributed import Client, LocalCluster

        self.cluster = None
        if isinstance(scheduler, str):
            scheduler = SchedulerAddress(scheduler)
        if scheduler is None:
            with dask.config.set(
                {
                    "distributed.scheduler.allowed-failures": 0,
                    "distributed.worker.daemon": False,
                }
            ):
                self.cluster = LocalCluster(
                    n_workers=workers or default_workers(),
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=":0",
                    memory_limit=0,
                    silence_logs=logging.CRITICAL,
                )
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(
                    scheduler.address,
                    timeout=f"{SCHEDULER_TIMEOUT_S}s",
                    security=scheduler.security(),
                )
            except (OSError, TimeoutError, ValueError) as exc:
                # (the message may span lines: keep the first)
                first = (str(exc).strip().splitlines() or [""])[0]
                raise InputError(
                    f"cannot reach the Dask scheduler "
                    f"{scheduler.address!r} ({type(exc).__name__}"
                    f"{': ' + first if first else ''})",
                    source="command line",
                    field="--scheduler",
                ) from None
        self.events = queue_module.SimpleQueue()
        self.client.subscribe_topic(
            PROGRESS_TOPIC, lambda event: self.events.put(tuple(event[1]))
        )
        threads = sum(self.client.nthreads().values()) or 1
        self.workers = (
            min(workers or threads, threads)
            if scheduler is not None
            else (workers or default_workers())
        )

    def submit(self, task: Task):
        task = dataclasses.replace(task, dask_events=True)
        return self.client.submit(
            execute,
            task,
            pure=False,
            key=f"run-{task.run_id}-attempt{task.attempt}",
        )

    @staticmethod
    def result(future) -> dict:
        try:
            return future.result()
        except Exception as exc:  # KilledWorker, a lost scheduler...
            raise WorkerLost(
                f"the Dask worker running it died "
                f"({type(exc).__name__}: {exc})"
            ) from None

    def events_now(self):
        while True:
            try:
                yield self.events.get_nowait()
            except queue_module.Empty:
                return

    def close(self) -> None:
        try:
            self.client.unsubscribe_topic(PROGRESS_TOPIC)
        except Exception:
            pass
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def abort(self) -> None:
        try:
            self.close()
        except Exception:
            pass

    def kill(self, future) -> None:
        """Give up a run that hangs (its Dask worker goes on until it ends
        or the cluster restarts it)."""
        future.cancel()


def make_backend(
    executor: str,
    workers: int | None,
    scheduler: SchedulerAddress | str | None,
    n_tasks: int | None = None,
):
    """Where runs go: a Dask backend, or a LocalBackend of ``workers``
    (default one per core) processes, no more than ``n_tasks`` of them."""
    if executor == "dask":
        return DaskBackend(workers, scheduler)
    count = workers or default_workers()
    return LocalBackend(count if n_tasks is None else min(count, n_tasks))


class WorkerPool:
    """Workers that outlive one study. A caller that runs many small
    studies one after another (a calibration runs one per batch of
    evaluations) keeps its worker processes between them instead of
    starting new ones each time: a new process imports Drake, numpy,
    scipy and pandas, about 3 s of CPU before its first run. Started by
    the first study with runs to do; :meth:`close` (or the end of a
    ``with`` block) ends the workers, :meth:`abort` ends them now. A
    worker is still replaced after ``runs_per_worker`` runs."""

    def __init__(
        self,
        executor: str = "local",
        workers: int | None = None,
        scheduler: SchedulerAddress | str | None = None,
    ):
        self.executor = executor
        self.workers = workers
        self.scheduler = scheduler
        self._backend = None

    def backend(self):
        """The pool's backend, started on the first call."""
        if self._backend is None:
            self._backend = make_backend(
                self.executor, self.workers, self.scheduler
            )
        return self._backend

    def close(self) -> None:
        if self._backend is not None:
            backend, self._backend = self._backend, None
            backend.close()

    def abort(self) -> None:
        if self._backend is not None:
            backend, self._backend = self._backend, None
            backend.abort()

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, kind, value, traceback) -> None:
        if kind is None:
            self.close()
        else:
            self.abort()


def end_local_workers() -> None:
    """End every LocalBackend worker of this process, pool or no pool."""
    end_processes(
        [p for p in multiprocessing.active_children() if _is_local_worker(p)]
    )


STOP_WAIT_S = 5.0
"""How long a terminated worker gets to exit before it is killed [s]."""


def stop_pool(pool: ProcessPoolExecutor) -> None:
    """Shut ``pool`` down now: end its workers first (an interrupted study
    must not go on simulating in the background), then cancel what has not
    started. The workers are ended without the pool's lock: a KeyboardInterrupt
    that came while this thread held it (inside ``submit``) would leave it
    held, and ``shutdown`` would wait for it forever; then the shutdown is
    skipped (its manager thread sees the workers gone and stops)."""
    end_processes(list((getattr(pool, "_processes", None) or {}).values()))
    lock = getattr(pool, "_shutdown_lock", None)
    if lock is None or lock.acquire(timeout=1.0):
        if lock is not None:
            lock.release()
        pool.shutdown(wait=False, cancel_futures=True)


def end_processes(processes) -> None:
    """SIGTERM each live process of ``processes``, then SIGKILL those still
    alive :data:`STOP_WAIT_S` later; returns when all have exited."""
    processes = [p for p in processes if p.is_alive()]
    for process in processes:
        process.terminate()
    deadline = time.monotonic() + STOP_WAIT_S
    for process in processes:
        process.join(timeout=max(0.0, deadline - time.monotonic()))
    for process in processes:
        if process.is_alive():
            process.kill()
            process.join(timeout=STOP_WAIT_S)
