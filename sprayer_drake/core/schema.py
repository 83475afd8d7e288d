"""Typed configs read from plain data (YAML): every unknown key and wrong
type is a one-line :class:`InputError` naming the file and the dotted
field, before Drake's :func:`~pydrake.common.yaml.yaml_load_typed` builds
the dataclass (or pydrake struct)."""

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


def load_typed(
    schema: Any, data: dict, source: str, defaults: Any, where: str = ""
) -> Any:
    """``data`` (a partial mapping, checked by :func:`check_fields`) on top
    of ``defaults``, as an instance of ``schema``."""
    check_fields(data, schema, where, source)
    text = yaml.safe_dump(data) if data else "{}\n"
    return yaml_load_typed(schema=schema, data=text, defaults=defaults)
