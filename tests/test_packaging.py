"""The package as a user installs it: a wheel holding every subpackage and
the data, installed non-editable in a fresh virtual environment, working
from an empty folder with the shipped study given by name.

The fresh environment reuses this one's installed dependencies (a ``.pth``
file naming this environment's site-packages, and ``--no-deps``), so the
test builds and installs only the package itself."""

import os
import shutil
import site
import subprocess
import sys
import tomllib
import venv
import zipfile
from pathlib import Path

import pytest

import sprayer_drake

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

REPO = Path(__file__).resolve().parents[1]
PACKAGE_DIR = Path(sprayer_drake.__file__).resolve().parent
SOURCES = (
    "pyproject.toml",
    "README.md",
    "sprayer_drake",
    "sdf",
    "terrain",
    "studies",
)
"""What the build needs from the checkout (copied, so that the build leaves
nothing in it)."""


def _pyproject() -> dict:
    return tomllib.loads((REPO / "pyproject.toml").read_text())


def test_every_subpackage_is_listed_for_the_wheel():
    listed = set(_pyproject()["tool"]["setuptools"]["packages"])
    found = {
        ".".join(p.relative_to(PACKAGE_DIR.parent).parts[:-1])
        for p in PACKAGE_DIR.rglob("__init__.py")
    }
    assert found - listed == set()


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel, built from a copy of the checkout."""
    src = tmp_path_factory.mktemp("src")
    for name in SOURCES:
        path = REPO / name
        if path.is_dir():
            shutil.copytree(
                path,
                src / name,
                ignore=shutil.ignore_patterns("__pycache__", "*.pyc"),
            )
        else:
            shutil.copy(path, src / name)
    dist = tmp_path_factory.mktemp("dist")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "--quiet",
            "-w",
            str(dist),
            str(src),
        ],
        check=True,
        capture_output=True,
    )
    (built,) = dist.glob("sprayer_drake-*.whl")
    return built


def test_the_wheel_holds_the_code_and_the_data(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for path in (
        "sprayer_drake/study/report/__init__.py",
        "sprayer_drake/trajopt/problem.py",
        "sprayer_drake/_data/sdf/package.xml",
        "sprayer_drake/_data/sdf/sprayer.sdf",
        "sprayer_drake/_data/sdf/corner.sdf",
        "sprayer_drake/_data/sdf/optimization_tire.sdf",  # the leg template
        "sprayer_drake/_data/terrain/iso8608_D_300m.yaml",
        "sprayer_drake/_data/terrain/example_heightmap.csv",
        "sprayer_drake/_data/studies/paper_2023.yaml",
        "sprayer_drake/_data/studies/paper_2023_extended.yaml",
        "sprayer_drake/_data/studies/smoke.yaml",
        "sprayer_drake/_data/studies/calibrate_aggressive_paper.yaml",
    ):
        assert path in names
    modules = {
        p.relative_to(PACKAGE_DIR.parent).as_posix()
        for p in PACKAGE_DIR.rglob("*.py")
    }
    assert modules - names == set()


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory) -> Path:
    """A fresh environment with the wheel installed non-editable; returns
    its bin folder."""
    env = tmp_path_factory.mktemp("env")
    venv.EnvBuilder(with_pip=False).create(env)
    env_python = env / "bin" / "python"
    purelib = subprocess.run(
        [
            str(env_python),
            "-c",
            "import sysconfig; print(sysconfig.get_paths()['purelib'])",
        ],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    # this environment's dependencies, after the fresh one's own packages
    (Path(purelib) / "dependencies.pth").write_text(
        "\n".join(site.getsitepackages()) + "\n"
    )
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(env_python),
            "install",
            "--no-deps",
            "--no-index",
            "--quiet",
            str(wheel),
        ],
        check=True,
        capture_output=True,
    )
    return env / "bin"


def _environment(cwd: Path) -> dict:
    """A user's environment: no PYTHONPATH into a checkout, the mesh cache
    in ``cwd``."""
    environment = dict(os.environ, SPRAYER_DRAKE_CACHE=str(cwd / "cache"))
    environment.pop("PYTHONPATH", None)
    return environment


def _run(bin_dir: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(bin_dir / "sprayer-drake"), *args],
        cwd=cwd,
        env=_environment(cwd),
        capture_output=True,
        text=True,
    )


def test_the_installed_package_runs_from_an_empty_folder(installed, tmp_path):
    where = subprocess.run(
        [
            str(installed / "python"),
            "-c",
            "import sprayer_drake, sprayer_drake.core.paths as p; "
            "print(sprayer_drake.__file__); print(p.data_dir('studies'))",
        ],
        cwd=tmp_path,
        env=_environment(tmp_path),
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    package = Path(where[0]).parent
    assert REPO not in package.parents  # the wheel, not the checkout
    assert Path(where[1]) == package / "_data" / "studies"
    before = sorted(
        p for p in package.rglob("*") if "__pycache__" not in p.parts
    )

    result = _run(
        installed,
        tmp_path,
        "simulate",
        "--terrain",
        "single_ramp",
        "--duration",
        "0.5",
        "--out",
        "X",
    )
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "X" / "metrics.json").is_file()

    result = _run(
        installed,
        tmp_path,
        "study",
        "smoke",
        "--out",
        "Y",
        "--workers",
        "1",
        "--no-progress",
    )
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "Y" / "metrics.csv").is_file()
    assert (tmp_path / "Y" / "report.html").is_file()

    after = sorted(
        p for p in package.rglob("*") if "__pycache__" not in p.parts
    )
    assert after == before  # nothing generated inside the package
