"""Factorial studies (issue 42): every cell of the factors on every
terrain screened on the fast tier beside its terrain's baseline, then the
quoted cells the screen's numbers call for confirmed on the reference;
the report's sign map and signs.csv; bad input is one line naming the
field."""

import pandas as pd
import pytest
from cli_helpers import assert_study_rejected, run_cli, write

from sprayer_drake.study.factorial import (
    REFERENCE_SUFFIX,
    SCREEN_SUFFIX,
    Cell,
    confirmations,
    level_label,
)
from sprayer_drake.study.spec import load_study

STUDY = """
name: fac
defaults: {terrain: flat, duration_s: 1.6, speed_m_s: 3.0,
           metrics_start_s: 0.2, log_period_s: 0.01, drive: {start_s: 0.2}}
factorial:
  id: f
  baseline: {suspension: baseline}
  variant: {suspension: optimized}
  terrains:
    flat: {terrain: flat}
    slow: {terrain: flat, speed_m_s: 2.0}
  factors:
    k: {path: optimization.leg_stiffness_factor, levels: [1, 3]}
    damper: {path: optimization.cylinder_damper, levels: [false, true]}
  screen: {tire: {model: radial_spring}}
  confirm:
    quoted: [{k: 1, damper: false}, {k: 3, damper: true}]
    terrains: [flat]
    near_zero_points: 0
    always: [{damper: false}]
  paper:
    baseline: {max_tire_load_N: 40000, rms_accel_comfort_m_s2: 1.0,
               boom_height_std_mm: 100}
    variant: {max_tire_load_N: 44000, rms_accel_comfort_m_s2: 0.5,
              boom_height_std_mm: 80}
"""


def test_the_factorial_expands_into_screened_cells_and_baselines(tmp_path):
    study = load_study(write(tmp_path, STUDY))
    ids = study.run_ids
    # 2 terrains x (4 cells + 1 baseline), all screened
    assert len(ids) == 10
    assert all(i.endswith(SCREEN_SUFFIX) for i in ids)
    assert "f_flat_baseline__screen" in ids
    assert "f_slow_k3_damper1__screen" in ids
    run = study.run("f_slow_k3_damper1__screen")
    s = run.scenario
    assert s.suspension == "optimized" and s.speed_m_s == 2.0
    assert s.optimization.leg_stiffness_factor == 3.0
    assert s.optimization.cylinder_damper is True
    # the screening tier on every tire, the legs' too
    assert s.tire.model == "radial_spring"
    assert s.optimization.tire.model == "radial_spring"
    assert study.run("f_flat_baseline__screen").scenario.suspension == (
        "baseline"
    )


def test_the_screen_chooses_what_the_reference_confirms(tmp_path):
    study = load_study(write(tmp_path, STUDY))
    f = study.factorial
    # screened changes: k1 damper0 far from zero, k3 damper1 near zero
    values = {
        "f_flat_baseline__screen": 100.0,
        "f_flat_k1_damper0__screen": 150.0,
        "f_flat_k3_damper1__screen": 105.0,
    }

    def metric_of(run_id, name):
        return values.get(run_id, 120.0)

    # k1 damper0 is undamped (always); k3 damper1 is 5 points from zero,
    # confirmed once the band is wider than that, not before
    chosen = {(t, c.label) for t, c in confirmations(f, metric_of)}
    assert chosen == {("flat", "k1_damper0")}
    f.near_zero_points = 10.0
    chosen = {(t, c.label) for t, c in confirmations(f, metric_of)}
    assert chosen == {("flat", "k1_damper0"), ("flat", "k3_damper1")}
    # a screened run that did not finish is not confirmed
    values["f_flat_k1_damper0__screen"] = None
    chosen = {(t, c.label) for t, c in confirmations(f, metric_of)}
    assert ("flat", "k1_damper0") not in chosen


def test_the_nearest_cell_is_confirmed_too(tmp_path):
    study = load_study(
        write(
            tmp_path,
            STUDY.replace("near_zero_points: 0", "nearest_paper: true"),
        )
    )
    f = study.factorial
    # the paper: +10 %, -50 %, -20 %; k3 damper0 is nearest
    changes = {
        "k1_damper0": (50.0, 50.0, 50.0),
        "k1_damper1": (0.0, 0.0, 0.0),
        "k3_damper0": (12.0, -45.0, -18.0),
        "k3_damper1": (30.0, 30.0, 30.0),
    }
    metrics = ("max_tire_load_N", "rms_accel_comfort_m_s2")
    metrics += ("boom_height_std_mm",)

    def metric_of(run_id, name):
        cell = run_id.removeprefix("f_flat_").removesuffix(SCREEN_SUFFIX)
        if cell == "baseline" or cell not in changes:
            return 100.0
        return 100.0 + changes[cell][metrics.index(name)]

    chosen = {c.label for _, c in confirmations(f, metric_of)}
    assert "k3_damper0" in chosen and "k1_damper1" not in chosen


@pytest.mark.parametrize(
    "value, label", [(True, "1"), (False, "0"), (3.0, "3"), (0.2, "0p2")]
)
def test_levels_name_runs_safely(value, label):
    assert level_label(value) == label
    assert Cell((("r", value),)).label == f"r{label}"


@pytest.mark.parametrize(
    "change, words",
    [
        (("levels: [1, 3]", "levels: []"), "factorial.factors.k"),
        (
            ("[{k: 1, damper: false},", "[{k: 2, damper: false},"),
            "is not a level of k",
        ),
        (
            ("always: [{damper: false}]", "always: [{spring: 1}]"),
            "unknown factor 'spring'",
        ),
        (
            ("terrains: [flat]", "terrains: [hilly]"),
            "factorial.confirm.terrains",
        ),
        (("k: {path", "k: {colour: red, path"), "colour"),
        (
            (
                "    slow: {terrain: flat, speed_m_s: 2.0}\n",
                "    slow: {terrain: flat, member: m7}\n",
            ),
            "member",
        ),
        (("levels: [1, 3]", "levels: [1, 3, -1]"), "leg_stiffness_factor"),
        (
            ("{max_tire_load_N: 40000,", "{max_tire_load_N: lots,"),
            "factorial.paper.baseline.max_tire_load_N",
        ),
    ],
)
def test_a_bad_factorial_is_one_line_naming_the_field(tmp_path, change, words):
    assert_study_rejected(
        write(tmp_path, STUDY.replace(*change)), tmp_path / "out", words
    )


@pytest.mark.parametrize(
    "readings, words",
    [
        ("{max_tire_load: all_dynamic}", None),
        ("{max_tire_load: peak}", "unknown reading 'peak'"),
        ("{tire_load: all_dynamic}", "unknown Table 3 metric"),
    ],
)
def test_headline_readings_are_named_readings(tmp_path, readings, words):
    text = STUDY + f"headline_readings: {readings}\n"
    path = write(tmp_path, text)
    if words is None:
        study = load_study(path)
        assert study.headline_readings == {"max_tire_load": "all_dynamic"}
    else:
        assert_study_rejected(path, tmp_path / "out", words)


@pytest.mark.slow  # 10 screened and 2 reference short simulations
def test_a_factorial_screens_confirms_and_maps_the_signs(tmp_path):
    out = tmp_path / "out"
    result = run_cli(
        "study",
        str(write(tmp_path, STUDY)),
        "--out",
        str(out),
        "--workers",
        "2",
        "--no-progress",
        "--no-cache",
    )
    assert result.returncode == 0, result.stderr
    runs = sorted(p.name for p in (out / "runs").iterdir())
    reference = [r for r in runs if r.endswith(REFERENCE_SUFFIX)]
    # the undamped quoted cell on the quoted terrain, and its baseline
    assert reference == [
        "f_flat_baseline__reference",
        "f_flat_k1_damper0__reference",
    ]
    ref = load_study(write(tmp_path, STUDY))  # the screen alone
    assert len(runs) == len(ref.runs) + 2
    table = pd.read_csv(out / "signs.csv")
    row = table[
        (table.terrain == "flat")
        & (table.cell == "damper off, k 1")
        & (table.tier == "reference")
        & (table.metric == "max_tire_load_N")
    ].iloc[0]
    b = pd.read_json(
        out / "runs" / "f_flat_baseline__reference" / "metrics.json",
        typ="series",
    )
    v = pd.read_json(
        out / "runs" / "f_flat_k1_damper0__reference" / "metrics.json",
        typ="series",
    )
    assert row.baseline == pytest.approx(b["max_tire_load_N"])
    assert row.change_pct == pytest.approx(
        100 * (v["max_tire_load_N"] / b["max_tire_load_N"] - 1)
    )
    report = (out / "report.md").read_text()
    assert "What Table 3's signs rest on" in report
    # the confirmed cell's value is the reference's, marked R
    assert f"{row.change_pct:+.1f} % R" in report
    # the cells stay out of Table 3's per-comparison section
    assert "f_flat_k1_damper0__screen →" not in report


SIGNS_CSV = """terrain,cell,tier,metric,baseline,variant,change_pct,status
identified,"damper off, k 1",reference,max_tire_load_N,100,80,-20.0,ok
identified,"damper off, k 1",reference,rms_accel_comfort_m_s2,1,0.9,-10.0,ok
identified,"damper off, k 1",reference,boom_height_std_mm,100,80,-20.0,ok
identified,"damper off, k 1",reference,max_tire_load_all_N,100,110,10.0,ok
identified,"damper off, k 3",reference,max_tire_load_N,100,120,20.0,ok
identified,"damper off, k 3",reference,rms_accel_comfort_m_s2,1,1.5,50.0,ok
identified,"damper off, k 3",reference,boom_height_std_mm,100,90,-10.0,ok
identified,"damper on, k 3",reference,max_tire_load_N,100,,,rolled over
identified,"damper off, k 1",screen,max_tire_load_N,100,130,30.0,ok
"""
SUMMARY_STUDY = """
name: shown
defaults: {terrain: flat, duration_s: 0.4}
runs:
  - id: baseline_flat
    scenario: {suspension: baseline}
signs_summary: {file: signs.csv, study: fac.yaml}
"""


def test_a_shipped_signs_csv_says_what_the_papers_signs_need(tmp_path):
    """From a factorial's signs.csv: the defaults' changes on the
    reference, the cells where all three of the paper's signs hold (in
    the headline readings and in others), and the runs that are no
    result."""
    from sprayer_drake.study.report.context import ReportContext
    from sprayer_drake.study.report.signs import write_signs_summary

    write(tmp_path, SIGNS_CSV, "signs.csv")
    write(tmp_path, STUDY.replace("[1, 3]", "[1, 3]"), "fac.yaml")
    study = load_study(write(tmp_path, SUMMARY_STUDY)).to_dict()
    # the defaults: k 1, damper off (the scenario's)
    assert study["signs_summary"]["defaults"] == {"k": 1.0, "damper": False}
    ctx = ReportContext(tmp_path, study, [])
    write_signs_summary(ctx)
    text = ctx.doc.markdown()
    assert "What the paper's signs need" in text
    # the defaults on the reference, headline readings
    assert "identified: max_tire_load -20.0 %" in text
    # the paper here: +10 %, -50 %, -20 %. k 3 misses the comfort's sign
    # (+50 %) and k 1 the load's over the regular tires (-20 %); k 1 holds
    # all three with the load read over every tire (+10 %)
    assert (
        "All three of the paper's signs, on the reference: damper off, k 1 "
        "(the defaults) on identified, with the load read as all_total and "
        "the comfort as eq1." in text
    )
    assert "damper off, k 3 on identified" not in text
    assert "`sprayer-drake study fac` reruns it" in text
    assert "damper on, k 3 on identified (rolled over)" in text
    assert (
        "At the settings the paper's text supports, the paper's three "
        "signs appear only in readings other than the headline, on "
        "identified; in the headline readings they appear in no confirmed "
        "cell." in text
    )
    # the screen's numbers are not the reference's
    assert "+30.0 %" not in text
