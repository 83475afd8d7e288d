"""Helpers the command-line tests share."""

import io
import os
import subprocess
import sys
from contextlib import redirect_stderr, redirect_stdout


def run_cli(*args, cwd=None):
    """``python -m sprayer_drake.cli ARGS``, as a user runs it."""
    return subprocess.run(
        [sys.executable, "-m", "sprayer_drake.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


def run_cli_here(*args, cwd=None):
    """``sprayer-drake ARGS`` in this process: the command line's
    :func:`~sprayer_drake.cli.main.main`, which the console script runs
    once its imports are done, with stdout and stderr captured; the same
    result as :func:`run_cli` (an exception it raised instead of a
    one-line error fails the test as its traceback would). For the many
    bad-input cases whose subject is the message: a new process costs
    3-4 s of imports each. The process itself (the launcher, signals, the
    interpreter's exit) is tested through :func:`run_cli`."""
    from sprayer_drake.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    before = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with redirect_stdout(out), redirect_stderr(err):
            try:
                code = main([str(a) for a in args])
            except SystemExit as exc:  # (argparse's --help, --version)
                code = exc.code
    finally:
        os.chdir(before)
    return subprocess.CompletedProcess(
        ["sprayer-drake", *args], code, out.getvalue(), err.getvalue()
    )


def write(tmp_path, text, name="s.yaml"):
    """``text`` written to ``tmp_path / name``; the path."""
    path = tmp_path / name
    path.write_text(text)
    return path


def assert_study_rejected(path, out, words):
    """``sprayer-drake study PATH --out OUT`` exits 2 with one line naming
    the file and containing ``words``, and writes nothing to ``out`` (in
    this process: :func:`run_cli_here`)."""
    result = run_cli_here("study", str(path), "--out", str(out))
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith(f"sprayer-drake: error: {path}: ")
    assert words in result.stderr and result.stderr.count("\n") == 1
    assert not out.exists()
