"""Physics: the machine standing on flat ground after 3 s of settling."""

import numpy as np
import pytest
from conftest import SETTLE_S

from sprayer_drake.core.naming import CORNERS

NOMINAL_CORNER_HEIGHT_MM = 1614.0


def settled(log):
    """Means over the samples after the settle time."""
    return log[log["time_s"] >= SETTLE_S].mean()


def load_sum_N(values):
    return sum(values[f"tire_fz_{c}_N"] for c in CORNERS)


def test_corners_at_paper_height(settled_flat):
    s = settled(settled_flat)
    for c in CORNERS:
        assert s[f"corner_height_{c}_mm"] == pytest.approx(
            NOMINAL_CORNER_HEIGHT_MM, abs=5.0
        ), c


def test_struts_at_nominal_stroke(settled_flat):
    s = settled(settled_flat)
    for c in CORNERS:
        assert abs(s[f"stroke_{c}_mm"]) < 5.0, c


def test_tire_loads_sum_to_weight(settled_flat):
    s = settled(settled_flat)
    weight = settled_flat.attrs["total_mass_kg"] * 9.81
    assert load_sum_N(s) == pytest.approx(weight, rel=0.005)


def test_machine_is_at_rest(settled_flat):
    late = settled_flat[settled_flat["time_s"] >= SETTLE_S]
    for c in CORNERS:
        assert late[f"stroke_rate_{c}_mm_s"].abs().max() < 1.0
    assert late["chassis_roll_deg"].abs().max() < 0.05
    assert late["chassis_pitch_deg"].abs().max() < 0.05
    # the drive holds the wheels during the initialisation (measured
    # 7e-5 m/s; with free wheels the polygonal tire rolled off the mesh
    # vertex it starts on at 0.010 m/s, docs/simulation.md)
    assert late["speed_m_s"].abs().max() < 1e-3
    assert settled_flat["x_m"].abs().max() < 2e-3


def test_hard_stops_idle_at_rest(settled_flat):
    late = settled_flat[settled_flat["time_s"] >= SETTLE_S]
    for c in CORNERS:
        assert (late[f"hard_stop_force_{c}_N"] == 0).all()


def test_air_spring_carries_the_static_strut_load(settled_flat):
    s = settled(settled_flat)
    expected = np.array(settled_flat.attrs["static_strut_load_N"])
    carried = np.array([s[f"cylinder_force_{c}_N"] for c in CORNERS])
    np.testing.assert_allclose(carried, expected, rtol=0.01)


def test_boom_sensors_near_target_at_rest(settled_flat):
    s = settled(settled_flat)
    for sensor in ("L_outer", "L_inner", "center", "R_inner", "R_outer"):
        assert s[f"boom_height_{sensor}_mm"] == pytest.approx(1270.0, abs=5.0)


def test_halving_the_time_step_changes_little(
    settled_flat, settled_flat_half_step
):
    a, b = settled(settled_flat), settled(settled_flat_half_step)
    for c in CORNERS:
        assert (
            abs(a[f"corner_height_{c}_mm"] - b[f"corner_height_{c}_mm"]) < 1.0
        )
        assert abs(a[f"stroke_{c}_mm"] - b[f"stroke_{c}_mm"]) < 1.0
        assert a[f"tire_fz_{c}_N"] == pytest.approx(
            b[f"tire_fz_{c}_N"], rel=0.005
        )
    assert load_sum_N(a) == pytest.approx(load_sum_N(b), rel=0.005)
