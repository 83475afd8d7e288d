"""A calibration file: which scenario or terrain fields to identify, within
which bounds, against which targets.

::

    name: calibrate_aggressive_paper
    description: ...
    scenario:                      # the base scenario (any Scenario fields)
      suspension: baseline
      terrain: aggressive
      duration_s: 35
    parameters:                    # dotted scenario paths
      aggressive_terrain.first_terrace.crest_height_m:
        {min: 0.3, max: 1.2, nominal: 0.5}
      hard_stop.stiffness_N_m: {min: 1.0e6, max: 1.0e7, scale: log}
    targets:
      metrics:                     # metric name: value and tolerance
        max_tire_load_N: {value: 81029, tolerance: 4051}
      series:                      # optional: measured time series
        file: measured.csv         # CSV or Parquet with time_s, relative
        channels: {stroke_FR_mm: fr_stroke}   #   to this file
        weight: 1.0
    constraints:                   # optional: metric bounds a candidate
      extension_stop_episodes_FR: {min: 2, max: 2}   # must meet
    fidelity:                      # optional: screen on a fast tire
      screen: radial_spring        #   template, then run the best
      confirm: 5                   #   `confirm` again on the base's tire
    regularisation: 0.01           # pull toward the nominal values
    optimizer: {sampler: tpe, trials: 48, batch: 2, seed: 0}
    sensitivity: {step: 0.05, refine: 2}   # central differences at the
                                   # optimum; Levenberg-Marquardt polish

The objective of an evaluation (smaller is better)::

    J = sum_metrics ((value - target) / tolerance)^2
        + weight * sum_channels mean((run - measured)^2) / var(measured)
        + regularisation * sum_parameters ((p - nominal) / (max - min))^2

with a metric the run does not produce counted as
:data:`MISSING_RESIDUAL` tolerances off, and a failed run as
:data:`FAILED_OBJECTIVE` (recorded, never dropped). A log-scale parameter's
distance is measured in log space.

A constraint is a statement a candidate must meet, not a number to come
near (an integer count such as the stop episodes is one: as a residual it
makes the objective a staircase). An evaluation that breaks one is
*infeasible*: its objective is J + :data:`INFEASIBLE_PENALTY` (1 + the sum
of the distances outside the bounds, in the metric's units), so every
feasible evaluation ranks before every infeasible one, and the sampler
still sees which infeasible ones were nearer.

With ``fidelity``, every search trial, polish step and probe runs with the
regular tires on the ``screen`` template (``tire: {model: <screen>}``);
then the ``confirm`` best distinct feasible evaluations run again on the
base scenario's own tire (by default the hydroelastic reference), and the
calibration's best is the best *confirmed* one. The run cache keys on the
resolved scenario, so on the tire template too.

:func:`load_calibration` checks everything (every parameter path and
bound, every target's metric name, the measured file and its columns)
before anything runs or is written; a fault is a one-line
:class:`InputError` naming the file and the field.
"""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sprayer_drake.analysis.metrics import metric_names
from sprayer_drake.core.errors import (
    InputError,
    as_number,
    brief,
    optional_string,
    require_mapping,
    type_name,
)
from sprayer_drake.core.paths import file_or_shipped
from sprayer_drake.core.yaml_io import read_yaml_file
from sprayer_drake.machine.tires import TIRE_TEMPLATES
from sprayer_drake.scenario.load import scenario_from_dict
from sprayer_drake.scenario.terrain import (
    check_terrain_covers,
    scenario_terrain,
)
from sprayer_drake.study.spec import RUN_ID_PATTERN
from sprayer_drake.study.sweep import field_type, set_path
from sprayer_drake.study.validation import read_reference

CALIBRATION_KEYS = (
    "name",
    "description",
    "scenario",
    "parameters",
    "targets",
    "regularisation",
    "optimizer",
    "sensitivity",
    "max_run_wall_s",
    "constraints",
    "fidelity",
)
PARAMETER_KEYS = ("min", "max", "nominal", "scale")
TARGET_KEYS = ("metrics", "series")
METRIC_TARGET_KEYS = ("value", "tolerance")
SERIES_KEYS = ("file", "channels", "weight")
OPTIMIZER_KEYS = ("sampler", "trials", "batch", "seed", "startup_trials")
SAMPLERS = ("tpe", "cmaes")
SENSITIVITY_KEYS = ("step", "refine")
CONSTRAINT_KEYS = ("min", "max")
FIDELITY_KEYS = ("screen", "confirm")
INFEASIBLE_PENALTY = 1.0e3
"""Added to the objective of an evaluation that breaks a constraint,
times (1 + its distance outside the bounds): above any feasible run's J,
below a failed run's."""
MISSING_RESIDUAL = 10.0
"""A target metric the run does not produce counts as this many
tolerances off (e.g. a third hard-stop episode that never happens)."""
FAILED_OBJECTIVE = 1.0e6
"""The objective of a failed evaluation: far above any run's."""


@dataclass(frozen=True)
class Parameter:
    """One identified field."""

    path: str
    lo: float
    hi: float
    nominal: float
    log: bool = False
    integer: bool = False

    def unit(self, value: float) -> float:
        """``value`` mapped onto [0, 1] across the bounds (log: in log)."""
        if self.log:
            return (math.log(value) - math.log(self.lo)) / (
                math.log(self.hi) - math.log(self.lo)
            )
        return (value - self.lo) / (self.hi - self.lo)

    def value(self, unit: float) -> float:
        """The value at ``unit`` in [0, 1] across the bounds."""
        if self.log:
            return math.exp(
                math.log(self.lo)
                + unit * (math.log(self.hi) - math.log(self.lo))
            )
        return self.lo + unit * (self.hi - self.lo)


@dataclass(frozen=True)
class MetricTarget:
    name: str
    value: float
    tolerance: float


@dataclass(frozen=True)
class Constraint:
    """A metric a candidate must keep within [lo, hi] (either may be
    open: -inf / inf)."""

    name: str
    lo: float
    hi: float

    def violation(self, value) -> float:
        """How far ``value`` lies outside the bounds (0: within; a metric
        the run did not produce: 1)."""
        if value is None or not math.isfinite(float(value)):
            return 1.0
        value = float(value)
        return max(self.lo - value, value - self.hi, 0.0)


@dataclass(frozen=True)
class Fidelity:
    """Screen on a fast tire template, confirm the best on the base's."""

    screen: str
    """The tire template every screened evaluation runs on."""
    confirm: int
    """How many of the best distinct feasible evaluations run again on
    the base scenario's tire."""


@dataclass
class SeriesTarget:
    path: Path
    channels: list[tuple[str, str]]
    weight: float
    reference: pd.DataFrame = field(repr=False, default=None)


@dataclass
class Calibration:
    """A validated calibration file."""

    name: str
    source: str
    base: dict
    """The base scenario mapping."""
    parameters: list[Parameter]
    metric_targets: list[MetricTarget]
    series: SeriesTarget | None = None
    description: str = ""
    regularisation: float = 0.0
    sampler: str = "tpe"
    trials: int = 48
    batch: int = 2
    seed: int = 0
    startup_trials: int = 8
    sensitivity_step: float = 0.05
    """Central-difference step [share of each parameter's range]."""
    max_run_wall_s: float | None = None
    """Wall-time budget of each evaluation [s]: one past it fails (and is
    penalised)."""
    refine_iterations: int = 2
    """Levenberg-Marquardt polish steps after the search (0: none; the
    sensitivities at the best point are computed either way)."""
    constraints: list[Constraint] = field(default_factory=list)
    fidelity: Fidelity | None = None

    @property
    def reference_tire(self) -> str:
        """The tire template of the base scenario (what a confirmation,
        and every evaluation without ``fidelity``, runs on)."""
        tire = self.base.get("tire")
        if isinstance(tire, dict) and "model" in tire:
            return str(tire["model"])
        return "hydroelastic"

    def tier(self, confirm: bool = False) -> str:
        """The tire template an evaluation runs on: the screen's, unless
        ``confirm`` or the calibration has no ``fidelity``."""
        if self.fidelity is None or confirm:
            return self.reference_tire
        return self.fidelity.screen

    def scenario_mapping(
        self, values: dict[str, float], confirm: bool = False
    ) -> dict:
        """The base scenario with ``values`` (path -> value) set, its
        regular tires on :meth:`tier`."""
        data = copy.deepcopy(self.base)
        for p in self.parameters:
            value = values[p.path]
            set_path(
                data, p.path, int(round(value)) if p.integer else float(value)
            )
        if self.fidelity is not None and not confirm:
            data["tire"] = {"model": self.fidelity.screen}
        return data

    @property
    def nominal(self) -> dict[str, float]:
        return {p.path: p.nominal for p in self.parameters}


def calibration_path(name_or_path: str | Path) -> Path:
    """A calibration file's path, or a shipped calibration's name (a
    ``studies/calibrate_<what>.yaml`` file, e.g.
    ``calibrate_aggressive_paper``)."""
    return file_or_shipped("studies", name_or_path)


def load_calibration(path: str | Path) -> Calibration:
    """Read and check a calibration file (see the module docstring)."""
    source = str(path)
    path = calibration_path(path)
    data = read_yaml_file(path, source, what="calibration")
    return calibration_from_dict(data, source, path.parent)


def _number(
    value: Any,
    fail,
    where: str,
    positive: bool = False,
    minimum: float | None = None,
) -> float:
    number = as_number(value)
    if number is None or not math.isfinite(number):
        fail(f"expected a finite number, got {brief(value)}", where)
    if positive and not number > 0:
        fail(f"must be > 0, got {number:g}", where)
    if minimum is not None and number < minimum:
        fail(f"must be >= {minimum:g}, got {number:g}", where)
    return number


def _whole(value: Any, fail, where: str, minimum: int) -> int:
    if (
        isinstance(value, bool)
        or not isinstance(value, int)
        or value < minimum
    ):
        fail(
            f"expected a whole number >= {minimum}, got {brief(value)}", where
        )
    return value


def _parameters(data: Any, fail) -> list[Parameter]:
    if not isinstance(data, dict) or not data:
        fail(
            "expected a mapping of dotted scenario fields -> {min, max, "
            f"nominal, scale}}, got {type_name(data)}",
            "parameters",
        )
    out = []
    for path, spec in data.items():
        where = f"parameters.{path}"
        try:
            tp = field_type(str(path))
        except InputError as exc:
            fail(exc.detail, where)
        if tp not in (float, int):
            fail(
                f"a calibration parameter must be a number; this field is "
                f"{getattr(tp, '__name__', tp)}",
                where,
            )
        require_mapping(
            spec, PARAMETER_KEYS, fail, where, "{min, max, nominal, scale}"
        )
        for key in ("min", "max"):
            if key not in spec:
                fail("missing", f"{where}.{key}")
        lo = _number(spec["min"], fail, f"{where}.min")
        hi = _number(spec["max"], fail, f"{where}.max")
        if not lo < hi:
            fail(f"empty bounds: min ({lo:g}) must be < max ({hi:g})", where)
        scale = spec.get("scale", "linear")
        if scale not in ("linear", "log"):
            fail(
                f"must be linear or log, got {brief(scale)}", f"{where}.scale"
            )
        if scale == "log" and lo <= 0:
            fail("a log scale needs min > 0", where)
        nominal = _number(
            spec.get(
                "nominal",
                0.5 * (lo + hi) if scale == "linear" else math.sqrt(lo * hi),
            ),
            fail,
            f"{where}.nominal",
        )
        if not lo <= nominal <= hi:
            fail(
                f"must lie within [{lo:g}, {hi:g}], got {nominal:g}",
                f"{where}.nominal",
            )
        out.append(
            Parameter(str(path), lo, hi, nominal, scale == "log", tp is int)
        )
    return out


def _metric_targets(data: Any, fail) -> list[MetricTarget]:
    if data is None:
        return []
    if not isinstance(data, dict):
        fail(
            f"expected a mapping of metric name -> {{value, tolerance}}, "
            f"got {type_name(data)}",
            "targets.metrics",
        )
    known = metric_names()
    out = []
    for name, spec in data.items():
        where = f"targets.metrics.{name}"
        if not known(str(name)):
            fail("names no metric (see docs/schema.md, 'Metrics')", where)
        require_mapping(
            spec, METRIC_TARGET_KEYS, fail, where, "{value, tolerance}"
        )
        for key in METRIC_TARGET_KEYS:
            if key not in spec:
                fail("missing", f"{where}.{key}")
        out.append(
            MetricTarget(
                str(name),
                _number(spec["value"], fail, f"{where}.value"),
                _number(
                    spec["tolerance"],
                    fail,
                    f"{where}.tolerance",
                    positive=True,
                ),
            )
        )
    return out


def _constraints(data: Any, fail) -> list[Constraint]:
    if data is None:
        return []
    if not isinstance(data, dict):
        fail(
            f"expected a mapping of metric name -> {{min, max}}, got "
            f"{type_name(data)}",
            "constraints",
        )
    known = metric_names()
    out = []
    for name, spec in data.items():
        where = f"constraints.{name}"
        if not known(str(name)):
            fail("names no metric (see docs/schema.md, 'Metrics')", where)
        require_mapping(spec, CONSTRAINT_KEYS, fail, where, "{min, max}")
        if not spec:
            fail("give min, max or both", where)
        lo = (
            _number(spec["min"], fail, f"{where}.min")
            if "min" in spec
            else -math.inf
        )
        hi = (
            _number(spec["max"], fail, f"{where}.max")
            if "max" in spec
            else math.inf
        )
        if lo > hi:
            fail(f"empty bounds: min ({lo:g}) is above max ({hi:g})", where)
        out.append(Constraint(str(name), lo, hi))
    return out


def _fidelity(data: Any, fail) -> Fidelity | None:
    if data is None:
        return None
    require_mapping(data, FIDELITY_KEYS, fail, "fidelity", "{screen, confirm}")
    screen = data.get("screen")
    if screen not in TIRE_TEMPLATES:
        fail(
            f"expected a tire template ({', '.join(TIRE_TEMPLATES)}), got "
            f"{brief(screen)}",
            "fidelity.screen",
        )
    confirm = _whole(data.get("confirm", 5), fail, "fidelity.confirm", 1)
    return Fidelity(str(screen), confirm)


def _series(data: Any, folder: Path, fail) -> SeriesTarget | None:
    if data is None:
        return None
    where = "targets.series"
    require_mapping(data, SERIES_KEYS, fail, where, "{file, channels, weight}")
    if "file" not in data:
        fail("missing", f"{where}.file")
    if not isinstance(data["file"], str):
        fail(
            f"expected a file name, got {type_name(data['file'])}",
            f"{where}.file",
        )
    path = (folder / data["file"]).resolve()
    channels = data.get("channels")
    if not isinstance(channels, dict) or not channels:
        fail(
            "expected a mapping of RunLog column -> file column",
            f"{where}.channels",
        )
    try:
        reference = read_reference(path)
    except InputError as exc:
        fail(f"{exc.detail} ({path})", f"{where}.file")
    pairs = []
    for column, ref_column in channels.items():
        if not isinstance(ref_column, str):
            fail(
                f"expected a column name, got {type_name(ref_column)}",
                f"{where}.channels.{column}",
            )
        if ref_column not in reference.columns:
            fail(
                f"{path.name} has no column {ref_column!r} (columns: "
                f"{', '.join(map(str, reference.columns))})",
                f"{where}.channels.{column}",
            )
        values = pd.to_numeric(reference[ref_column], errors="coerce")
        if not np.all(np.isfinite(values.to_numpy(float))):
            fail(
                f"column {ref_column!r} of {path.name} holds values that "
                "are not finite numbers",
                f"{where}.channels.{column}",
            )
        pairs.append((str(column), ref_column))
    weight = _number(
        data.get("weight", 1.0), fail, f"{where}.weight", positive=True
    )
    return SeriesTarget(path, pairs, weight, reference)


def calibration_from_dict(
    data: Any, source: str = "<calibration>", folder: Path = Path(".")
) -> Calibration:
    """Check a calibration mapping (as read from YAML)."""

    def fail(message: str, where: str | None = None):
        raise InputError(message, source=source, field=where)

    require_mapping(
        data,
        CALIBRATION_KEYS,
        fail,
        None,
        f"a mapping with keys {', '.join(CALIBRATION_KEYS)}",
    )
    name = data.get("name")
    if not isinstance(name, str) or not RUN_ID_PATTERN.match(name):
        fail(
            f"expected a name made of letters, digits, '.', '_', '-', got "
            f"{brief(name)}",
            "name",
        )
    description = optional_string(data, "description", fail, "description")
    base = data.get("scenario") or {}
    if not isinstance(base, dict):
        fail(
            f"expected a mapping of scenario fields, got {type_name(base)}",
            "scenario",
        )
    parameters = _parameters(data.get("parameters"), fail)
    targets = data.get("targets")
    require_mapping(
        targets,
        TARGET_KEYS,
        fail,
        "targets",
        "a mapping with metrics and/or series",
    )
    metric_targets = _metric_targets(targets.get("metrics"), fail)
    series = _series(targets.get("series"), folder, fail)
    if not metric_targets and series is None:
        fail("name at least one metric or a series", "targets")
    regularisation = _number(
        data.get("regularisation", 0.0), fail, "regularisation", minimum=0.0
    )
    optimizer = data.get("optimizer") or {}
    require_mapping(
        optimizer,
        OPTIMIZER_KEYS,
        fail,
        "optimizer",
        "{sampler, trials, batch, seed, startup_trials}",
    )
    sampler = optimizer.get("sampler", "tpe")
    if sampler not in SAMPLERS:
        fail(
            f"must be one of {', '.join(SAMPLERS)}, got {brief(sampler)}",
            "optimizer.sampler",
        )
    trials = _whole(optimizer.get("trials", 48), fail, "optimizer.trials", 1)
    batch = _whole(optimizer.get("batch", 2), fail, "optimizer.batch", 1)
    seed = _whole(optimizer.get("seed", 0), fail, "optimizer.seed", 0)
    startup = _whole(
        optimizer.get("startup_trials", min(8, trials)),
        fail,
        "optimizer.startup_trials",
        1,
    )
    sensitivity = data.get("sensitivity") or {}
    require_mapping(
        sensitivity, SENSITIVITY_KEYS, fail, "sensitivity", "{step, refine}"
    )
    step = _number(
        sensitivity.get("step", 0.05), fail, "sensitivity.step", positive=True
    )
    if step > 0.25:
        fail(
            f"must be <= 0.25 (a share of each parameter's range), got "
            f"{step:g}",
            "sensitivity.step",
        )
    refine = _whole(
        sensitivity.get("refine", 2), fail, "sensitivity.refine", 0
    )
    budget = data.get("max_run_wall_s")
    if budget is not None:
        budget = _number(budget, fail, "max_run_wall_s", positive=True)
    constraints = _constraints(data.get("constraints"), fail)
    fidelity = _fidelity(data.get("fidelity"), fail)
    calibration = Calibration(
        name=name,
        source=source,
        base=base,
        parameters=parameters,
        metric_targets=metric_targets,
        series=series,
        description=description,
        regularisation=regularisation,
        sampler=sampler,
        trials=trials,
        batch=batch,
        seed=seed,
        startup_trials=startup,
        sensitivity_step=step,
        refine_iterations=refine,
        max_run_wall_s=budget,
        constraints=constraints,
        fidelity=fidelity,
    )
    if fidelity is not None and fidelity.screen == calibration.reference_tire:
        fail(
            f"screens on {fidelity.screen}, the tire the base scenario "
            "confirms on: choose a faster template, or drop fidelity",
            "fidelity.screen",
        )
    # the scenario at the nominal values and at both corners of the bounds
    # must be valid: a fault now, not after an hour of evaluations
    for (label, values), confirm in itertools.product(
        (
            ("nominal", calibration.nominal),
            ("min", {p.path: p.lo for p in parameters}),
            ("max", {p.path: p.hi for p in parameters}),
        ),
        (False, True) if fidelity is not None else (False,),
    ):
        try:
            scenario = scenario_from_dict(
                calibration.scenario_mapping(values, confirm), source
            )
            check_terrain_covers(scenario, scenario_terrain(scenario))
        except InputError as exc:
            where = exc.field or "scenario"
            where = (
                f"parameters.{where}"
                if any(p.path == exc.field for p in parameters)
                else f"scenario.{where}"
            )
            fail(f"{exc.detail} (at the parameters' {label} values)", where)
    return calibration
