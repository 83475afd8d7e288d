"""Units: cylinder sizing and its metrics on synthetic series with known
answers (no simulation)."""

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_metrics import synthetic_log

from sprayer_drake.analysis.metrics import compute_metrics, metric_names
from sprayer_drake.analysis.sizing import (
    MAX_WORKING_PRESSURE_BAR,
    STANDARD_BORES_MM,
    Cylinder,
    cylinder_sizing,
    sizing_table,
    suggest_cylinder,
    travelled_m,
)
from sprayer_drake.core.naming import CORNERS

DOCS = Path(__file__).resolve().parents[1] / "docs"
BORE_100 = Cylinder(bore_m=0.1, rod_m=0.05)
BORE_AREA_100_M2 = math.pi / 4 * 0.1**2  # 7.854e-3 m^2
ANNULUS_100_M2 = math.pi / 4 * (0.1**2 - 0.05**2)  # 5.890e-3 m^2


def strut_log(force_N, rate_mm_s, duration_s=10.0, fs=100.0, speed_m_s=2.0):
    """A log of every corner carrying ``force_N`` at ``rate_mm_s`` (scalars
    or functions of time), travelling along x at ``speed_m_s``."""
    t = np.arange(0.0, duration_s + 1e-9, 1.0 / fs)
    cols = {"time_s": t, "x_m": speed_m_s * t}
    for c in CORNERS:
        cols[f"cylinder_force_{c}_N"] = np.broadcast_to(
            force_N(t) if callable(force_N) else force_N, t.shape
        )
        cols[f"stroke_rate_{c}_mm_s"] = np.broadcast_to(
            rate_mm_s(t) if callable(rate_mm_s) else rate_mm_s, t.shape
        )
    return pd.DataFrame(cols)


def test_constant_force_has_every_percentile_at_its_value():
    s = cylinder_sizing(strut_log(-25e3, 40.0), BORE_100, start_s=0.0)
    for corner in ("all", *CORNERS):
        row = s.table.loc[("force_N", corner)]
        assert list(row) == pytest.approx([25e3] * 4)
    assert s.p99("stroke_rate_mm_s") == pytest.approx(40.0)


def test_sine_stroke_rate_percentiles_follow_the_arcsine_law():
    """|V sin| over whole periods: P(|v| <= x) = (2/pi) arcsin(x/V), so
    the q-quantile is V sin(q pi / 2)."""
    amplitude = 250.0
    log = strut_log(
        1e3,
        lambda t: amplitude * np.sin(2 * np.pi * 1.3 * t),
        duration_s=100.0,
        fs=1000.0,
    )
    row = cylinder_sizing(log, BORE_100, start_s=0.0).table.loc[
        ("stroke_rate_mm_s", "all")
    ]
    for stat, q in (("p50", 0.50), ("p95", 0.95), ("p99", 0.99)):
        assert row[stat] == pytest.approx(
            amplitude * math.sin(q * math.pi / 2), rel=2e-3
        )
    assert row["max"] == pytest.approx(amplitude, rel=1e-4)


def test_flow_and_pressure_use_bore_area_out_and_annulus_in():
    v_m_s = 0.1
    flow = BORE_100.flow_L_min([100.0, -100.0])
    assert flow == pytest.approx(
        [BORE_AREA_100_M2 * v_m_s * 6e4, ANNULUS_100_M2 * v_m_s * 6e4]
    )
    assert flow[0] == pytest.approx(47.124, rel=1e-4)
    pressure = BORE_100.pressure_bar([100e3, -100e3])
    assert pressure == pytest.approx(
        [100e3 / BORE_AREA_100_M2 / 1e5, 100e3 / ANNULUS_100_M2 / 1e5]
    )
    assert pressure[0] == pytest.approx(127.32, rel=1e-4)


def test_pump_flow_is_the_four_cylinders_summed():
    s = cylinder_sizing(strut_log(1e3, 100.0), BORE_100, start_s=0.0)
    assert s.p99("flow_L_min", "total") == pytest.approx(
        4 * s.p99("flow_L_min")
    )
    assert s.p99("flow_L_min", "FR") == pytest.approx(47.124, rel=1e-4)


def test_energy_per_100_m_of_a_known_power():
    """10 kN pushing at 0.1 m/s: 1 kW a cylinder, 4 kW together, at 2 m/s
    that is 2 kJ/m, 200 kJ/100 m; the supply gives p_s Q."""
    s = cylinder_sizing(
        strut_log(10e3, 100.0),
        BORE_100,
        supply_pressure_bar=200.0,
        start_s=0.0,
    )
    assert s.travelled_m == pytest.approx(20.0)
    assert s.p99("mechanical_power_kW", "total") == pytest.approx(4.0)
    assert s.delivered_energy_kJ_100m == pytest.approx(200.0)
    assert s.net_mechanical_energy_kJ_100m == pytest.approx(200.0)
    supply_kW = 4 * 200e5 * BORE_AREA_100_M2 * 0.1 / 1e3  # 62.8 kW
    assert s.p99("hydraulic_power_kW", "total") == pytest.approx(supply_kW)
    assert s.hydraulic_energy_kJ_100m == pytest.approx(supply_kW * 50.0)


def test_a_cylinder_pushed_back_absorbs_and_delivers_nothing():
    s = cylinder_sizing(strut_log(10e3, -100.0), BORE_100, start_s=0.0)
    assert s.delivered_energy_kJ_100m == 0.0
    assert s.net_mechanical_energy_kJ_100m == pytest.approx(-200.0)
    assert s.table.loc[("mechanical_power_kW", "RL"), "max"] == pytest.approx(
        -1.0
    )


def test_distance_from_the_path_or_a_speed():
    log = strut_log(1e3, 10.0, speed_m_s=3.0)
    log["y_m"] = 0.75 * log["x_m"]  # 3-4-5: 5/4 of x
    assert travelled_m(log) == pytest.approx(1.25 * 30.0)
    assert travelled_m(
        log.drop(columns=["x_m"]), speed_m_s=1.5
    ) == pytest.approx(15.0)
    with pytest.raises(ValueError, match="speed_m_s"):
        travelled_m(log.drop(columns=["x_m"]))
    standing = cylinder_sizing(
        strut_log(1e3, 10.0, speed_m_s=0.0), BORE_100, start_s=0.0
    )
    assert math.isnan(standing.delivered_energy_kJ_100m)


def bore_area_m2(bore_mm):
    return math.pi / 4 * (1e-3 * bore_mm) ** 2


@pytest.mark.parametrize("margin, bore_mm", [(1 - 1e-9, 63), (1 + 1e-9, 80)])
def test_suggested_bore_at_the_boundary(margin, bore_mm):
    """The p99 push exactly at 210 bar over the 63 mm bore: just below it
    63 mm is chosen, just above 80 mm."""
    p_pa = MAX_WORKING_PRESSURE_BAR * 1e5
    force = p_pa * bore_area_m2(63) * margin
    s = suggest_cylinder(strut_log(force, 50.0), start_s=0.0)
    assert (s.bore_mm, s.covers_p99_force) == (pytest.approx(bore_mm), True)
    assert s.pressure_p99_bar <= MAX_WORKING_PRESSURE_BAR
    assert s.rod_mm == pytest.approx(bore_mm * math.sqrt(1 - 1 / 1.6))
    assert s.pump_flow_p99_L_min == pytest.approx(
        4 * bore_area_m2(bore_mm) * 0.05 * 6e4
    )
    assert s.hydraulic_power_p99_kW == pytest.approx(
        p_pa * s.pump_flow_p99_L_min / 6e4 / 1e3
    )


def test_a_pull_is_sized_on_the_annulus():
    """A pull the 63 mm annulus just carries: the 50 mm bore's full area
    would, its annulus would not."""
    p_pa = MAX_WORKING_PRESSURE_BAR * 1e5
    force = -p_pa * bore_area_m2(63) / 1.6 * (1 - 1e-9)
    assert bore_area_m2(50) * p_pa > -force
    assert suggest_cylinder(
        strut_log(force, 0.0), start_s=0.0
    ).bore_mm == pytest.approx(63)


def test_the_bore_covers_p99_not_the_peak():
    """Spikes on 0.5 % of the samples do not move the p99."""
    p_pa = MAX_WORKING_PRESSURE_BAR * 1e5
    base = 0.9 * p_pa * bore_area_m2(40)
    s = suggest_cylinder(
        strut_log(
            lambda t: np.where(np.arange(t.size) % 200 == 0, 10 * base, base),
            0.0,
        ),
        start_s=0.0,
    )
    assert s.bore_mm == pytest.approx(40)
    too_big = suggest_cylinder(
        strut_log(2 * p_pa * bore_area_m2(200), 0.0), start_s=0.0
    )
    assert not too_big.covers_p99_force
    assert too_big.bore_mm == pytest.approx(max(STANDARD_BORES_MM))


def test_a_rod_must_be_thinner_than_its_bore():
    with pytest.raises(ValueError, match="rod"):
        Cylinder(bore_m=0.05, rod_m=0.05)


def test_sizing_table_is_tidy():
    s = cylinder_sizing(strut_log(-25e3, 40.0), BORE_100, start_s=0.0)
    table = sizing_table(s)
    assert list(table.columns) == ["quantity", "corner", "statistic", "value"]
    row = table[
        (table.quantity == "force_N")
        & (table.corner == "all")
        & (table.statistic == "p99")
    ]
    assert row.value.tolist() == pytest.approx([25e3])
    bore = table[table.quantity == "bore_mm"]
    assert bore.value.tolist() == pytest.approx([100.0])
    assert not table.duplicated(["quantity", "corner", "statistic"]).any()


def test_metrics_carry_corner_height_rms_and_cylinders_p99():
    """Passive struts: corner-height RMS only. Cylinders (what the run's
    suspension variant declares in ``log.attrs``): the p99 force and
    stroke rate too, as the sizing computes them."""
    log = synthetic_log()
    for i, c in enumerate(CORNERS):  # +-3 mm, +-4 mm
        log[f"corner_height_{c}_mm"] = 1614.0 + (3.0, -3.0, 4.0, -4.0)[i]
    m = compute_metrics(log, start_s=5.0)
    assert m["corner_height_rms_mm"] == pytest.approx(
        math.sqrt((9 + 9 + 16 + 16) / 4)
    )
    assert "cylinder_force_p99_N" not in m
    log.attrs["struts_are_cylinders"] = True
    m = compute_metrics(log, start_s=5.0)
    # pooled |force| 30, 60, 90, 120 kN; |rate| 10, 20, 30, 40 mm/s
    assert m["cylinder_force_p99_N"] == pytest.approx(120e3)
    assert m["stroke_rate_p99_mm_s"] == pytest.approx(40.0)
    s = cylinder_sizing(log, BORE_100, start_s=5.0)
    assert m["cylinder_force_p99_N"] == pytest.approx(s.p99("force_N"))
    known = metric_names()
    assert [n for n in m if not known(n)] == []


def test_the_new_metrics_and_parameters_are_documented():
    schema = (DOCS / "schema.md").read_text()
    for name in (
        "corner_height_rms_mm",
        "cylinder_force_p99_N",
        "stroke_rate_p99_mm_s",
    ):
        assert f"`{name}`" in schema
    parameters = (DOCS / "parameters.md").read_text()
    assert "ISO 3320" in parameters and "210" in parameters
