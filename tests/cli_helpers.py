"""Helpers the command-line tests share."""

import subprocess
import sys


def run_cli(*args, cwd=None):
    """``python -m sprayer_drake.cli ARGS``, as a user runs it."""
    return subprocess.run(
        [sys.executable, "-m", "sprayer_drake.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


def write(tmp_path, text, name="s.yaml"):
    """``text`` written to ``tmp_path / name``; the path."""
    path = tmp_path / name
    path.write_text(text)
    return path


def assert_study_rejected(path, out, words):
    """``sprayer-drake study PATH --out OUT`` exits 2 with one line naming
    the file and containing ``words``, and writes nothing to ``out``."""
    result = run_cli("study", str(path), "--out", str(out))
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith(f"sprayer-drake: error: {path}: ")
    assert words in result.stderr and result.stderr.count("\n") == 1
    assert not out.exists()
