"""Faults survived: a damaged mesh cache, a half-written run folder, an
unwritable cache, Ctrl-C in a study, a run past its wall-time budget and
one that hangs, and a machine that leaves its terrain during the run.
Each asserts that nothing is lost, and where a study resumes, that its
results are byte-identical to an uninterrupted one's."""

import os
import shutil
import signal
import subprocess
import sys
import time

import pytest
from cli_helpers import run_cli

from sprayer_drake.core.lock import LOCK_FILE
from sprayer_drake.core.paths import data_dir
from sprayer_drake.study import runner
from sprayer_drake.study.runner import run_study
from sprayer_drake.study.spec import load_study, study_from_dict
from sprayer_drake.study.worker import HANG_ENV
from sprayer_drake.terrain import load_terrain

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

SMOKE = data_dir("studies") / "smoke.yaml"


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """The smoke study, run once, uninterrupted: the reference."""
    out = tmp_path_factory.mktemp("smoke") / "out"
    study = load_study(SMOKE)
    assert run_study(study, out, workers=1, progress=False).exit_code == 0
    return study, out


def test_a_damaged_mesh_cache_entry_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("SPRAYER_DRAKE_CACHE", str(tmp_path))
    path = load_terrain("single_ramp").mesh_path()
    whole = path.read_bytes()
    path.write_bytes(whole[: len(whole) // 3])  # truncated
    assert load_terrain("single_ramp").mesh_path() == path
    assert path.read_bytes() == whole
    path.with_name(path.name + ".sha256").unlink()  # no digest either
    path.write_bytes(b"v 0 0 0\n")
    load_terrain("single_ramp").mesh_path()
    assert path.read_bytes() == whole


def test_an_unwritable_cache_is_refused_before_any_work(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    env = dict(os.environ, SPRAYER_DRAKE_CACHE=str(blocker / "cache"))
    out = tmp_path / "out"
    started = time.monotonic()
    for command in (
        [
            "simulate",
            "--terrain",
            "single_ramp",
            "--duration",
            "0.5",
            "--out",
            str(out),
        ],
        ["study", str(SMOKE), "--out", str(out)],
    ):
        result = subprocess.run(
            [sys.executable, "-m", "sprayer_drake.cli", *command],
            capture_output=True,
            text=True,
            env=env,
        )
        assert result.returncode == 2, result.stderr
        assert "SPRAYER_DRAKE_CACHE" in result.stderr
        assert "Traceback" not in result.stderr
    assert not out.exists()
    assert time.monotonic() - started < 30


def test_resume_redoes_a_half_written_run_only(smoke, tmp_path):
    study, reference = smoke
    out = tmp_path / "out"
    shutil.copytree(reference, out)
    damaged, kept = (out / "runs" / r.id for r in study.runs)
    text = (damaged / "metrics.json").read_text()
    (damaged / "metrics.json").write_text(text[: len(text) // 2])
    (damaged / ".log.parquet.partial").write_bytes(b"cut short")
    kept_mtime = (kept / "metrics.json").stat().st_mtime_ns
    result = run_study(study, out, workers=1, resume=True, progress=False)
    assert result.outcomes[damaged.name].status == "done"
    assert "incomplete or damaged" in result.outcomes[damaged.name].note
    assert result.outcomes[kept.name].status == "resumed"
    assert (kept / "metrics.json").stat().st_mtime_ns == kept_mtime
    assert not (damaged / ".log.parquet.partial").exists()
    assert (out / "metrics.csv").read_bytes() == (
        reference / "metrics.csv"
    ).read_bytes()


def _ctrl_c_default() -> None:
    """The child takes SIGINT as a terminal's foreground process does: a
    test run as a background job (``cmd &`` in a script, as CI may) has it
    ignored, the ignoring is inherited, and Python keeps it ignored."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize(
    "signum, code",
    [(signal.SIGINT, 130), (signal.SIGTERM, 143)],
    ids=["ctrl_c", "sigterm"],
)
def test_ctrl_c_stops_the_study_and_resume_completes_it(
    smoke, tmp_path, signum, code
):
    """SIGINT to the study's process group (what Ctrl-C sends), or SIGTERM
    to its main process alone (``kill PID``, a batch scheduler), once its
    first run has finished: exit 130 or 143, no worker left (a SIGTERM
    used to kill the main process at once and orphan its workers),
    nothing half-written, no lock left; --resume then gives the
    uninterrupted metrics.csv, byte for byte."""
    study, reference = smoke
    out = tmp_path / "out"
    # the second run hangs (fault injection), so the interrupt is sure to
    # come while a run is in progress: two 0.4 s runs can both finish
    # before it is delivered
    hanging = dict(os.environ, **{HANG_ENV: study.runs[1].id})
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sprayer_drake.cli",
            "study",
            str(SMOKE),
            "--out",
            str(out),
            "--workers",
            "1",
            "--no-progress",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        env=hanging,
        preexec_fn=_ctrl_c_default,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(
        out.glob("runs/*/run.json")
    ):
        time.sleep(0.02)
    if signum == signal.SIGINT:
        os.killpg(process.pid, signum)
    else:
        process.send_signal(signum)
    _, err = process.communicate(timeout=60)
    assert process.returncode == code, err
    assert "continue with --resume" in err
    deadline = time.monotonic() + 10  # workers wind down
    while (
        subprocess.run(
            ["pgrep", "-g", str(process.pid)], capture_output=True
        ).returncode
        == 0
    ):
        assert time.monotonic() < deadline, "a worker outlived the study"
        time.sleep(0.2)
    assert not [p for p in out.rglob(".*") if p.is_file()], "half-written"
    assert not (out / LOCK_FILE).exists()
    result = run_cli(
        "study", str(SMOKE), "--out", str(out), "--resume", "--no-progress"
    )
    assert result.returncode == 0, result.stderr
    assert (out / "metrics.csv").read_bytes() == (
        reference / "metrics.csv"
    ).read_bytes()


TWO_RUNS = {
    "name": "budget",
    "runs": [
        {"id": "short", "scenario": {"terrain": "flat", "duration_s": 0.4}},
        {"id": "long", "scenario": {"terrain": "flat", "duration_s": 30.0}},
    ],
}


def test_a_run_past_its_wall_time_budget_fails_and_the_other_goes_on(tmp_path):
    study = study_from_dict(dict(TWO_RUNS, max_run_wall_s=4.0))
    result = run_study(study, tmp_path / "out", workers=2, progress=False)
    assert result.outcomes["short"].status == "done"
    assert result.outcomes["long"].status == "failed"
    assert "wall-time budget of 4 s" in result.outcomes["long"].error
    assert (tmp_path / "out" / "runs" / "long" / "failed.json").is_file()
    assert not (tmp_path / "out" / "runs" / "long" / "metrics.json").exists()


def test_a_run_that_hangs_is_killed_and_the_other_goes_on(
    tmp_path, monkeypatch
):
    monkeypatch.setenv(HANG_ENV, "long")
    monkeypatch.setattr(runner, "HANG_GRACE_S", 10.0)
    study = study_from_dict(dict(TWO_RUNS, max_run_wall_s=3.0))
    started = time.monotonic()
    result = run_study(study, tmp_path / "out", workers=2, progress=False)
    assert time.monotonic() - started < 90
    assert result.outcomes["short"].status == "done"
    assert result.outcomes["long"].status == "failed"
    assert "its worker was killed" in result.outcomes["long"].error


def test_a_machine_that_leaves_its_terrain_is_a_failed_run(tmp_path):
    """A heightmap that covers the path, with a 10 m drop at x = 8 m: the
    machine falls, every tire leaves the ground, the run fails (exit 1)
    and writes nothing."""
    heights = ["0.0"] * 18 + ["-10.0"] * 22
    header = "# x0_m: -10\n# y0_m: -4\n# dx_m: 1\n# dy_m: 1\n"
    (tmp_path / "cliff.csv").write_text(
        header + "".join(",".join(heights) + "\n" for _ in range(9))
    )
    out = tmp_path / "out"
    result = run_cli(
        "simulate",
        "--terrain",
        str(tmp_path / "cliff.csv"),
        "--speed",
        "3",
        "--duration",
        "12",
        "--out",
        str(out),
    )
    assert result.returncode == 1, result.stderr
    assert "simulation failed" in result.stderr
    assert (
        "every tire lost contact" in result.stderr
        or "rolled over" in result.stderr
        or "left the terrain" in result.stderr
    ), result.stderr
    assert not out.exists()


def test_simulate_replaces_an_earlier_run_whole(tmp_path):
    """A second simulate into the same folder leaves none of the first
    run's files (here its replay) and records the installed versions."""
    import json
    from importlib import metadata

    out = tmp_path / "run"
    first = run_cli(
        "simulate",
        "--terrain",
        "flat",
        "--duration",
        "0.3",
        "--replay",
        "--out",
        str(out),
    )
    assert first.returncode == 0, first.stderr
    assert (out / "replay.html").is_file()
    second = run_cli(
        "simulate", "--terrain", "flat", "--duration", "0.3", "--out", str(out)
    )
    assert second.returncode == 0, second.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        "log.parquet",
        "metrics.json",
        "run.json",
    ]
    run = json.loads((out / "run.json").read_text())
    assert run["drake_version"] == metadata.version("drake")
