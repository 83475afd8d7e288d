"""Studies: a named set of runs (scenarios) loaded from YAML, run in parallel.

A study file (``studies/*.yaml``)::

    name: paper_2023
    description: Adams, Darr & Shah (2023), Table 2.
    defaults: {metrics_start_s: 5.0}     # scenario fields for every run
    runs:
      - id: baseline_aggressive          # a folder name: [A-Za-z0-9._-]
        scenario: {suspension: baseline, terrain: aggressive}
      - id: optimized_aggressive
        scenario: {suspension: optimized, terrain: aggressive}
    comparisons:                         # optional: baseline -> variant pairs
      - {baseline: baseline_aggressive, variant: optimized_aggressive}
    paper:                               # optional: published values by run id
      baseline_aggressive: {max_tire_load_N: 81029}

Each run's scenario is ``defaults`` deep-merged with the run's ``scenario``
mapping and validated by :func:`sprayer_drake.scenario.scenario_from_dict`,
so every Scenario field works here. The whole study is validated by
:func:`load_study` before anything runs or is written; a fault is an
:class:`InputError` naming the file and the field
(``studies/x.yaml: runs[2].id: 'a' used twice (also runs[0].id)``).

Without ``comparisons``, each non-baseline run (not a sweep point) is paired
with the baseline run whose resolved scenario differs from it only in
``suspension`` (or, failing that, the unique baseline run on the same
terrain and speed).

A ``sweep`` mapping generates more runs from parameters to vary (a grid, a
list, a Sobol' or Latin-hypercube design): see :mod:`sprayer_drake.sweep`.

:func:`run_study` runs the runs in worker processes and writes::

    OUT/study.json                 the resolved study (written first)
    OUT/runs/<id>/log.parquet      the RunLog
    OUT/runs/<id>/metrics.json     deterministic metrics
    OUT/runs/<id>/run.json         wall time, versions, the full scenario
    OUT/runs/<id>/failed.json      instead of the three above, if it failed
    OUT/metrics.csv                one row per run id (sorted)
    OUT/report.html, report.md, figures/   (sprayer_drake.report)
"""

from __future__ import annotations

import copy
import csv
import dataclasses
import io
import json
import math
import multiprocessing
import os
import platform
import queue as queue_module
import re
import sys
import time
import traceback
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Sequence

import yaml

from sprayer_drake.errors import (InputError, SimulationFailed,
                                  optional_string, require_mapping, type_name)
from sprayer_drake.files import atomic_write_bytes
from sprayer_drake.scenario import Scenario, as_number, scenario_from_dict

STUDY_KEYS = ("name", "description", "defaults", "runs", "sweep",
              "comparisons", "paper", "replay", "crosscheck")
CROSSCHECK_KEYS = ("prismatic", "replay", "baseline", "limited")
"""A trajectory-optimisation cross-check: the paper's prismatic method
(an ``optimized`` run), the replay of the optimised forces (a
``trajopt_replay`` run), optionally the baseline on the same terrain and
replays of plans under limits (``trajopt.limits``)."""
RUN_KEYS = ("id", "scenario", "description")
REPLAY_FILE = "replay.html"
COMPARISON_KEYS = ("baseline", "variant")
RUN_ID_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")
"""A run id is a folder name on any file system: letters, digits, ``.``,
``_``, ``-``, not starting with ``.`` or ``-``, at most 64 characters."""
RUN_FILES = ("log.parquet", "metrics.json", "run.json")
FAILED_FILE = "failed.json"
BASELINE = "baseline"


# --------------------------------------------------------------------------
# The study definition
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class StudyRun:
    """One run of a study."""

    id: str
    scenario: Scenario
    """The validated scenario (defaults merged with the run's mapping)."""
    scenario_input: dict
    """The merged mapping (defaults + the run's) the scenario was built
    from."""
    scenario_given: dict = field(default_factory=dict)
    """The run's own ``scenario`` mapping, as written in the file."""
    description: str = ""
    sweep_values: dict | None = None
    """For a sweep point: its values by dotted scenario path."""


@dataclass(frozen=True)
class Comparison:
    """A baseline run and a variant of it (e.g. the optimized suspension)."""

    baseline: str
    variant: str


@dataclass(frozen=True)
class CrossCheck:
    """Runs compared by the trajectory-optimisation cross-check."""

    prismatic: str
    replay: str
    baseline: str | None = None
    limited: tuple[str, ...] = ()


@dataclass
class Study:
    """A validated study: what :func:`load_study` returns."""

    name: str
    runs: list[StudyRun]
    description: str = ""
    source: str = "<study>"
    defaults: dict = field(default_factory=dict)
    comparisons: list[Comparison] = field(default_factory=list)
    comparisons_inferred: bool = False
    """True if ``comparisons`` were not given and were paired automatically."""
    paper: dict[str, dict[str, float]] = field(default_factory=dict)
    """Published values, ``paper[run_id][metric_name]``."""
    replay: bool = False
    """Write a 3-D replay (``runs/<id>/replay.html``) of every run."""
    crosscheck: list[CrossCheck] = field(default_factory=list)
    sweep: Any = None
    """The :class:`sprayer_drake.sweep.Sweep`, if the study has one."""

    def run(self, run_id: str) -> StudyRun:
        for r in self.runs:
            if r.id == run_id:
                return r
        raise KeyError(run_id)

    @property
    def run_ids(self) -> list[str]:
        return [r.id for r in self.runs]

    def to_dict(self) -> dict:
        """Plain data for ``study.json`` (and the report)."""
        return {
            "name": self.name,
            "description": self.description,
            "source": self.source,
            "defaults": self.defaults,
            "runs": [{"id": r.id, "description": r.description,
                      "scenario_given": r.scenario_given,
                      "scenario_input": r.scenario_input,
                      "scenario": resolved_scenario(r.scenario),
                      **({"sweep": r.sweep_values}
                         if r.sweep_values is not None else {})}
                     for r in self.runs],
            "sweep": self.sweep.to_dict() if self.sweep is not None
            else None,
            "comparisons": [{"baseline": c.baseline, "variant": c.variant}
                            for c in self.comparisons],
            "comparisons_inferred": self.comparisons_inferred,
            "paper": self.paper,
            "replay": self.replay,
            "crosscheck": [{"prismatic": c.prismatic, "replay": c.replay,
                            "baseline": c.baseline,
                            "limited": list(c.limited)}
                           for c in self.crosscheck],
        }


def resolved_scenario(scenario: Scenario) -> dict:
    """The full scenario as JSON data (what run.json records)."""
    from sprayer_drake.simulate import scenario_as_dict

    return json.loads(json.dumps(scenario_as_dict(scenario), default=str))


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses a key given twice in one mapping."""


class _DuplicateKey(Exception):
    pass


def _construct_unique_mapping(loader, node, deep=False):
    loader.flatten_mapping(node)
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            raise _DuplicateKey(f"key '{key}' given twice (line "
                                f"{key_node.start_mark.line + 1})")
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping)


def _has_path(data: Any, dotted: str) -> bool:
    node = data
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return False
        node = node[part]
    return True


def deep_merge(base: dict, override: dict) -> dict:
    """``override`` on top of ``base``; nested mappings merge key by key."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _read_yaml(path: Path, source: str) -> Any:
    if not path.is_file():
        raise InputError("study file does not exist", source=source)
    try:
        return yaml.load(path.read_text(), Loader=_UniqueKeyLoader)
    except _DuplicateKey as exc:
        raise InputError(str(exc), source=source) from None
    except yaml.YAMLError as exc:
        first = str(exc).splitlines()[0]
        raise InputError(f"not valid YAML ({first})", source=source) from None


def load_study(path: str | Path) -> Study:
    """Read and validate a study YAML; InputError on the first fault."""
    source = str(path)
    return study_from_dict(_read_yaml(Path(path), source), source)


def study_from_dict(data: Any, source: str = "<study>") -> Study:
    """Validate a study mapping (as read from YAML) and build the Study."""
    def fail(message: str, where: str | None = None):
        raise InputError(message, source=source, field=where)

    if not isinstance(data, dict):
        fail(f"expected a mapping with keys {', '.join(STUDY_KEYS)}, got "
             f"{type_name(data)}")
    for key in data:
        if key not in STUDY_KEYS:
            fail(f"unknown field (known: {', '.join(STUDY_KEYS)})", str(key))

    name = data.get("name")
    if name is None:
        fail("missing (every study needs a name)", "name")
    if not isinstance(name, str) or not name.strip():
        fail(f"expected a non-empty string, got {name!r}", "name")
    description = optional_string(data, "description", fail, "description")

    defaults = data.get("defaults") or {}
    if not isinstance(defaults, dict):
        fail(f"expected a mapping of scenario fields, got "
             f"{type_name(defaults)}", "defaults")

    runs_data = data.get("runs")
    has_sweep = data.get("sweep") is not None
    if runs_data is None and not has_sweep:
        fail("missing (a study needs at least one run, or a sweep)", "runs")
    if runs_data is None:
        runs_data = []
    if not isinstance(runs_data, list):
        fail(f"expected a list of runs, got {type_name(runs_data)}", "runs")
    if not runs_data and not has_sweep:
        fail("is empty (a study needs at least one run)", "runs")

    runs: list[StudyRun] = []
    seen: dict[str, tuple[str, str]] = {}   # casefolded id -> (where, id)
    for i, item in enumerate(runs_data):
        where = f"runs[{i}]"
        require_mapping(item, RUN_KEYS, fail, where,
                        "a mapping with id and scenario")
        run_id = item.get("id")
        if run_id is None:
            fail("missing (every run needs an id)", f"{where}.id")
        if not isinstance(run_id, str):
            fail(f"expected a string, got {type_name(run_id)} {run_id!r}",
                 f"{where}.id")
        if not RUN_ID_PATTERN.match(run_id):
            fail(f"{run_id!r} is not a safe folder name (letters, digits, "
                 "'.', '_', '-'; not starting with '.' or '-'; at most 64 "
                 "characters)", f"{where}.id")
        folded = run_id.casefold()
        if folded in seen:
            first_where, first_id = seen[folded]
            if first_id == run_id:
                fail(f"{run_id!r} used twice (also {first_where})",
                     f"{where}.id")
            fail(f"{run_id!r} clashes with {first_id!r} ({first_where}): "
                 "ids must differ in more than letter case", f"{where}.id")
        seen[folded] = (f"{where}.id", run_id)
        run_description = optional_string(item, "description", fail,
                                          f"{where}.description")
        mapping = item.get("scenario")
        if mapping is None:
            mapping = {}
        if not isinstance(mapping, dict):
            fail(f"expected a mapping of scenario fields, got "
                 f"{type_name(mapping)}", f"{where}.scenario")
        given = copy.deepcopy(mapping)
        merged = deep_merge(defaults, mapping)
        try:
            scenario = scenario_from_dict(merged, source)
        except InputError as exc:
            if exc.field is None:
                bad = f"{where}.scenario"
            elif _has_path(mapping, exc.field):
                bad = f"{where}.scenario.{exc.field}"
            elif _has_path(defaults, exc.field):
                bad = f"defaults.{exc.field} (in {where})"
            else:
                bad = f"{where}.scenario.{exc.field}"
            raise InputError(exc.detail, source=source, field=bad) from None
        runs.append(StudyRun(run_id, scenario, merged, given,
                             run_description))
    sweep = None
    if has_sweep:
        sweep = _sweep_runs(data["sweep"], defaults, runs, seen, source,
                            fail)
    ids = [r.id for r in runs]

    comparisons: list[Comparison] = []
    comparisons_data = data.get("comparisons")
    inferred = comparisons_data is None
    if comparisons_data is not None:
        if not isinstance(comparisons_data, list):
            fail(f"expected a list of {{baseline: ID, variant: ID}}, got "
                 f"{type_name(comparisons_data)}", "comparisons")
        for i, item in enumerate(comparisons_data):
            where = f"comparisons[{i}]"
            require_mapping(item, COMPARISON_KEYS, fail, where,
                            "a mapping {baseline: ID, variant: ID}")
            for key in COMPARISON_KEYS:
                value = item.get(key)
                if value is None:
                    fail("missing", f"{where}.{key}")
                if value not in ids:
                    fail(f"{value!r} is not a run id (runs: "
                         f"{', '.join(ids)})", f"{where}.{key}")
            if item["baseline"] == item["variant"]:
                fail("baseline and variant are the same run", where)
            comparisons.append(Comparison(item["baseline"], item["variant"]))
    else:
        # sweep points are not paired (name them in comparisons to pair
        # them): each would get a Table 3 and a set of figures
        comparisons = infer_comparisons(
            [(r.id, resolved_scenario(r.scenario)) for r in runs
             if r.sweep_values is None])

    paper_data = data.get("paper") or {}
    if not isinstance(paper_data, dict):
        fail(f"expected a mapping of run id -> metric values, got "
             f"{type_name(paper_data)}", "paper")
    paper: dict[str, dict[str, float]] = {}
    for run_id, values in paper_data.items():
        where = f"paper.{run_id}"
        if run_id not in ids:
            fail(f"not a run id (runs: {', '.join(ids)})", where)
        if not isinstance(values, dict):
            fail(f"expected a mapping of metric name -> number, got "
                 f"{type_name(values)}", where)
        paper[run_id] = {}
        for metric, value in values.items():
            if not isinstance(metric, str):
                fail(f"metric names are strings, got {metric!r}", where)
            number = as_number(value)
            if number is None or not math.isfinite(number):
                fail(f"expected a finite number, got {value!r}",
                     f"{where}.{metric}")
            paper[run_id][metric] = number

    replay = data.get("replay", False)
    if not isinstance(replay, bool):
        fail(f"expected true or false, got {replay!r}", "replay")
    for r in runs:
        if r.scenario.suspension == "trajopt_replay" and "replay" not in r.id:
            where = ("sweep.id" if r.sweep_values is not None
                     else f"runs[{ids.index(r.id)}].id")
            fail(f"{r.id!r} replays an optimised plan: its id must contain "
                 "'replay'", where)
    crosscheck = _crosscheck(data.get("crosscheck"), runs, fail)
    return Study(name=name.strip(), description=description.strip(),
                 source=source, defaults=defaults, runs=runs,
                 comparisons=comparisons, comparisons_inferred=inferred,
                 paper=paper, replay=replay, crosscheck=crosscheck,
                 sweep=sweep)


def _sweep_runs(data: Any, defaults: dict, runs: list[StudyRun],
                seen: dict, source: str, fail):
    """Parse ``sweep`` (:mod:`sprayer_drake.sweep`), validate every point's
    scenario (before anything runs) and append one StudyRun per distinct
    point to ``runs``; return the Sweep."""
    from sprayer_drake.sweep import parse_sweep, point_mapping

    sweep = parse_sweep(data, fail)
    made: set[str] = set()
    for index, (run_id, point) in enumerate(zip(sweep.ids, sweep.points)):
        if run_id in made:               # a point that coincides: one run
            continue
        folded = run_id.casefold()
        if folded in seen:
            fail(f"point {index} gets the id {run_id!r}, already used by "
                 f"{seen[folded][0]}", "sweep.id")
        seen[folded] = (f"sweep point {index}", run_id)
        given = point_mapping(sweep.scenario, point)
        merged = deep_merge(defaults, given)
        try:
            scenario = scenario_from_dict(copy.deepcopy(merged), source)
        except InputError as exc:
            shown = ", ".join(f"{p}={v!r}" for p, v in point.items())
            bad_path = next((p for p in point if exc.field is not None and (
                exc.field == p or exc.field.startswith(p + "."))), None)
            if bad_path is not None:
                bad = f"sweep.parameters.{bad_path}"
                message = (f"value {point[bad_path]!r} (point {index}, run "
                           f"{run_id}): {exc.detail}")
            else:
                if exc.field is None:
                    bad = "sweep.scenario"
                elif _has_path(sweep.scenario, exc.field):
                    bad = f"sweep.scenario.{exc.field}"
                elif _has_path(defaults, exc.field):
                    bad = f"defaults.{exc.field} (in sweep point {index})"
                else:
                    bad = f"sweep point {index} ({shown}): {exc.field}"
                message = exc.detail
            raise InputError(message, source=source, field=bad) from None
        made.add(run_id)
        runs.append(StudyRun(run_id, scenario, merged, given,
                             sweep.description, dict(point)))
    return sweep


def _crosscheck(data: Any, runs: list[StudyRun], fail) -> list[CrossCheck]:
    """Validate the ``crosscheck`` list (see :data:`CROSSCHECK_KEYS`)."""
    if data is None:
        return []
    if not isinstance(data, list):
        fail(f"expected a list of {{prismatic: ID, replay: ID, ...}}, got "
             f"{type_name(data)}", "crosscheck")
    by_id = {r.id: r for r in runs}
    need = {"prismatic": "optimized", "replay": "trajopt_replay",
            "baseline": "baseline", "limited": "trajopt_replay"}
    out = []
    for i, item in enumerate(data):
        where = f"crosscheck[{i}]"
        require_mapping(item, CROSSCHECK_KEYS, fail, where, "a mapping")
        for key in ("prismatic", "replay"):
            if item.get(key) is None:
                fail("missing", f"{where}.{key}")
        limited = item.get("limited") or []
        if not isinstance(limited, list):
            fail(f"expected a list of run ids, got {type_name(limited)}",
                 f"{where}.limited")
        refs = [(key, item.get(key)) for key in ("prismatic", "replay",
                                                 "baseline")]
        refs += [(f"limited[{j}]", v) for j, v in enumerate(limited)]
        for key, value in refs:
            if value is None:
                continue
            if value not in by_id:
                fail(f"{value!r} is not a run id", f"{where}.{key}")
            kind = need[key.split("[")[0]]
            if by_id[value].scenario.suspension != kind:
                fail(f"{value!r} must be a suspension: {kind} run, it is "
                     f"{by_id[value].scenario.suspension}", f"{where}.{key}")
        terrains = {by_id[v].scenario.terrain for _, v in refs if v}
        if len(terrains) > 1:
            fail(f"the runs are on different terrains "
                 f"({', '.join(sorted(terrains))})", where)
        out.append(CrossCheck(item["prismatic"], item["replay"],
                              item.get("baseline"), tuple(limited)))
    return out


def infer_comparisons(runs: Sequence[tuple[str, dict]]) -> list[Comparison]:
    """Pair each non-baseline run with a baseline run.

    ``runs`` is ``(id, resolved scenario dict)`` in study order. A variant's
    partner is the baseline run whose scenario equals the variant's apart
    from ``suspension``; failing that, the only baseline run with the same
    ``terrain`` (and ``speed_m_s`` where the scenario has one). Unpaired
    runs stay unpaired.
    """
    def strip(s: dict) -> dict:
        return {k: v for k, v in s.items() if k != "suspension"}

    baselines = [(i, s) for i, s in runs if s.get("suspension") == BASELINE]
    out = []
    for run_id, s in runs:
        if s.get("suspension") == BASELINE:
            continue
        same = [b for b, bs in baselines if strip(bs) == strip(s)]
        if len(same) != 1:
            same = [b for b, bs in baselines
                    if bs.get("terrain") == s.get("terrain")
                    and bs.get("speed_m_s") == s.get("speed_m_s")]
        if len(same) == 1:
            out.append(Comparison(same[0], run_id))
    return out


# --------------------------------------------------------------------------
# Running
# --------------------------------------------------------------------------

@dataclass
class RunOutcome:
    """What happened to one run in :func:`run_study`."""

    id: str
    status: str
    """'done' (ran now), 'resumed' (finished before; skipped), 'failed'."""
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


def versions() -> dict:
    """Versions that decide a run's numbers (recorded in run.json)."""
    from importlib import metadata

    def version(name):
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            return "unknown"

    return {"python_version": platform.python_version(),
            "package_version": version("sprayer_drake"),
            "drake_version": version("drake"),
            "platform": platform.platform()}


def run_dir(out_dir: Path, run_id: str) -> Path:
    return Path(out_dir) / "runs" / run_id


def run_is_finished(folder: Path, scenario: dict | None = None) -> bool:
    """A run folder holds a finished run (all of log.parquet, metrics.json,
    run.json) and, if ``scenario`` is given, for that resolved scenario."""
    if not all((folder / name).is_file() for name in RUN_FILES):
        return False
    if scenario is None:
        return True
    try:
        saved = json.loads((folder / "run.json").read_text())
    except (OSError, ValueError):
        return False
    return saved.get("scenario") == scenario


def _clear_run(folder: Path) -> None:
    for name in (*RUN_FILES, FAILED_FILE, REPLAY_FILE):
        (folder / name).unlink(missing_ok=True)


_QUEUE = None


def _init_worker(events) -> None:
    global _QUEUE
    _QUEUE = events


def _send(event: tuple) -> None:
    if _QUEUE is not None:
        try:
            _QUEUE.put_nowait(event)
        except Exception:        # progress is never worth failing a run
            pass


@dataclass(frozen=True)
class _Task:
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
    import signal
    os.kill(os.getpid(), signal.SIGKILL)


def _execute(task: _Task) -> dict:
    """Worker: build, simulate, measure and save one run. Never raises for
    a failing run: returns its error instead."""
    from sprayer_drake.cli import write_run_outputs
    from sprayer_drake.metrics import compute_metrics
    from sprayer_drake.simulate import simulate

    start = time.perf_counter()
    if task.dask_events:
        global _QUEUE
        try:
            _QUEUE = _DaskEvents()
        except Exception:            # progress is never worth failing a run
            _QUEUE = None
    try:
        scenario = scenario_from_dict(copy.deepcopy(task.scenario_input),
                                      task.source)
        _send(("start", task.run_id, scenario.duration_s))
        _maybe_kill_self(task.run_id)
        meshcat = None
        if task.replay:
            from sprayer_drake.replay import replay_meshcat
            meshcat = replay_meshcat(scenario)
        frames = {}
        log = simulate(scenario, lambda t, d: _send(
            ("progress", task.run_id, t, d)), meshcat=meshcat, frames=frames)
        metrics = compute_metrics(log, scenario.metrics_start_s)
        info = versions()
        info.update(log.attrs)
        info.update({"run_id": task.run_id, "study": task.study_name,
                     "attempt": task.attempt, "worker_pid": os.getpid(),
                     "total_wall_time_s": time.perf_counter() - start})
        if meshcat is not None:     # before the outputs that mark it done
            atomic_write_bytes(Path(task.folder) / REPLAY_FILE,
                               meshcat.StaticHtml().encode())
        write_run_outputs(Path(task.folder), log, metrics, info, frames)
        return {"status": "done", "wall_time_s": info["wall_time_s"]}
    except Exception as exc:
        return {"status": "failed",
                "error": str(exc).strip().splitlines()[0] if str(exc).strip()
                else type(exc).__name__,
                "error_type": type(exc).__name__,
                "time_s": getattr(exc, "time_s", None),
                "attempt": task.attempt,
                "traceback": None if isinstance(exc, SimulationFailed)
                else traceback.format_exc(),
                "total_wall_time_s": time.perf_counter() - start}


def _write_json(path: Path, data: Any) -> None:
    atomic_write_bytes(path, (json.dumps(data, indent=2, sort_keys=True,
                                          default=str) + "\n").encode())


def _write_failed(study: Study, run: StudyRun, folder: Path,
                  result: dict) -> None:
    _clear_run(folder)
    record = {"run_id": run.id, "study": study.name, "status": "failed",
              "scenario": resolved_scenario(run.scenario)}
    record.update({k: v for k, v in result.items() if k != "status"})
    record.update(versions())
    _write_json(folder / FAILED_FILE, record)


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


def _clock(seconds: float) -> str:
    seconds = max(0, int(round(seconds)))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class _Progress:
    """Runs done / running / failed and an estimate of the time left, as a
    tqdm bar (with one bar per running run in simulated time when the
    backend reports it) or as one line per finished run.

    The estimate weighs each run by its cost (simulated seconds, twice for
    the optimized configuration): time left = remaining cost / the cost
    finished per wall second so far."""

    def __init__(self, mode: bool | str, total: int, workers: int,
                 name: str, costs: dict[str, float] | None = None):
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
            except ImportError:        # no tqdm: one line per run instead
                self.enabled, self.lines = False, True
                return
            self.tqdm = tqdm
            self.overall = tqdm(total=total, desc=f"study {name}",
                                unit="run", position=0, dynamic_ncols=True,
                                bar_format="{desc}: {n}/{total} runs "
                                           "|{bar}| {postfix}")
            self._postfix()

    def eta_s(self) -> float | None:
        """Estimated wall time left [s]; None before the first run ends."""
        if self.done_cost <= 0:
            return None
        rate = self.done_cost / max(time.perf_counter() - self.started,
                                    1e-9)
        return max(self.total_cost - self.done_cost, 0.0) / rate

    def status(self) -> str:
        eta = self.eta_s()
        left = "estimating time left" if eta is None else \
            f"~{_clock(eta)} left"
        return (f"{self.done}/{self.total} done, {len(self.running)} "
                f"running, {self.failed} failed, {left}")

    def _postfix(self) -> None:
        if self.overall is not None:
            self.overall.set_postfix_str(self.status(), refresh=True)

    def submitted(self, run_id: str) -> None:
        """The run is handed to a worker (at most one per worker is)."""
        self.running.add(run_id)
        self._postfix()

    def start(self, run_id: str, duration: float) -> None:
        if run_id in self.finished:     # a late event (Dask delivers them
            return                      # asynchronously)
        self.running.add(run_id)
        if not self.enabled or run_id in self.bars:
            return
        pos = self.free.pop(0) if self.free else len(self.positions) + 1
        self.positions[run_id] = pos
        self.bars[run_id] = self.tqdm(
            total=duration, desc=run_id, position=pos, leave=False,
            dynamic_ncols=True,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f}"
                       " s simulated [{elapsed}<{remaining}]")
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
            print(f"[{self.status()}] {message}", file=sys.stderr,
                  flush=True)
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
            print(f"[{self.status()}] {message}", file=sys.stderr,
                  flush=True)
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


EXECUTORS = ("local", "dask")


def run_study(study: Study, out_dir: str | Path, workers: int | None = None,
              resume: bool = False, progress: bool | str = True,
              report: bool = True, executor: str = "local",
              scheduler: str | None = None) -> StudyResult:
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
    ``tcp://HOST:PORT``, whose workers must see OUT at the same path).
    Either way each worker writes its run folder itself (atomically), and a
    run whose worker died is retried once, then recorded as failed."""
    started = time.perf_counter()
    out = Path(out_dir)
    if executor not in EXECUTORS:
        raise InputError(f"must be one of {', '.join(EXECUTORS)}, got "
                         f"{executor!r}", field="executor")
    if scheduler is not None and executor != "dask":
        raise InputError("needs the dask executor (--executor dask)",
                         field="scheduler")
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", source=str(out))
    if workers is not None and workers < 1:
        raise InputError(f"must be >= 1, got {workers}", field="workers")
    outcomes: dict[str, RunOutcome] = {}
    todo: list[tuple[StudyRun, str]] = []
    for run in study.runs:
        folder = run_dir(out, run.id)
        scenario = resolved_scenario(run.scenario)
        if resume and run_is_finished(folder, scenario):
            saved = json.loads((folder / "run.json").read_text())
            outcomes[run.id] = RunOutcome(run.id, "resumed",
                                          saved.get("wall_time_s"))
            continue
        note = ""
        if resume and run_is_finished(folder):
            note = "redone: the saved run had a different scenario"
        todo.append((run, note))

    # the backend first: a scheduler that cannot be reached is bad input,
    # and nothing is written yet
    backend = None
    if todo and executor == "dask":
        backend = _DaskBackend(workers, scheduler)
    elif todo:
        backend = _LocalBackend(min(workers or default_workers(), len(todo)))
    try:
        (out / "runs").mkdir(parents=True, exist_ok=True)
        _write_json(out / "study.json", study.to_dict())
        tasks: list[_Task] = []
        for run, note in todo:
            folder = run_dir(out, run.id)
            folder.mkdir(parents=True, exist_ok=True)
            _clear_run(folder)
            outcomes[run.id] = RunOutcome(run.id, "pending", note=note)
            tasks.append(_Task(run.id, run.scenario_input, study.source,
                               str(folder), study.name, study.replay))
    except BaseException:
        if backend is not None:
            backend.abort()
        raise

    if tasks:
        # longest first (the optimized configuration costs about twice the
        # baseline per simulated second), so the pool ends together; the
        # results do not depend on the order
        cost = {r.id: run_cost(r.scenario) for r in study.runs}
        tasks.sort(key=lambda task: -cost[task.run_id])
        _run_tasks(study, tasks, backend, outcomes, progress,
                   {t.run_id: cost[t.run_id] for t in tasks})

    write_metrics_csv(study, out)
    if report:
        from sprayer_drake.report import write_report
        write_report(out)
    return StudyResult(out, {r.id: outcomes[r.id] for r in study.runs},
                       time.perf_counter() - started)


def run_cost(scenario: Scenario) -> float:
    """Relative cost of a run: simulated seconds, twice for the optimized
    configuration (it costs about twice the baseline per second)."""
    return scenario.duration_s * (2.0 if scenario.suspension == "optimized"
                                  else 1.0)


class _WorkerLost(Exception):
    """The process running a task died (or the cluster lost it)."""


class _LocalBackend:
    """Worker processes on this machine: one single-process
    ``concurrent.futures`` pool per worker slot (spawned), so a worker that
    dies breaks only its own pool and loses only its run; the slot gets a
    new pool. Progress events come back through a multiprocessing queue."""

    def __init__(self, workers: int):
        self.workers = workers
        self.context = multiprocessing.get_context("spawn")
        self.events = self.context.Queue()
        self.pools: list[ProcessPoolExecutor | None] = [None] * workers
        self.slots: dict = {}          # future -> slot

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=1, mp_context=self.context,
                                   initializer=_init_worker,
                                   initargs=(self.events,))

    def _replace(self, slot: int) -> None:
        pool = self.pools[slot]
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)
        self.pools[slot] = self._new_pool()

    def submit(self, task: _Task):
        busy = set(self.slots.values())
        slot = next(i for i in range(self.workers) if i not in busy)
        if self.pools[slot] is None:
            self.pools[slot] = self._new_pool()
        try:
            future = self.pools[slot].submit(_execute, task)
        except BrokenProcessPool:
            self._replace(slot)
            future = self.pools[slot].submit(_execute, task)
        self.slots[future] = slot
        return future

    def result(self, future) -> dict:
        slot = self.slots.pop(future)
        try:
            return future.result()
        except Exception as exc:      # the worker process itself died
            self._replace(slot)
            raise _WorkerLost("its worker process died"
                              + (f" ({exc})" if str(exc) else "")) from None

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
        for pool in self.pools:
            if pool is not None:
                _stop_pool(pool)


SCHEDULER_TIMEOUT_S = 10.0
"""How long to try to reach a ``--scheduler`` before giving up [s]."""


class _DaskBackend:
    """Dask ``distributed``: a LocalCluster of one-thread worker processes,
    or an existing scheduler. The scheduler re-runs a task whose worker
    died ``allowed-failures`` times before it gives up (KilledWorker); our
    LocalCluster sets that to 0 so that, as with the local pool, the study
    retries the run once itself (and counts the attempt). An existing
    cluster keeps its own setting (dask's default: 3) and the study's one
    retry comes on top."""

    def __init__(self, workers: int | None, scheduler: str | None):
        import logging

        import dask
        from distributed import Client, LocalCluster

        self.cluster = None
        if scheduler is None:
            with dask.config.set({
                    "distributed.scheduler.allowed-failures": 0,
                    "distributed.worker.daemon": False}):
                self.cluster = LocalCluster(
                    n_workers=workers or default_workers(),
                    threads_per_worker=1, processes=True,
                    dashboard_address=":0", memory_limit=0,
                    silence_logs=logging.CRITICAL)
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(scheduler,
                                     timeout=f"{SCHEDULER_TIMEOUT_S}s")
            except (OSError, TimeoutError, ValueError) as exc:
                # (the message may span lines: keep the first)
                first = (str(exc).strip().splitlines() or [""])[0]
                raise InputError(f"cannot reach the Dask scheduler "
                                 f"{scheduler!r} ({type(exc).__name__}"
                                 f"{': ' + first if first else ''})",
                                 source="command line",
                                 field="--scheduler") from None
        self.events = queue_module.SimpleQueue()
        self.client.subscribe_topic(
            PROGRESS_TOPIC, lambda event: self.events.put(tuple(event[1])))
        threads = sum(self.client.nthreads().values()) or 1
        self.workers = min(workers or threads, threads) \
            if scheduler is not None else (workers or default_workers())

    def submit(self, task: _Task):
        task = dataclasses.replace(task, dask_events=True)
        return self.client.submit(
            _execute, task, pure=False,
            key=f"run-{task.run_id}-attempt{task.attempt}")

    @staticmethod
    def result(future) -> dict:
        try:
            return future.result()
        except Exception as exc:       # KilledWorker, a lost scheduler...
            raise _WorkerLost(f"the Dask worker running it died "
                              f"({type(exc).__name__}: {exc})") from None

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


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Shut ``pool`` down now: cancel what has not started, end the workers
    (an interrupted study must not go on simulating in the background)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)


MAX_ATTEMPTS = 2
"""A run whose worker dies is tried once more, then recorded as failed."""


def _run_tasks(study: Study, tasks: list[_Task], backend,
               outcomes: dict[str, RunOutcome], progress: bool | str,
               costs: dict[str, float]) -> None:
    """Run ``tasks`` on ``backend`` with at most one per worker in flight
    (so nothing sits in a queue when the study is interrupted, and the
    progress knows what is running). The worker writes the run folder; here
    only failures are recorded, and lost runs are resubmitted once."""
    workers = backend.workers
    bars = _Progress(progress, len(tasks), workers, study.name, costs)

    def drain():
        for event in backend.events_now():
            if event[0] == "start":
                bars.start(event[1], event[2])
            elif event[0] == "progress":
                bars.advance(event[1], event[2])

    def record(task: _Task, result: dict) -> None:
        run = study.run(task.run_id)
        outcome = outcomes[task.run_id]
        outcome.wall_time_s = result.get("wall_time_s")
        if result["status"] == "done":
            outcome.status = "done"
            message = f"{task.run_id}: done ({outcome.wall_time_s:.1f} s)"
            if task.attempt > 1:
                message += f" on attempt {task.attempt}"
        else:
            outcome.status = "failed"
            outcome.error = result["error"]
            _write_failed(study, run, Path(task.folder), result)
            message = f"{task.run_id}: FAILED: {outcome.error}"
        bars.finish(task.run_id, message, ok=outcome.status == "done")

    waiting = list(tasks)
    in_flight: dict = {}
    try:
        while waiting or in_flight:
            while waiting and len(in_flight) < workers:
                task = waiting.pop(0)
                in_flight[backend.submit(task)] = task
                bars.submitted(task.run_id)
            time.sleep(0.05)
            drain()
            for future in [f for f in in_flight if f.done()]:
                task = in_flight.pop(future)
                try:
                    result = backend.result(future)
                except _WorkerLost as exc:
                    if task.attempt < MAX_ATTEMPTS:
                        retry = dataclasses.replace(task,
                                                    attempt=task.attempt + 1)
                        waiting.insert(0, retry)
                        bars.retry(task.run_id, f"{task.run_id}: {exc}; "
                                   "retrying")
                        continue
                    result = {"status": "failed", "error_type": "WorkerLost",
                              "attempt": task.attempt,
                              "error": f"{exc}, on each of {task.attempt} "
                                       "attempts; rerun with --resume"}
                record(task, result)
        drain()
    except BaseException:
        backend.abort()
        bars.close()
        raise
    backend.close()
    bars.close()


# --------------------------------------------------------------------------
# metrics.csv
# --------------------------------------------------------------------------

def _csv_value(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def run_status(folder: Path) -> str:
    """'ok', 'failed' or 'missing' for a saved run folder."""
    if (folder / FAILED_FILE).is_file():
        return "failed"
    if (folder / "metrics.json").is_file():
        return "ok"
    return "missing"


def metrics_table(run_ids: Iterable[str], out_dir: Path
                  ) -> tuple[list[str], list[dict]]:
    """Columns and rows of metrics.csv: ``run_id``, ``status``, then every
    metric name sorted; rows sorted by run id."""
    rows = []
    names: set[str] = set()
    for run_id in sorted(run_ids):
        folder = run_dir(out_dir, run_id)
        status = run_status(folder)
        row = {"run_id": run_id, "status": status}
        if status == "ok":
            metrics = json.loads((folder / "metrics.json").read_text())
            names.update(metrics)
            row.update(metrics)
        rows.append(row)
    return ["run_id", "status", *sorted(names)], rows


def write_metrics_csv(study: Study, out_dir: str | Path) -> Path:
    """``OUT/metrics.csv`` from the saved runs (byte-deterministic)."""
    out = Path(out_dir)
    columns, rows = metrics_table(study.run_ids, out)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_csv_value(row.get(c)) for c in columns])
    path = out / "metrics.csv"
    atomic_write_bytes(path, buffer.getvalue().encode())
    return path
