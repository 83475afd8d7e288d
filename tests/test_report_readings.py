"""Table 3 and the ensemble in every reading of the three quantities
(:mod:`sprayer_drake.analysis.readings`): the headline beside the paper's
values and in the tally, the other readings beside the paper's one change
per quantity, each with its verdict; from hand-made saved runs (a
metrics.json and a run.json each, no log, no simulation)."""

import json
from pathlib import Path

import pandas as pd
import pytest

from sprayer_drake.analysis.readings import READINGS
from sprayer_drake.study.report import write_report
from sprayer_drake.study.report.context import ReportContext
from sprayer_drake.study.report.ensemble import (
    ENSEMBLE_METRICS,
    write_summary_table,
)

SCENARIO = {
    "suspension": "baseline",
    "terrain": "aggressive",
    "speed_m_s": 5.36,
    "duration_s": 35.0,
    "metrics_start_s": 5.0,
}
PAPER = {
    "baseline": {
        "max_tire_load_N": 81029,
        "rms_accel_comfort_m_s2": 1.50,
        "boom_height_std_mm": 970.47,
    },
    "variant": {
        "max_tire_load_N": 95476,
        "rms_accel_comfort_m_s2": 2.19,
        "boom_height_std_mm": 781.46,
        "stroke_in_range_pct_101_6": 81.0,
    },
}
"""The paper's Table 3: +17.8 % load, +46.0 % comfort, -19.5 % boom."""

# (baseline, variant) per reading's metric; against the paper's signs:
BASELINE_VARIANT = {
    "max_tire_load_N": (80000.0, 60000.0),  # -25 %: missed
    "max_tire_dynamic_load_N": (30000.0, 36000.0),  # +20 %: held
    "max_tire_load_all_N": (80000.0, 64000.0),  # -20 %: missed
    "max_tire_dynamic_load_all_N": (30000.0, 45000.0),  # +50 %: held
    "rms_accel_comfort_m_s2": (1.40, 1.26),  # -10 %: missed
    "rms_accel_comfort_kinematic_m_s2": (1.00, 1.10),  # +10 %: held
    "iso2631_av_m_s2": (0.60, 0.90),  # +50 %: held
    "boom_height_std_mm": (900.0, 720.0),  # -20 %: held
    "boom_height_std_L_outer_mm": (800.0, 880.0),  # +10 %: missed
}
WORDS = {
    "max_tire_load": "max tire load",
    "comfort": "comfort",
    "boom_height_std": "boom height SD",
}
PAPER_CHANGE = {
    "max_tire_load": 100 * (95476 / 81029 - 1),
    "comfort": 100 * (2.19 / 1.50 - 1),
    "boom_height_std": 100 * (781.46 / 970.47 - 1),
}


def run_metrics(side: int, scale: float = 1.0) -> dict:
    """A run's metrics.json: every reading (``side`` 0 the baseline, 1
    the variant; ``scale`` multiplies the variant's), the load readings'
    peaks and the comfort readings' band shares."""
    metrics: dict = {}
    for metric, values in BASELINE_VARIANT.items():
        metrics[metric] = values[side] * (scale if side else 1.0)
    for stem in (
        "max_tire_load",
        "max_tire_dynamic_load",
        "max_tire_load_all",
        "max_tire_dynamic_load_all",
    ):
        metrics[f"{stem}_tire"] = ("FR", "opt_RL")[side]
        metrics[f"{stem}_time_s"] = (12.34, 20.5)[side]
        metrics[f"{stem}_event"] = ("stop impact", "ballast bounce")[side]
    for stem in ("rms_accel_comfort", "rms_accel_comfort_kinematic"):
        shares = ((5, 40, 30, 15, 10), (3, 55, 20, 12, 10))[side]
        for band, share in zip(
            ("0_0p5", "0p5_2", "2_8", "8_20", "20_80"), shares
        ):
            metrics[f"{stem}_band_{band}_hz_pct"] = float(share)
    metrics["stroke_in_range_pct_101_6"] = (100.0, 88.0)[side]
    metrics["stroke_in_range_pct_152_4"] = (100.0, 96.0)[side]
    if side:
        metrics["opt_tire_liftoff_fraction"] = 0.1
        metrics["opt_tire_liftoff_longest_s"] = 0.4
    return metrics


def save_run(out: Path, run_id: str, metrics: dict, suspension: str) -> dict:
    scenario = dict(SCENARIO, suspension=suspension)
    folder = out / "runs" / run_id
    folder.mkdir(parents=True)
    (folder / "metrics.json").write_text(json.dumps(metrics))
    (folder / "run.json").write_text(json.dumps({"scenario": scenario}))
    return {"id": run_id, "scenario": scenario}


def table3_report(out: Path, headline_readings=None) -> str:
    """The report of a study with one comparison, b -> v, beside the
    paper's Table 3; its markdown."""
    runs = [
        save_run(out, "b", run_metrics(0), "baseline"),
        save_run(out, "v", run_metrics(1), "optimized"),
    ]
    study = {
        "name": "readings",
        "runs": runs,
        "comparisons": [{"baseline": "b", "variant": "v"}],
        "paper": {"b": PAPER["baseline"], "v": PAPER["variant"]},
    }
    if headline_readings is not None:
        study["headline_readings"] = headline_readings
    (out / "study.json").write_text(json.dumps(study))
    return write_report(out)["markdown"].read_text()


def table_rows(md: str) -> list[list[str]]:
    """Every markdown table row's cells."""
    return [
        [cell.strip() for cell in line.strip().strip("|").split("|")]
        for line in md.splitlines()
        if line.startswith("|") and not line.startswith("|---")
    ]


def section(md: str, heading: str) -> str:
    return md.split(heading, 1)[1].split("\n## ", 1)[0]


def reading_row(md: str, quantity: str, reading: str) -> list[str]:
    """The row of ``reading`` of ``quantity`` in Table 3's readings."""
    table3 = section(md, "## Table 3 beside the paper")
    found = [
        row
        for row in table_rows(table3)
        if row[0] == quantity and row[1].split(" (")[0] == reading
    ]
    assert len(found) == 1, (quantity, reading, found)
    return found[0]


def headline_table(md: str) -> list[list[str]]:
    """The rows of the comparison's table beside the paper's values."""
    table3 = section(md, "## Table 3 beside the paper")
    return [row for row in table_rows(table3.split("### b → v", 1)[1]) if row][
        1:4
    ]


def expected_verdict(metric: str, quantity: str) -> str:
    b, v = BASELINE_VARIANT[metric]
    ours, paper = 100 * (v - b) / abs(b), PAPER_CHANGE[quantity]
    if (ours > 0) != (paper > 0):
        return "sign missed"
    return f"sign held, {abs(ours / paper):.2f} × the paper's"


def test_the_headline_row_and_every_other_reading_with_its_verdict(
    tmp_path,
):
    md = table3_report(tmp_path)
    # the table beside the paper: one headline row per quantity, named by
    # its reading and the paper's words, ours beside the paper's values
    load, comfort, boom = headline_table(md)
    assert load[0].startswith("Maximum vertical tire load [N] — ")
    assert "regular_total" in load[0] and "P:L90" in load[0]
    assert load[1:4] == ["80,000 → 60,000", "81,029 → 95,476", "-25.0 %"]
    assert load[5] == "sign missed"
    assert "eq1" in comfort[0] and comfort[1] == "1.40 → 1.26"
    assert "outer_right" in boom[0] and boom[1] == "900.0 → 720.0"
    # every reading of each quantity, the headline first, each with its
    # change, the paper's change for the quantity and its own verdict
    for quantity, readings in READINGS.items():
        for i, r in enumerate(readings):
            row = reading_row(md, WORDS[quantity], r.name)
            role = "headline" if i == 0 else "other reading"
            assert row[1] == f"{r.name} ({role})"
            b, v = BASELINE_VARIANT[r.metric]
            assert row[3] == f"{100 * (v - b) / abs(b):+.1f} %"
            assert row[4] == f"{PAPER_CHANGE[quantity]:+.1f} %"
            assert row[5] == expected_verdict(r.metric, quantity)
    # behind a load reading its peaks, behind a comfort reading its bands
    row = reading_row(md, "max tire load", "all_dynamic")
    assert row[6] == (
        "FR at 12.34 s (stop impact) → opt_RL at 20.50 s (ballast bounce)"
    )
    row = reading_row(md, "comfort", "eq1_kinematic")
    assert row[6] == "0.5–2 Hz 40 → 55 %, 2–8 Hz 30 → 20 %"
    # the tally counts the headlines alone: load and comfort missed
    assert "In numbers: 1 of 3 published baseline → variant changes" in md


def test_a_study_may_choose_another_headline(tmp_path):
    md = table3_report(tmp_path, {"max_tire_load": "all_dynamic"})
    load = headline_table(md)[0]
    assert load[0].startswith(
        "Maximum vertical tire dynamic load (above static), optimization "
        "tires too [N] — all_dynamic: "
    )
    # ours of that reading beside the paper's one value of the quantity
    assert load[1:4] == ["30,000 → 45,000", "81,029 → 95,476", "+50.0 %"]
    assert load[5] == "sign held, 2.80 × the paper's"
    assert reading_row(md, "max tire load", "all_dynamic")[1] == (
        "all_dynamic (headline)"
    )
    assert reading_row(md, "max tire load", "regular_total")[1] == (
        "regular_total (other reading)"
    )
    # the readings of the quantity: the chosen headline first
    table3 = section(md, "## Table 3 beside the paper")
    loads = [r[1] for r in table_rows(table3) if r[0] == "max tire load"]
    assert loads[0] == "all_dynamic (headline)" and len(loads) == 4
    # the tally follows the headline: now load held, comfort missed
    assert "In numbers: 2 of 3 published baseline → variant changes" in md


def test_a_verdict_is_missed_on_the_opposite_sign_and_held_on_the_same(
    tmp_path,
):
    md = table3_report(tmp_path)
    # the paper's load goes up: our regular_total goes down, regular_
    # dynamic up
    assert reading_row(md, "max tire load", "regular_total")[5] == (
        "sign missed"
    )
    ratio = 20.0 / PAPER_CHANGE["max_tire_load"]
    assert reading_row(md, "max tire load", "regular_dynamic")[5] == (
        f"sign held, {ratio:.2f} × the paper's"
    )
    # the paper's boom SD goes down: our right goes down, our left up
    ratio = -20.0 / PAPER_CHANGE["boom_height_std"]
    assert reading_row(md, "boom height SD", "outer_right")[5] == (
        f"sign held, {ratio:.2f} × the paper's"
    )
    assert reading_row(md, "boom height SD", "outer_left")[5] == (
        "sign missed"
    )


MEMBER_SCALES = {"m0": 1.0, "m1": 0.5, "m2": 1.5, "m3": 2.0}
"""Each member's variant readings are the hand-made variant's times its
scale: the dynamic load's change, +20 % at scale 1, is -40 % at 0.5 and
+80 %, +140 % at 1.5 and 2: 3 of 4 members with the paper's +17.8 %; the
left boom SD's, +10 % at 1, is -45, +65 and +120 %: 1 of 4 with the
paper's -19.5 %."""


@pytest.fixture
def ensemble_out(tmp_path):
    runs = []
    for name, scale in MEMBER_SCALES.items():
        runs.append(
            save_run(
                tmp_path, f"ens_{name}_baseline", run_metrics(0), "baseline"
            )
        )
        runs.append(
            save_run(
                tmp_path,
                f"ens_{name}_variant",
                run_metrics(1, scale),
                "optimized",
            )
        )
    study = {
        "name": "ens",
        "runs": runs,
        "comparisons": [
            {"baseline": f"ens_{m}_baseline", "variant": f"ens_{m}_variant"}
            for m in MEMBER_SCALES
        ],
        "ensemble": {
            "id": "ens",
            "members_file": "members.csv",
            "members": [{"member": m, "values": {}} for m in MEMBER_SCALES],
            "baseline": {"suspension": "baseline"},
            "variant": {"suspension": "optimized"},
            "paper": PAPER,
        },
    }
    (tmp_path / "study.json").write_text(json.dumps(study))
    write_report(tmp_path)
    return tmp_path


def test_ensemble_csv_has_a_row_for_every_reading_of_every_member(
    ensemble_out,
):
    table = pd.read_csv(ensemble_out / "ensemble.csv")
    metrics = [r.metric for readings in READINGS.values() for r in readings]
    assert len(metrics) == 9 and set(metrics) <= set(ENSEMBLE_METRICS)
    for name, scale in MEMBER_SCALES.items():
        rows = table[table["member"] == name].set_index("metric")
        assert list(rows.index) == list(ENSEMBLE_METRICS)
        for m in metrics:
            b, v = BASELINE_VARIANT[m]
            assert rows.loc[m, "baseline"] == pytest.approx(b)
            assert rows.loc[m, "optimized"] == pytest.approx(v * scale)
            assert rows.loc[m, "change_pct"] == pytest.approx(
                100 * (v * scale - b) / b
            )
        # the variant's lift-off, the baseline has no optimization tire
        lift = rows.loc["opt_tire_liftoff_fraction"]
        assert lift["optimized"] == pytest.approx(0.1)
        assert pd.isna(lift["baseline"]) and pd.isna(lift["change_pct"])


def summary_rows(md: str) -> dict[tuple[str, str], list[str]]:
    text = section(md, "## The prediction as an ensemble")
    # (quantity, reading), or (quantity, metric) for a variant value
    return {
        (row[0], row[2] if row[1] == "—" else row[1]): row
        for row in table_rows(text)[1:]
    }


def test_the_summary_gives_each_reading_its_share_of_the_paper_sign(
    ensemble_out,
):
    md = (ensemble_out / "report.md").read_text()
    rows = summary_rows(md)
    # the dynamic load: +20, -40, +80, +140 %: 3 of 4 with the paper's +
    row = rows[("max tire load", "regular_dynamic (other reading)")]
    assert row[3] == "+20.0 %"  # the best member, m0
    assert row[4] == "+50.0 %"  # the median of the four
    assert row[6] == "75 %"
    assert row[7] == f"{PAPER_CHANGE['max_tire_load']:+.1f} %"
    assert row[8].startswith("sign held")
    # the left boom SD: +10, -45, +65, +120 %: 1 of 4 with the paper's -
    row = rows[("boom height SD", "outer_left (other reading)")]
    assert row[6] == "25 %" and row[8] == "sign missed"
    # the headline first, marked so, then the quantity's other readings:
    # the total load -25, -62.5, +12.5, +50 %: 2 of 4
    keys = list(rows)
    assert keys[0] == ("max tire load", "regular_total (headline)")
    assert rows[keys[0]][6] == "50 %"
    assert keys[4] == ("comfort", "eq1 (headline)")
    assert keys[7] == ("boom height SD", "outer_right (headline)")
    # the lift-off, the variant's values
    lift = [row for key, row in rows.items() if key[0] == "lift-off"]
    assert [row[2] for row in lift] == [
        "Share of the window with an optimization tire lifted off [-] "
        "(variant)",
        "Longest optimization tire lift-off [s] (variant)",
    ]
    assert [row[3] for row in lift] == ["0.1", "0.4"]
    # the Discussion's verdict line: per reading, the headline first
    line = next(
        item
        for item in md.split("## Discussion", 1)[1].splitlines()
        if "Over the ensemble's 4 members" in item
    )
    assert line.index("regular_total (headline) 50 %") < line.index(
        "regular_dynamic 75 %"
    )
    assert "outer_right (headline) 50 %" in line
    assert "outer_left 25 %" in line


def test_the_summary_leaves_out_readings_without_rows(tmp_path):
    """An ensemble.csv written before the readings (the shipped one):
    the headline names alone."""
    rows = [
        {
            "member": m,
            "metric": "max_tire_load_N",
            "baseline": 80000.0,
            "optimized": v,
            "change_pct": 100 * (v / 80000.0 - 1),
        }
        for m, v in (("a", 60000.0), ("b", 90000.0))
    ]
    ctx = ReportContext(tmp_path, {}, [])
    write_summary_table(ctx, rows, "a", PAPER, 2)
    table = table_rows(ctx.doc.markdown())
    assert [row[1] for row in table[1:]] == ["regular_total (headline)"]
    assert table[1][6] == "50 %"
