"""``suspension: active`` in the full diagram: every controller wires in,
and over the single ramp the cylinders' logged total force respects every
limit (the controller's feedback included) while the controller holds the
corners closer to 1614 mm than the passive baseline does; and a replayed
plan's force limit holds on the whole cylinder force."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from sprayer_drake import Scenario, compute_metrics, simulate
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.scenario.config import ACTIVE_CONTROLLERS, DriveConfig
from sprayer_drake.sim.diagram import build_diagram, free_input_names
from sprayer_drake.suspension.actuator import cylinder_areas_m2
from sprayer_drake.terrain.library import FRONT_AXLE_X_M, RAMP_FOOT_X_M

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses


def active(controller: str, **fields) -> Scenario:
    s = Scenario(suspension="active", terrain="flat", duration_s=0.1, **fields)
    s.active.control.controller = controller
    return s


@pytest.mark.parametrize("controller", ACTIVE_CONTROLLERS)
def test_each_controller_wires_in_and_initialises(controller):
    built = build_diagram(active(controller))
    assert sorted(free_input_names(built.diagram)) == sorted(
        built.deliberately_free_inputs
    )
    active_suspension = built.diagram.GetSubsystemByName("active_suspension")
    for name in (
        "active_controller",
        "cylinder_command_delay",
        "cylinder_valve",
        "active_struts",
    ):
        assert active_suspension.HasSubsystemNamed(name), name
    Simulator(built.diagram).Initialize()


def short_ramp(suspension: str) -> Scenario:
    """The FR wheels over the single ramp in 7 s: launched at 0.5 s from
    4 m before the foot."""
    s = Scenario(
        suspension=suspension,
        terrain="single_ramp",
        duration_s=7.0,
        speed_m_s=4.47,
        metrics_start_s=1.0,
        initial_x_m=RAMP_FOOT_X_M - FRONT_AXLE_X_M - 4.0,
        drive=DriveConfig(start_s=0.5),
    )
    s.active.control.controller = "lqr"
    return s


@pytest.fixture(scope="module")
def ramp_runs():
    return {
        name: simulate(short_ramp(name)) for name in ("baseline", "active")
    }


def test_the_logged_cylinder_force_respects_every_limit(ramp_runs):
    log = ramp_runs["active"]
    a = short_ramp("active").active.actuator
    cap, annulus = cylinder_areas_m2(a)
    f = np.column_stack([log[f"cylinder_force_{c}_N"] for c in CORNERS])
    s = 1e-3 * np.column_stack([log[f"stroke_{c}_mm"] for c in CORNERS])
    v = 1e-3 * np.column_stack([log[f"stroke_rate_{c}_mm_s"] for c in CORNERS])
    assert np.abs(f).max() > 0.5 * a.supply_pressure_Pa * annulus, (
        "the ramp should load the cylinders near a limit"
    )
    assert f.max() <= a.supply_pressure_Pa * cap * (1 + 1e-9)
    assert f.min() >= -a.supply_pressure_Pa * annulus * (1 + 1e-9)
    assert not np.any((np.abs(s) >= a.stroke_m) & (f * s > 0))
    driving = f * v > 0
    area = np.where(f >= 0, cap, annulus)
    assert np.all(
        np.abs(v[driving]) * area[driving] <= a.flow_max_m3_s * (1 + 1e-9)
    )
    assert np.maximum(f * v, 0).sum(axis=1).max() <= a.pump_power_max_W * (
        1 + 1e-9
    )
    # the cylinder column is the cylinder's alone: strut force = air
    # spring + hard stops + it
    assert np.allclose(
        log["cylinder_active_force_FR_N"], log["cylinder_force_FR_N"]
    )


def test_the_lqr_holds_the_corners_closer_to_1614_mm(ramp_runs):
    baseline, lqr = (
        compute_metrics(ramp_runs[n])["corner_height_rms_mm"]
        for n in ("baseline", "active")
    )
    assert lqr < 0.85 * baseline, (baseline, lqr)


def test_the_replay_holds_the_plans_force_limit_feedback_included():
    """A plan made within 36 kN, pushes only: its stroke feedback would add
    to the planned force; the replayed cylinder stays inside the limit."""
    s = short_ramp("trajopt_replay")
    s.trajopt.limits.force_max_N = 36000.0
    s.trajopt.limits.pushes_only = True
    log = simulate(s)
    f = np.column_stack([log[f"cylinder_force_{c}_N"] for c in CORNERS])
    parts = sum(
        np.column_stack([log[f"{stem}_{c}_N"] for c in CORNERS])
        for stem in ("cylinder_feedforward_force", "cylinder_feedback_force")
    )
    assert f.max() <= 36000.0 + 1e-6 and f.min() >= 0.0
    assert np.mean(f >= 36000.0 - 1.0) > 0.05, "the limit should bind"
    np.testing.assert_allclose(parts, f, atol=1e-6)
