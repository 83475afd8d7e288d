"""The run folder: which files a finished or failed run leaves, and reading
one back.

::

    <run>/log.parquet        the RunLog
    <run>/metrics.json       deterministic metrics
    <run>/run.json           wall time, versions, the full scenario (written
                             last: its presence marks the run complete)
    <run>/failed.json        instead of the three above, if the run failed
    <run>/replay.html        with a replay: the 3-D replay
    <run>/trajopt_plan.parquet  a trajopt_replay run: the plan it replayed

A study keeps its runs under ``OUT/runs/<id>``.
"""

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

RUN_FILES = ("log.parquet", "metrics.json", "run.json")
"""The files of a finished run."""
FAILED_FILE = "failed.json"
REPLAY_FILE = "replay.html"
PLAN_FRAME = "trajopt_plan"
"""File stem of the replayed plan in a run folder (``.parquet``)."""
PLAN_FILE = f"{PLAN_FRAME}.parquet"


def run_dir(out_dir: Path, run_id: str) -> Path:
    """The folder of run ``run_id`` in a study's output folder."""
    return Path(out_dir) / "runs" / run_id


def read_json(path: Path) -> dict | None:
    """A JSON file's content, or None if it is missing or unreadable."""
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def run_is_finished(folder: Path, scenario: dict | None = None) -> bool:
    """A run folder holds a finished, whole run (log.parquet with a valid
    footer, metrics.json and run.json that parse) and, if ``scenario`` is
    given, for that resolved scenario. A half-written or damaged folder is
    not finished: a resumed study runs it again."""
    if not all((folder / name).is_file() for name in RUN_FILES):
        return False
    saved = read_json(folder / "run.json")
    if not isinstance(saved, dict) or not isinstance(
        read_json(folder / "metrics.json"), dict
    ):
        return False
    try:
        pq.read_metadata(folder / "log.parquet")
    except (OSError, ValueError, pa.ArrowException):
        return False
    return scenario is None or saved.get("scenario") == scenario


def run_status(folder: Path) -> str:
    """'ok', 'failed' or 'missing' for a saved run folder (a metrics.json
    that does not parse is missing)."""
    if (folder / FAILED_FILE).is_file():
        return "failed"
    if isinstance(read_json(folder / "metrics.json"), dict):
        return "ok"
    return "missing"


def clear_run(folder: Path, keep: frozenset[str] = frozenset()) -> None:
    """Remove what an earlier run left in ``folder``: its files, and the
    temporary files of a write that was cut short (``.<name>.*``, and
    the staging folder of :func:`~sprayer_drake.results.outputs.
    write_run_outputs`, ``.staging-*``); the files named in ``keep``
    stay (a new run's, written whole before the old ones go)."""
    for name in (*RUN_FILES, FAILED_FILE, REPLAY_FILE, PLAN_FILE):
        if name not in keep:
            (folder / name).unlink(missing_ok=True)
        for partial in folder.glob(f".{name}.*"):
            partial.unlink(missing_ok=True)
    for staging in folder.glob(".staging-*"):
        shutil.rmtree(staging, ignore_errors=True)


@dataclass
class SavedRun:
    """One run as saved in its folder."""

    id: str
    folder: Path
    status: str  # 'ok', 'failed', 'missing'
    scenario: dict = field(default_factory=dict)
    metrics: dict | None = None
    info: dict | None = None  # run.json
    failure: dict | None = None  # failed.json
    _log: Any = None

    @classmethod
    def read(
        cls, run_id: str, folder: Path, scenario: dict | None = None
    ) -> "SavedRun":
        """The run saved in ``folder``; ``scenario`` (the resolved scenario,
        if known) defaults to the one its run.json or failed.json holds."""
        run = cls(run_id, folder, run_status(folder), dict(scenario or {}))
        if run.status == "ok":
            run.metrics = read_json(folder / "metrics.json")
            run.info = read_json(folder / "run.json")
        elif run.status == "failed":
            run.failure = read_json(folder / FAILED_FILE) or {}
        saved = (run.info or run.failure or {}).get("scenario")
        if not run.scenario and isinstance(saved, dict):
            run.scenario = saved
        return run

    @property
    def suspension(self) -> str:
        return str(self.scenario.get("suspension", "?"))

    @property
    def terrain(self) -> str:
        return str(self.scenario.get("terrain", "?"))

    @property
    def start_s(self) -> float:
        return float(self.scenario.get("metrics_start_s", 5.0))

    @property
    def reused(self) -> bool:
        """Copied from the run cache, not simulated for this study (its
        run.json says so under ``cache``)."""
        cache = (self.info or {}).get("cache")
        return isinstance(cache, dict) and cache.get("hit") is True

    def log(self) -> pd.DataFrame | None:
        """The RunLog, read once; None for a run without one."""
        if self.status != "ok":
            return None
        if self._log is None:
            path = self.folder / "log.parquet"
            self._log = pd.read_parquet(path) if path.is_file() else False
        return self._log if self._log is not False else None

    def plan(self) -> pd.DataFrame | None:
        """The trajectory-optimisation plan a replay run saved, or None."""
        path = self.folder / PLAN_FILE
        return pd.read_parquet(path) if path.is_file() else None

    def metric(self, name: str) -> float | None:
        if not self.metrics or name not in self.metrics:
            return None
        value = self.metrics[name]
        return float(value) if isinstance(value, (int, float)) else None
