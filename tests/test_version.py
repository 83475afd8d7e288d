"""``sprayer-drake --version`` answers with the versions, exit 0."""

import subprocess
import sys

from sprayer_drake.results.provenance import package_version


def test_version_names_the_package_drake_and_python():
    done = subprocess.run(
        [sys.executable, "-m", "sprayer_drake.cli", "--version"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    line = done.stdout.strip()
    assert line.startswith(
        f"sprayer-drake {package_version('sprayer_drake')} "
    )
    assert f"Drake {package_version('drake')}" in line
    assert "Python 3." in line
