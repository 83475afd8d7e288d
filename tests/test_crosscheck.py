"""The trajectory-optimisation cross-check as a study: validation, the
saved plan, the report section, and bad limits through the CLI."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.paths import data_dir
from sprayer_drake.study.report import write_report
from sprayer_drake.study.report.crosscheck import compare, high_band_share
from sprayer_drake.study.runner import run_study
from sprayer_drake.study.spec import load_study

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

CROSSCHECK = data_dir("studies") / "trajopt_crosscheck.yaml"

# every tire on the fast tier: the subject is the cross-check's runs and
# report, not the tire
SMALL = """\
name: small_crosscheck
defaults: {terrain: flat, duration_s: 7.0, speed_m_s: 4.47,
           tire: {model: radial_spring},
           optimization: {tire: {model: radial_spring}}}
runs:
  - id: prismatic
    scenario: {suspension: optimized}
  - id: replay
    scenario: {suspension: trajopt_replay}
  - id: replay_stroke
    scenario: {suspension: trajopt_replay,
               trajopt: {limits: {stroke_m: 0.1016}}}
crosscheck:
  - {prismatic: prismatic, replay: replay, limited: [replay_stroke]}
"""


def test_shipped_crosscheck_study_loads():
    study = load_study(CROSSCHECK)
    assert len(study.crosscheck) == 2
    terrains = {study.run(c.replay).scenario.terrain for c in study.crosscheck}
    assert terrains == {"single_ramp", "aggressive"}
    for run in study.runs:
        if run.scenario.suspension == "trajopt_replay":
            assert "replay" in run.id


@pytest.mark.parametrize(
    "text, words",
    [
        (
            "name: t\n"
            "runs: [{id: plan, scenario: {suspension: trajopt_replay}}]\n",
            "runs[0].id: 'plan' replays an optimised plan: "
            "its id must contain 'replay'",
        ),
        (
            "name: t\nruns: [{id: a, scenario: {suspension: optimized}}]\n"
            "crosscheck: [{prismatic: a, replay: zz}]\n",
            "crosscheck[0].replay: 'zz' is not a run id",
        ),
        (
            "name: t\nruns: [{id: a}, {id: replay, scenario: {suspension: "
            "trajopt_replay}}]\n"
            "crosscheck: [{prismatic: a, replay: replay}]\n",
            "crosscheck[0].prismatic: 'a' must be a suspension: optimized "
            "run, it is baseline",
        ),
        (
            "name: t\nruns: [{id: a, scenario: {suspension: optimized}}, {id: "
            "replay, scenario: {suspension: trajopt_replay, "
            "terrain: single_ramp}}]"
            "\ncrosscheck: [{prismatic: a, replay: replay}]\n",
            "crosscheck[0]: the runs are on different terrains",
        ),
        (
            "name: t\n"
            "runs: [{id: a, scenario: {trajopt: {knot_period_s: 0.05}}}]\n",
            "runs[0].scenario.trajopt.knot_period_s: must lie in (0, 0.01] s",
        ),
        (
            "name: t\n"
            "runs: [{id: a, scenario: {trajopt: {limits: {stroke_m: -1}}}}]"
            "\n",
            "runs[0].scenario.trajopt.limits.stroke_m: must be >= 0",
        ),
    ],
)
def test_bad_crosscheck_definitions(tmp_path, text, words):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        load_study(path)
    assert words in str(info.value) and "\n" not in str(info.value)


def test_compare_finds_the_shared_slow_part():
    """Two signals that share a slow part and differ by 20 Hz rattle:
    raw r is low, r after the low-pass is ~1, and the rattle is the high
    band of the first."""
    fs = 500.0
    t = np.arange(0, 20, 1 / fs)
    slow = np.sin(2 * np.pi * 0.3 * t)
    rattle = 2.0 * np.sin(2 * np.pi * 20.0 * t)
    pair = compare(slow + rattle, slow, fs)
    assert pair.r < 0.6 and pair.r_low_pass > 0.99
    share, peak = high_band_share(slow + rattle, fs)
    assert share > 0.7 and peak == pytest.approx(20.0, abs=0.5)


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("crosscheck")
    path = folder / "small.yaml"
    path.write_text(SMALL)
    out = folder / "out"
    result = run_study(load_study(path), out, workers=1, progress=False)
    return out, result


def test_replay_runs_save_their_plan(small_study):
    out, result = small_study
    assert result.exit_code == 0
    for run_id in ("replay", "replay_stroke"):
        plan = pd.read_parquet(out / "runs" / run_id / "trajopt_plan.parquet")
        assert len(plan) == 701 and "cylinder_force_FL_N" in plan
        log = pd.read_parquet(out / "runs" / run_id / "log.parquet")
        assert "cylinder_feedback_force_FL_N" in log
    assert not (out / "runs" / "prismatic" / "trajopt_plan.parquet").exists()


def test_report_has_the_crosscheck(small_study):
    out, _ = small_study
    paths = write_report(out)
    text = paths["markdown"].read_text()
    assert "## Trajectory-optimisation cross-check" in text
    assert "r(a,b)" in text and "What each limit costs" in text
    assert "Comfort against boom stability" in text
    for kind in ("force", "stroke", "corner_height"):
        assert (out / "figures" / f"{kind}__crosscheck_flat.png").is_file()


def test_cli_infeasible_limit_exits_2_and_writes_nothing(tmp_path):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(
        "suspension: trajopt_replay\nterrain: single_ramp\n"
        "duration_s: 14\ntrajopt: {limits: {stroke_m: 0.05}}"
        "\n"
    )
    out = tmp_path / "out"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "sprayer_drake.cli",
            "simulate",
            "--scenario",
            str(scenario),
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1
    assert (
        "trajopt.limits: infeasible on single_ramp: stroke_m = 50.0 mm "
        "is too small" in result.stderr
    )
    assert not out.exists()
