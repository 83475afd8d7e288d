"""Soak with faults (issue 33, item 6), at the size CI can afford: a sweep
of short runs on two workers while workers are killed with SIGKILL at
random moments. Every run ends finished or recorded as failed, once; after
``--resume``, ``metrics.csv`` is byte-identical to the fault-free sweep's.
``benchmarks/soak_faults.py`` is the same check; its 100-run figures are
in docs/reliability.md."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

SOAK = Path(__file__).resolve().parents[1] / "benchmarks" / "soak_faults.py"


def test_a_sweep_whose_workers_are_killed_loses_and_doubles_nothing(
    tmp_path,
):
    out = tmp_path / "soak"
    result = subprocess.run(
        [
            sys.executable,
            str(SOAK),
            "--runs",
            "16",
            "--kill-every",
            "1.5",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    report = json.loads((out / "soak.json").read_text())
    assert report["kills_injected"] >= 1, report  # faults were injected
    assert report["every_run_finished_or_failed_once"], report
    assert report["resume_exit_code"] == 0, report
    assert report["metrics_csv_identical"], report
