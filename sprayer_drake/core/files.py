"""Writing outputs so that nothing half-written is ever left behind."""

import os
import tempfile
from pathlib import Path

from sprayer_drake.core.errors import InputError


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temporary file in the same folder,
    then an atomic rename; the folder is created if missing."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def writable_folder(
    path: str | Path, source: str = "command line", field: str = "--out"
) -> Path:
    """``path`` as a folder that can be created or written; InputError
    (nothing created) if it is a file or its nearest existing folder is
    not writable."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(
            f"{path} exists and is not a folder", source=source, field=field
        )
    existing = path
    while not existing.exists():
        if existing.parent == existing:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(
            f"{existing} is a file: {path} cannot be created",
            source=source,
            field=field,
        )
    if not os.access(existing, os.W_OK | os.X_OK):
        raise InputError(
            f"cannot write to {existing} (permission denied)",
            source=source,
            field=field,
        )
    return path
