"""Ensembles: a study's ``ensemble`` builds one baseline -> variant pair
per member of a members file, the report writes ``ensemble.csv`` from the
pairs' metrics and summarises it, and a bad members file is one line
naming the field."""

import math

import pandas as pd
import pytest
from cli_helpers import assert_study_rejected, run_cli, write

from sprayer_drake.study.report.ensemble import ENSEMBLE_METRICS
from sprayer_drake.study.spec import load_study

MEMBERS = "member,drive.acceleration_m_s2\nm0,2.0\nm1,1.5\nm2,3.0\n"
# (every tire on the fast tier: the subject is the ensemble, not the tire)
STUDY = """
name: ens
defaults: {terrain: flat, duration_s: 1.6, speed_m_s: 3.0,
           metrics_start_s: 0.2, log_period_s: 0.01, drive: {start_s: 0.2},
           tire: {model: radial_spring},
           optimization: {tire: {model: radial_spring}}}
runs:
  - id: baseline_flat
    scenario: {suspension: baseline}
  - id: optimized_flat
    scenario: {suspension: optimized}
ensemble:
  id: ens
  members: members.csv
  baseline: {suspension: baseline}
  variant: {suspension: optimized}
  paper:
    baseline: {max_tire_load_N: 40000, rms_accel_comfort_m_s2: 1.0}
    variant: {max_tire_load_N: 44000, rms_accel_comfort_m_s2: 0.5}
"""


def test_the_ensemble_expands_into_pairs_of_validated_runs(tmp_path):
    write(tmp_path, MEMBERS, "members.csv")
    study = load_study(write(tmp_path, STUDY))
    ids = study.run_ids
    assert ids[:2] == ["baseline_flat", "optimized_flat"]
    assert ids[2:] == [
        f"ens_{m}_{side}"
        for m in ("m0", "m1", "m2")
        for side in ("baseline", "variant")
    ]
    m1 = study.run("ens_m1_variant")
    assert m1.scenario.drive.acceleration_m_s2 == 1.5
    assert m1.scenario.suspension == "optimized"
    assert study.run("ens_m1_baseline").scenario.suspension == "baseline"
    pairs = {(c.baseline, c.variant) for c in study.comparisons}
    assert ("ens_m2_baseline", "ens_m2_variant") in pairs
    assert ("baseline_flat", "optimized_flat") in pairs
    # size: the first N members
    text = STUDY.replace(
        "members: members.csv", "members: members.csv\n  size: 2"
    )
    assert len(load_study(write(tmp_path, text, "two.yaml")).runs) == 2 + 4


@pytest.mark.parametrize(
    "members, change, words",
    [
        (
            MEMBERS,
            ("members.csv", "nope.csv"),
            "ensemble.members: no such file",
        ),
        (
            "name,drive.acceleration_m_s2\nm0,2\n",
            None,
            "ensemble.members: members.csv has no 'member' column",
        ),
        (
            "member,drive.acceleration\nm0,2\n",
            None,
            "column 'drive.acceleration': not a scenario field",
        ),
        (
            "member,drive.acceleration_m_s2\nm0,fast\n",
            None,
            "row 1: drive.acceleration_m_s2 is 'fast', not a finite number",
        ),
        (
            "member,drive.acceleration_m_s2\nm0,2\nm0,3\n",
            None,
            "row 2: member 'm0' is not a new folder-safe name",
        ),
        (
            "member,drive.acceleration_m_s2\nm0,-2\n",
            None,
            "member m0:",
        ),
        (
            MEMBERS,
            ("rms_accel_comfort_m_s2: 0.5}", "rms_accel_comfort_m_s2: x}"),
            "ensemble.paper.variant.rms_accel_comfort_m_s2: expected a "
            "finite number, got 'x'",
        ),
        (MEMBERS, ("  id: ens\n", "  id: ens\n  size: 9\n"), "ensemble.size"),
        (MEMBERS, ("  id: ens\n", "  id: ens\n  colour: red\n"), "colour"),
    ],
)
def test_a_bad_ensemble_is_one_line_naming_the_field(
    tmp_path, members, change, words
):
    write(tmp_path, members, "members.csv")
    text = STUDY if change is None else STUDY.replace(*change)
    assert_study_rejected(write(tmp_path, text), tmp_path / "out", words)


@pytest.mark.slow  # 8 short simulations
def test_the_report_writes_ensemble_csv_and_its_summary(tmp_path):
    write(tmp_path, MEMBERS, "members.csv")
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
    table = pd.read_csv(out / "ensemble.csv")
    assert list(table.columns) == [
        "member",
        "metric",
        "baseline",
        "optimized",
        "change_pct",
    ]
    assert sorted(table["member"].unique()) == ["m0", "m1", "m2"]
    # every row is its two runs' metrics, and the change follows from
    # them; a value is empty where its run has no such metric (the
    # baseline has no optimization tire to lift off), and so is the change
    for row in table.itertuples():
        b = pd.read_json(
            out / "runs" / f"ens_{row.member}_baseline" / "metrics.json",
            typ="series",
        )
        v = pd.read_json(
            out / "runs" / f"ens_{row.member}_variant" / "metrics.json",
            typ="series",
        )
        for value, run in ((row.baseline, b), (row.optimized, v)):
            if math.isnan(value):
                assert row.metric not in run
            else:
                assert value == pytest.approx(run[row.metric])
        if row.metric in b and row.metric in v:
            assert row.change_pct == pytest.approx(
                100 * (v[row.metric] - b[row.metric]) / abs(b[row.metric])
            )
        else:
            assert math.isnan(row.change_pct)
    # a row per member and metric: every reading of the three quantities
    assert sorted(table["metric"].unique()) == sorted(ENSEMBLE_METRICS)
    assert len(table) == 3 * len(ENSEMBLE_METRICS)
    assert (
        table[table["metric"] == "opt_tire_liftoff_fraction"]["optimized"]
        .notna()
        .all()
    )
    report = (out / "report.md").read_text()
    assert "The prediction as an ensemble" in report
    load = table[table["metric"] == "max_tire_load_N"]["change_pct"]
    assert f"{load.median():+.1f} %" in report
    assert "+10.0 %" in report  # the paper's change, from its values
    # the members stay out of the per-run sections: one Table 3
    assert "ens_m0_baseline" not in report.split("The prediction as")[0]
    assert not math.isnan(load.iloc[0])


SHIPPED = """member,metric,baseline,optimized,change_pct
best,max_tire_load_N,80000,60000,-25.0
best,rms_accel_comfort_m_s2,1.4,1.2,-14.285714285714286
second,max_tire_load_N,90000,63000,-30.0
second,rms_accel_comfort_m_s2,1.5,1.65,10.0
"""
SUMMARY_STUDY = """
name: shown
defaults: {terrain: flat, duration_s: 0.4}
runs:
  - id: baseline_flat
    scenario: {suspension: baseline}
ensemble_summary: {file: shipped.csv, study: ens.yaml}
"""


def test_a_shipped_ensemble_is_shown_without_rerunning(tmp_path):
    """``ensemble_summary``: another study's measured ensemble.csv in this
    study's report, its published values from that study's
    ``ensemble.paper``; nothing of it is run."""
    from sprayer_drake.study.report import write_report
    from sprayer_drake.study.runner import run_study

    write(tmp_path, MEMBERS, "members.csv")
    write(tmp_path, STUDY, "ens.yaml")
    write(tmp_path, SHIPPED, "shipped.csv")
    study = load_study(write(tmp_path, SUMMARY_STUDY))
    assert study.run_ids == ["baseline_flat"]  # the members are not run
    summary = study.ensemble_summary
    assert summary["members"] == ["best", "second"]
    assert summary["paper"]["variant"]["max_tire_load_N"] == 44000
    out = tmp_path / "out"
    assert run_study(study, out, workers=1, progress=False).exit_code == 0
    report = (out / "report.md").read_text()
    section = report.split("The prediction as an ensemble")[1]
    assert "Not rerun here: 2 members" in section
    # the load: medians of -25 and -30, no member with the paper's +10 %
    assert "| -27.5 % |" in section and "| 0 % |" in section
    # the comfort: one of two members with the paper's sign (-50 %)
    assert "| 50 % |" in section
    write_report(out)  # rebuilt from study.json alone, the same
    assert (out / "report.md").read_text() == report


@pytest.mark.parametrize(
    "change, words",
    [
        (("file: shipped.csv", "file: none.csv"), "ensemble_summary.file"),
        (("study: ens.yaml", "study: shipped.csv"), "ensemble_summary"),
        (("study: ens.yaml", "study: ens.yaml, x: 1"), "x"),
    ],
)
def test_a_bad_ensemble_summary_is_one_line(tmp_path, change, words):
    write(tmp_path, MEMBERS, "members.csv")
    write(tmp_path, STUDY, "ens.yaml")
    write(tmp_path, SHIPPED, "shipped.csv")
    text = SUMMARY_STUDY.replace(*change)
    assert_study_rejected(write(tmp_path, text), tmp_path / "out", words)


def test_a_shipped_ensemble_csv_with_wrong_columns_is_refused(tmp_path):
    write(tmp_path, MEMBERS, "members.csv")
    write(tmp_path, STUDY, "ens.yaml")
    write(tmp_path, "member,metric,change_pct\nbest,x,1\n", "shipped.csv")
    assert_study_rejected(
        write(tmp_path, SUMMARY_STUDY),
        tmp_path / "out",
        "shipped.csv: expected the columns member, metric, baseline",
    )
