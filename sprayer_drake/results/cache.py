"""The run cache: a finished run reused, not recomputed, when its fully
resolved scenario and the code are those of a run made before.

An entry is keyed by :func:`run_key`: the SHA-256 of the resolved scenario
(the mapping ``run.json`` records), the content of the files it names
(terrain file, the heightmap a terrain file points to, the model file) and
:func:`code_version` (the package's Python source, its SDF models, the
Drake and Python versions). Git plays no part: a wheel has none.

::

    <cache>/<key[:2]>/<key>/log.parquet, metrics.json, run.json, ...
    <cache>/<key[:2]>/<key>/entry.json   the key, where the run came from
                                         (written last)

Only a finished run is stored (a failed one never is), into a temporary
folder renamed into place, so an entry is whole or absent; an entry that
is damaged anyway (a file missing or unreadable) is a miss, never an
error. The cache lives in ``$SPRAYER_DRAKE_RUN_CACHE``, else
``$SPRAYER_DRAKE_CACHE/runs`` (``~/.cache/sprayer_drake/runs``);
``SPRAYER_DRAKE_RUN_CACHE=off`` turns it off.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import platform
import shutil
import tempfile
import time
from pathlib import Path

import yaml

from sprayer_drake.core.files import writable_folder
from sprayer_drake.core.paths import (
    cache_root,
    data_dir,
    resolve_url,
    shipped_file,
)
from sprayer_drake.results.outputs import write_json
from sprayer_drake.results.provenance import package_version
from sprayer_drake.results.store import (
    FAILED_FILE,
    REPLAY_FILE,
    read_json,
    run_is_finished,
)

RUN_CACHE_ENV = "SPRAYER_DRAKE_RUN_CACHE"
"""Environment variable naming the run cache folder (``off``: no cache)."""
OFF = "off"
ENTRY_FILE = "entry.json"
"""Written last into an entry: the key and where the run came from."""


# --------------------------------------------------------------------------
# the key
# --------------------------------------------------------------------------


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _canonical(data) -> bytes:
    return json.dumps(
        data, sort_keys=True, separators=(",", ":"), default=str
    ).encode()


def tree_digest(root: Path, patterns: tuple[str, ...] = ("*",)) -> str:
    """SHA-256 of the files under ``root`` matching ``patterns`` (their
    paths relative to ``root`` and their bytes), hidden files and
    ``__pycache__`` left out; the same for an empty or missing folder."""
    root = Path(root)
    files = {
        p for pattern in patterns for p in root.rglob(pattern) if p.is_file()
    }
    digest = hashlib.sha256()
    for path in sorted(files):
        relative = path.relative_to(root)
        if any(
            part.startswith(".") or part == "__pycache__"
            for part in relative.parts
        ):
            continue
        data = path.read_bytes()
        digest.update(f"{relative.as_posix()}\0{len(data)}\0".encode())
        digest.update(data)
    return digest.hexdigest()


PACKAGE_ROOT = Path(__file__).resolve().parents[1]
"""The installed ``sprayer_drake`` package folder."""


def code_parts(
    package: Path = PACKAGE_ROOT, models: Path | None = None
) -> dict:
    """What of the code decides a run's numbers: the package's Python
    source, the model files (``sdf/``: SDF, package.xml, meshes) and the
    Drake and Python versions."""
    return {
        "source": tree_digest(package, ("*.py",)),
        "models": tree_digest(
            models if models is not None else data_dir("sdf")
        ),
        "drake": package_version("drake"),
        "python": platform.python_version(),
    }


@functools.cache
def code_version() -> str:
    """This process's code version (:func:`code_parts`, hashed once)."""
    return _sha256(_canonical(code_parts()))


def _file_digest(path: Path) -> str | None:
    try:
        return _sha256(Path(path).read_bytes())
    except OSError:
        return None


def referenced_files(scenario: dict) -> dict[str, Path]:
    """The files a resolved scenario reads, by role: its terrain file (a
    shipped one by name, or a path), the heightmap a terrain YAML points
    to, and the model file. A spec that names no file gives none (one
    taken for a file that is not read only makes the key stricter)."""
    out: dict[str, Path] = {}
    spec = str(scenario.get("terrain", "")).strip()
    if spec:
        shipped = shipped_file("terrain", spec.partition(":")[0])
        path = shipped if shipped is not None else Path(spec)
        if path.is_file():
            out["terrain"] = path
            if path.suffix in (".yaml", ".yml"):
                try:
                    data = yaml.safe_load(path.read_text())
                except (OSError, ValueError, yaml.YAMLError):
                    data = None
                if isinstance(data, dict) and data.get("file"):
                    out["terrain.file"] = path.parent / str(data["file"])
    url = scenario.get("model_url")
    if url:
        try:
            out["model"] = resolve_url(str(url))
        except (OSError, ValueError):
            pass
    return out


def run_key(scenario: dict, code: str | None = None) -> str:
    """The cache key of a run of the resolved ``scenario`` with the code
    version ``code`` (default: :func:`code_version`)."""
    files = {
        role: _file_digest(path)
        for role, path in referenced_files(scenario).items()
    }
    return _sha256(
        _canonical(
            {
                "scenario": scenario,
                "files": files,
                "code": code or code_version(),
            }
        )
    )


# --------------------------------------------------------------------------
# the store
# --------------------------------------------------------------------------


def _copy(source: Path, target: Path) -> None:
    """``source`` to ``target`` via a temporary file and a rename."""
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.")
    os.close(fd)
    try:
        shutil.copyfile(source, tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _run_files(folder: Path, replay: bool) -> list[Path]:
    """The files of a finished run folder but ``run.json`` (written last):
    what an entry holds or a hit restores."""
    skip = {"run.json", ENTRY_FILE, FAILED_FILE}
    if not replay:
        skip.add(REPLAY_FILE)
    return sorted(
        p
        for p in folder.iterdir()
        if p.is_file() and not p.name.startswith(".") and p.name not in skip
    )


class RunCache:
    """Finished runs by :func:`run_key`, in the folder ``root``."""

    def __init__(self, root: str | Path):
        self.root = Path(root)

    def entry(self, key: str) -> Path:
        return self.root / key[:2] / key

    def lookup(
        self, key: str, scenario: dict, replay: bool = False
    ) -> Path | None:
        """The whole entry of ``key`` for ``scenario`` (with its 3-D
        replay if ``replay``), or None: missing, partial or damaged."""
        folder = self.entry(key)
        meta = read_json(folder / ENTRY_FILE)
        if not isinstance(meta, dict) or meta.get("key") != key:
            return None
        if not run_is_finished(folder, scenario):
            return None
        if replay and not (folder / REPLAY_FILE).is_file():
            return None
        return folder

    def restore(
        self,
        key: str,
        scenario: dict,
        folder: Path,
        run_id: str,
        study: str,
        replay: bool = False,
    ) -> dict | None:
        """Fill the run folder ``folder`` from the entry of ``key``; its
        run.json (the entry's, with this run's id and study) says where
        it came from under ``cache``. None, and nothing restored, on a
        miss."""
        entry = self.lookup(key, scenario, replay)
        if entry is None:
            return None
        meta = read_json(entry / ENTRY_FILE) or {}
        info = read_json(entry / "run.json")
        if not isinstance(info, dict):  # removed since the lookup
            return None
        try:
            for path in _run_files(entry, replay):
                _copy(path, folder / path.name)
        except OSError:
            return None
        info.update(
            {
                "run_id": run_id,
                "study": study,
                "cache": {
                    "hit": True,
                    "key": key,
                    "source": meta.get("source"),
                    "stored_at": meta.get("stored_at"),
                },
            }
        )
        write_json(folder / "run.json", info)
        return info

    def store(
        self, key: str, scenario: dict, folder: Path, source: dict
    ) -> bool:
        """Keep the finished run in ``folder`` as the entry of ``key``
        (``source``: where it was made, recorded in entry.json). An entry
        already whole is kept; a damaged one is replaced. False if
        nothing was stored."""
        folder = Path(folder)
        replay = (folder / REPLAY_FILE).is_file()
        if (
            not run_is_finished(folder, scenario)
            or self.lookup(key, scenario, replay) is not None
        ):
            return False
        final = self.entry(key)
        final.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=final.parent, prefix=f".{key}."))
        try:
            for path in [*_run_files(folder, replay), folder / "run.json"]:
                shutil.copyfile(path, tmp / path.name)
            write_json(
                tmp / ENTRY_FILE,
                {
                    "key": key,
                    "source": source,
                    "stored_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                },
            )
            if final.exists():  # damaged, or without the replay
                shutil.rmtree(final, ignore_errors=True)
            os.rename(tmp, final)
        except OSError:  # another process stored it first
            shutil.rmtree(tmp, ignore_errors=True)
            return False
        return True


def default_cache_dir() -> Path | None:
    """``$SPRAYER_DRAKE_RUN_CACHE`` (None for ``off``), else the
    ``runs`` folder of the cache (:func:`~sprayer_drake.core.paths.
    cache_root`)."""
    value = os.environ.get(RUN_CACHE_ENV, "").strip()
    if value.lower() == OFF:
        return None
    return Path(value) if value else cache_root() / "runs"


def open_cache(
    cache: RunCache | bool | str | Path | None = True,
    source: str | None = None,
    field: str = "run cache",
) -> RunCache | None:
    """The run cache ``cache`` asks for: True for the default folder
    (:func:`default_cache_dir`), False or None for none, a folder, or a
    :class:`RunCache` as it is. InputError (``source``: ``field``) if the
    folder cannot be written; nothing is created."""
    if isinstance(cache, RunCache):
        return cache
    if cache is None or cache is False:
        return None
    if cache is True:
        root = default_cache_dir()
        if root is None:
            return None
        source = source or (
            RUN_CACHE_ENV
            if os.environ.get(RUN_CACHE_ENV)
            else "default run cache"
        )
    else:
        root = Path(cache)
    writable_folder(root, source=source or "run cache", field=field)
    return RunCache(root)
