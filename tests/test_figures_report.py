"""Figures and the report, from synthetic RunLogs (no simulation)."""

import json
import re

import numpy as np
import pandas as pd
import pytest

from sprayer_drake.analysis import figures as F
from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.results.outputs import write_run_outputs
from sprayer_drake.scenario.load import scenario_from_dict
from sprayer_drake.sim.numerics import numerics_caveats
from sprayer_drake.study.report import load_saved, write_report
from sprayer_drake.study.report.numbers import rel_change

CORNERS = ("FL", "FR", "RL", "RR")
SENSORS = ("L_outer", "L_inner", "center", "R_inner", "R_outer")
PNG = b"\x89PNG\r\n\x1a\n"


def synthetic_log(
    optimized: bool,
    seed: int = 0,
    duration_s: float = 10.0,
    rate_hz: float = 100.0,
) -> pd.DataFrame:
    """A RunLog with the schema's columns and plausible-looking signals:
    the optimized one strokes far past the hard stops, rolls less, and has
    optimization tire loads that touch zero (lift-off)."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration_s + 1e-9, 1.0 / rate_hz)
    moving = np.clip(t - 5.0, 0.0, None)
    amp = 230.0 if optimized else 80.0
    cols = {
        "time_s": t,
        "x_m": 5.0 * moving,
        "y_m": 0.0 * t,
        "speed_m_s": np.where(t > 5.0, 5.36, 0.0),
        "chassis_roll_deg": (0.5 if optimized else 2.0) * np.sin(1.3 * moving),
        "chassis_pitch_deg": (0.4 if optimized else 1.5)
        * np.sin(0.9 * moving),
        "cab_acc_x_m_s2": rng.normal(0, 0.3, t.size),
        "cab_acc_y_m_s2": rng.normal(0, 0.4, t.size),
        "cab_acc_z_m_s2": rng.normal(0, 1.5 if optimized else 1.0, t.size),
    }
    for axis in "xyz":
        cols[f"cab_specific_force_{axis}_m_s2"] = cols[
            f"cab_acc_{axis}_m_s2"
        ] + (9.81 if axis == "z" else 0.0)
    cols["chassis_roll_rate_deg_s"] = np.gradient(cols["chassis_roll_deg"], t)
    cols["chassis_pitch_rate_deg_s"] = np.gradient(
        cols["chassis_pitch_deg"], t
    )
    for i, c in enumerate(CORNERS):
        stroke = amp * np.sin(0.8 * moving + i)
        if not optimized:
            stroke = np.clip(stroke, -101.6, 101.6)
        cols[f"stroke_{c}_mm"] = stroke
        cols[f"stroke_rate_{c}_mm_s"] = np.gradient(stroke, t)
        cols[f"tire_fz_{c}_N"] = 40e3 + 20e3 * np.sin(2.0 * moving + i)
        cols[f"corner_height_{c}_mm"] = 1614.0 + (
            2 if optimized else 40
        ) * np.sin(moving + i)
        force = 34e3 + (30e3 if optimized else 10e3) * np.sin(moving + i)
        cols[f"cylinder_force_{c}_N"] = force
        cols[f"air_spring_force_{c}_N"] = 0 * t if optimized else force
        cols[f"damper_force_{c}_N"] = 0 * t
        cols[f"hard_stop_force_{c}_N"] = 0 * t
        if optimized:
            cols[f"opt_tire_fz_{c}_N"] = np.clip(
                3e3 + 4e3 * np.sin(3 * moving + i), 0, None
            )
    for k, s in enumerate(SENSORS):
        cols[f"boom_height_{s}_mm"] = 1270.0 + (
            300 if optimized else 400
        ) * np.sin(0.7 * moving + k)
    return pd.DataFrame(cols)


SCENARIO = {
    "suspension": "baseline",
    "terrain": "aggressive",
    "speed_m_s": 5.36,
    "duration_s": 10.0,
    "boom_control": True,
    "boom_target_height_m": 1.27,
    "metrics_start_s": 5.0,
}


OPTIMIZED_AT_4_MS = {"plant": {"time_step": 0.004}, "log_period_s": 0.004}
"""The synthetic optimized runs are at the 4 ms option, which no
convergence study covers for that configuration: their runs carry a
numerics note for the report to list."""
CAVEAT = "not checked for convergence"


def save_run(out, run_id, log, suspension):
    scenario = dict(SCENARIO, suspension=suspension)
    if suspension == "optimized":
        scenario.update(OPTIMIZED_AT_4_MS)
    metrics = compute_metrics(log, 5.0)
    write_run_outputs(
        out / "runs" / run_id,
        log,
        metrics,
        {
            "scenario": scenario,
            "wall_time_s": 1.5,
            "real_time_factor": 6.7,
            "drake_version": "1.51.1",
            "python_version": "3.11",
            "package_version": "0.1.0",
            "numerics_caveats": numerics_caveats(
                scenario_from_dict(dict(scenario), "test")
            ),
        },
    )
    return scenario, metrics


@pytest.fixture(scope="module")
def logs():
    return {
        "baseline_aggressive": synthetic_log(False, 1),
        "optimized_aggressive": synthetic_log(True, 2),
    }


def test_each_figure_renders(logs):
    one = {"baseline_aggressive": logs["baseline_aggressive"]}
    figures = [
        F.stroke_figure(logs, "FR"),
        F.roll_figure(logs),
        F.pitch_figure(logs),
        F.boom_height_figure(logs, target_mm=1270),
        F.stroke_velocity_figure(logs),
        F.cylinder_force_figure(logs),
        F.opt_tire_load_figure(logs),
        F.stroke_coverage_figure(
            logs, paper={"optimized_aggressive": {101.6: 81.0, 152.4: 95.4}}
        ),
        F.stroke_figure(one),
    ]
    for fig in figures:
        assert fig is not None
        assert F.png_bytes(fig).startswith(PNG)
    # the hard stops are drawn on the stroke figure
    ax = figures[0].axes[0]
    assert {
        round(line.get_ydata()[0], 1)
        for line in ax.lines
        if line.get_linestyle() == "--"
    } == {101.6, -101.6}
    # the paper's points are on the coverage figure
    assert "paper 81 %" in {t.get_text() for t in figures[7].axes[0].texts}


def test_figures_degrade_when_a_configuration_is_missing(logs):
    partial = {
        "baseline_aggressive": logs["baseline_aggressive"],
        "optimized_aggressive": None,
    }
    fig = F.roll_figure(partial, title="Roll")
    title = fig._suptitle.get_text()
    assert "baseline_aggressive only" in title
    assert "optimized_aggressive is missing" in title
    # optimized-only columns absent: nothing to draw, not an error
    assert F.opt_tire_load_figure(partial) is None
    assert F.stroke_figure({"a": None, "b": None}) is None


def test_stroke_coverage_matches_the_metric(logs):
    log = logs["optimized_aggressive"]
    metrics = compute_metrics(log, 5.0)
    cov = F.stroke_coverage(log, [101.6, 152.4], 5.0)
    assert cov[0] == pytest.approx(metrics["stroke_in_range_pct_101_6"])
    assert cov[1] == pytest.approx(metrics["stroke_in_range_pct_152_4"])
    assert F.stroke_coverage(log, [0.0, 1e6], 5.0)[1] == 100.0


def test_save_png_writes_atomically(tmp_path, logs):
    path = tmp_path / "f" / "roll.png"
    F.save_png(F.roll_figure(logs), path)
    assert path.read_bytes().startswith(PNG)
    assert [p.name for p in path.parent.iterdir()] == ["roll.png"]


def test_relative_change():
    assert rel_change(81029, 95476) == pytest.approx(17.83, abs=0.01)
    assert rel_change(970.47, 781.46) == pytest.approx(-19.48, abs=0.01)
    assert rel_change(0.0, 1.0) is None and rel_change(None, 1.0) is None


@pytest.fixture(scope="module")
def synthetic_study(tmp_path_factory, logs):
    """A saved 'paper-like' study: baseline and optimized on aggressive, a
    failed optimized single-ramp run, and no baseline single-ramp run."""
    out = tmp_path_factory.mktemp("synthetic")
    runs = []
    for run_id, log in logs.items():
        suspension = run_id.split("_")[0]
        scenario, _ = save_run(out, run_id, log, suspension)
        runs.append(
            {
                "id": run_id,
                "scenario": scenario,
                "scenario_given": {"suspension": suspension},
            }
        )
    failed = out / "runs" / "optimized_single_ramp"
    failed.mkdir(parents=True)
    (failed / "failed.json").write_text(
        json.dumps(
            {
                "run_id": "optimized_single_ramp",
                "error_type": "SimulationFailed",
                "error": "simulation failed at t = 0.010 s: "
                "state became non-finite",
                "time_s": 0.01,
            }
        )
    )
    runs.append(
        {
            "id": "optimized_single_ramp",
            "scenario": dict(
                SCENARIO, suspension="optimized", terrain="single_ramp"
            ),
        }
    )
    runs.append(
        {
            "id": "baseline_single_ramp",
            "scenario": dict(SCENARIO, terrain="single_ramp"),
        }
    )
    study = {
        "name": "synthetic",
        "description": "made-up logs",
        "source": "x",
        "defaults": {"boom_control": True},
        "runs": runs,
        "comparisons": [
            {
                "baseline": "baseline_aggressive",
                "variant": "optimized_aggressive",
            },
            {
                "baseline": "baseline_single_ramp",
                "variant": "optimized_single_ramp",
            },
        ],
        "paper": {
            "baseline_aggressive": {
                "max_tire_load_N": 81029,
                "rms_accel_comfort_m_s2": 1.50,
                "boom_height_std_mm": 970.47,
            },
            "optimized_aggressive": {
                "max_tire_load_N": 95476,
                "rms_accel_comfort_m_s2": 2.19,
                "boom_height_std_mm": 781.46,
                "stroke_in_range_pct_101_6": 81.0,
                "stroke_in_range_pct_152_4": 95.4,
            },
        },
    }
    (out / "study.json").write_text(json.dumps(study))
    paths = write_report(out)
    return out, paths


def test_report_is_self_contained(synthetic_study):
    out, paths = synthetic_study
    text = paths["html"].read_text()
    sources = re.findall(r'src\s*=\s*["\']?([^"\'\s>]+)', text)
    assert sources and all(
        s.startswith("data:image/png;base64,") for s in sources
    )
    assert "http://" not in text and "https://" not in text
    assert "<link" not in text
    assert len(sources) == len(list((out / "figures").glob("*.png")))


def test_report_content(synthetic_study):
    out, paths = synthetic_study
    md = paths["markdown"].read_text()
    for words in (
        "## Study definition",
        "## Table 3",
        "81,029",
        "95,476",
        "+17.8 %",
        "-19.5 %",
        "## Stroke coverage",
        "81.00",
        "iso2631",
        "ISO a_v",
        "## Discussion",
        "## Failed runs",
        "state became non-finite",
        "baseline_single_ramp",
        "## Runs: times and versions",
        "1.51.1",
    ):
        assert words in md, words
    # figures referenced from OUT/figures, and they exist
    refs = re.findall(r"\]\((figures/[^)]+\.png)\)", md)
    assert refs and all((out / r).read_bytes().startswith(PNG) for r in refs)
    names = {r.split("/")[1].split("__")[0] for r in refs}
    assert {
        "stroke_FR",
        "roll",
        "pitch",
        "stroke_velocity",
        "boom_height_R_outer",
        "cylinder_force",
        "opt_tire_load",
        "stroke_coverage",
    } <= names
    # the answer first: Table 3 straight after the few lines of the head,
    # then the figures; the definition last, folded, the resolved
    # scenarios with it
    heads = [line for line in md.splitlines() if line.startswith("## ")]
    assert heads[0].startswith("## Table 3 beside the paper")
    assert heads.index("## Figures") < heads.index("## Study definition")
    assert heads[-1] == "## Study definition"
    tail = md.split("## Study definition", 1)[1]
    assert tail.count("<details>") == 2 and "```yaml" in tail
    assert "```yaml" not in md.split("## Study definition", 1)[0]
    discussion = md.split("## Discussion", 1)[1]
    assert (
        "the same direction" in discussion
        or "the opposite direction" in discussion
    )
    assert "1 run(s) failed (optimized_single_ramp)" in discussion
    assert "baseline_single_ramp has not been run" not in discussion
    # the optimized run at the 4 ms option is flagged, alone
    numerics = [
        line
        for line in md.splitlines()
        if line.startswith("- ") and CAVEAT in line
    ]
    assert len(numerics) == 1
    assert numerics[0].startswith("- optimized_aggressive: ")


def test_report_verdict_follows_the_numbers(synthetic_study, logs):
    out, paths = synthetic_study
    md = paths["markdown"].read_text()
    ours_b = compute_metrics(logs["baseline_aggressive"], 5.0)
    ours_v = compute_metrics(logs["optimized_aggressive"], 5.0)
    row = next(
        line
        for line in md.splitlines()
        if line.startswith("| Boom height std")
    )
    # synthetic optimized boom varies less: our change negative, as the
    # paper's (-19.5 %), and its size against the paper's
    assert ours_v["boom_height_std_mm"] < ours_b["boom_height_std_mm"]
    ours = 100 * (
        ours_v["boom_height_std_mm"] / ours_b["boom_height_std_mm"] - 1
    )
    ratio = ours / (100 * (781.46 / 970.47 - 1))
    assert row.rstrip().endswith(f"| sign held, {ratio:.2f} × the paper's |")


def test_report_without_study_json_infers_from_runs(tmp_path, logs):
    save_run(tmp_path, "b", logs["baseline_aggressive"], "baseline")
    save_run(tmp_path, "o", logs["optimized_aggressive"], "optimized")
    study, runs = load_saved(tmp_path)
    assert [r.id for r in runs] == ["b", "o"]
    assert study["comparisons"] == [{"baseline": "b", "variant": "o"}]
    paths = write_report(tmp_path)
    assert "b → o" in paths["markdown"].read_text()


def test_report_lists_a_shared_numerics_caveat_once(tmp_path, logs):
    save_run(tmp_path, "b", logs["baseline_aggressive"], "baseline")
    save_run(tmp_path, "o1", logs["optimized_aggressive"], "optimized")
    save_run(tmp_path, "o2", logs["optimized_aggressive"], "optimized")
    md = write_report(tmp_path)["markdown"].read_text()
    notes = [
        line
        for line in md.splitlines()
        if line.startswith("- ") and CAVEAT in line
    ]
    assert len(notes) == 1 and notes[0].startswith("- o1, o2: ")
