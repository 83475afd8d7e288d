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
from pathlib import Path

from sprayer_drake.core.errors import InputError, type_name
from sprayer_drake.core.schema import load_typed
from sprayer_drake.core.yaml_io import read_yaml_file
from sprayer_drake.scenario.config import Scenario
from sprayer_drake.scenario.migrate import migrate_scenario
from sprayer_drake.scenario.validate import validate_scenario


def scenario_from_dict(data: dict, source: str = "<scenario>") -> Scenario:
    """Build and validate a Scenario from a (partial) mapping (keys of an
    earlier release moved to their places first, :mod:`.migrate`)."""
    data = migrate_scenario(data, source)
    scenario = load_typed(Scenario, data, source, Scenario())
    validate_scenario(scenario, source)
    return scenario


def load_scenario(
    path: str | Path | None = None, overrides: dict | None = None
) -> Scenario:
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
        data = read_yaml_file(Path(path), source, what="scenario")
        if data is None:
            data = {}
        if (
            isinstance(data, dict)
            and "runs" in data
            or isinstance(data, dict)
            and "sweep" in data
        ):
            raise InputError(
                "is a study file (it has runs or a sweep): run "
                "it with `sprayer-drake study FILE`",
                source=source,
            )
        if (
            isinstance(data, dict)
            and "parameters" in data
            and "targets" in data
        ):
            raise InputError(
                "is a calibration file: run it with "
                "`sprayer-drake calibrate FILE`",
                source=source,
            )
        if not isinstance(data, dict):
            raise InputError(
                f"a scenario file is a mapping of scenario "
                f"fields, got {type_name(data)}",
                source=source,
            )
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
            raise InputError(
                exc.detail, source="command line", field=exc.field
            ) from None
        raise


def scenario_as_dict(scenario: Scenario) -> dict:
    """Plain-data view of a scenario (for metadata and reports)."""
    out = {}
    for f in dataclasses.fields(scenario):
        value = getattr(scenario, f.name)
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            value = dataclasses.asdict(value)
        elif hasattr(value, "__fields__"):
            value = {g.name: getattr(value, g.name) for g in value.__fields__}
        out[f.name] = value
    return out


def resolved_scenario(scenario: Scenario) -> dict:
    """The full scenario as JSON data (what run.json records)."""
    return json.loads(json.dumps(scenario_as_dict(scenario), default=str))
