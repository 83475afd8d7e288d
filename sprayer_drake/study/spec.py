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

Each run's scenario is ``defaults`` deep-merged with the run's
``scenario`` mapping and validated by
:func:`sprayer_drake.scenario.load.scenario_from_dict`, so every Scenario
field works here. The whole study is validated by
:func:`load_study` before anything runs or is written; a fault is an
:class:`InputError` naming the file and the field
(``studies/x.yaml: runs[2].id: 'a' used twice (also runs[0].id)``).

Without ``comparisons``, each non-baseline run (not a sweep point) is paired
with the baseline run whose resolved scenario differs from it only in
``suspension`` (or, failing that, the unique baseline run on the same
terrain and speed).

A ``sweep`` mapping generates more runs from parameters to vary (a grid, a
list, a Sobol' or Latin-hypercube design): see :mod:`.sweep`. An
``ensemble`` mapping generates a baseline -> variant pair per member of a
parameter set file: see :mod:`.ensemble`. An ``ensemble_summary``
(``{file, study}``) shows an ensemble another study measured, from its
shipped ``ensemble.csv``, in this study's report without rerunning it.

:func:`sprayer_drake.study.runner.run_study` runs them. A study shipped
with the package is also found by its name (``paper_2023``, ``smoke``):
:func:`load_study`.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sprayer_drake.analysis.readings import check_reading
from sprayer_drake.core.errors import (
    InputError,
    as_number,
    brief,
    did_you_mean,
    optional_string,
    require_mapping,
    type_name,
)
from sprayer_drake.core.paths import file_or_shipped
from sprayer_drake.core.yaml_io import read_yaml_file
from sprayer_drake.scenario.config import Scenario
from sprayer_drake.scenario.load import resolved_scenario, scenario_from_dict
from sprayer_drake.scenario.terrain import (
    check_terrain_covers,
    scenario_terrain,
)
from sprayer_drake.study.comparisons import (
    Comparison,
    CrossCheck,
    Retained,
    parse_comparisons,
    parse_crosscheck,
    parse_retained,
)
from sprayer_drake.study.ensemble import (
    Ensemble,
    parse_ensemble,
    parse_ensemble_summary,
)
from sprayer_drake.study.factorial import (
    REFERENCE_SUFFIX,
    Factorial,
    parse_factorial,
    parse_signs_summary,
)
from sprayer_drake.study.sweep import deep_merge, parse_sweep, point_mapping
from sprayer_drake.study.validation import ValidationEntry, parse_validation
from sprayer_drake.suspension.variants import variant_class

STUDY_KEYS = (
    "name",
    "description",
    "defaults",
    "runs",
    "sweep",
    "comparisons",
    "paper",
    "replay",
    "crosscheck",
    "validation",
    "retained",
    "max_run_wall_s",
    "ensemble",
    "ensemble_summary",
    "factorial",
    "headline_readings",
    "signs_summary",
)
RUN_KEYS = ("id", "scenario", "description")
RUN_ID_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")
"""A run id is a folder name on any file system: letters, digits, ``.``,
``_``, ``-``, not starting with ``.`` or ``-``, at most 64 characters."""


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
    ensemble_member: str | None = None
    """For an ensemble run: its member's name."""
    factorial_cell: dict | None = None
    """For a factorial run: its terrain, cell ({factor: level}, empty for
    the terrain's baseline) and tier (``screen`` or ``reference``)."""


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
    retained: list[Retained] = field(default_factory=list)
    """Runs measured by the share of an ideal's improvement they retain
    (the report's active-suspension section)."""
    sweep: Any = None
    """The :class:`sprayer_drake.study.sweep.Sweep`, if the study has one."""
    max_run_wall_s: float | None = None
    """Wall-time budget of each run [s]: a run past it is failed."""
    validation: list[ValidationEntry] = field(default_factory=list)
    """Runs validated against reference time series (the report's
    Validation section)."""
    ensemble: Ensemble | None = None
    """The ensemble (:mod:`.ensemble`), if the study has one."""
    ensemble_summary: dict | None = None
    """An ensemble another study measured, shown in the report from its
    shipped ``ensemble.csv`` (:func:`.ensemble.parse_ensemble_summary`)."""
    factorial: Factorial | None = None
    """The factorial screen-then-confirm block (:mod:`.factorial`)."""
    signs_summary: dict | None = None
    """A factorial another study measured, shown in the report from its
    shipped ``signs.csv`` (:func:`.factorial.parse_signs_summary`)."""
    headline_readings: dict[str, str] = field(default_factory=dict)
    """Table 3 metric -> the reading the report heads it with
    (:mod:`sprayer_drake.analysis.readings`; unnamed: the headline)."""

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
            "runs": [
                {
                    "id": r.id,
                    "description": r.description,
                    "scenario_given": r.scenario_given,
                    "scenario_input": r.scenario_input,
                    "scenario": resolved_scenario(r.scenario),
                    **(
                        {"sweep": r.sweep_values}
                        if r.sweep_values is not None
                        else {}
                    ),
                    **(
                        {"factorial": r.factorial_cell}
                        if r.factorial_cell is not None
                        else {}
                    ),
                }
                for r in self.runs
            ],
            "sweep": self.sweep.to_dict() if self.sweep is not None else None,
            "ensemble": (
                self.ensemble.to_dict() if self.ensemble is not None else None
            ),
            "ensemble_summary": self.ensemble_summary,
            "factorial": (
                self.factorial.to_dict()
                if self.factorial is not None
                else None
            ),
            "headline_readings": self.headline_readings,
            "signs_summary": self.signs_summary,
            "comparisons": [
                {"baseline": c.baseline, "variant": c.variant}
                for c in self.comparisons
            ],
            "comparisons_inferred": self.comparisons_inferred,
            "paper": self.paper,
            "replay": self.replay,
            "crosscheck": [
                {
                    "prismatic": c.prismatic,
                    "replay": c.replay,
                    "baseline": c.baseline,
                    "limited": list(c.limited),
                }
                for c in self.crosscheck
            ],
            "validation": [v.to_dict() for v in self.validation],
            "retained": [
                {
                    "baseline": r.baseline,
                    "ideal": r.ideal,
                    "runs": list(r.runs),
                }
                for r in self.retained
            ],
        }


def _has_path(data: Any, dotted: str) -> bool:
    node = data
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return False
        node = node[part]
    return True


def study_path(name_or_path: str | Path) -> Path:
    """The study file ``name_or_path`` names: a path, or the name of a study
    shipped with the package (``paper_2023`` for ``studies/paper_2023.yaml``)
    when no such file exists."""
    return file_or_shipped("studies", name_or_path)


def load_study(path: str | Path) -> Study:
    """Read and validate a study YAML (a path, or a shipped study's name);
    InputError on the first fault."""
    source = str(path)
    path = study_path(path)
    return study_from_dict(read_yaml_file(path, source), source, path.parent)


def study_from_dict(
    data: Any, source: str = "<study>", folder: Path | None = None
) -> Study:
    """Validate a study mapping (as read from YAML) and build the Study;
    ``folder`` is where the study's relative file names start (its file's
    folder; default: the current one)."""
    folder = Path(".") if folder is None else folder

    def fail(message: str, where: str | None = None):
        raise InputError(message, source=source, field=where)

    if not isinstance(data, dict):
        fail(
            f"expected a mapping with keys {', '.join(STUDY_KEYS)}, got "
            f"{type_name(data)}"
        )
    scenario_fields = {f.name for f in dataclasses.fields(Scenario)}
    if not set(data) & set(STUDY_KEYS) and set(data) & scenario_fields:
        fail(
            "is a scenario file (its fields are a scenario's): run it with "
            "`sprayer-drake simulate --scenario FILE`"
        )
    if "parameters" in data and "targets" in data:
        fail(
            "is a calibration file: run it with `sprayer-drake calibrate FILE`"
        )
    for key in data:
        if key not in STUDY_KEYS:
            fail(
                f"unknown field{did_you_mean(key, STUDY_KEYS)} (known: "
                f"{', '.join(STUDY_KEYS)})",
                str(key),
            )

    name = data.get("name")
    if name is None:
        fail("missing (every study needs a name)", "name")
    if not isinstance(name, str) or not name.strip():
        fail(f"expected a non-empty string, got {brief(name)}", "name")
    description = optional_string(data, "description", fail, "description")

    defaults = data.get("defaults") or {}
    if not isinstance(defaults, dict):
        fail(
            f"expected a mapping of scenario fields, got "
            f"{type_name(defaults)}",
            "defaults",
        )

    has_sweep = data.get("sweep") is not None
    has_ensemble = data.get("ensemble") is not None
    has_factorial = data.get("factorial") is not None
    seen: dict[str, tuple[str, str]] = {}  # casefolded id -> (where, id)
    runs = _parse_runs(
        data.get("runs"),
        has_sweep or has_ensemble or has_factorial,
        defaults,
        seen,
        source,
        fail,
    )
    sweep = None
    if has_sweep:
        sweep = _sweep_runs(data["sweep"], defaults, runs, seen, source, fail)
    ensemble = None
    if has_ensemble:
        ensemble = parse_ensemble(
            data["ensemble"], folder, fail, RUN_ID_PATTERN
        )
        _ensemble_runs(ensemble, defaults, runs, seen, source, fail)
    factorial = None
    if has_factorial:
        factorial = parse_factorial(
            data["factorial"], folder, fail, RUN_ID_PATTERN
        )
        add_factorial_runs(
            factorial, factorial.screened_runs(), defaults, runs, seen, source
        )
    headline = parse_headline_readings(data.get("headline_readings"), fail)
    signs = None
    if data.get("signs_summary") is not None:
        signs = parse_signs_summary(data["signs_summary"], folder, fail)
    summary = None
    if data.get("ensemble_summary") is not None:
        summary = parse_ensemble_summary(
            data["ensemble_summary"], folder, fail
        )
    _check_terrains(runs, fail)
    comparisons, inferred = parse_comparisons(
        data.get("comparisons"), runs, fail
    )
    if ensemble is not None:
        comparisons += [
            Comparison(*ensemble.run_ids(m)) for m in ensemble.members
        ]
    paper = _parse_paper(data.get("paper") or {}, runs, fail)
    replay = data.get("replay", False)
    if not isinstance(replay, bool):
        fail(f"expected true or false, got {brief(replay)}", "replay")
    ids = [r.id for r in runs]
    for r in runs:
        replays = variant_class(r.scenario.suspension).needs_plan
        if replays and "replay" not in r.id:
            where = (
                "sweep.id"
                if r.sweep_values is not None
                else f"runs[{ids.index(r.id)}].id"
            )
            fail(
                f"{r.id!r} replays an optimised plan: its id must contain "
                "'replay'",
                where,
            )
    crosscheck = parse_crosscheck(data.get("crosscheck"), runs, fail)
    retained = parse_retained(data.get("retained"), runs, fail)
    validation = parse_validation(data.get("validation"), ids, folder, fail)
    budget = data.get("max_run_wall_s")
    if budget is not None:
        budget = as_number(budget)
        if budget is None or not budget > 0 or not math.isfinite(budget):
            fail(
                f"must be a positive number of seconds, got "
                f"{data.get('max_run_wall_s')!r}",
                "max_run_wall_s",
            )
    return Study(
        name=name.strip(),
        description=description.strip(),
        source=source,
        defaults=defaults,
        runs=runs,
        comparisons=comparisons,
        comparisons_inferred=inferred,
        paper=paper,
        replay=replay,
        crosscheck=crosscheck,
        retained=retained,
        sweep=sweep,
        validation=validation,
        max_run_wall_s=budget,
        ensemble=ensemble,
        ensemble_summary=summary,
        factorial=factorial,
        headline_readings=headline,
        signs_summary=signs,
    )


def parse_headline_readings(data: Any, fail) -> dict[str, str]:
    """``headline_readings``: {Table 3 metric: reading name}."""
    if data is None:
        return {}
    if not isinstance(data, dict):
        fail(
            f"expected a mapping of Table 3 metric -> reading, got "
            f"{type_name(data)}",
            "headline_readings",
        )
    for quantity, name in data.items():
        problem = check_reading(str(quantity), name)
        if problem:
            fail(problem, f"headline_readings.{quantity}")
    return {str(k): str(v) for k, v in data.items()}


def add_factorial_runs(
    factorial: Factorial,
    planned,
    defaults: dict,
    runs: list[StudyRun],
    seen: dict,
    source: str,
) -> list[StudyRun]:
    """Append the factorial's ``planned`` runs ((run id, mapping, terrain,
    cell) of :meth:`Factorial.screened_runs` or
    :func:`~.factorial.confirmation_runs`) to ``runs``, each scenario
    validated now (a fault names the terrain and cell); return them."""
    added = []
    for run_id, mapping, terrain, cell in planned:
        folded = run_id.casefold()
        where = f"factorial ({terrain}, {cell.label if cell else 'baseline'})"
        if not RUN_ID_PATTERN.match(run_id) or folded in seen:
            raise InputError(
                f"gives the run id {brief(run_id)}: "
                + (
                    f"already used by {seen[folded][0]}"
                    if folded in seen
                    else "not a safe folder name (at most 64 characters)"
                ),
                source=source,
                field=where,
            )
        seen[folded] = (where, run_id)
        merged = deep_merge(defaults, mapping)
        try:
            scenario = scenario_from_dict(copy.deepcopy(merged), source)
        except InputError as exc:
            raise InputError(
                exc.detail,
                source=source,
                field=f"{where}: {exc.field or 'scenario'}",
            ) from None
        tier = "reference" if run_id.endswith(REFERENCE_SUFFIX) else "screen"
        run = StudyRun(
            run_id,
            scenario,
            merged,
            mapping,
            f"factorial {terrain}, "
            + (cell.label if cell else "baseline")
            + f", {tier}",
            factorial_cell={
                "terrain": terrain,
                "cell": dict(cell.levels) if cell else {},
                "tier": tier,
            },
        )
        runs.append(run)
        added.append(run)
    return added


def _parse_runs(
    runs_data: Any,
    has_sweep: bool,
    defaults: dict,
    seen: dict,
    source: str,
    fail,
) -> list[StudyRun]:
    """The ``runs`` list, each run's scenario validated; ``seen`` collects
    the casefolded ids (a sweep's ids must not clash with them)."""
    if runs_data is None and not has_sweep:
        fail("missing (a study needs at least one run, or a sweep)", "runs")
    if runs_data is None:
        runs_data = []
    if not isinstance(runs_data, list):
        fail(f"expected a list of runs, got {type_name(runs_data)}", "runs")
    if not runs_data and not has_sweep:
        fail("is empty (a study needs at least one run)", "runs")

    runs: list[StudyRun] = []
    for i, item in enumerate(runs_data):
        where = f"runs[{i}]"
        require_mapping(
            item, RUN_KEYS, fail, where, "a mapping with id and scenario"
        )
        run_id = item.get("id")
        if run_id is None:
            fail("missing (every run needs an id)", f"{where}.id")
        if not isinstance(run_id, str):
            fail(
                f"expected a string, got {type_name(run_id)} {brief(run_id)}",
                f"{where}.id",
            )
        if not RUN_ID_PATTERN.match(run_id):
            fail(
                f"{brief(run_id)} is not a safe folder name (letters, digits, "
                "'.', '_', '-'; not starting with '.' or '-'; at most 64 "
                "characters)",
                f"{where}.id",
            )
        folded = run_id.casefold()
        if folded in seen:
            first_where, first_id = seen[folded]
            if first_id == run_id:
                fail(
                    f"{brief(run_id)} used twice (also {first_where})",
                    f"{where}.id",
                )
            fail(
                f"{brief(run_id)} clashes with {first_id!r} ({first_where}): "
                "ids must differ in more than letter case",
                f"{where}.id",
            )
        seen[folded] = (f"{where}.id", run_id)
        run_description = optional_string(
            item, "description", fail, f"{where}.description"
        )
        mapping = item.get("scenario")
        if mapping is None:
            mapping = {}
        if not isinstance(mapping, dict):
            fail(
                f"expected a mapping of scenario fields, got "
                f"{type_name(mapping)}",
                f"{where}.scenario",
            )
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
        runs.append(StudyRun(run_id, scenario, merged, given, run_description))
    return runs


def _ensemble_runs(
    ensemble: Ensemble,
    defaults: dict,
    runs: list[StudyRun],
    seen: dict,
    source: str,
    fail,
) -> None:
    """Append each member's baseline and variant run to ``runs``, every
    scenario validated now (a fault names the member)."""
    for member in ensemble.members:
        given = ensemble.baseline_mapping(member)
        pair = (given, deep_merge(given, ensemble.variant))
        for run_id, mapping in zip(ensemble.run_ids(member), pair):
            folded = run_id.casefold()
            if not RUN_ID_PATTERN.match(run_id) or folded in seen:
                fail(
                    f"member {member.name!r} gives the run id "
                    f"{brief(run_id)}: "
                    + (
                        f"already used by {seen[folded][0]}"
                        if folded in seen
                        else "not a safe folder name (at most 64 characters)"
                    ),
                    "ensemble.members",
                )
            seen[folded] = (f"ensemble member {member.name}", run_id)
            merged = deep_merge(defaults, mapping)
            try:
                scenario = scenario_from_dict(copy.deepcopy(merged), source)
            except InputError as exc:
                raise InputError(
                    f"member {member.name}: {exc.detail}",
                    source=source,
                    field=f"ensemble ({exc.field or 'scenario'})",
                ) from None
            runs.append(
                StudyRun(
                    run_id,
                    scenario,
                    merged,
                    mapping,
                    f"ensemble member {member.name}",
                    ensemble_member=member.name,
                )
            )


def _check_terrains(runs: list[StudyRun], fail) -> None:
    """Every run's terrain loads and covers its path (each terrain loaded
    once): a fault now, not in a worker after the others have run."""
    loaded: dict = {}
    for i, run in enumerate(runs):
        s = run.scenario
        key = (s.terrain, dataclasses.astuple(s.aggressive_terrain))
        where = (
            "sweep"
            if run.sweep_values is not None
            else "ensemble"
            if run.ensemble_member is not None
            else f"runs[{i}]"
        ) + ".scenario.terrain"
        try:
            if key not in loaded:
                loaded[key] = scenario_terrain(s)
            check_terrain_covers(s, loaded[key])
        except InputError as exc:
            fail(f"{exc.detail} (run {run.id})", where)


def _parse_paper(
    paper_data: Any, runs: list[StudyRun], fail
) -> dict[str, dict[str, float]]:
    """``paper``: published values, run id -> metric name -> number."""
    if not isinstance(paper_data, dict):
        fail(
            f"expected a mapping of run id -> metric values, got "
            f"{type_name(paper_data)}",
            "paper",
        )
    ids = [r.id for r in runs]
    paper: dict[str, dict[str, float]] = {}
    for run_id, values in paper_data.items():
        where = f"paper.{run_id}"
        if run_id not in ids:
            fail(f"not a run id (runs: {', '.join(ids)})", where)
        if not isinstance(values, dict):
            fail(
                f"expected a mapping of metric name -> number, got "
                f"{type_name(values)}",
                where,
            )
        paper[run_id] = {}
        for metric, value in values.items():
            if not isinstance(metric, str):
                fail(f"metric names are strings, got {brief(metric)}", where)
            number = as_number(value)
            if number is None or not math.isfinite(number):
                fail(
                    f"expected a finite number, got {brief(value)}",
                    f"{where}.{metric}",
                )
            paper[run_id][metric] = number
    return paper


def _sweep_runs(
    data: Any,
    defaults: dict,
    runs: list[StudyRun],
    seen: dict,
    source: str,
    fail,
):
    """Parse ``sweep`` (:mod:`.sweep`), validate every point's
    scenario (before anything runs) and append one StudyRun per distinct
    point to ``runs``; return the Sweep."""
    sweep = parse_sweep(data, fail)
    made: set[str] = set()
    for index, (run_id, point) in enumerate(zip(sweep.ids, sweep.points)):
        if run_id in made:  # a point that coincides: one run
            continue
        folded = run_id.casefold()
        if folded in seen:
            fail(
                f"point {index} gets the id {brief(run_id)}, already used by "
                f"{seen[folded][0]}",
                "sweep.id",
            )
        seen[folded] = (f"sweep point {index}", run_id)
        given = point_mapping(sweep.scenario, point)
        merged = deep_merge(defaults, given)
        try:
            scenario = scenario_from_dict(copy.deepcopy(merged), source)
        except InputError as exc:
            shown = ", ".join(f"{p}={v!r}" for p, v in point.items())
            bad_path = next(
                (
                    p
                    for p in point
                    if exc.field is not None
                    and (exc.field == p or exc.field.startswith(p + "."))
                ),
                None,
            )
            if bad_path is not None:
                bad = f"sweep.parameters.{bad_path}"
                message = (
                    f"value {point[bad_path]!r} (point {index}, run "
                    f"{run_id}): {exc.detail}"
                )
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
        runs.append(
            StudyRun(
                run_id, scenario, merged, given, sweep.description, dict(point)
            )
        )
    return sweep
