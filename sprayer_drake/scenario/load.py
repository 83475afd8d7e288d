"""Loading scenarios: YAML (or a mapping) -> a validated :class:`Scenario`.

A scenario file holds any subset of the fields of
:class:`~sprayer_drake.scenario.config.Scenario`; the rest keep their
defaults. Loading goes through Drake's
:func:`pydrake.common.yaml.yaml_load_typed` (which also reads the
:class:`MultibodyPlantConfig`), after a walk over the YAML that turns
unknown keys and wrong types into a one-line :class:`InputError` naming
file and field.
"""

import dataclasses
import json
import typing
from pathlib import Path
from typing import Any

import yaml
from pydrake.common.yaml import yaml_load_typed

from sprayer_drake.core.errors import InputError, as_number
from sprayer_drake.scenario.config import Scenario
from sprayer_drake.scenario.validate import validate_scenario


def _schema_fields(schema: Any) -> dict[str, Any]:
    """Field name -> type for a dataclass or a pydrake struct."""
    if dataclasses.is_dataclass(schema):
        return {f.name: f.type for f in dataclasses.fields(schema)}
    if hasattr(schema, "__fields__"):
        return {f.name: f.type for f in schema.__fields__}
    raise TypeError(f"not a schema: {schema!r}")


def _is_schema(tp: Any) -> bool:
    return dataclasses.is_dataclass(tp) or hasattr(tp, "__fields__")


def _check_tree(data: Any, schema: Any, where: str, source: str) -> None:
    """Unknown keys and wrong types -> InputError naming the dotted field.

    Numbers are normalised to float in place."""
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping of fields, got {data!r}",
                         source=source, field=where or None)
    known = _schema_fields(schema)
    for key, value in data.items():
        dotted = f"{where}.{key}" if where else str(key)
        if key not in known:
            raise InputError(
                f"unknown field (known: {', '.join(sorted(known))})",
                source=source, field=dotted)
        tp = known[key]
        if _is_schema(tp):
            _check_tree(value, tp, dotted, source)
        elif tp is float:
            number = as_number(value)
            if number is None:
                raise InputError(f"expected a number, got {value!r}",
                                 source=source, field=dotted)
            data[key] = number
        elif tp is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise InputError(f"expected a whole number, got {value!r}",
                                 source=source, field=dotted)
        elif typing.get_origin(tp) is dict:
            if not isinstance(value, dict):
                raise InputError(f"expected a mapping, got {value!r}",
                                 source=source, field=dotted)
            for name, item in value.items():
                number = as_number(item)
                if number is None:
                    raise InputError(f"expected a number, got {item!r}",
                                     source=source, field=f"{dotted}.{name}")
                value[name] = number
        elif tp is bool:
            if not isinstance(value, bool):
                raise InputError(f"expected true or false, got {value!r}",
                                 source=source, field=dotted)
        elif tp is str:
            if not isinstance(value, str):
                raise InputError(f"expected a string, got {value!r}",
                                 source=source, field=dotted)


def scenario_from_dict(data: dict, source: str = "<scenario>") -> Scenario:
    """Build and validate a Scenario from a (partial) mapping."""
    _check_tree(data, Scenario, "", source)
    text = yaml.safe_dump(data) if data else "{}\n"
    scenario = yaml_load_typed(schema=Scenario, data=text, defaults=Scenario())
    validate_scenario(scenario, source)
    return scenario


def load_scenario(path: str | Path | None = None,
                  overrides: dict | None = None) -> Scenario:
    """Load a scenario YAML (or, with no ``path``, the defaults), apply
    ``overrides``, validate; return the :class:`Scenario`.

    Every field is in SI units named in the field (``duration_s`` [s],
    ``speed_m_s`` [m/s], ``plant.time_step`` [s] ...; docs/parameters.md).
    ``overrides`` maps top-level or dotted field names to values, as the CLI
    passes them (``{"duration_s": 30, "plant.time_step": 0.001}``).

    Raises :class:`~sprayer_drake.core.errors.InputError`, one line naming
    the file (``command line`` for an override) and the field, for a missing
    file, invalid YAML, an unknown field, a wrong type or a value out of its
    physical range.
    """
    source = str(path) if path is not None else "<defaults>"
    data: dict = {}
    if path is not None:
        path = Path(path)
        if not path.is_file():
            raise InputError("scenario file does not exist", source=source)
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as exc:
            first = str(exc).splitlines()[0]
            raise InputError(f"not valid YAML ({first})", source=source)
    overrides = overrides or {}
    for dotted, value in overrides.items():
        node = data
        *parents, leaf = dotted.split(".")
        for name in parents:
            node = node.setdefault(name, {})
        node[leaf] = value
    try:
        return scenario_from_dict(data, source)
    except InputError as exc:
        if exc.field in overrides:
            raise InputError(exc.detail, source="command line",
                             field=exc.field) from None
        raise


def scenario_as_dict(scenario: Scenario) -> dict:
    """Plain-data view of a scenario (for metadata and reports)."""
    out = {}
    for f in dataclasses.fields(scenario):
        value = getattr(scenario, f.name)
        if dataclasses.is_dataclass(value):
            value = dataclasses.asdict(value)
        elif hasattr(value, "__fields__"):
            value = {g.name: getattr(value, g.name) for g in value.__fields__}
        out[f.name] = value
    return out


def resolved_scenario(scenario: Scenario) -> dict:
    """The full scenario as JSON data (what run.json records)."""
    return json.loads(json.dumps(scenario_as_dict(scenario), default=str))
