"""Where the project's data lives, and the package map for ``package://``."""

from pathlib import Path

from pydrake.multibody.parsing import PackageMap

PACKAGE_ROOT = Path(__file__).resolve().parent
PROJECT_ROOT = PACKAGE_ROOT.parent
SDF_DIR = PROJECT_ROOT / "sdf"
SDF_PACKAGE_NAME = "sprayer"


def add_sprayer_package(package_map: PackageMap) -> None:
    """Register ``package://sprayer`` (the SDF models) in ``package_map``."""
    if not package_map.Contains(SDF_PACKAGE_NAME):
        package_map.AddPackageXml(str(SDF_DIR / "package.xml"))


def resolve_url(url: str) -> Path:
    """Return the file a ``package://`` or plain path refers to."""
    if url.startswith("package://"):
        package_map = PackageMap()
        add_sprayer_package(package_map)
        package, _, rest = url[len("package://"):].partition("/")
        if not package_map.Contains(package):
            raise FileNotFoundError(f"unknown package '{package}' in {url}")
        return Path(package_map.GetPath(package)) / rest
    return Path(url)
