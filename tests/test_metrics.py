"""Units: metrics on synthetic signals with known answers."""

import numpy as np
import pandas as pd
import pytest

from sprayer_drake.analysis.metrics import (
    compute_metrics,
    metrics_window,
    rms,
    rms_accel_comfort,
    stroke_in_range_pct,
)
from sprayer_drake.core.naming import CORNERS


def test_rms_of_a_sine():
    t = np.linspace(0, 10, 100001)
    assert rms(3.0 * np.sin(2 * np.pi * 2 * t)) == pytest.approx(
        3.0 / np.sqrt(2), rel=1e-4)


def test_rms_accel_comfort_is_root_sum_square_of_zero_mean_rms():
    t = np.linspace(0, 10, 100001)
    ax = 1.0 * np.sin(2 * np.pi * t) + 5.0       # offset is removed
    ay = 2.0 * np.sin(2 * np.pi * 3 * t)
    az = 2.0 * np.sin(2 * np.pi * 5 * t) - 9.81
    expected = np.sqrt(0.5 * (1 + 4 + 4))
    assert rms_accel_comfort(ax, ay, az) == pytest.approx(expected, rel=1e-4)


def test_stroke_in_range():
    strokes = np.array([0.0, 50.0, -101.6, 101.7, -150.0, 160.0, 20.0, 0.0])
    assert stroke_in_range_pct(strokes, 101.6) == pytest.approx(62.5)
    assert stroke_in_range_pct(strokes, 152.4) == pytest.approx(87.5)


def synthetic_log(duration=10.0, fs=100.0):
    t = np.arange(0, duration + 1e-9, 1 / fs)
    cols = {"time_s": t, "x_m": t, "speed_m_s": np.ones_like(t),
            "chassis_roll_deg": np.where(t >= 5, 2.0, 0.0),
            "chassis_pitch_deg": np.zeros_like(t),
            "chassis_roll_rate_deg_s": np.zeros_like(t),
            "chassis_pitch_rate_deg_s": np.zeros_like(t),
            "cab_acc_x_m_s2": np.zeros_like(t),
            "cab_acc_y_m_s2": np.zeros_like(t),
            "cab_acc_z_m_s2": np.sin(2 * np.pi * t),
            "boom_height_R_outer_mm": 1270 + np.where(t >= 5, 10.0 * (
                (np.arange(len(t)) % 2) * 2 - 1), 500.0)}
    for i, c in enumerate(CORNERS):
        cols[f"stroke_{c}_mm"] = np.full_like(t, 50.0 * i)
        cols[f"stroke_rate_{c}_mm_s"] = np.full_like(t, 10.0 * (i + 1))
        cols[f"tire_fz_{c}_N"] = np.where(t >= 5, 40e3 + i, 99e3)
        cols[f"corner_height_{c}_mm"] = np.full_like(t, 1614.0)
        cols[f"cylinder_force_{c}_N"] = np.full_like(t, -30e3 * (i + 1))
    return pd.DataFrame(cols)


def test_metrics_use_the_window_after_initialisation():
    m = compute_metrics(synthetic_log(), start_s=5.0)
    assert m["window_start_s"] == 5.0
    assert m["max_tire_load_N"] == pytest.approx(40e3 + 3)   # 99 kN is before
    assert m["roll_rms_deg"] == pytest.approx(2.0)
    assert m["boom_height_std_mm"] == pytest.approx(10.0, rel=0.01)
    assert m["stroke_in_range_pct_101_6"] == pytest.approx(75.0)
    assert m["stroke_in_range_pct_152_4"] == pytest.approx(100.0)
    assert m["cylinder_force_max_N"] == pytest.approx(120e3)
    assert m["rms_accel_comfort_m_s2"] == pytest.approx(1 / np.sqrt(2),
                                                        rel=1e-2)
    # p95 of pooled |rates| 10, 20, 30, 40 mm/s
    assert m["stroke_rate_p95_mm_s"] == pytest.approx(40.0)


def test_short_run_is_measured_over_its_last_second():
    log = synthetic_log(duration=3.0)
    assert metrics_window(log, 5.0) == pytest.approx((2.0, 3.0))


def test_iso2631_metrics_of_a_vertical_sine():
    """A 4 Hz, 1 m/s^2 vertical sine at the seat: a_v = |Wk(4 Hz)|/sqrt(2)."""
    from sprayer_drake.analysis.comfort import weighting_response
    log = synthetic_log(duration=40.0, fs=200.0)
    t = log["time_s"].to_numpy()
    log["cab_acc_z_m_s2"] = np.sin(2 * np.pi * 4.0 * t)
    m = compute_metrics(log, start_s=5.0)
    expected = abs(weighting_response(4.0, "Wk")) / np.sqrt(2)
    assert m["iso2631_av_m_s2"] == pytest.approx(expected, rel=0.01)
    assert m["iso2631_awx_m_s2"] == 0.0
    assert m["iso2631_crest_factor_z"] == pytest.approx(np.sqrt(2), rel=0.01)
    # unweighted equation 1 sees the full 1/sqrt(2)
    assert m["rms_accel_comfort_m_s2"] == pytest.approx(1 / np.sqrt(2),
                                                        rel=1e-3)
