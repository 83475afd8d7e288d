"""Units: metrics on synthetic signals with known answers."""

import numpy as np
import pandas as pd
import pytest

from sprayer_drake.analysis.comfort import weighting_response
from sprayer_drake.analysis.metrics import (
    compute_metrics,
    first_compression,
    metrics_window,
    rms,
    rms_accel_comfort,
    stroke_in_range_pct,
)
from sprayer_drake.core.naming import CORNERS


def test_rms_of_a_sine():
    t = np.linspace(0, 10, 100001)
    assert rms(3.0 * np.sin(2 * np.pi * 2 * t)) == pytest.approx(
        3.0 / np.sqrt(2), rel=1e-4
    )


def test_rms_accel_comfort_is_root_sum_square_of_zero_mean_rms():
    t = np.linspace(0, 10, 100001)
    ax = 1.0 * np.sin(2 * np.pi * t) + 5.0  # offset is removed
    ay = 2.0 * np.sin(2 * np.pi * 3 * t)
    az = 2.0 * np.sin(2 * np.pi * 5 * t) - 9.81
    expected = np.sqrt(0.5 * (1 + 4 + 4))
    assert rms_accel_comfort(ax, ay, az) == pytest.approx(expected, rel=1e-4)


def test_stroke_in_range():
    strokes = np.array([0.0, 50.0, -101.6, 101.7, -150.0, 160.0, 20.0, 0.0])
    assert stroke_in_range_pct(strokes, 101.6) == pytest.approx(62.5)
    assert stroke_in_range_pct(strokes, 152.4) == pytest.approx(87.5)


G = 9.81


def synthetic_log(duration=10.0, fs=100.0):
    t = np.arange(0, duration + 1e-9, 1 / fs)
    cols = {
        "time_s": t,
        "x_m": t,
        "speed_m_s": np.ones_like(t),
        "chassis_roll_deg": np.where(t >= 5, 2.0, 0.0),
        "chassis_pitch_deg": np.zeros_like(t),
        "chassis_roll_rate_deg_s": np.zeros_like(t),
        "chassis_pitch_rate_deg_s": np.zeros_like(t),
        "cab_acc_x_m_s2": np.zeros_like(t),
        "cab_acc_y_m_s2": np.zeros_like(t),
        "cab_acc_z_m_s2": np.sin(2 * np.pi * t),
        "boom_height_R_outer_mm": 1270
        + np.where(t >= 5, 10.0 * ((np.arange(len(t)) % 2) * 2 - 1), 500.0),
    }
    for i, c in enumerate(CORNERS):
        cols[f"stroke_{c}_mm"] = np.full_like(t, 50.0 * i)
        cols[f"stroke_rate_{c}_mm_s"] = np.full_like(t, 10.0 * (i + 1))
        cols[f"tire_fz_{c}_N"] = np.where(t >= 5, 40e3 + i, 99e3)
        cols[f"corner_height_{c}_mm"] = np.full_like(t, 1614.0)
        cols[f"cylinder_force_{c}_N"] = np.full_like(t, -30e3 * (i + 1))
    return with_level_seat_accelerometer(pd.DataFrame(cols))


def with_level_seat_accelerometer(log):
    """The specific-force columns of a cab that stays level: the kinematic
    acceleration with +g along z."""
    for axis in "xyz":
        log[f"cab_specific_force_{axis}_m_s2"] = log[
            f"cab_acc_{axis}_m_s2"
        ] + (G if axis == "z" else 0.0)
    return log


def test_metrics_use_the_window_after_initialisation():
    m = compute_metrics(synthetic_log(), start_s=5.0)
    assert m["window_start_s"] == 5.0
    assert m["max_tire_load_N"] == pytest.approx(40e3 + 3)  # 99 kN is before
    assert m["roll_rms_deg"] == pytest.approx(2.0)
    assert m["boom_height_std_mm"] == pytest.approx(10.0, rel=0.01)
    assert m["stroke_in_range_pct_101_6"] == pytest.approx(75.0)
    assert m["stroke_in_range_pct_152_4"] == pytest.approx(100.0)
    assert m["cylinder_force_max_N"] == pytest.approx(120e3)
    assert m["rms_accel_comfort_m_s2"] == pytest.approx(
        1 / np.sqrt(2), rel=1e-2
    )
    # p95 of pooled |rates| 10, 20, 30, 40 mm/s
    assert m["stroke_rate_p95_mm_s"] == pytest.approx(40.0)


def test_short_run_is_measured_over_its_last_second():
    log = synthetic_log(duration=3.0)
    assert metrics_window(log, 5.0) == pytest.approx((2.0, 3.0))


def test_iso2631_metrics_of_a_vertical_sine():
    """A 4 Hz, 1 m/s^2 vertical sine at the seat: a_v = |Wk(4 Hz)|/sqrt(2)."""
    log = synthetic_log(duration=40.0, fs=200.0)
    t = log["time_s"].to_numpy()
    log["cab_acc_z_m_s2"] = np.sin(2 * np.pi * 4.0 * t)
    m = compute_metrics(with_level_seat_accelerometer(log), start_s=5.0)
    expected = abs(weighting_response(4.0, "Wk")) / np.sqrt(2)
    assert m["iso2631_av_m_s2"] == pytest.approx(expected, rel=0.01)
    assert m["iso2631_awx_m_s2"] == 0.0
    assert m["iso2631_crest_factor_z"] == pytest.approx(np.sqrt(2), rel=0.01)
    # unweighted equation 1 sees the full 1/sqrt(2)
    assert m["rms_accel_comfort_m_s2"] == pytest.approx(
        1 / np.sqrt(2), rel=1e-3
    )
    assert m["iso2631_mtvv_z_m_s2"] == pytest.approx(expected, rel=0.02)
    assert m["iso2631_av_kinematic_m_s2"] == pytest.approx(
        m["iso2631_av_m_s2"]
    )  # a level cab: gravity is only an offset


def test_comfort_is_measured_on_what_a_seat_accelerometer_reads():
    """A cab rocking +/-5 deg in roll at 1 Hz with no translation: the
    kinematic acceleration is zero, the accelerometer's lateral reading is
    g sin(roll), and equation 1 and ISO 2631-1 see it."""
    log = synthetic_log(duration=40.0, fs=200.0)
    t = log["time_s"].to_numpy()
    roll = np.radians(5.0) * np.sin(2 * np.pi * t)
    log["cab_acc_z_m_s2"] = 0.0
    log["cab_specific_force_x_m_s2"] = 0.0
    log["cab_specific_force_y_m_s2"] = G * np.sin(roll)
    log["cab_specific_force_z_m_s2"] = G * np.cos(roll)
    m = compute_metrics(log, start_s=5.0)
    assert m["rms_accel_comfort_kinematic_m_s2"] == 0.0
    lateral = G * np.sin(np.radians(5.0)) / np.sqrt(2)  # 0.605 m/s^2
    assert m["rms_accel_comfort_m_s2"] == pytest.approx(lateral, rel=0.01)
    assert m["iso2631_awy_m_s2"] == pytest.approx(
        lateral * abs(weighting_response(1.0, "Wd")), rel=0.02
    )
    assert m["iso2631_av_kinematic_m_s2"] == 0.0


def test_stop_episodes_are_counted_merged_and_timed():
    """Two spells at the extension stop 0.1 s apart are one episode; a
    third, 5 s later, another; the compression stop is never reached."""
    log = synthetic_log(duration=20.0, fs=100.0)
    t = log["time_s"].to_numpy()
    stroke = np.zeros_like(t)
    stroke[(t >= 8.0) & (t < 8.5)] = 105.0
    stroke[(t >= 8.6) & (t < 9.0)] = 103.0  # a bounce: same episode
    stroke[(t >= 14.0) & (t < 14.2)] = 101.6  # at the stop counts
    log["stroke_FR_mm"] = stroke
    m = compute_metrics(log, start_s=5.0)
    assert m["extension_stop_episodes_FR"] == 2
    assert m["extension_stop_episode_1_FR_s"] == pytest.approx(
        0.5 * (8.0 + 8.99)
    )
    assert m["extension_stop_episode_2_FR_s"] == pytest.approx(
        0.5 * (14.0 + 14.19)
    )
    assert "extension_stop_episode_3_FR_s" not in m
    assert m["extension_stop_s_FR"] == pytest.approx(0.5 + 0.4 + 0.2)
    assert m["compression_stop_episodes_FR"] == 0
    # FL's synthetic stroke is 0, RR's a constant 150 mm: one long episode
    assert m["extension_stop_episodes_FL"] == 0
    assert m["extension_stop_episodes_RR"] == 1


@pytest.mark.slow
def test_every_metric_a_run_produces_is_a_known_name(
    settled_flat, settled_flat_optimized
):
    """The names a calibration target may use (metric_names) cover every
    metric of a baseline and an optimized run, and no more than that."""
    from sprayer_drake.analysis.metrics import metric_names

    known = metric_names()
    for log in (settled_flat, settled_flat_optimized):
        names = compute_metrics(log)
        assert [n for n in names if not known(n)] == []
    assert not known("max_tire_load") and not known("stroke_mean_XX_mm")


def test_dynamic_tire_load_is_the_load_above_each_tires_static_load():
    log = synthetic_log()  # 40e3 + i N in the window
    assert "max_tire_dynamic_load_N" not in compute_metrics(log, start_s=5.0)
    log.attrs["static_tire_load_N"] = [38e3, 39e3, 40e3, 37e3]
    m = compute_metrics(log, start_s=5.0)
    # FL 2000, FR 1001, RL 2, RR 3003 above static
    assert m["max_tire_dynamic_load_N"] == pytest.approx(3003.0)
    assert m["max_tire_load_N"] == pytest.approx(40003.0)


def test_optimization_tire_liftoff_fraction_longest_episode_and_count():
    log = synthetic_log()  # 100 Hz, window 5..10 s: 501 samples
    t = log["time_s"].to_numpy()
    off = ((t >= 6.0) & (t < 6.5)) | ((t >= 8.0) & (t < 8.2))  # 0.5 + 0.2 s
    for c in CORNERS:
        log[f"opt_tire_fz_{c}_N"] = 30e3
    log["opt_tire_fz_RR_N"] = np.where(off, 0.0, 31e3)
    m = compute_metrics(log, start_s=5.0)
    assert m["opt_tire_load_max_N"] == pytest.approx(31e3)
    assert m["opt_tire_liftoff_episodes"] == 2
    assert m["opt_tire_liftoff_longest_s"] == pytest.approx(0.5, abs=0.011)
    assert m["opt_tire_liftoff_fraction"] == pytest.approx(70 / 501, abs=2e-3)
    assert m["opt_tire_liftoff_s"] == pytest.approx(0.7, abs=0.011)
    from sprayer_drake.analysis.metrics import metric_names

    known = metric_names()
    assert [n for n in m if not known(n)] == []


def test_first_compression_is_the_deepest_before_the_extension_stop():
    t = np.arange(0.0, 20.0, 0.01)
    # FR: a 40 mm dip at 8 s (launch), 75 mm at 11 s, then into the stop
    # at 13 s and a deeper 120 mm compression afterwards; RL never at its
    # stop: the whole window's minimum
    fr = (
        -40 * np.exp(-0.5 * ((t - 8) / 0.2) ** 2)
        - 75 * np.exp(-0.5 * ((t - 11) / 0.2) ** 2)
        + 110 * np.exp(-0.5 * ((t - 13) / 0.3) ** 2)
        - 120 * np.exp(-0.5 * ((t - 17) / 0.2) ** 2)
    )
    rl = -30 * np.exp(-0.5 * ((t - 15) / 0.2) ** 2)
    w = pd.DataFrame(
        {"time_s": t}
        | {f"stroke_{c}_mm": np.zeros_like(t) for c in CORNERS}
        | {"stroke_FR_mm": fr, "stroke_RL_mm": rl}
    )
    out = first_compression(w, 101.6)
    assert out["stroke_first_compression_FR_mm"] == pytest.approx(-75, abs=0.5)
    assert out["stroke_first_compression_FR_s"] == pytest.approx(11.0)
    assert out["stroke_first_compression_RL_mm"] == pytest.approx(-30, abs=0.1)
    assert out["stroke_first_compression_RL_s"] == pytest.approx(15.0)
