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
            raise _DuplicateKey(f"key '{key}' given twice (line "
                                f"{key_node.start_mark.line + 1})")
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping)


def read_yaml_file(path: Path, source: str, what: str = "study") -> Any:
    """The content of the YAML file ``path``; ``what`` names the kind of
    file in the message when it does not exist."""
    if not path.is_file():
        raise InputError(f"{what} file does not exist", source=source)
    try:
        return yaml.load(path.read_text(), Loader=_UniqueKeyLoader)
    except _DuplicateKey as exc:
        raise InputError(str(exc), source=source) from None
    except yaml.YAMLError as exc:
        first = str(exc).splitlines()[0]
        raise InputError(f"not valid YAML ({first})", source=source) from None
