"""Scenario files written for an earlier release load unchanged: each key
that moved is moved to its new place, with one line saying which key
moved where (docs/migration.md).

The notes are :class:`ScenarioMigration` warnings (Python shows each once
per place it is raised; the command line prints them as ``note:`` lines).
"""

import copy
import warnings
from typing import Any

from sprayer_drake.core.errors import InputError

MOVED_KEYS: dict[tuple[str, ...], tuple[str, ...]] = {
    ("resolution", "tire_hint_m"): ("tire", "resolution_hint_m"),
    ("resolution", "optimization_tire_hint_m"): (
        "optimization",
        "tire",
        "resolution_hint_m",
    ),
}
"""Old dotted path -> new dotted path, since 0.2.0 (0.3.0: the tire became
a template with its own block)."""


def moved_path(dotted: str) -> str:
    """``dotted`` (a scenario field's path) at its place today: a path in
    or under a moved key's old place moved with it (no note: the run's
    scenario gives it when it loads)."""
    parts = tuple(dotted.split("."))
    for old, new in MOVED_KEYS.items():
        if parts[: len(old)] == old:
            return ".".join(new + parts[len(old) :])
    return dotted


class ScenarioMigration(UserWarning):
    """A scenario key of an earlier release, moved to its new place."""


def _pop(data: dict, path: tuple[str, ...]) -> tuple[Any, bool]:
    """(value, True) popped from ``data`` at ``path``, or (None, False)."""
    node: Any = data
    for name in path[:-1]:
        node = node.get(name)
        if not isinstance(node, dict):
            return None, False
    if path[-1] not in node:
        return None, False
    return node.pop(path[-1]), True


def _prune(data: dict, path: tuple[str, ...]) -> None:
    """Drop the parents of ``path`` that the move left empty."""
    for depth in range(len(path) - 1, 0, -1):
        node = data
        for name in path[: depth - 1]:
            node = node[name]
        if node.get(path[depth - 1]) == {}:
            del node[path[depth - 1]]


def migrate_scenario(data: dict, source: str) -> dict:
    """``data`` (a scenario mapping) with every moved key in its new place
    (a copy; ``data`` itself is left as it is). Raises
    :class:`InputError` if a key is set under both its old and its new
    name."""
    if not isinstance(data, dict) or not any(
        isinstance(data.get(old[0]), dict) for old in MOVED_KEYS
    ):
        return data
    data = copy.deepcopy(data)
    for old, new in MOVED_KEYS.items():
        value, found = _pop(data, old)
        if not found:
            continue
        _prune(data, old)
        node = data
        for name in new[:-1]:
            child = node.setdefault(name, {})
            if isinstance(child, str):  # a model named by itself
                child = node[name] = {"model": child}
            node = child
        if new[-1] in node:
            raise InputError(
                f"set twice: here and under its old name {'.'.join(old)}",
                source=source,
                field=".".join(new),
            )
        node[new[-1]] = value
        warnings.warn(
            ScenarioMigration(
                f"{source}: '{'.'.join(old)}' moved to '{'.'.join(new)}' "
                "(docs/migration.md)"
            ),
            stacklevel=3,
        )
    return data
