"""Units: the boom metrics on synthetic series with known answers."""

import math

import numpy as np
import pandas as pd
import pytest
from test_metrics import synthetic_log

from sprayer_drake.analysis.boom_metrics import (
    F10_BAND_MM,
    F25_BAND_MM,
    count_episodes,
    height_metrics,
    height_rmsd_mm,
    owner_sensor,
    points_by_sensor,
    share_within_pct,
    true_height_sensors,
)
from sprayer_drake.analysis.metrics import compute_metrics, metric_names

TARGET_MM = 1270.0


def sine_about_target(amplitude_mm, n=200_001, periods=7):
    """``n`` samples of ``periods`` whole periods of a sine about the
    target (the last sample, a repeat of the first, left out)."""
    phase = np.linspace(0.0, 2 * np.pi * periods, n)[:-1]
    return TARGET_MM + amplitude_mm * np.sin(phase)


def test_rmsd_of_a_sine_about_the_target():
    assert height_rmsd_mm(
        sine_about_target(300.0), TARGET_MM
    ) == pytest.approx(300.0 / math.sqrt(2), rel=1e-4)
    # an offset counts: a constant 40 mm above the target
    assert height_rmsd_mm(
        np.full(10, TARGET_MM + 40.0), TARGET_MM
    ) == pytest.approx(40.0)


@pytest.mark.parametrize("amplitude_mm", [150.0, 300.0, 600.0])
def test_f10_f25_of_a_sine_follow_the_arcsine_distribution(amplitude_mm):
    """Share of time |A sin| <= b is (2/pi) arcsin(b/A)."""
    h = sine_about_target(amplitude_mm)
    for band in (F10_BAND_MM, F25_BAND_MM):
        expected = (
            100.0 * (2 / math.pi) * math.asin(min(1.0, band / amplitude_mm))
        )
        assert share_within_pct(h, TARGET_MM, band) == pytest.approx(
            expected, abs=0.05
        )


def test_f10_bound_is_inclusive_and_min_clearance_is_the_lowest_height():
    h = np.array(
        [
            TARGET_MM + 100.0,
            TARGET_MM - 100.0,
            TARGET_MM + 100.5,
            TARGET_MM - 250.0,
            12.0,
            TARGET_MM,
        ]
    )
    m = height_metrics(pd.DataFrame({"boom_height_X_mm": h}), "X", TARGET_MM)
    assert m["boom_f10_X_pct"] == pytest.approx(100 * 3 / 6)
    assert m["boom_f25_X_pct"] == pytest.approx(100 * 5 / 6)
    assert m["boom_min_clearance_X_mm"] == 12.0


def test_episodes_are_runs_of_true_samples_edges_included():
    assert count_episodes([]) == 0
    assert count_episodes([0, 0, 0]) == 0
    assert count_episodes([1, 1, 0, 0, 1, 0, 1, 1]) == 3
    assert count_episodes([0, 1, 0, 1]) == 2


def test_contact_points_belong_to_the_longest_matching_sensor():
    sensors = ("R", "R_outer", "center", "L_outer")
    assert owner_sensor("R_outer_tip", sensors) == "R_outer"
    assert owner_sensor("R_outer", sensors) == "R_outer"
    assert owner_sensor("R_inner_strut", sensors) == "R"
    assert owner_sensor("center_frame", sensors) == "center"
    assert owner_sensor("centerline", sensors) == "centerline"  # no "_"
    columns = [
        "boom_contact_force_R_outer_tip_N",
        "boom_height_R_outer_mm",
        "boom_contact_force_R_outer_hinge_N",
        "boom_point_height_R_outer_tip_mm",
        "boom_contact_force_center_frame_N",
    ]
    assert points_by_sensor(columns, sensors) == {
        "R_outer": ["R_outer_tip", "R_outer_hinge"],
        "center": ["center_frame"],
    }


def test_true_height_sensors_leave_the_readings_out():
    columns = [
        "time_s",
        "boom_height_L_outer_mm",
        "boom_height_measured_L_outer_mm",
        "boom_height_R_outer_mm",
        "boom_point_height_R_outer_tip_mm",
        "boom_sensors_valid",
    ]
    assert true_height_sensors(columns) == ["L_outer", "R_outer"]


def boom_log(target_m=1.0):
    """The synthetic RunLog (10 s at 100 Hz, window from 5 s) with boom
    contact points, breakaway angles and sensor readings."""
    log = synthetic_log()
    log.attrs["scenario"] = {"boom_target_height_m": target_m}
    i = np.arange(len(log))  # sample k is at t = k / 100 s

    def spells(*ranges, value=1.0):
        x = np.zeros(len(log))
        for a, b in ranges:
            x[(i >= a) & (i < b)] = value
        return x

    log["boom_height_L_outer_mm"] = 1100.0
    log["boom_height_center_mm"] = 1270.0
    tip = 300.0 * spells((450, 550), (720, 750), (990, 2000))
    tip[460] = 8000.0  # before the window
    hinge = 200.0 * spells((700, 730))
    hinge[710] = 5000.0
    log["boom_contact_force_R_outer_tip_N"] = tip
    log["boom_contact_force_R_outer_hinge_N"] = hinge + spells(
        (800, 820), value=0.5
    )  # below STRIKE_FORCE_N
    log["boom_point_height_R_outer_tip_mm"] = (
        30.0 - spells((460, 461), value=80.0) - spells((720, 721), value=45.0)
    )
    log["boom_contact_force_center_frame_N"] = 0.0
    log["breakaway_angle_R_deg"] = (
        spells((600, 650), value=12.0)
        + spells((470, 480), value=20.0)
        + spells((900, 920), value=3.0)
    )
    log["breakaway_angle_L_deg"] = 0.5
    alternating = 1270.0 + 10.0 * ((i % 2) * 2 - 1)
    valid = spells((600, 2000))
    log["boom_sensors_valid"] = valid
    log["boom_height_measured_R_outer_mm"] = np.where(
        valid > 0, alternating, 0.0
    )
    return log


def test_boom_metrics_of_a_run():
    m = compute_metrics(boom_log(), start_s=5.0)
    known = metric_names()
    assert [n for n in m if not known(n)] == []
    # numbers are finite; the load peaks' tire and event are words
    assert all(isinstance(v, str) and v or np.isfinite(v) for v in m.values())
    # target 1.0 m from the scenario: L_outer 100 mm above it, on the bound
    assert m["boom_height_rmsd_L_outer_mm"] == pytest.approx(100.0)
    assert m["boom_f10_L_outer_pct"] == 100.0
    assert m["boom_min_clearance_L_outer_mm"] == 1100.0
    # R_outer is the headline: 1260 mm at the 251 even samples of 5-10 s,
    # 1280 mm at the 250 odd ones
    assert m["boom_height_rmsd_mm"] == pytest.approx(
        math.sqrt((251 * 260.0**2 + 250 * 280.0**2) / 501)
    )
    assert m["boom_height_rmsd_mm"] == m["boom_height_rmsd_R_outer_mm"]
    assert m["boom_f10_pct"] == 0.0 and m["boom_f25_pct"] == 0.0
    assert m["boom_min_clearance_mm"] == pytest.approx(1260.0)
    # strikes: one from before the window, tip and hinge overlapping as
    # one, one to the window's end; 0.5 N is no contact
    assert m["boom_strike_count_R_outer"] == 3 == m["boom_strike_count"]
    assert m["boom_strike_time_R_outer_s"] == pytest.approx(0.50 + 0.50 + 0.11)
    assert m["boom_strike_time_s"] == m["boom_strike_time_R_outer_s"]
    assert m["boom_contact_force_max_N"] == 5000.0  # 8 kN is before
    assert m["boom_point_height_min_R_outer_mm"] == -15.0
    assert m["boom_strike_count_center"] == 0
    assert m["boom_contact_force_max_center_N"] == 0.0
    assert "boom_strike_count_L_outer" not in m  # no contact points
    assert m["boom_breakaway_events_R"] == 2
    assert m["boom_breakaway_angle_max_R_deg"] == 12.0
    assert m["boom_breakaway_events_L"] == 0
    assert m["boom_breakaway_angle_max_L_deg"] == 0.5


def test_the_target_defaults_to_the_papers():
    log = boom_log()
    log.attrs.pop("scenario")
    m = compute_metrics(log, start_s=5.0)
    assert m["boom_height_rmsd_L_outer_mm"] == pytest.approx(170.0)
    assert m["boom_f10_L_outer_pct"] == 0.0
    assert m["boom_f25_L_outer_pct"] == 100.0


def test_measured_height_counts_only_samples_after_initialisation():
    """The 0.0 logged before the first reading (5-6 s, in the window) is
    left out: the SD is that of 1270 +/- 10 mm."""
    log = boom_log()
    m = compute_metrics(log, start_s=5.0)
    assert m["boom_height_std_measured_R_outer_mm"] == pytest.approx(
        10.0, rel=0.01
    )
    assert "boom_height_rmsd_measured_R_outer_mm" not in m
    log["boom_sensors_valid"] = 0.0
    m = compute_metrics(log, start_s=5.0)
    assert not [n for n in m if "measured" in n]


def test_a_log_without_contact_or_breakaway_reports_neither():
    m = compute_metrics(synthetic_log(), start_s=5.0)
    assert "boom_height_rmsd_mm" in m
    assert not [
        n
        for n in m
        if n.startswith(
            ("boom_strike", "boom_contact", "boom_point", "boom_breakaway")
        )
    ]


@pytest.mark.slow
def test_a_short_run_before_the_sensors_initialise(settled_flat):
    """A 3.25 s simulated run: the sensors are never valid, so no
    measured-height metric; the true-height ones are there and finite."""
    m = compute_metrics(settled_flat)
    assert not [n for n in m if "measured" in n]
    for name in (
        "boom_height_rmsd_mm",
        "boom_f10_pct",
        "boom_f25_pct",
        "boom_min_clearance_mm",
    ):
        assert np.isfinite(m[name])
