"""The report's active-suspension section (study/report/active.py): the
share of the ideal's improvement each run keeps, and the cylinder sizing,
from saved runs (synthetic RunLogs, no simulation)."""

import json

import numpy as np
import pytest
from test_figures_report import save_run, synthetic_log

from sprayer_drake.core.naming import CORNERS
from sprayer_drake.study.report import write_report
from sprayer_drake.study.report.active import retained_share


def test_retained_share():
    assert retained_share(10.0, 2.0, 6.0) == pytest.approx(0.5)
    assert retained_share(10.0, 2.0, 12.0) == pytest.approx(-0.25)
    assert retained_share(10.0, 10.0, 6.0) is None  # no ideal gain
    assert retained_share(10.0, 9.9, 6.0) is None  # under 2 %: noise
    assert retained_share(1.0, 2.0, 1.5) is None  # the ideal is worse
    assert retained_share(10.0, None, 6.0) is None


def with_corner_amplitude(log, amplitude_mm):
    log = log.copy()
    moving = np.clip(log["time_s"].to_numpy() - 5.0, 0.0, None)
    for i, c in enumerate(CORNERS):
        log[f"corner_height_{c}_mm"] = 1614.0 + amplitude_mm * np.sin(
            moving + i
        )
    return log


def test_the_section_reports_the_share_kept_and_the_sizing(tmp_path):
    runs = {
        "b": ("baseline", with_corner_amplitude(synthetic_log(False), 40)),
        "i": (
            "trajopt_replay",
            with_corner_amplitude(synthetic_log(True), 0.0),
        ),
        "a": ("active", with_corner_amplitude(synthetic_log(True), 20)),
    }
    scenarios = {
        k: save_run(tmp_path, k, log, susp)[0]
        for k, (susp, log) in runs.items()
    }
    study = {
        "name": "t",
        "runs": [
            {"id": k, "scenario": scenarios[k], "scenario_given": {}}
            for k in runs
        ],
        "comparisons": [],
        "retained": [{"baseline": "b", "ideal": "i", "runs": ["a"]}],
    }
    (tmp_path / "study.json").write_text(json.dumps(study))
    md = write_report(tmp_path)["markdown"].read_text()
    assert "the share of the ideal's improvement kept" in md
    row = next(
        line
        for line in md.splitlines()
        if line.startswith("| Corner height RMS")
    )
    # RMS of a sine: 40 / sqrt 2 against 20 / sqrt 2 with the ideal at 0
    assert "(50 %)" in row, row
    lines = md.splitlines()
    header = next(k for k, line in enumerate(lines) if "bore/rod" in line)
    sized = [
        line.split("|")[1].strip()
        for line in lines[header + 2 :]
        if line.startswith("|")
    ][:2]
    assert sized == ["i", "a"], "the ideal and the active run are sized"
    bores = [
        line.split("|")[4].strip() for line in lines[header + 2 : header + 4]
    ]
    assert all("/" in b for b in bores), bores


def test_the_bandwidth_delay_map_marks_a_diverged_point_unstable(tmp_path):
    base = with_corner_amplitude(synthetic_log(False), 40)
    ideal = with_corner_amplitude(synthetic_log(True), 0.0)
    scenarios = {
        "b": save_run(tmp_path, "b", base, "baseline")[0],
        "i": save_run(tmp_path, "i", ideal, "trajopt_replay")[0],
    }
    points = []
    for k, (bw, delay) in enumerate(
        [(2, 0.0), (20, 0.0), (2, 0.1), (20, 0.1)]
    ):
        run_id = f"p{k}"
        values = {
            "active.actuator.bandwidth_Hz": bw,
            "active.actuator.delay_s": delay,
        }
        points.append({"id": run_id, "values": values})
        if k == 2:  # diverged: a failed run, no metrics
            folder = tmp_path / "runs" / run_id
            folder.mkdir(parents=True)
            scenarios[run_id] = dict(scenarios["b"], suspension="active")
            (folder / "failed.json").write_text(
                json.dumps(
                    {"error": "state diverged", "scenario": scenarios[run_id]}
                )
            )
            continue
        scenarios[run_id] = save_run(
            tmp_path,
            run_id,
            with_corner_amplitude(synthetic_log(True), 10.0 * (k + 1)),
            "active",
        )[0]
    study = {
        "name": "t",
        "comparisons": [],
        "runs": [
            {"id": k, "scenario": v, "scenario_given": {}}
            for k, v in scenarios.items()
        ],
        "sweep": {
            "id": "p",
            "design": "grid",
            "points": points,
            "parameters": [
                "active.actuator.bandwidth_Hz",
                "active.actuator.delay_s",
            ],
        },
        "retained": [{"baseline": "b", "ideal": "i", "runs": ["p0"]}],
    }
    (tmp_path / "study.json").write_text(json.dumps(study))
    paths = write_report(tmp_path)
    md = paths["markdown"].read_text()
    assert (paths["figures"] / "active_map_aggressive.png").is_file()
    assert "1 of 4 points diverged" in md
