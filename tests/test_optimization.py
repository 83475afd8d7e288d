"""The paper's optimization configuration: static, single ramp, stability,
and exactly how its diagram differs from the baseline's."""

import numpy as np
import pytest
from conftest import SETTLE_S
from pydrake.multibody.tree import BodyIndex

from sprayer_drake.core.naming import CORNERS
from sprayer_drake.core.protocol import FRONT_AXLE_X_M
from sprayer_drake.scenario import Scenario, scenario_from_dict
from sprayer_drake.sim.diagram import build_diagram
from sprayer_drake.sim.simulate import simulate
from sprayer_drake.suspension.optimization_leg import regular_deflection_m
from sprayer_drake.terrain import load_terrain
from sprayer_drake.terrain.library import RAMP_HEIGHT_M

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

TRAVEL_MM = 101.6


def settled(log):
    return log[log["time_s"] >= SETTLE_S].mean()


def test_static_tire_loads_match_baseline(
    settled_flat, settled_flat_optimized
):
    base, opt = settled(settled_flat), settled(settled_flat_optimized)
    for c in CORNERS:
        assert opt[f"tire_fz_{c}_N"] == pytest.approx(
            base[f"tire_fz_{c}_N"], rel=0.01
        ), c


def test_static_corner_heights(settled_flat_optimized):
    s = settled(settled_flat_optimized)
    for c in CORNERS:
        # the optimization joint carries the sprung load at ~1614 mm, to
        # the bottom of the statically deflected optimization tire (a tire
        # deflecting as the regular tire does, tests/test_optimization_tire
        # .py): so the corner stands at 1614 mm as the baseline's does
        joint = s[f"opt_joint_position_{c}_mm"]
        assert joint == pytest.approx(1614.0, abs=1.0), c
        assert s[f"corner_height_{c}_mm"] == pytest.approx(1614.0, abs=2.0), c
        assert s[f"cylinder_force_{c}_N"] > 30e3
        # the leg carries the strut's load, the regular tire the rest
        assert s[f"opt_tire_fz_{c}_N"] == pytest.approx(
            s[f"cylinder_force_{c}_N"], rel=0.02
        ), c


LEG_SETTINGS = [
    (radius, factor) for radius in (0.2, 0.4655) for factor in (1.0, 3.0, 10.0)
]
"""Every leg the signs study runs (studies/paper_2023_signs.yaml): the
default 0.2 m wheel and the half-diameter one, at 1, 3 and 10 times the
regular tire's stiffness."""


@pytest.mark.parametrize("tier", ["hydroelastic", "radial_spring"])
@pytest.mark.parametrize("radius, factor", LEG_SETTINGS)
def test_every_leg_stands_the_corners_at_1614_mm(radius, factor, tier):
    """Issue 42: for every leg setting the corners stand within 2 mm of
    1614 mm on flat ground after the settle, on both tire tiers (the
    damper carries nothing at rest; it is on here, off by default)."""
    tire = {"model": tier}
    log = simulate(
        scenario_from_dict(
            {
                "suspension": "optimized",
                "terrain": "flat",
                "duration_s": SETTLE_S + 0.25,
                "tire": tire,
                "optimization": {
                    "leg_radius_m": radius,
                    "leg_stiffness_factor": factor,
                    "cylinder_damper": tier == "hydroelastic",
                    "tire": tire,
                },
            }
        )
    )
    s = settled(log)
    for c in CORNERS:
        assert s[f"corner_height_{c}_mm"] == pytest.approx(1614.0, abs=2.0), c


def fr_on_ramp(log):
    """Sample masks: FR wheel centre on the ramp's plateau, and well past
    the ramp."""
    terrain = load_terrain("single_ramp")
    x_fr = log["x_m"].to_numpy() + 2.0
    h = terrain.height(x_fr, np.full_like(x_fr, -1.524))
    return np.isclose(h, RAMP_HEIGHT_M), x_fr


def test_ramp_stroke_mirrors_the_ramp(ramp_optimized):
    log = ramp_optimized
    plateau, x_fr = fr_on_ramp(log)
    stroke = log["stroke_FR_mm"].to_numpy()
    # compresses by roughly the ramp height on the plateau, beyond -101.6
    assert np.median(stroke[plateau]) == pytest.approx(-355.6, rel=0.1)
    assert stroke.min() < -TRAVEL_MM
    # and extends back once past the ramp (x of the ramp's end + 5 m)
    from sprayer_drake.terrain.library import RAMP_FOOT_X_M, RAMP_LENGTH_M

    after = x_fr > RAMP_FOOT_X_M + RAMP_LENGTH_M + 5.0
    assert np.abs(np.median(stroke[after])) < 20.0


def test_ramp_holds_the_corner_to_optimization_tire_distance(ramp_optimized):
    log = ramp_optimized[ramp_optimized["time_s"] >= 5.0]
    in_contact = log["opt_tire_fz_FR_N"] > 1.0
    distance = log.loc[in_contact, "opt_joint_position_FR_mm"]
    assert (distance - 1614.0).abs().max() < 2.0
    # and the corner itself, over the deflecting optimization tire: its
    # height off 1614 mm is the joint's and the leg's deflection change
    # from its static 50.3 mm, under the load the leg carries (the leg
    # deflects as the regular tire within 1.2 % at the corner loads,
    # 0.6 mm); measured 3.0 mm at the 99th percentile, the rest being the
    # ground under the leg against the corner's (the undamped cylinder's
    # leg swings 22-35 kN here, 40-54 mm: 11.6 mm of corner height)
    height = log.loc[in_contact, "corner_height_FR_mm"].to_numpy() - 1614.0
    leg_mm = 1e3 * regular_deflection_m(
        log.loc[in_contact, "opt_tire_fz_FR_N"].to_numpy()
    )
    joint = distance.to_numpy() - 1614.0
    residual = height - joint + (leg_mm - 50.3)
    assert np.percentile(np.abs(residual), 99) < 4.0


def test_ramp_roll_at_most_half_the_baseline(
    ramp_optimized, ramp_control_on_off
):
    baseline = ramp_control_on_off[True]  # same scenario, baseline
    assert (
        ramp_optimized["chassis_roll_deg"].abs().max()
        <= 0.5 * baseline["chassis_roll_deg"].abs().max()
    )


def test_baseline_ramp_compresses_then_hits_the_extension_stop(
    ramp_control_on_off,
):
    log = ramp_control_on_off[True]
    stroke = log["stroke_FR_mm"].to_numpy()
    i_min, i_max = int(np.argmin(stroke)), int(np.argmax(stroke))
    assert stroke[i_min] < -30.0 and i_min < i_max  # compression first
    assert stroke[i_max] > TRAVEL_MM  # into the stop
    assert log["hard_stop_force_FR_N"].min() < -1000.0


def test_stable_on_aggressive_terrain_at_the_baseline_step():
    """5.36 m/s over the first terrace at the default step. The machine
    stands 30 m down the field (on the rolling waves), so it crosses the
    crest (x = 57.4 m) at about 11.5 s instead of 17.1 s: the same
    crossing at full speed, 5.5 s less of driving up to it."""
    log = simulate(
        Scenario(
            suspension="optimized",
            terrain="aggressive",
            speed_m_s=5.36,
            initial_x_m=30.0,
            duration_s=14.5,
        )
    )
    crest = log["x_m"] + FRONT_AXLE_X_M >= 57.4
    assert crest.any() and log.loc[crest, "time_s"].iloc[0] < 13.0
    assert np.all(np.isfinite(log.select_dtypes("number").to_numpy()))
    assert log["speed_m_s"].iloc[-1] == pytest.approx(5.36, abs=0.3)
    assert log["chassis_roll_rate_deg_s"].abs().max() < 200.0
    for c in CORNERS:
        assert log[f"cylinder_force_{c}_N"].abs().max() < 5e5


def plant_inventory(built):
    plant = built.plant
    bodies = {
        (
            plant.GetModelInstanceName(b.model_instance()),
            b.name(),
            round(b.default_mass(), 6),
        )
        for b in (
            plant.get_body(BodyIndex(i)) for i in range(1, plant.num_bodies())
        )
    }  # not world
    joints = {
        (
            plant.GetModelInstanceName(j.model_instance()),
            j.name(),
            j.type_name(),
        )
        for j in (plant.get_joint(i) for i in plant.GetJointIndices())
    }
    actuators = {
        (a.name(), a.has_controller())
        for a in (
            plant.get_joint_actuator(i)
            for i in plant.GetJointActuatorIndices()
        )
    }
    return bodies, joints, actuators


def test_diagram_differs_exactly_as_the_paper_says():
    base = build_diagram(Scenario(suspension="baseline"))
    opt = build_diagram(Scenario(suspension="optimized"))

    def systems(b):
        return {s.get_name() for s in b.diagram.GetSystems()}

    # the joints' equilibrium sources, and the optimization tires' own
    # tire group (their template's load reading, joined to the regular
    # tires' by a mux): the subsystem and its tires, nothing else
    assert systems(opt) - systems(base) == {
        f"optimization_equilibrium_{c}" for c in CORNERS
    } | {"optimization_tire_loads", "tire_load_mux"}
    assert systems(base) - systems(opt) == set()
    # the air spring force and the hard stops are disabled
    assert (
        base.suspension.air_spring_enabled
        and base.suspension.hard_stops_enabled
    )
    assert not opt.suspension.air_spring_enabled
    assert not opt.suspension.hard_stops_enabled
    # the plant gains the four optimization subsystems and the rim ballast
    (b_bodies, b_joints, b_act), (o_bodies, o_joints, o_act) = (
        plant_inventory(base),
        plant_inventory(opt),
    )
    assert b_bodies <= o_bodies and b_joints <= o_joints and b_act <= o_act
    added_bodies = o_bodies - b_bodies
    assert {(i, n) for i, n, _ in added_bodies} == (
        {
            (f"optimization_{c}::optimization_tire", n)
            for c in CORNERS
            for n in ("fork", "wheel")
        }
        | {(f"sprayer::{c}", "rim_ballast") for c in CORNERS}
    )
    ballast = {i: m for i, n, m in added_bodies if n == "rim_ballast"}
    for k, c in enumerate(CORNERS):
        g = 9.81
        assert ballast[f"sprayer::{c}"] == pytest.approx(
            base.static_loads.strut_load_N[k] / g
        )
    opt_models = [f"optimization_{c}::optimization_tire" for c in CORNERS]
    assert o_joints - b_joints == (
        {
            (m, f"optimization_{c}", "prismatic")
            for m, c in zip(opt_models, CORNERS)
        }
        | {(m, "axle", "revolute") for m in opt_models}
        | {
            (f"sprayer::{c}", "spindle_welds_to_rim_ballast", "weld")
            for c in CORNERS
        }
    )
    assert o_act - b_act == {(f"optimization_{c}", True) for c in CORNERS}
    for _, corner in opt.optimization.items():
        gains = corner.actuator.get_controller_gains()
        assert (gains.p, gains.d) == (1e8, 1e6)  # Table 1
        assert corner.joint.get_default_translation() == 1.614
