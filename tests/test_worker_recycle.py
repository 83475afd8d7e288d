"""A local study worker is replaced after N runs (issue 33, item 2:
Drake 1.58's bindings keep each finished run's diagram, about 4.2 MB a
run, so a worker that never restarts grows without bound): with
SPRAYER_DRAKE_RUNS_PER_WORKER=2 a one-worker study of five runs uses three
worker processes, two runs each at most, and the metrics are those of a
study whose worker never restarts."""

import json

import pytest
from cli_helpers import run_cli, write

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.settings import (
    RUNS_PER_WORKER,
    RUNS_PER_WORKER_ENV,
    runs_per_worker,
)

GRID = """\
name: recycle
defaults: {terrain: flat, duration_s: 0.2}
sweep:
  id: d
  design: list
  parameters:
    air_spring.damping_rebound_N_s_m: [12000, 13000, 14000, 15000, 16000]
"""


def test_the_setting(monkeypatch):
    monkeypatch.delenv(RUNS_PER_WORKER_ENV, raising=False)
    assert runs_per_worker() == RUNS_PER_WORKER
    monkeypatch.setenv(RUNS_PER_WORKER_ENV, "7")
    assert runs_per_worker() == 7
    for bad in ("0", "two", "1.5"):
        monkeypatch.setenv(RUNS_PER_WORKER_ENV, bad)
        with pytest.raises(InputError, match=RUNS_PER_WORKER_ENV):
            runs_per_worker()


@pytest.mark.slow
def test_a_worker_is_replaced_after_n_runs(tmp_path, monkeypatch):
    study = write(tmp_path, GRID)
    outs = {}
    for n in ("2", "1000"):
        monkeypatch.setenv(RUNS_PER_WORKER_ENV, n)
        out = tmp_path / f"n{n}"
        result = run_cli(
            "study",
            str(study),
            "--out",
            str(out),
            "--workers",
            "1",
            "--no-progress",
        )
        assert result.returncode == 0, result.stderr
        outs[n] = out
    pids = [
        json.loads(p.read_text())["worker_pid"]
        for p in sorted((outs["2"] / "runs").glob("*/run.json"))
    ]
    assert len(pids) == 5
    assert len(set(pids)) == 3
    assert max(pids.count(p) for p in set(pids)) == 2
    once = {
        json.loads(p.read_text())["worker_pid"]
        for p in (outs["1000"] / "runs").glob("*/run.json")
    }
    assert len(once) == 1
    assert (outs["2"] / "metrics.csv").read_bytes() == (
        outs["1000"] / "metrics.csv"
    ).read_bytes()
