"""Reading YAML files the strict way: a key given twice in one mapping is
an error (PyYAML would keep the last silently), and every fault is a
one-line :class:`InputError` naming the file."""

from pathlib import Path
from typing import Any

import yaml

from sprayer_drake.core.errors import InputError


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
            raise _DuplicateKey(
                f"key '{key}' given twice (line "
                f"{key_node.start_mark.line + 1})"
            )
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping
)


def yaml_error_text(exc: yaml.YAMLError) -> str:
    """A YAML error as one line, with the line and column it points at."""
    mark = getattr(exc, "problem_mark", None) or getattr(
        exc, "context_mark", None
    )
    problem = (
        getattr(exc, "problem", None)
        or (str(exc).strip().splitlines() or ["invalid"])[0]
    )
    where = (
        f"line {mark.line + 1}, column {mark.column + 1}: "
        if mark is not None
        else ""
    )
    return f"not valid YAML ({where}{problem})"


def read_text_file(path: Path, source: str, what: str) -> str:
    """The UTF-8 text of ``path`` (a file, or a pipe such as bash's
    ``<(...)``); InputError for a missing file, a folder, a device, a
    binary file or another encoding."""
    if not path.exists():
        raise InputError(f"{what} file does not exist", source=source)
    if path.is_dir():
        raise InputError(f"is a folder, not a {what} file", source=source)
    if not (path.is_file() or path.is_fifo()):  # a pipe: <(...) in bash
        raise InputError(
            f"is not a regular file (a device or a socket), not a {what} file",
            source=source,
        )
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(
            f"cannot read it ({exc.strerror or exc})", source=source
        ) from None
    if b"\x00" in data:
        raise InputError(
            f"not a text file (NUL bytes: binary, or UTF-16); "
            f"a {what} file is UTF-8 text",
            source=source,
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(
            f"not UTF-8 text (byte {exc.start}); a {what} file is UTF-8 text",
            source=source,
        ) from None


def read_yaml_file(path: Path, source: str, what: str = "study") -> Any:
    """The content of the YAML file ``path``; ``what`` names the kind of
    file in the messages."""
    text = read_text_file(Path(path), source, what)
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except _DuplicateKey as exc:
        raise InputError(str(exc), source=source) from None
    except yaml.YAMLError as exc:
        raise InputError(yaml_error_text(exc), source=source) from None
