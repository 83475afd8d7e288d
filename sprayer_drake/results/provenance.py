"""What decides a run's numbers besides its scenario: the versions."""

import platform
from importlib import metadata


def package_version(name: str) -> str:
    """The installed version of distribution ``name``, or 'unknown'."""
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "unknown"


def versions() -> dict:
    """Versions that decide a run's numbers (recorded in run.json)."""
    return {
        "python_version": platform.python_version(),
        "package_version": package_version("sprayer_drake"),
        "drake_version": package_version("drake"),
        "platform": platform.platform(),
    }
