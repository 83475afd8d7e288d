"""Calibration: recovering known parameters, resuming a killed calibration
to the same result, and bad input.

The scenario is cheap: 1.6 s on flat ground, launching at 0.2 s; two
parameters (the launch acceleration and the rebound damping) move the
launch's pitch and squat. Targets are the metrics of a run at known
values, with a 1 % tolerance. The recovery and the resume run on the fast
tire tier (their subject is the search, not the tire; the targets come
from the same tier); the screened calibration's base is the reference
tire, as its fidelity option needs."""

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
import yaml
from cli_helpers import run_cli

from sprayer_drake import compute_metrics, load_scenario, simulate
from sprayer_drake.calibration.spec import load_calibration
from sprayer_drake.core.errors import InputError

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

BASE = {
    "terrain": "flat",
    "duration_s": 1.6,
    "drive": {"start_s": 0.2},
    "speed_m_s": 3.0,
    "metrics_start_s": 0.2,
    "log_period_s": 0.01,
}
FAST = {**BASE, "tire": {"model": "radial_spring"}}
"""The recovery's scenario: BASE on the radial-spring tire."""
TRUTH = {
    "drive.acceleration_m_s2": 2.0,
    "air_spring.damping_rebound_N_s_m": 24000.0,
}
TARGETS = (
    "pitch_rate_rms_deg_s",
    "stroke_mean_FL_mm",
    "stroke_mean_RL_mm",
    "rms_accel_comfort_m_s2",
)


def calibration_file(folder, metric_targets, **changes):
    data = {
        "name": "recovery",
        "scenario": BASE,
        "parameters": {
            "drive.acceleration_m_s2": {
                "min": 1.0,
                "max": 3.0,
                "nominal": 1.5,
            },
            "air_spring.damping_rebound_N_s_m": {
                "min": 8000,
                "max": 40000,
                "nominal": 16000,
            },
        },
        "targets": {"metrics": metric_targets},
        "optimizer": {
            "sampler": "tpe",
            "trials": 10,
            "batch": 5,
            "seed": 1,
            "startup_trials": 6,
        },
        "sensitivity": {"step": 0.05, "refine": 2},
    }
    data.update(changes)
    path = folder / "calibration.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def targets():
    m = compute_metrics(simulate(load_scenario(None, {**FAST, **TRUTH})))
    return {
        k: {"value": float(m[k]), "tolerance": 0.01 * abs(float(m[k]))}
        for k in TARGETS
    }


@pytest.fixture(scope="module")
def recovered(targets, tmp_path_factory):
    folder = tmp_path_factory.mktemp("calibration")
    path = calibration_file(folder, targets, scenario=FAST)
    out = folder / "out"
    result = run_cli(
        "calibrate",
        str(path),
        "--out",
        str(out),
        "--workers",
        "2",
        "--no-progress",
    )
    assert result.returncode == 0, result.stderr
    return path, out


def test_calibrate_recovers_the_known_parameters(recovered):
    _, out = recovered
    best = yaml.safe_load((out / "best_scenario.yaml").read_text())
    assert best["drive"]["acceleration_m_s2"] == pytest.approx(
        TRUTH["drive.acceleration_m_s2"], rel=0.05
    )
    assert best["air_spring"]["damping_rebound_N_s_m"] == pytest.approx(
        TRUTH["air_spring.damping_rebound_N_s_m"], rel=0.05
    )
    # the best scenario is a ready-to-use scenario file
    load_scenario(out / "best_scenario.yaml")
    history = pd.read_csv(out / "history.csv")
    assert (history["kind"] == "search").sum() == 10
    assert (history["status"] == "ok").all()
    assert {"objective", "drive.acceleration_m_s2", *TARGETS} <= set(
        history.columns
    )
    report = (out / "report.md").read_text()
    assert "Identified" in report and "correlation" in report
    for name in ("convergence.png", "parameters.png", "correlation.png"):
        assert (out / "figures" / name).is_file()
    assert (out / "report.html").is_file()
    assert not (out / "best_terrain.yaml").exists()  # no terrain parameter


def test_a_calibration_keeps_its_workers_between_batches(recovered):
    """Every batch of evaluations (the search's, the polish's, the
    sensitivities') runs on the same two worker processes, not on two
    new ones per batch (each new one imports Drake and scipy first)."""
    _, out = recovered
    runs = list((out / "evaluations" / "runs").glob("*/run.json"))
    pids = {json.loads(p.read_text())["worker_pid"] for p in runs}
    assert len(runs) > 10 * 2 and len(pids) == 2


def test_a_killed_calibration_resumes_to_the_same_result(recovered, tmp_path):
    """Killed while its second batch runs, then resumed: the runs finished
    before the kill are not run again, and history and best equal the
    uninterrupted calibration's."""
    path, reference = recovered
    out = tmp_path / "out"
    command = [
        sys.executable,
        "-m",
        "sprayer_drake.cli",
        "calibrate",
        str(path),
        "--out",
        str(out),
        "--workers",
        "2",
        "--no-progress",
    ]
    process = subprocess.Popen(
        command,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    marker = out / "evaluations" / "runs" / "trial_0006" / "run.json"
    deadline = time.monotonic() + 300
    while not marker.exists() and time.monotonic() < deadline:
        assert process.poll() is None, "ended before it could be killed"
        time.sleep(0.2)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    finished = {
        p.parent.name: p.stat().st_mtime_ns
        for p in (out / "evaluations" / "runs").glob("*/run.json")
    }
    assert "trial_0006" in finished and "refine_1_step" not in finished
    result = run_cli(
        "calibrate",
        str(path),
        "--out",
        str(out),
        "--workers",
        "2",
        "--no-progress",
        "--resume",
    )
    assert result.returncode == 0, result.stderr
    for label, mtime in finished.items():
        assert (
            out / "evaluations" / "runs" / label / "run.json"
        ).stat().st_mtime_ns == mtime, f"{label} was run again"
    assert (out / "history.csv").read_bytes() == (
        reference / "history.csv"
    ).read_bytes()
    assert (out / "best_scenario.yaml").read_bytes() == (
        reference / "best_scenario.yaml"
    ).read_bytes()


def test_a_second_calibration_into_the_same_folder_needs_resume(recovered):
    path, out = recovered
    result = run_cli("calibrate", str(path), "--out", str(out))
    assert result.returncode == 2 and "--resume" in result.stderr


@pytest.mark.parametrize(
    "change, words",
    [
        (
            {"parameters": {"drive.acceleration": {"min": 1, "max": 2}}},
            "parameters.drive.acceleration: not a scenario field",
        ),
        (
            {"parameters": {"drive.acceleration_m_s2": {"min": 2, "max": 2}}},
            "parameters.drive.acceleration_m_s2: empty bounds",
        ),
        (
            {"parameters": {"terrain": {"min": 0, "max": 1}}},
            "parameters.terrain: a calibration parameter must be a number",
        ),
        (
            {
                "targets": {
                    "metrics": {"max_tire_load": {"value": 1, "tolerance": 1}}
                }
            },
            "targets.metrics.max_tire_load: names no metric",
        ),
        (
            {
                "targets": {
                    "metrics": {
                        "max_tire_load_N": {"value": 1, "tolerance": 0}
                    }
                }
            },
            "targets.metrics.max_tire_load_N.tolerance: must be > 0",
        ),
        ({"targets": {}}, "targets: name at least one metric or a series"),
        (
            {
                "targets": {
                    "series": {
                        "file": "missing.csv",
                        "channels": {"stroke_FL_mm": "s"},
                    }
                }
            },
            "targets.series.file: reference file does not exist",
        ),
        (
            {
                "targets": {
                    "series": {
                        "file": "measured.csv",
                        "channels": {"stroke_FL_mm": "nope"},
                    }
                }
            },
            "targets.series.channels.stroke_FL_mm: measured.csv has no column",
        ),
        (
            {
                "targets": {
                    "series": {
                        "file": "measured.csv",
                        "channels": {"stroke_FL_mm": "bad"},
                    }
                }
            },
            "holds values that are not finite numbers",
        ),
        (
            {"optimizer": {"sampler": "annealing"}},
            "optimizer.sampler: must be one of tpe, cmaes",
        ),
        ({"colour": "red"}, "colour: unknown field"),
        (
            {"fidelity": {"screen": "brush"}},
            "fidelity.screen: expected a tire template (hydroelastic, "
            "radial_spring), got 'brush'",
        ),
        (
            {"fidelity": {"screen": "hydroelastic"}},
            "fidelity.screen: screens on hydroelastic, the tire the base",
        ),
        (
            {"fidelity": {"screen": "radial_spring", "confirm": 0}},
            "fidelity.confirm: expected a whole number >= 1",
        ),
        (
            {"constraints": {"stop_episodes": {"max": 2}}},
            "constraints.stop_episodes: names no metric",
        ),
        (
            {
                "constraints": {
                    "extension_stop_episodes_FR": {"min": 3, "max": 2}
                }
            },
            "constraints.extension_stop_episodes_FR: empty bounds",
        ),
        (
            {"constraints": {"extension_stop_episodes_FR": {}}},
            "constraints.extension_stop_episodes_FR: give min, max or both",
        ),
    ],
)
def test_bad_calibration_is_one_line_naming_the_field(tmp_path, change, words):
    (tmp_path / "measured.csv").write_text(
        "time_s,s,bad\n0,1,1\n0.1,2,x\n0.2,3,3\n"
    )
    path = calibration_file(
        tmp_path,
        {"max_tire_load_N": {"value": 4e4, "tolerance": 1e3}},
        **change,
    )
    with pytest.raises(InputError) as info:
        load_calibration(path)
    message = str(info.value)
    assert message.startswith(f"{path}: ") and "\n" not in message
    assert words in message


def test_bad_calibration_exits_2_and_writes_nothing(tmp_path):
    path = calibration_file(
        tmp_path, {"max_tire_load": {"value": 4e4, "tolerance": 1e3}}
    )
    out = tmp_path / "out"
    result = run_cli("calibrate", str(path), "--out", str(out))
    assert result.returncode == 2, result.stderr
    assert result.stderr == (
        f"sprayer-drake: error: {path}: "
        "targets.metrics.max_tire_load: names no metric "
        "(see docs/schema.md, 'Metrics')\n"
    )
    assert not out.exists()


def test_screened_calibration_confirms_its_best_on_the_reference_tire(
    targets, tmp_path
):
    """fidelity: every search trial runs on the radial-spring tire, the
    best two distinct feasible ones again on the hydroelastic tire; the
    best is a confirmation, and best_scenario.yaml is on the reference."""
    path = calibration_file(
        tmp_path,
        targets,
        fidelity={"screen": "radial_spring", "confirm": 2},
        constraints={"extension_stop_episodes_FR": {"max": 0}},
        optimizer={"trials": 4, "batch": 4, "seed": 1, "startup_trials": 4},
        sensitivity={"step": 0.05, "refine": 0},
    )
    out = tmp_path / "out"
    result = run_cli(
        "calibrate",
        str(path),
        "--out",
        str(out),
        "--workers",
        "2",
        "--no-progress",
    )
    assert result.returncode == 0, result.stderr
    history = pd.read_csv(out / "history.csv")
    screened = history[history["kind"] != "confirm"]
    confirmed = history[history["kind"] == "confirm"]
    assert (screened["tier"] == "radial_spring").all()
    assert len(confirmed) == 2 and (confirmed["tier"] == "hydroelastic").all()
    # the confirmations are the two best screened evaluations, run again
    best_two = screened.sort_values("objective")["label"].head(2)
    assert sorted(confirmed["label"]) == sorted("confirm_" + best_two)
    runs = out / "evaluations" / "runs"
    for label in confirmed["label"]:
        run = yaml.safe_load((runs / label / "run.json").read_text())
        assert run["scenario"]["tire"]["model"] == "hydroelastic"
    first = yaml.safe_load((runs / "trial_0000" / "run.json").read_text())
    assert first["scenario"]["tire"]["model"] == "radial_spring"
    summary = yaml.safe_load((out / "calibration.json").read_text())
    assert summary["best"]["label"].startswith("confirm_")
    assert summary["best"]["tier"] == "hydroelastic"
    best = yaml.safe_load((out / "best_scenario.yaml").read_text())
    assert "tire" not in best  # the base's own (reference) tire
    report = (out / "report.md").read_text()
    assert "Screened and confirmed" in report
    assert "Identifiability from the search" in report
    assert (out / "figures" / "profiles.png").is_file()
