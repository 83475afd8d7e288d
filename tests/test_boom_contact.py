"""The booms meet the ground: the contact force law, the terrain ceiling
that keeps it cheap, the breakaway hinges, and a scripted strike on a bank
under the right outer section."""

from pathlib import Path

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.multibody.tree import BodyIndex

from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.boom.ground_contact import contact_forces
from sprayer_drake.scenario.config import BoomContactConfig, Scenario
from sprayer_drake.scenario.load import load_scenario
from sprayer_drake.sim.actions import push_at_frame
from sprayer_drake.sim.diagram import build_diagram
from sprayer_drake.sim.simulate import run_diagram, simulate
from sprayer_drake.terrain.grid import GridTerrain
from sprayer_drake.terrain.library import BANK_FACE_X_M

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

CONFIG = BoomContactConfig()
RETURN_S = 1.0
"""docs/parameters.md: a broken-away section is back on its stop within
1 s of the peak of its swing."""


def slope_terrain(angle_deg: float) -> GridTerrain:
    """A plane rising along x at ``angle_deg``."""
    xs, ys = np.array([-10.0, 10.0]), np.array([-10.0, 10.0])
    z = np.outer(np.tan(np.radians(angle_deg)) * xs, [1.0, 1.0])
    return GridTerrain("slope", xs, ys, z)


def test_a_still_point_below_flat_ground_feels_the_spring_along_z():
    flat = slope_terrain(0.0)
    f, f_n, h = contact_forces(
        np.array([[1.0, 2.0, -0.004]]), np.zeros((1, 3)), flat, CONFIG
    )
    assert h[0] == pytest.approx(-0.004)
    assert f_n[0] == pytest.approx(CONFIG.stiffness_N_m * 0.004)
    np.testing.assert_allclose(f[0], [0.0, 0.0, f_n[0]], atol=1e-9)


def test_above_the_ground_or_moving_out_fast_there_is_no_force():
    flat = slope_terrain(0.0)
    _, f_n, _ = contact_forces(
        np.array([[0.0, 0.0, 0.01], [0.0, 0.0, -0.001]]),
        np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 5.0]]),
        flat,
        CONFIG,
    )
    # the damper never pulls: -k g - c dg/dt = 2000 - 1e5 < 0
    np.testing.assert_array_equal(f_n, [0.0, 0.0])


def test_on_a_slope_the_force_is_along_its_normal_with_friction_against_slip():
    slope = slope_terrain(30.0)
    depth = 0.01  # vertically, at x = 0
    v = np.array([[3.0, 0.0, 3.0 * np.tan(np.radians(30.0))]])  # along it
    f, f_n, _ = contact_forces(
        np.array([[0.0, 0.0, -depth]]), v, slope, CONFIG
    )
    n = np.array([-np.sin(np.radians(30.0)), 0.0, np.cos(np.radians(30.0))])
    assert f_n[0] == pytest.approx(CONFIG.stiffness_N_m * depth * n[2])
    normal_part = f[0] @ n
    tangential = f[0] - normal_part * n
    assert normal_part == pytest.approx(f_n[0])
    # sliding faster than the regularisation: full Coulomb, against v
    assert np.linalg.norm(tangential) == pytest.approx(
        CONFIG.friction * f_n[0]
    )
    assert tangential @ v[0] < 0


def test_the_height_ceiling_is_never_below_the_surface():
    rng = np.random.default_rng(5)
    xs = np.cumsum(rng.uniform(0.05, 1.5, 60)) - 20.0
    ys = np.cumsum(rng.uniform(0.05, 1.5, 40)) - 20.0
    terrain = GridTerrain(
        "random", xs, ys, rng.normal(0.0, 0.3, (len(xs), len(ys)))
    )
    ceiling = terrain.ceiling(1.0)
    x = rng.uniform(xs[0] - 5.0, xs[-1] + 5.0, 100_000)
    y = rng.uniform(ys[0] - 5.0, ys[-1] + 5.0, 100_000)
    assert np.all(terrain.height(x, y) <= ceiling(x, y))
    # and it is a useful bound, not the global maximum
    assert np.mean(ceiling(x, y)) < terrain.z.max() - 0.3


def _illustrated_names(sd):
    inspector = sd.scene_graph.model_inspector()
    return {
        inspector.GetName(g)
        for g in inspector.GetAllGeometryIds(Role.kIllustration)
    }


def test_contact_points_are_shown_only_when_contact_is_on():
    on = _illustrated_names(build_diagram(Scenario(boom_ground_contact=True)))
    off = _illustrated_names(
        build_diagram(Scenario(boom_ground_contact=False))
    )
    markers = {n.split("::")[-1] for n in on if "boom_contact_" in n}
    assert {
        "boom_contact_R_outer",
        "boom_contact_R_outer_tip",
        "boom_contact_center_frame",
    } <= markers
    assert len(markers) == 13
    assert not any("boom_contact_" in n for n in off)


def _push_at_right_tip(force_N: float):
    """An action that pushes the right outer section's tip rearward (-x,
    world) with ``force_N``."""
    return push_at_frame("boom_right_tip", [-force_N, 0.0, 0.0])


def test_the_outer_section_holds_below_the_breakout_torque_and_yields_above():
    """0.8 T0 at the tip's 3.0 m lever leaves it on its stop; 1.25 T0
    swings it to where the spring balances the push (T0 + k theta =
    F L cos theta); released, it returns to the stop."""
    scenario = Scenario(
        terrain="flat", duration_s=5.2, boom_ground_contact=False
    )
    b = scenario.breakaway
    lever = 3.0
    sd = build_diagram(scenario)
    log = run_diagram(
        sd,
        actions=[
            (0.0, _push_at_right_tip(0.8 * b.breakout_torque_N_m / lever)),
            (1.0, _push_at_right_tip(1.25 * b.breakout_torque_N_m / lever)),
            (4.0, _push_at_right_tip(0.0)),
        ],
    )
    t, angle = log["time_s"].to_numpy(), log["breakaway_angle_R_deg"]
    held = angle[(t > 0.2) & (t < 1.0)]
    assert held.abs().max() < 0.01
    f = 1.25 * b.breakout_torque_N_m
    thetas = np.linspace(0.0, 1.0, 100_001)
    spring = b.breakout_torque_N_m + b.stiffness_N_m_rad * thetas
    balance = thetas[np.argmin(np.abs(spring - f * np.cos(thetas)))]
    assert angle[(t > 3.8) & (t < 4.0)].mean() == pytest.approx(
        np.degrees(balance), rel=0.05
    )
    assert angle[t >= 4.0 + RETURN_S].abs().max() < 0.5
    assert log["breakaway_angle_L_deg"].abs().max() < 0.01


STRIKE_SCENARIO = (
    Path(__file__).resolve().parents[1] / "scenarios" / "boom_strike.yaml"
)


def _bank_scenario(contact: bool, duration_s: float) -> Scenario:
    """scenarios/boom_strike.yaml, contact on or off, shortened."""
    return load_scenario(
        str(STRIKE_SCENARIO),
        {"boom_ground_contact": contact, "duration_s": duration_s},
    )


@pytest.fixture(scope="module")
def bank_strike():
    return simulate(_bank_scenario(True, 4.2))


def test_on_the_bank_the_booms_stay_on_the_ground(bank_strike):
    log = bank_strike
    heights = log[
        [c for c in log.columns if c.startswith("boom_point_height_")]
    ]
    assert heights.min().min() > -20.0
    sensors = log[
        [
            c
            for c in log.columns
            if c.startswith("boom_height_") and "measured" not in c
        ]
    ]
    assert sensors.min().min() > -20.0
    # the strike happened: the outer section met the bank's face
    assert log["boom_contact_force_R_outer_N"].max() > 1000.0
    x_boom = log["x_m"] + 3.7
    struck = log["boom_contact_force_R_outer_N"] > 0
    assert x_boom[struck].min() > BANK_FACE_X_M - 0.5


def test_the_bank_breaks_the_right_outer_section_away_and_it_returns(
    bank_strike,
):
    log = bank_strike
    t = log["time_s"].to_numpy()
    angle = log["breakaway_angle_R_deg"].to_numpy()
    peak = int(np.argmax(angle))
    assert angle[peak] > 5.0
    back = t[peak:][angle[peak:] < 0.5]
    assert back.size and back[0] - t[peak] <= RETURN_S
    assert np.abs(log["breakaway_angle_L_deg"]).max() < 0.01
    m = compute_metrics(log)
    assert m["boom_strike_count_R_outer"] >= 1
    assert m["boom_strike_count_L_outer"] == 0
    assert m["boom_breakaway_events_R"] >= 1
    assert m["boom_breakaway_events_L"] == 0


def test_without_contact_the_boom_passes_through_the_bank():
    log = simulate(_bank_scenario(False, 3.4))
    assert log["boom_height_R_outer_mm"].min() < -100.0
    assert not any(c.startswith("boom_contact_force_") for c in log.columns)


def test_with_breakaway_off_the_sections_stay_on_their_stops():
    scenario = Scenario(
        terrain="flat", duration_s=1.0, boom_ground_contact=False
    )
    scenario.breakaway.enabled = False
    sd = build_diagram(scenario)
    on = build_diagram(Scenario(boom_ground_contact=False))
    assert sd.total_mass_kg == pytest.approx(on.total_mass_kg)
    lever = 3.0
    log = run_diagram(
        sd,
        actions=[
            (
                0.0,
                _push_at_right_tip(
                    2.0 * scenario.breakaway.breakout_torque_N_m / lever
                ),
            )
        ],
    )
    assert log["breakaway_angle_R_deg"].abs().max() < 0.05


def test_a_moved_sensor_rides_the_wing_section_beneath_it():
    """Inboard of the breakaway hinge (y -15.3 m) a sensor is on the main
    wing, outboard of it on the section that breaks away."""
    for y, body in ((-12.0, "boom_right"), (-17.0, "boom_right_outer")):
        scenario = Scenario(boom_ground_contact=False)
        scenario.sensors.positions_y_m = {"R_outer": y}
        sd = build_diagram(scenario)
        mount = {m.name: m for m in sd.boom_geometry.mounts}["R_outer"]
        wing = sd.plant.get_body(BodyIndex(mount.body_index))
        assert wing.name() == body
        X_WB = wing.EvalPoseInWorld(sd.plant.CreateDefaultContext())
        p_W = X_WB.multiply(mount.p_BS)
        assert p_W[1] == pytest.approx(y)
        assert p_W[2] == pytest.approx(1.27, abs=1e-6)
