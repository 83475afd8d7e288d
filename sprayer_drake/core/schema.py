"""Typed configs read from plain data (YAML): every unknown key and wrong
type is a one-line :class:`InputError` naming the file and the dotted
field, before Drake's :func:`~pydrake.common.yaml.yaml_load_typed` builds
the dataclass (or pydrake struct)."""

import copy
import dataclasses
import typing
from typing import Any

import yaml
from pydrake.common.yaml import yaml_load_typed

from sprayer_drake.core.errors import (
    InputError,
    as_number,
    brief,
    did_you_mean,
)


def _schema_fields(schema: Any) -> dict[str, Any]:
    """Field name -> type for a dataclass or a pydrake struct."""
    if dataclasses.is_dataclass(schema):
        return {f.name: f.type for f in dataclasses.fields(schema)}
    if hasattr(schema, "__fields__"):
        return {f.name: f.type for f in schema.__fields__}
    raise TypeError(f"not a schema: {schema!r}")


def _is_schema(tp: Any) -> bool:
    return dataclasses.is_dataclass(tp) or hasattr(tp, "__fields__")


def check_fields(data: Any, schema: Any, where: str, source: str) -> None:
    """Unknown keys and wrong types -> InputError naming the dotted field.

    Numbers are normalised to float in place."""
    if not isinstance(data, dict):
        raise InputError(
            f"expected a mapping of fields, got {brief(data)}",
            source=source,
            field=where or None,
        )
    known = _schema_fields(schema)
    for key, value in data.items():
        dotted = f"{where}.{key}" if where else str(key)
        if key not in known:
            raise InputError(
                f"unknown field{did_you_mean(key, known)} (known: "
                f"{', '.join(sorted(known))})",
                source=source,
                field=dotted,
            )
        tp = known[key]
        if _is_schema(tp):
            check_fields(value, tp, dotted, source)
        elif tp is float:
            number = as_number(value)
            if number is None:
                raise InputError(
                    f"expected a number, got {brief(value)}",
                    source=source,
                    field=dotted,
                )
            data[key] = number
        elif tp is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise InputError(
                    f"expected a whole number, got {brief(value)}",
                    source=source,
                    field=dotted,
                )
        elif typing.get_origin(tp) is dict:
            if not isinstance(value, dict):
                raise InputError(
                    f"expected a mapping, got {brief(value)}",
                    source=source,
                    field=dotted,
                )
            for name, item in value.items():
                number = as_number(item)
                if number is None:
                    raise InputError(
                        f"expected a number, got {brief(item)}",
                        source=source,
                        field=f"{dotted}.{name}",
                    )
                value[name] = number
        elif tp is bool:
            if not isinstance(value, bool):
                raise InputError(
                    f"expected true or false, got {brief(value)}",
                    source=source,
                    field=dotted,
                )
        elif tp is str:
            if not isinstance(value, str):
                raise InputError(
                    f"expected a string, got {brief(value)}",
                    source=source,
                    field=dotted,
                )


def is_model_choice(tp: Any) -> bool:
    """Whether ``tp`` is the base of a config family chosen by its
    ``model`` key: a dataclass with a ``models`` registry (model name ->
    the config dataclass of that model), e.g. a tire template's config."""
    return dataclasses.is_dataclass(tp) and isinstance(
        getattr(tp, "models", None), dict
    )


def load_model_choice(
    base: Any, value: Any, source: str, default: Any, where: str
) -> Any:
    """One member of the family ``base`` (:func:`is_model_choice`) from
    ``value``: a model name, or a mapping with an optional ``model`` (else
    ``default``'s) and that model's fields, on top of ``default`` when it
    is of the same model."""
    if isinstance(value, str):
        value = {"model": value}
    if not isinstance(value, dict):
        raise InputError(
            f"expected a model name or a mapping with 'model', got "
            f"{brief(value)}",
            source=source,
            field=where or None,
        )
    value = dict(value)
    name = value.pop("model", getattr(default, "model", None))
    config_type = base.models.get(name) if isinstance(name, str) else None
    if config_type is None:
        raise InputError(
            f"unknown model {brief(name)}"
            f"{did_you_mean(str(name), base.models)} (known: "
            f"{', '.join(base.models)})",
            source=source,
            field=f"{where}.model" if where else "model",
        )
    start = default if type(default) is config_type else config_type()
    return load_typed(config_type, value, source, start, where)


def _split_model_choices(
    schema: Any, data: dict, defaults: Any, source: str, where: str
) -> list[tuple[tuple[str, ...], Any]]:
    """Take every model-chosen field (nested ones too) out of ``data``,
    loaded on its own; return (attribute path, config) pairs."""
    found: list[tuple[tuple[str, ...], Any]] = []
    known = _schema_fields(schema)
    for key in list(data):
        tp = known.get(key)
        if tp is None:
            continue  # check_fields names it
        dotted = f"{where}.{key}" if where else str(key)
        default = getattr(defaults, key, None)
        if is_model_choice(tp):
            found.append(
                (
                    (key,),
                    load_model_choice(
                        tp, data.pop(key), source, default, dotted
                    ),
                )
            )
        elif _is_schema(tp) and isinstance(data[key], dict):
            for path, config in _split_model_choices(
                tp, data[key], default, source, dotted
            ):
                found.append(((key, *path), config))
    return found


def load_typed(
    schema: Any, data: dict, source: str, defaults: Any, where: str = ""
) -> Any:
    """``data`` (a partial mapping, checked by :func:`check_fields`) on top
    of ``defaults``, as an instance of ``schema``. A field whose type is a
    model-chosen family (:func:`is_model_choice`) is loaded as the member
    its ``model`` names."""
    choices = []
    if isinstance(data, dict):
        data = copy.deepcopy(data)
        choices = _split_model_choices(schema, data, defaults, source, where)
    check_fields(data, schema, where, source)
    text = yaml.safe_dump(data) if data else "{}\n"
    loaded = yaml_load_typed(schema=schema, data=text, defaults=defaults)
    for path, config in choices:
        owner = loaded
        for name in path[:-1]:
            owner = getattr(owner, name)
        setattr(owner, path[-1], config)
    return loaded
