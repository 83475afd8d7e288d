"""A disk that fills up while results are written (ENOSPC): one line, exit
1, no traceback, and the previous results whole (every run's files are
written into a staging folder and moved into place only once all are
written)."""

import subprocess
import sys

from cli_helpers import run_cli

FULL_DISK = """
import errno, sys
import sprayer_drake.core.files as files
import sprayer_drake.results.outputs as outputs
real = files.atomic_write_bytes
def full(path, data):
    if str(path).endswith("run.json"):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))
    return real(path, data)
outputs.atomic_write_bytes = full
from sprayer_drake.cli.main import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_full_disk_leaves_the_previous_run_whole(tmp_path):
    out = tmp_path / "run"
    first = run_cli(
        "simulate", "--terrain", "flat", "--duration", "0.5", "--out", str(out)
    )
    assert first.returncode == 0, first.stderr
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert {"log.parquet", "metrics.json", "run.json"} <= set(before)
    second = subprocess.run(
        [
            sys.executable,
            "-c",
            FULL_DISK,
            "simulate",
            "--terrain",
            "flat",
            "--duration",
            "0.7",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert second.returncode == 1, second.stderr
    assert second.stderr.startswith(
        "sprayer-drake: error: no space left on the device writing "
    )
    assert second.stderr.count("\n") == 1 and "Traceback" not in second.stderr
    # the earlier run, byte for byte, and nothing else (no staging left)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
