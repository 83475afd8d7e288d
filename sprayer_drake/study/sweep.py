"""Sweeps: many runs of one study generated from parameters to vary.

A study file may hold a ``sweep`` mapping (beside or instead of ``runs``)::

    sweep:
      id: damping                 # run-id prefix (a short folder name)
      design: sobol               # grid | list | sobol | lhs
      scenario: {terrain: single_ramp}   # merged on defaults, every point
      samples: 16                 # sobol: base samples N; lhs: points
      seed: 0                     # sobol / lhs
      parameters:                 # dotted scenario paths
        air_spring.damping_rebound_N_s_m: {min: 8000, max: 32000}
        boom_controller.lift.kp_1_s: {min: 0.5, max: 4, scale: log}

* ``grid``: every combination of the parameters' value lists;
* ``list``: the value lists zipped (all the same length), point i takes
  every parameter's i-th value;
* ``sobol``: SALib's Saltelli/Sobol' sampler (``SALib.sample.sobol``,
  scrambled, first-order and total indices): ``samples * (D + 2)`` points
  for D parameters, ``samples`` a power of two;
* ``lhs``: SALib's Latin hypercube, ``samples`` points.

A grid/list parameter is a list of values or ``{start, stop, num, scale}``
(``scale: linear`` or ``log``); a sobol/lhs parameter is
``{min, max, scale}``. Sampled values of whole-number fields are rounded.

Each distinct point is one ordinary run: its scenario is ``defaults``, then
``sweep.scenario``, then the point's values, validated like any run's; its
id is ``<id>_<readable values>_<hash>`` (at most 64 characters), the hash a
stable digest of the values, so the same point always gets the same id
(and ``--resume`` keeps it). Points that coincide share one run.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import itertools
import json
import math
import re
import typing
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sprayer_drake.core.errors import (
    InputError,
    as_number,
    brief,
    optional_string,
    require_mapping,
    type_name,
)
from sprayer_drake.core.schema import is_model_choice
from sprayer_drake.scenario.config import Scenario
from sprayer_drake.scenario.migrate import moved_path

SWEEP_KEYS = (
    "id",
    "description",
    "design",
    "scenario",
    "parameters",
    "samples",
    "seed",
)
DESIGNS = ("grid", "list", "sobol", "lhs")
SAMPLED = ("sobol", "lhs")
RANGE_KEYS = ("start", "stop", "num", "scale")
BOUND_KEYS = ("min", "max", "scale")
SCALES = ("linear", "log")
MAX_RUNS = 5000
"""A sweep of more runs than this is refused (a typo, most likely)."""
PREFIX_MAX = 24
HASH_CHARS = 8


@dataclass
class Sweep:
    """A validated sweep: its design and its points in design order."""

    prefix: str
    design: str
    parameters: list[str]
    """The dotted scenario paths, in the order given."""
    points: list[dict]
    """One mapping path -> value per design point (design order, which
    the Sobol analysis needs)."""
    ids: list[str]
    """The run id of each point (coinciding points share one)."""
    scenario: dict = field(default_factory=dict)
    description: str = ""
    samples: int | None = None
    seed: int | None = None
    bounds: dict = field(default_factory=dict)
    """path -> [min, max] (sampled designs)."""
    scale: dict = field(default_factory=dict)
    """path -> 'linear' | 'log'."""

    def to_dict(self) -> dict:
        return {
            "id": self.prefix,
            "design": self.design,
            "description": self.description,
            "parameters": self.parameters,
            "scenario": self.scenario,
            "samples": self.samples,
            "seed": self.seed,
            "bounds": self.bounds,
            "scale": self.scale,
            "points": [
                {"id": i, "values": v} for i, v in zip(self.ids, self.points)
            ],
        }


# --------------------------------------------------------------------------
# Scenario paths
# --------------------------------------------------------------------------


def _fields(schema: Any) -> dict[str, Any]:
    if dataclasses.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {
            f.name: hints.get(f.name, f.type)
            for f in dataclasses.fields(schema)
        }
    if hasattr(schema, "__fields__"):
        return {f.name: f.type for f in schema.__fields__}
    return {}


def _is_schema(tp: Any) -> bool:
    return dataclasses.is_dataclass(tp) or hasattr(tp, "__fields__")


def field_type(path: str) -> Any:
    """The type of the scenario field at dotted ``path``; InputError (field
    = ``path``) naming the known fields if there is none. A path of an
    earlier release is checked at its new place (:mod:`sprayer_drake.
    scenario.migrate`; the run's scenario moves it when it loads); a
    model-chosen block (``tire``) has the fields of its default model."""
    schema: Any = Scenario
    default: Any = Scenario()
    parts = moved_path(path).split(".")
    for i, part in enumerate(parts):
        known = _fields(schema)
        if part not in known:
            where = ".".join(parts[:i]) or "the scenario"
            raise InputError(
                f"not a scenario field ({where} has: "
                f"{', '.join(sorted(known))})",
                field=path,
            )
        tp = known[part]
        if is_model_choice(tp):
            tp = type(getattr(default, part))
        last = i == len(parts) - 1
        if typing.get_origin(tp) is dict:  # e.g. sensors.positions_y_m.X
            if i == len(parts) - 2:
                return float
            if last:
                raise InputError(
                    f"is a mapping: vary one of its entries ({path}.NAME)",
                    field=path,
                )
            raise InputError("not a scenario field", field=path)
        if last:
            if _is_schema(tp):
                raise InputError(
                    "is a group of fields, not one field (e.g. "
                    f"{path}.{sorted(_fields(tp))[0]})",
                    field=path,
                )
            return tp
        if not _is_schema(tp):
            raise InputError(
                f"not a scenario field ({'.'.join(parts[: i + 1])}"
                " has no sub-fields)",
                field=path,
            )
        schema = tp
        default = getattr(default, part, None)
    raise InputError("not a scenario field", field=path)


def deep_merge(base: dict, override: dict) -> dict:
    """``override`` on top of ``base``; nested mappings merge key by key."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def set_path(data: dict, path: str, value: Any) -> None:
    node = data
    *parents, leaf = path.split(".")
    for name in parents:
        child = node.get(name)
        if not isinstance(child, dict):
            child = node[name] = {}
        node = child
    node[leaf] = value


# --------------------------------------------------------------------------
# Values and ids
# --------------------------------------------------------------------------


def _plain(value: Any) -> Any:
    """JSON-stable form of a value (numpy scalars, -0.0)."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and value == 0.0:
        return 0.0
    return value


def _short_value(value: Any) -> str:
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, float):
        text = (
            f"{value:.4g}".replace("e+0", "e")
            .replace("e+", "e")
            .replace("e-0", "e-")
        )
    else:
        text = str(value)
    return text


def _short_name(path: str) -> str:
    leaf = path.split(".")[-1]
    # drop the unit suffix after the first unit-like token: kp_1_s -> kp
    words = leaf.split("_")
    keep = []
    for w in words:
        if keep and (
            w
            in ("N", "m", "s", "Pa", "W", "m2", "m3", "rad", "1", "deg", "mm")
            or w.isdigit()
        ):
            break
        keep.append(w)
    if len("_".join(keep)) > 12:  # cab_acceleration_weight
        keep = [w[:4] for w in keep]  # -> cab_acce_weig
    return "_".join(keep)[:16]


def point_id(prefix: str, paths: list[str], values: dict) -> str:
    """``<prefix>_<name>-<value>..._<hash8>``: a safe folder name of at most
    64 characters; the hash is a digest of the values by path, so the same
    point always gets the same id."""
    canonical = json.dumps(
        {p: values[p] for p in sorted(values)},
        sort_keys=True,
        separators=(",", ":"),
    )
    digest = hashlib.sha256(canonical.encode()).hexdigest()[:HASH_CHARS]
    readable = "_".join(
        f"{_short_name(p)}-{_short_value(values[p])}" for p in paths
    )
    readable = re.sub(r"[^A-Za-z0-9.-]+", "_", readable)
    room = 64 - len(prefix) - len(digest) - 2
    readable = readable[: max(room, 0)].rstrip("_.-")
    return "_".join(part for part in (prefix, readable, digest) if part)


# --------------------------------------------------------------------------
# Parsing
# --------------------------------------------------------------------------


def _convert(value: Any, tp: Any, fail, where: str) -> Any:
    """A sweep value for a field of type ``tp`` (as the scenario reads it)."""
    if tp is float:
        number = as_number(value)
        if number is None or not math.isfinite(number):
            fail(f"expected a finite number, got {brief(value)}", where)
        return number
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            fail(f"expected a whole number, got {brief(value)}", where)
        return value
    if tp is bool:
        if not isinstance(value, bool):
            fail(f"expected true or false, got {brief(value)}", where)
        return value
    if tp is str:
        if not isinstance(value, str):
            fail(
                f"expected a string, got {type_name(value)} {brief(value)}",
                where,
            )
        return value
    fail(
        f"a field of type {getattr(tp, '__name__', tp)} cannot be swept", where
    )


def _scale(spec: dict, fail, where: str) -> str:
    scale = spec.get("scale", "linear")
    if scale not in SCALES:
        fail(
            f"must be one of {', '.join(SCALES)}, got {brief(scale)}",
            f"{where}.scale",
        )
    return scale


def _values(spec: Any, tp: Any, fail, where: str) -> list:
    """The value list of a grid/list parameter."""
    if isinstance(spec, dict):
        for key in spec:
            if key not in RANGE_KEYS:
                fail(
                    f"unknown field (a grid/list parameter is a list of "
                    f"values or {{{', '.join(RANGE_KEYS)}}})",
                    f"{where}.{key}",
                )
        for key in ("start", "stop", "num"):
            if key not in spec:
                fail("missing", f"{where}.{key}")
        if tp not in (float, int):
            fail("a range needs a numeric field; give a list of values", where)
        start, stop = as_number(spec["start"]), as_number(spec["stop"])
        for key, v in (("start", start), ("stop", stop)):
            if v is None or not math.isfinite(v):
                fail(
                    f"expected a finite number, got {brief(spec[key])}",
                    f"{where}.{key}",
                )
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int):
            fail(f"expected a whole number, got {brief(num)}", f"{where}.num")
        if num < 1:
            fail(f"empty range: must be >= 1, got {num}", f"{where}.num")
        scale = _scale(spec, fail, where)
        if scale == "log":
            if start <= 0 or stop <= 0:
                fail("a log range needs start and stop > 0", where)
            values = np.geomspace(start, stop, num)
        else:
            values = np.linspace(start, stop, num)
        out = [float(v) for v in values]
        if tp is int:
            out = sorted({int(round(v)) for v in out})
        return out
    if not isinstance(spec, list):
        fail(
            f"expected a list of values or {{start, stop, num}}, got "
            f"{type_name(spec)}",
            where,
        )
    if not spec:
        fail("is empty (give at least one value)", where)
    return [_convert(v, tp, fail, f"{where}[{i}]") for i, v in enumerate(spec)]


def _bounds(spec: Any, tp: Any, fail, where: str) -> tuple[float, float, str]:
    if tp not in (float, int):
        fail(
            f"a sampled design needs a numeric field; this one is "
            f"{getattr(tp, '__name__', tp)} (use design: grid or list)",
            where,
        )
    require_mapping(
        spec, BOUND_KEYS, fail, where, "{min, max} for a sampled design"
    )
    bounds = []
    for key in ("min", "max"):
        if key not in spec:
            fail("missing", f"{where}.{key}")
        v = as_number(spec[key])
        if v is None or not math.isfinite(v):
            fail(
                f"expected a finite number, got {brief(spec[key])}",
                f"{where}.{key}",
            )
        bounds.append(v)
    lo, hi = bounds
    if not lo < hi:
        fail(f"empty range: min ({lo:g}) must be < max ({hi:g})", where)
    scale = _scale(spec, fail, where)
    if scale == "log" and lo <= 0:
        fail("a log scale needs min > 0", where)
    return lo, hi, scale


def _whole(value: Any, name: str, fail, where: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        fail(f"expected a whole number, got {brief(value)}", where)
    if value < minimum:
        fail(f"must be >= {minimum}, got {value}", where)
    return value


def _sample(
    design: str,
    paths: list[str],
    bounds: dict,
    scale: dict,
    samples: int,
    seed: int,
) -> np.ndarray:
    """Design matrix (rows = points) in the parameters' own units."""
    unit_bounds = []
    for p in paths:
        lo, hi = bounds[p]
        unit_bounds.append(
            [math.log10(lo), math.log10(hi)] if scale[p] == "log" else [lo, hi]
        )
    problem = {
        "num_vars": len(paths),
        "names": list(paths),
        "bounds": unit_bounds,
    }
    if design == "sobol":
        from SALib.sample import sobol as sobol_sample

        x = sobol_sample.sample(
            problem, samples, calc_second_order=False, scramble=True, seed=seed
        )
    else:
        from SALib.sample import latin

        x = latin.sample(problem, samples, seed=seed)
    x = np.asarray(x, dtype=float)
    for j, p in enumerate(paths):
        if scale[p] == "log":
            x[:, j] = 10.0 ** x[:, j]
    return x


def parse_sweep(data: Any, fail, where: str = "sweep") -> Sweep:
    """Validate a ``sweep`` mapping and generate its points (no scenario
    validation yet: see :func:`sprayer_drake.study.study_from_dict`).
    ``fail(message, field)`` raises the InputError."""
    require_mapping(
        data,
        SWEEP_KEYS,
        fail,
        where,
        f"a mapping with keys {', '.join(SWEEP_KEYS)}",
    )
    prefix = data.get("id", "sweep")
    if not isinstance(prefix, str) or not re.match(
        rf"^[A-Za-z0-9][A-Za-z0-9._-]{{0,{PREFIX_MAX - 1}}}$", prefix
    ):
        fail(
            f"{prefix!r} is not a short folder-name prefix (letters, "
            f"digits, '.', '_', '-'; at most {PREFIX_MAX} characters)",
            f"{where}.id",
        )
    description = optional_string(
        data, "description", fail, f"{where}.description"
    )
    design = data.get("design")
    if design is None:
        fail(f"missing (one of {', '.join(DESIGNS)})", f"{where}.design")
    if design not in DESIGNS:
        fail(
            f"must be one of {', '.join(DESIGNS)}, got {brief(design)}",
            f"{where}.design",
        )
    scenario = data.get("scenario") or {}
    if not isinstance(scenario, dict):
        fail(
            f"expected a mapping of scenario fields, got "
            f"{type_name(scenario)}",
            f"{where}.scenario",
        )
    params = data.get("parameters")
    if params is None:
        fail(
            "missing (a mapping of dotted scenario paths to values)",
            f"{where}.parameters",
        )
    if not isinstance(params, dict):
        fail(
            f"expected a mapping of dotted scenario paths, got "
            f"{type_name(params)}",
            f"{where}.parameters",
        )
    if not params:
        fail(
            "is empty (name at least one scenario field to vary)",
            f"{where}.parameters",
        )

    sampled = design in SAMPLED
    samples = data.get("samples")
    seed = data.get("seed")
    if sampled:
        if samples is None:
            fail(
                f"missing (design {design} needs a sample count)",
                f"{where}.samples",
            )
        samples = _whole(samples, "samples", fail, f"{where}.samples", 1)
        if design == "sobol" and samples & (samples - 1):
            fail(
                f"must be a power of two for a Sobol' design (its balance "
                f"properties), got {samples}",
                f"{where}.samples",
            )
        seed = _whole(
            0 if seed is None else seed, "seed", fail, f"{where}.seed", 0
        )
    else:
        for key, value in (("samples", samples), ("seed", seed)):
            if value is not None:
                fail(
                    f"only for the sampled designs ({', '.join(SAMPLED)})",
                    f"{where}.{key}",
                )

    paths: list[str] = []
    types: dict[str, Any] = {}
    values: dict[str, list] = {}
    bounds: dict[str, list[float]] = {}
    scale: dict[str, str] = {}
    for path, spec in params.items():
        pwhere = f"{where}.parameters.{path}"
        if not isinstance(path, str) or not path:
            fail(
                f"expected a dotted scenario path, got {brief(path)}",
                f"{where}.parameters",
            )
        try:
            tp = field_type(path)
        except InputError as exc:
            fail(exc.detail, pwhere)
        for other in paths:
            if path.startswith(other + ".") or other.startswith(path + "."):
                fail(f"overlaps {other}", pwhere)
        paths.append(path)
        types[path] = tp
        if sampled:
            lo, hi, sc = _bounds(spec, tp, fail, pwhere)
            bounds[path], scale[path] = [lo, hi], sc
        else:
            values[path] = _values(spec, tp, fail, pwhere)
            if isinstance(spec, dict):
                scale[path] = spec.get("scale", "linear")

    points: list[dict] = []
    if design == "grid":
        count = math.prod(len(values[p]) for p in paths)
        if count > MAX_RUNS:
            fail(
                f"the grid has {count} points (more than {MAX_RUNS})",
                f"{where}.parameters",
            )
        for combo in itertools.product(*(values[p] for p in paths)):
            points.append(dict(zip(paths, combo)))
    elif design == "list":
        lengths = {p: len(values[p]) for p in paths}
        if len(set(lengths.values())) > 1:
            fail(
                "design list zips the value lists, which must be equally "
                "long; got "
                + ", ".join(f"{p}: {n}" for p, n in lengths.items()),
                f"{where}.parameters",
            )
        for i in range(lengths[paths[0]]):
            points.append({p: values[p][i] for p in paths})
    else:
        count = samples * (len(paths) + 2) if design == "sobol" else samples
        if count > MAX_RUNS:
            fail(
                f"the design has {count} points (more than {MAX_RUNS})",
                f"{where}.samples",
            )
        x = _sample(design, paths, bounds, scale, samples, seed)
        for row in x:
            point = {}
            for p, v in zip(paths, row):
                point[p] = int(round(v)) if types[p] is int else float(v)
            points.append(point)
    points = [{p: _plain(v) for p, v in point.items()} for point in points]
    ids = [point_id(prefix, paths, point) for point in points]
    return Sweep(
        prefix=prefix,
        design=design,
        parameters=paths,
        points=points,
        ids=ids,
        scenario=copy.deepcopy(scenario),
        description=description.strip(),
        samples=samples if sampled else None,
        seed=seed if sampled else None,
        bounds=bounds,
        scale=scale,
    )


def point_mapping(scenario: dict, point: dict) -> dict:
    """The sweep's scenario mapping with a point's values set."""
    out = copy.deepcopy(scenario)
    for path, value in point.items():
        set_path(out, path, value)
    return out
