"""One command per output folder: a second simulate, study or calibration
into a folder another live command holds is refused at start in one line
naming the holder; a lock whose process is gone is taken over."""

import json
import os
import socket
import subprocess
import sys

import pandas as pd
import pytest
from cli_helpers import run_cli

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.lock import LOCK_FILE, folder_lock


def lock_of(folder, pid, host=None):
    (folder / LOCK_FILE).write_text(
        json.dumps(
            {
                "pid": pid,
                "host": host or socket.gethostname(),
                "command": "study smoke",
                "since": "2026-12-21 10:00:00",
            }
        )
    )


@pytest.fixture
def live_pid():
    process = subprocess.Popen(
        [sys.executable, "-c", "import time; time.sleep(60)"]
    )
    yield process.pid
    process.kill()
    process.wait()


def test_a_held_folder_is_refused_and_a_stale_lock_taken_over(
    tmp_path, live_pid
):
    lock_of(tmp_path, live_pid)
    with pytest.raises(InputError) as info:
        with folder_lock(tmp_path, "study x"):
            pass
    message = str(info.value)
    assert f"process {live_pid}" in message and "study smoke" in message
    assert "\n" not in message
    # the holder's lock is untouched by the refusal
    assert json.loads((tmp_path / LOCK_FILE).read_text())["pid"] == live_pid
    # a dead holder: stale, taken over, and released after the block
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
    )
    lock_of(tmp_path, int(dead.stdout))
    with folder_lock(tmp_path, "study x"):
        held = json.loads((tmp_path / LOCK_FILE).read_text())
        assert held["pid"] == os.getpid() and held["command"] == "study x"
    assert not (tmp_path / LOCK_FILE).exists()
    # a lock from another host cannot be checked: honoured, and said so
    lock_of(tmp_path, 1, host="elsewhere")
    with pytest.raises(InputError, match="another host"):
        with folder_lock(tmp_path, "study x"):
            pass


def test_the_lock_is_released_when_the_block_fails(tmp_path):
    with pytest.raises(RuntimeError):
        with folder_lock(tmp_path, "study x"):
            raise RuntimeError("boom")
    assert not (tmp_path / LOCK_FILE).exists()


@pytest.mark.parametrize("command", ["study", "calibrate", "simulate"])
def test_a_second_command_into_a_held_folder_exits_2(
    tmp_path, live_pid, command
):
    out = tmp_path / "out"
    out.mkdir()
    lock_of(out, live_pid)
    target = {
        "study": ["smoke"],
        "calibrate": ["calibrate_machine_ramp"],
        "simulate": ["--terrain", "flat", "--duration", "0.2"],
    }[command]
    result = run_cli(command, *target, "--out", str(out))
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith(f"sprayer-drake: error: {out}: is in use")
    assert result.stderr.count("\n") == 1
    assert sorted(p.name for p in out.iterdir()) == [LOCK_FILE]


@pytest.mark.slow  # two simulations
def test_two_simulates_into_one_folder_at_once(tmp_path):
    """Started together: one finishes (exit 0), the other is refused in one
    line (exit 2) or, if it started after the first had finished, replaces
    the run whole; either way the folder holds one run's files, each of
    them from the same run, and no lock is left."""
    out = tmp_path / "out"
    args = ["simulate", "--terrain", "flat", "--out", str(out)]
    processes = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "sprayer_drake.cli",
                *args,
                "--duration",
                duration,
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for duration in ("0.4", "0.6")
    ]
    results = [(p.wait(timeout=300), p.stderr.read()) for p in processes]
    codes = sorted(code for code, _ in results)
    assert codes in ([0, 0], [0, 2]), results
    for code, err in results:
        if code == 2:
            assert "is in use by simulate" in err and err.count("\n") == 1
    assert sorted(p.name for p in out.iterdir()) == [
        "log.parquet",
        "metrics.json",
        "run.json",
    ]
    run = json.loads((out / "run.json").read_text())
    metrics = json.loads((out / "metrics.json").read_text())
    log = pd.read_parquet(out / "log.parquet")
    duration = run["scenario"]["duration_s"]
    assert log["time_s"].iloc[-1] == pytest.approx(duration)
    assert metrics["window_end_s"] == pytest.approx(duration)
