"""What a running study shows: runs done, running and failed, and the
time left (a tqdm bar per running run, or one line per finished run)."""

from __future__ import annotations

import sys
import time
from typing import Any


def _clock(seconds: float) -> str:
    seconds = max(0, int(round(seconds)))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class Progress:
    """Runs done / running / failed and an estimate of the time left, as a
    tqdm bar (with one bar per running run in simulated time when the
    backend reports it) or as one line per finished run.

    The estimate weighs each run by its cost (simulated seconds, twice for
    the optimized configuration): time left = remaining cost / the cost
    finished per wall second so far."""

    def __init__(
        self,
        mode: bool | str,
        total: int,
        workers: int,
        name: str,
        costs: dict[str, float] | None = None,
    ):
        self.enabled = mode is True
        self.lines = mode == "lines"
        self.total = total
        self.costs = costs or {}
        self.total_cost = sum(self.costs.values()) or float(total)
        self.done_cost = 0.0
        self.done = self.failed = 0
        self.running: set[str] = set()
        self.finished: set[str] = set()
        self.started = time.perf_counter()
        self.bars: dict[str, Any] = {}
        self.free = list(range(1, workers + 1))
        self.positions: dict[str, int] = {}
        self.overall = None
        if self.enabled:
            try:
                from tqdm import tqdm
            except ImportError:  # no tqdm: one line per run instead
                self.enabled, self.lines = False, True
                return
            self.tqdm = tqdm
            self.overall = tqdm(
                total=total,
                desc=f"study {name}",
                unit="run",
                position=0,
                dynamic_ncols=True,
                bar_format="{desc}: {n}/{total} runs |{bar}| {postfix}",
            )
            self._postfix()

    def eta_s(self) -> float | None:
        """Estimated wall time left [s]; None before the first run ends."""
        if self.done_cost <= 0:
            return None
        rate = self.done_cost / max(time.perf_counter() - self.started, 1e-9)
        return max(self.total_cost - self.done_cost, 0.0) / rate

    def status(self) -> str:
        eta = self.eta_s()
        left = (
            "estimating time left" if eta is None else f"~{_clock(eta)} left"
        )
        return (
            f"{self.done}/{self.total} done, {len(self.running)} "
            f"running, {self.failed} failed, {left}"
        )

    def _postfix(self) -> None:
        if self.overall is not None:
            self.overall.set_postfix_str(self.status(), refresh=True)

    def submitted(self, run_id: str) -> None:
        """The run is handed to a worker (at most one per worker is)."""
        self.running.add(run_id)
        self._postfix()

    def start(self, run_id: str, duration: float) -> None:
        if run_id in self.finished:  # a late event (Dask delivers them
            return  # asynchronously)
        self.running.add(run_id)
        if not self.enabled or run_id in self.bars:
            return
        pos = self.free.pop(0) if self.free else len(self.positions) + 1
        self.positions[run_id] = pos
        self.bars[run_id] = self.tqdm(
            total=duration,
            desc=run_id,
            position=pos,
            leave=False,
            dynamic_ncols=True,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f}"
            " s simulated [{elapsed}<{remaining}]",
        )
        self._postfix()

    def advance(self, run_id: str, t: float) -> None:
        bar = self.bars.get(run_id)
        if bar is not None:
            bar.n = min(t, bar.total)
            bar.refresh()

    def _close_bar(self, run_id: str) -> None:
        bar = self.bars.pop(run_id, None)
        if bar is not None:
            bar.close()
            self.free.append(self.positions.pop(run_id))
            self.free.sort()

    def retry(self, run_id: str, message: str) -> None:
        """The run's worker died; it goes back to the queue."""
        self.running.discard(run_id)
        if self.lines:
            print(f"[{self.status()}] {message}", file=sys.stderr, flush=True)
        if self.enabled:
            self._close_bar(run_id)
            self.tqdm.write(message, file=sys.stderr)
            self._postfix()

    def finish(self, run_id: str, message: str, ok: bool = True) -> None:
        self.running.discard(run_id)
        self.finished.add(run_id)
        self.done += ok
        self.failed += not ok
        self.done_cost += self.costs.get(run_id, 1.0)
        if self.lines:
            print(f"[{self.status()}] {message}", file=sys.stderr, flush=True)
        if not self.enabled:
            return
        self._close_bar(run_id)
        self.overall.update(1)
        self._postfix()
        self.tqdm.write(message, file=sys.stderr)

    def close(self) -> None:
        for bar in self.bars.values():
            bar.close()
        self.bars.clear()
        if self.overall is not None:
            self.overall.close()
