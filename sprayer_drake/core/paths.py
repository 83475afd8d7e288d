"""Where the project's data lives: the SDF models, the named terrain files
and the shipped studies; the package map for ``package://sprayer``; the
cache for generated files.

The data are kept in the repository's top-level ``sdf/``, ``terrain/`` and
``studies/`` folders. A wheel carries them as package data under
``sprayer_drake/_data/`` (``pyproject.toml`` maps the folders in), found
through :mod:`importlib.resources`; in a source checkout (an editable
install, or the tests run from the checkout) they are the top-level folders
themselves. Nothing is ever written to either place: generated files go to
:func:`cache_root`.
"""

import os
from importlib import resources
from pathlib import Path

from pydrake.multibody.parsing import PackageMap

from sprayer_drake.core.errors import InputError

DATA_FOLDERS = ("sdf", "terrain", "studies")
"""The data folders, by their name in the repository and in the wheel."""
CALIBRATION_PREFIX = "calibrate_"
"""``studies/`` also holds the shipped calibration files, each named
``calibrate_<what>.yaml``; every other file there is a study."""
SDF_PACKAGE_NAME = "sprayer"
CACHE_ENV = "SPRAYER_DRAKE_CACHE"
"""Environment variable naming the cache folder (default
``~/.cache/sprayer_drake``)."""


def _checkout_root() -> Path:
    """The repository root, if this package runs from a source checkout."""
    return Path(__file__).resolve().parents[2]


def data_dir(folder: str) -> Path:
    """The shipped data folder ``folder`` (one of :data:`DATA_FOLDERS`)."""
    if folder not in DATA_FOLDERS:
        raise ValueError(
            f"unknown data folder {folder!r} (known: "
            f"{', '.join(DATA_FOLDERS)})"
        )
    installed = resources.files("sprayer_drake") / "_data" / folder
    if installed.is_dir():
        return Path(str(installed))
    return _checkout_root() / folder


def shipped_file(folder: str, name: str, suffixes=(".yaml",)) -> Path | None:
    """The shipped file ``name`` (a stem, e.g. ``paper_2023``) in ``folder``,
    or None if there is none."""
    if not name or "/" in name or "\\" in name or name.startswith("."):
        return None
    for suffix in suffixes:
        path = data_dir(folder) / f"{name}{suffix}"
        if path.is_file():
            return path
    return None


def file_or_shipped(folder: str, name_or_path: str | Path) -> Path:
    """``name_or_path`` as a path if such a file exists, else the shipped
    file of ``folder`` it names (``paper_2023`` for
    ``studies/paper_2023.yaml``), else the path (for its reader to report
    missing)."""
    path = Path(name_or_path)
    if not path.exists():
        shipped = shipped_file(folder, str(name_or_path))
        if shipped is not None:
            return shipped
    return path


def shipped_names(folder: str, suffix: str = ".yaml") -> list[str]:
    """Stems of the shipped files of ``folder`` with ``suffix``."""
    return sorted(p.stem for p in data_dir(folder).glob(f"*{suffix}"))


def shipped_studies() -> list[str]:
    """Names of the shipped studies (``studies/`` but its calibrations)."""
    return [
        n
        for n in shipped_names("studies")
        if not n.startswith(CALIBRATION_PREFIX)
    ]


def shipped_calibrations() -> list[str]:
    """Names of the shipped calibration files (``studies/calibrate_*``)."""
    return [
        n for n in shipped_names("studies") if n.startswith(CALIBRATION_PREFIX)
    ]


def add_sprayer_package(package_map: PackageMap) -> None:
    """Register ``package://sprayer`` (the SDF models) in ``package_map``."""
    if not package_map.Contains(SDF_PACKAGE_NAME):
        package_map.AddPackageXml(data_dir("sdf") / "package.xml")


def resolve_url(url: str) -> Path:
    """Return the file a ``package://`` or plain path refers to."""
    if url.startswith("package://"):
        package_map = PackageMap()
        add_sprayer_package(package_map)
        package, _, rest = url[len("package://") :].partition("/")
        if not package_map.Contains(package):
            raise FileNotFoundError(f"unknown package '{package}' in {url}")
        return Path(package_map.GetPath(package)) / rest
    return Path(url)


def cache_root() -> Path:
    """Where generated files go (terrain meshes): ``$SPRAYER_DRAKE_CACHE``
    or ``~/.cache/sprayer_drake``; never inside the package or git."""
    root = os.environ.get(CACHE_ENV)
    return Path(root) if root else Path.home() / ".cache" / "sprayer_drake"


def resolve_model_url(model_url: str) -> Path:
    """The SDF file a scenario's ``model_url`` names; an InputError
    (field ``model_url``) if the package is unknown or the file missing."""
    try:
        path = resolve_url(model_url)
    except FileNotFoundError as exc:
        raise InputError(
            str(exc), source=model_url, field="model_url"
        ) from None
    if not path.is_file():
        raise InputError(
            "SDF model file does not exist",
            source=model_url,
            field="model_url",
        )
    return path
