"""One command per output folder: a lock file naming its holder.

``OUT/.sprayer-drake.lock`` holds the holder's process id, host and start
time (JSON). A second study or calibration into the same folder while the
first runs is refused at start, in one line naming the holder; a lock whose
process is gone (killed, the machine restarted) is stale and is taken
over. The lock is created with ``O_EXCL``, so two commands starting at the
same instant cannot both take it.

A process on another host cannot be checked: its lock is honoured until it
is removed by hand (the message says so).
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import time
from collections.abc import Iterator
from pathlib import Path

from sprayer_drake.core.errors import InputError

LOCK_FILE = ".sprayer-drake.lock"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    return True


def _holder(path: Path) -> dict | None:
    """The lock's content, or None if it is unreadable (being written, or
    damaged: treated as stale after a moment)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _is_stale(holder: dict | None, path: Path) -> bool:
    if holder is None:
        # half-written by a process that died at once, or damaged; a
        # lock being written right now is younger than a second
        try:
            return time.time() - path.stat().st_mtime > 2.0
        except OSError:
            return True
    if holder.get("host") != socket.gethostname():
        return False
    pid = holder.get("pid")
    return not (isinstance(pid, int) and _alive(pid))


@contextlib.contextmanager
def folder_lock(folder: Path, command: str) -> Iterator[None]:
    """Hold ``folder``'s lock while the block runs (``folder`` must
    exist); InputError if another live command holds it."""
    path = Path(folder) / LOCK_FILE
    me = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "command": command,
        "since": time.strftime("%Y-%m-%d %H:%M:%S"),
    }
    for _ in range(3):
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            holder = _holder(path)
            if _is_stale(holder, path):
                path.unlink(missing_ok=True)
                continue
            who = holder or {}
            remote = who.get("host") != socket.gethostname()
            raise InputError(
                f"is in use by {who.get('command', 'another command')} "
                f"(process {who.get('pid', '?')} on {who.get('host', '?')}, "
                f"since {who.get('since', '?')}): wait for it, or choose "
                "another --out"
                + (
                    f" (a lock from another host: remove {path} if that "
                    "process is gone)"
                    if remote
                    else ""
                ),
                source=str(folder),
            ) from None
        with os.fdopen(fd, "w") as f:
            json.dump(me, f)
        break
    else:
        raise InputError(
            f"could not take its lock {path.name} (it keeps reappearing)",
            source=str(folder),
        )
    try:
        yield
    finally:
        holder = _holder(path)
        if holder is not None and holder.get("pid") == me["pid"]:
            path.unlink(missing_ok=True)


@contextlib.contextmanager
def locked_output_folder(folder: Path, command: str) -> Iterator[Path]:
    """Create ``folder`` if missing and hold its lock (:func:`folder_lock`)
    while the block runs; a folder this call created is removed again if
    the block leaves it empty (refused before anything was written)."""
    folder = Path(folder)
    created = not folder.exists()
    folder.mkdir(parents=True, exist_ok=True)
    try:
        with folder_lock(folder, command):
            yield folder
    finally:
        if created and folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
