"""End to end through the command line, and its errors."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from cli_helpers import run_cli, run_cli_here, write

from sprayer_drake import compute_metrics, load_scenario, simulate

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses


def test_simulate_writes_log_and_metrics(tmp_path):
    out = tmp_path / "run"
    result = run_cli(
        "simulate",
        "--suspension",
        "baseline",
        "--terrain",
        "flat",
        "--duration",
        "0.6",
        "--out",
        str(out),
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("\n") == 1  # a one-line summary
    assert str(out) in result.stdout
    log = pd.read_parquet(out / "log.parquet")
    assert log["time_s"].iloc[-1] == pytest.approx(0.6)
    assert "corner_height_FR_mm" in log.columns
    metrics = json.loads((out / "metrics.json").read_text())
    assert "max_tire_load_N" in metrics
    run = json.loads((out / "run.json").read_text())
    assert run["scenario"]["terrain"] == "flat"
    assert sorted(p.name for p in out.iterdir()) == [
        "log.parquet",
        "metrics.json",
        "run.json",
    ]


def test_python_api_gives_the_cli_metrics(tmp_path):
    """compute_metrics(log), with no window given, uses the scenario's own
    metrics_start_s, as `simulate` does for metrics.json."""
    scenario = write(
        tmp_path, "terrain: flat\nduration_s: 0.6\nmetrics_start_s: 0.3\n"
    )
    out = tmp_path / "run"
    result = run_cli(
        "simulate", "--scenario", str(scenario), "--out", str(out)
    )
    assert result.returncode == 0, result.stderr
    cli_metrics = json.loads((out / "metrics.json").read_text())
    api_metrics = compute_metrics(simulate(load_scenario(scenario)))
    assert cli_metrics["window_start_s"] == 0.3
    assert api_metrics == cli_metrics


def test_optimized_run_notes_its_unconverged_metrics(tmp_path):
    out = tmp_path / "run"
    result = run_cli(
        "simulate",
        "--suspension",
        "optimized",
        "--terrain",
        "single_ramp",
        "--duration",
        "0.3",
        "--out",
        str(out),
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("\n") == 1
    (note,) = [
        line
        for line in result.stderr.splitlines()
        if line.startswith("sprayer-drake: note: ")
    ]
    assert "not converged at a 2 ms step: the max tire load is 2.2 %" in note
    run = json.loads((out / "run.json").read_text())
    assert run["numerics_caveats"] == [note.split("note: ", 1)[1]]


def test_help_explains_every_option():
    result = run_cli("simulate", "--help")
    assert result.returncode == 0
    for option in (
        "--scenario",
        "--suspension",
        "--terrain",
        "--duration",
        "--time-step",
        "--log-period",
        "--contact-model",
        "--tire",
        "--out",
    ):
        assert option in result.stdout


def test_the_tire_option_puts_every_tire_on_that_model(tmp_path):
    out = tmp_path / "fast"
    args = ["--suspension", "optimized", "--duration", "0.2"]
    result = run_cli_here(
        "simulate", *args, "--tire", "radial_spring", "--out", str(out)
    )
    assert result.returncode == 0, result.stderr
    scenario = json.loads((out / "run.json").read_text())["scenario"]
    assert scenario["tire"]["model"] == "radial_spring"
    assert scenario["optimization"]["tire"]["model"] == "radial_spring"


@pytest.mark.parametrize(
    "args, words",
    [
        (["--duration", "0"], "duration_s: must be a positive"),
        (["--duration", "-3"], "duration_s: must be a positive"),
        (["--duration", "soon"], "invalid float value"),
        (["--terrain", "moon"], "unknown terrain"),
        (["--terrain", "missing/field.yaml"], "terrain file does not exist"),
        (
            ["--suspension", "magic"],
            "suspension: must be one of baseline, optimized, trajopt_replay",
        ),
        (["--time-step", "-0.002"], "plant.time_step: must be > 0"),
        (["--tire", "brush"], "argument --tire: invalid choice: 'brush'"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, args, words):
    out = tmp_path / "never"
    result = run_cli_here("simulate", *args, "--out", str(out))
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1
    assert "Traceback" not in result.stderr
    assert words in result.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    "yaml_text, words",
    [
        ("dampnig: 3\n", "dampnig: unknown field"),
        ("hard_stop: {stiffness_N_m: -1.0e+6}\n", "hard_stop.stiffness_N_m"),
        ("model_url: nowhere/sprayer.sdf\n", "SDF model file does not exist"),
        ("tire: {model: brush}\n", "tire.model"),
        ("tire: {model: radial_spring, spokes: 1}\n", "tire.spokes"),
        (
            "tire: {model: radial_spring, slip_damping_factor: 2.0}\n",
            "tire.slip_damping_factor: must lie in (0, 1.5]",
        ),
        (
            "optimization: {tire: {model: radial_spring, friction: -1}}\n",
            "optimization.tire.friction",
        ),
    ],
)
def test_bad_scenario_file_exits_2(tmp_path, yaml_text, words):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(yaml_text)
    out = tmp_path / "never"
    result = run_cli_here(
        "simulate", "--scenario", str(scenario), "--out", str(out)
    )
    assert result.returncode == 2
    assert result.stderr.startswith(f"sprayer-drake: error: {scenario}: ")
    assert words in result.stderr and result.stderr.count("\n") == 1
    assert not out.exists()


def test_bad_input_is_one_line_from_the_console_script_too(tmp_path):
    """The bad-input cases of the tests run the command line in their own
    process (:func:`run_cli_here`); here one of each command goes through a
    new process, as a user runs it: exit code 2, one line, no traceback,
    nothing written."""
    scenario = write(tmp_path, "dampnig: 3\n", "bad.yaml")
    study = write(tmp_path, "name: s\nruns: []\n", "study.yaml")
    out = tmp_path / "never"
    png = tmp_path / "never.png"
    for args, words in (
        (["simulate", "--scenario", scenario], "dampnig: unknown field"),
        (["terrain", "show", "moon", "--out", png], "unknown terrain"),
        (["study", study], "runs"),
        (
            ["validate", "--run", tmp_path, "--reference", tmp_path / "r.csv"]
            + ["--channels", "x"],
            "--run: holds no finished run",
        ),
    ):
        if "--out" not in args:
            args = [*args, "--out", out]
        result = run_cli(*map(str, args))
        assert result.returncode == 2, (args, result.stderr)
        assert result.stderr.count("\n") == 1, result.stderr
        assert words in result.stderr and "Traceback" not in result.stderr
        assert not out.exists() and not png.exists()


def test_failed_simulation_exits_1_and_writes_nothing(tmp_path):
    """A 1 cm^3 air spring is far too stiff for the 2 ms step: the run blows
    up, and is reported as failed, not as a result."""
    scenario = tmp_path / "stiff.yaml"
    scenario.write_text("air_spring: {gas_volume_nominal_m3: 1.0e-6}\n")
    out = tmp_path / "never"
    result = run_cli(
        "simulate",
        "--scenario",
        str(scenario),
        "--duration",
        "2",
        "--out",
        str(out),
    )
    assert result.returncode == 1, result.stdout
    assert "simulation failed at t = " in result.stderr
    assert "nothing written" in result.stderr
    assert not out.exists()


def test_terrain_show_writes_a_png(tmp_path):
    out = tmp_path / "pics" / "ramp.png"
    result = run_cli(
        "terrain",
        "show",
        "single_ramp",
        "--out",
        str(out),
        "--x-range",
        "10",
        "40",
    )
    assert result.returncode == 0, result.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "single_ramp" in result.stdout and str(out) in result.stdout
    assert [p.name for p in out.parent.iterdir()] == ["ramp.png"]


@pytest.mark.parametrize(
    "args, words",
    [
        (["iso8608:Z"], "class must be one of A-H"),
        (["moon"], "unknown terrain"),
        (["nowhere.csv"], "terrain file does not exist"),
        (["flat", "--x-range", "5", "1"], "MIN < MAX"),
    ],
)
def test_terrain_show_bad_input(tmp_path, args, words):
    out = tmp_path / "t.png"
    result = run_cli_here("terrain", "show", *args, "--out", str(out))
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and words in result.stderr
    assert not out.exists()


def test_replay_is_a_self_contained_page(tmp_path):
    out = tmp_path / "run"
    result = run_cli(
        "simulate", "--duration", "0.3", "--replay", "--out", str(out)
    )
    assert result.returncode == 0, result.stderr
    html = (out / "replay.html").read_text()
    assert "<html" in html[:2000].lower()
    assert 'src="http' not in html and "src='http" not in html
    # the scene and its animation are embedded: well beyond an empty page
    from pydrake.geometry import Meshcat

    empty = len(Meshcat().StaticHtml())
    assert len(html) > empty + 50_000


def test_a_reader_that_closes_stdout_early_ends_quietly():
    """``sprayer-drake terrain analyse ... | head -1``: the reader closes
    the pipe before the report is written. Exit 141 (128 + SIGPIPE, as a
    Unix tool), no traceback on stderr."""
    read_end, write_end = os.pipe()
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sprayer_drake.cli",
            "terrain",
            "analyse",
            "aggressive_identified",
        ],
        stdout=write_end,
        stderr=subprocess.PIPE,
        text=True,
    )
    os.close(write_end)
    os.close(read_end)  # gone before the command prints its first line
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 141, stderr
    assert stderr == ""


def test_the_console_script_imports_what_each_command_imports_first():
    """Every project module a command imports inside its function is in
    :data:`COMMAND_IMPORTS` for that command, so the console script
    imports it while a Ctrl-C is still one line (cli/launch.py)."""
    import ast

    from sprayer_drake.cli.main import COMMAND_IMPORTS

    commands = {
        "simulate.py": ("simulate",),
        "study.py": ("study", "report", "calibrate"),
        "calibrate.py": ("calibrate",),
        "validate.py": ("validate",),
        "terrain.py": ("terrain",),
    }
    cli = Path(__file__).parents[1] / "sprayer_drake" / "cli"
    for name, owners in commands.items():
        tree = ast.parse((cli / name).read_text())
        functions = [
            n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)
        ]
        local = {
            node.module
            for f in functions
            for node in ast.walk(f)
            if isinstance(node, ast.ImportFrom)
            and (node.module or "").startswith("sprayer_drake.")
        }
        listed = {m for c in owners for m in COMMAND_IMPORTS[c]}
        assert local <= listed, (name, local - listed)


PARSER_ONLY = """
import sys
from sprayer_drake.cli.main import import_command, make_parser
make_parser()
others = ("optuna", "distributed", "matplotlib", "scipy.stats")
print(*sorted(m for m in others if m in sys.modules))
import_command(["calibrate", "x", "--out", "y"])
print("optuna" in sys.modules)
"""


def test_the_parser_leaves_the_commands_libraries_alone():
    """Building every command's parser imports none of the libraries only
    some commands use (2 s of each process's start); the console script
    imports a command's own (here calibrate's Optuna) before it runs."""
    result = subprocess.run(
        [sys.executable, "-c", PARSER_ONLY], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == ["", "True"]
