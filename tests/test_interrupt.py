"""The interrupt path of the local backend, below the CLI: Ctrl-C is the
study's process's to handle, and its abort ends every worker whatever state
the interrupt left the pool in (tests/test_faults.py has Ctrl-C end to
end)."""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from sprayer_drake.core.lock import LOCK_FILE
from sprayer_drake.core.paths import data_dir
from sprayer_drake.study.backends import LocalBackend
from sprayer_drake.study.spec import load_study
from sprayer_drake.study.worker import HANG_ENV, Task

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

SMOKE = data_dir("studies") / "smoke.yaml"


def start_simulate(out, duration_s: str, sigint=signal.SIG_DFL):
    """``sprayer-drake simulate`` on flat ground into ``out``, its stdout
    and stderr piped; SIGINT at ``sigint`` in the child (the default: as a
    terminal's foreground process takes it, even when the tests run as a
    background job that inherited it ignored)."""
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sprayer_drake.cli",
            "simulate",
            "--terrain",
            "flat",
            "--duration",
            duration_s,
            "--out",
            str(out),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, sigint),
    )


@pytest.fixture
def hanging(tmp_path, monkeypatch):
    """A LocalBackend whose one worker has started a run that hangs; its
    pid."""
    run = load_study(SMOKE).runs[0]
    monkeypatch.setenv(HANG_ENV, run.id)  # inherited by the worker
    backend = LocalBackend(1)
    folder = tmp_path / run.id
    folder.mkdir()
    future = backend.submit(
        Task(run.id, run.scenario_input, str(SMOKE), str(folder), "smoke")
    )
    deadline = time.monotonic() + 120
    while not any(e[0] == "start" for e in backend.events_now()):
        assert time.monotonic() < deadline, "the worker never started"
        time.sleep(0.05)
    (pid,) = backend.pools[0]._processes
    yield backend, future, pid
    backend.abort()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie (exited, not yet reaped) counts as gone
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_a_worker_ignores_ctrl_c_and_abort_ends_it(hanging):
    backend, future, pid = hanging
    os.kill(pid, signal.SIGINT)
    time.sleep(1.0)
    assert _alive(pid) and not future.done(), (
        "the worker took the study's interrupt"
    )
    backend.abort()
    assert not _alive(pid)


def test_abort_ends_the_workers_when_the_interrupt_left_the_pool_locked(
    hanging,
):
    """A KeyboardInterrupt inside ``submit`` can leave the pool's shutdown
    lock held; ``shutdown`` would then wait for it forever (the study's
    process hung, its worker sleeping on)."""
    backend, _, pid = hanging
    backend.pools[0]._shutdown_lock.acquire()
    aborting = threading.Thread(target=backend.abort, daemon=True)
    aborting.start()
    aborting.join(timeout=30)
    backend.pools[0]._shutdown_lock.release()
    assert not aborting.is_alive(), "abort waited on the pool's lock"
    assert not _alive(pid)


WATCHDOG_PROBE = """
import threading, time
import sprayer_drake.cli.interrupt as guard
guard.GRACE_S = 1.0
lock = threading.Lock()
lock.acquire()
with guard.interrupt_guard("sprayer-drake: interrupted; probe"):
    try:
        print("ready", flush=True)
        time.sleep(60)
    finally:
        lock.acquire()          # the unwinding waits forever
"""


def test_the_watchdog_ends_a_command_whose_unwinding_hangs():
    """Ctrl-C whose KeyboardInterrupt lands where unwinding waits on a lock
    nobody will release: the command still leaves, 130, with its
    message."""
    process = subprocess.Popen(
        [sys.executable, "-c", WATCHDOG_PROBE],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    assert process.stdout.readline().strip() == "ready"
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=30)
    assert process.returncode == 130, err
    assert "interrupted; probe" in err


@pytest.mark.parametrize("delay_s", [0.3, 0.5, 0.7, 0.9])
def test_ctrl_c_while_the_modules_import_is_one_line_and_130(
    tmp_path, delay_s
):
    """A Ctrl-C in the first second (Drake, numpy and pandas still
    importing; the whole import takes about 2.4 s here): exit 130, one
    line, no Python traceback, nothing written. Several instants, since
    what breaks depends on the module being imported (a compiled one
    turns the interrupt into an ImportError; see ``cli/launch.py``)."""
    out = tmp_path / "out"
    process = start_simulate(out, "1")
    time.sleep(delay_s)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr
    assert stderr.count("\n") == 1 and "interrupted" in stderr
    assert not out.exists()


def test_ctrl_c_ignored_at_start_stays_ignored_while_importing(tmp_path):
    """Started with SIGINT ignored (nohup, a non-interactive shell's
    background job): a SIGINT during the imports does not stop it."""
    out = tmp_path / "out"
    process = start_simulate(out, "0.2", sigint=signal.SIG_IGN)
    time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 0, stderr
    assert (out / "metrics.json").is_file()


@pytest.mark.parametrize(
    "signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)]
)
def test_an_interrupted_simulate_is_one_line_and_keeps_the_earlier_run(
    tmp_path, signum, code
):
    """Ctrl-C or SIGTERM while ``simulate`` runs: exit 130 or 143, one
    line, no traceback (a Ctrl-C used to print KeyboardInterrupt's from
    inside the plant); the folder's earlier run is untouched, no lock is
    left."""
    out = tmp_path / "out"
    out.mkdir()
    earlier = {"metrics.json": b'{"earlier": 1}', "run.json": b"{}"}
    for name, data in earlier.items():
        (out / name).write_bytes(data)
    process = start_simulate(out, "60")
    deadline = time.monotonic() + 120
    while not (out / LOCK_FILE).exists():  # past the imports, running
        assert time.monotonic() < deadline and process.poll() is None
        time.sleep(0.05)
    time.sleep(1.0)
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == code, stderr
    assert "Traceback" not in stderr
    assert stderr.count("\n") == 1 and "interrupted; nothing written" in stderr
    assert sorted(p.name for p in out.iterdir()) == sorted(earlier)
    for name, data in earlier.items():
        assert (out / name).read_bytes() == data


LIBRARY_ERROR_SCRIPT = """
import os, signal, sys, time
from sprayer_drake.cli.interrupt import interrupt_guard, interrupted_exit_code

def library_call():
    try:
        os.kill(os.getpid(), {signum})
        time.sleep(5.0)  # the handler raises here
    except KeyboardInterrupt:
        raise TypeError("incompatible function arguments") from None

try:
    with interrupt_guard("interrupted"):
        raise TypeError("a real one")
except TypeError:
    pass
else:
    sys.exit("an error with no signal before it was changed")
try:
    with interrupt_guard("interrupted"):
        library_call()
except KeyboardInterrupt as exc:
    assert isinstance(exc.__cause__, TypeError), exc.__cause__
    os._exit(interrupted_exit_code())  # before the watchdog's 15 s
sys.exit("the library's error was not taken as the interrupt")
"""


@pytest.mark.parametrize(
    "signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)]
)
def test_an_interrupt_a_library_raised_as_its_own_error_is_the_interrupt(
    signum, code
):
    """A signal that lands inside a compiled library's argument conversion
    can come out as the library's error (nanobind's ``TypeError:
    SetFromVector(): incompatible function arguments``, seen in the
    SIGTERM simulate test): the guard raises it as the interrupt, with
    the signal's exit code, and an error with no signal before it stays
    what it is. (In a child process: the guard's watchdog would end this
    one.)"""
    result = subprocess.run(
        [
            sys.executable,
            "-c",
            LIBRARY_ERROR_SCRIPT.format(signum=int(signum)),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == code, result.stderr
