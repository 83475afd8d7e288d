"""The trajectory-optimisation cross-check: the reduced model's parameters
against the plant, recovery of a known force history, the limits, the
infeasibility message, and the replay in the full model."""

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import DiagramBuilder

from sprayer_drake.core.linear_systems import discretise
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.machine.model import add_sprayer, compute_static_loads
from sprayer_drake.scenario import Scenario, scenario_from_dict
from sprayer_drake.sim.diagram import build_diagram
from sprayer_drake.trajopt import (
    CylinderForceProblem,
    TrajoptInfeasible,
    optimise_cylinder_forces,
    ride_model_from_scenario,
)
from sprayer_drake.trajopt.road import RoadInputs

RAMP = {"terrain": "single_ramp", "speed_m_s": 4.47, "duration_s": 14.0}


@pytest.fixture(scope="module")
def ride():
    return ride_model_from_scenario(Scenario())


@pytest.fixture(scope="module")
def plant_and_model():
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(Scenario().plant, builder)
    model = add_sprayer(plant, Scenario().model_url)
    plant.Finalize()
    return plant, model


def test_masses_and_positions_are_the_plants(ride, plant_and_model):
    plant, model = plant_and_model
    context = plant.CreateDefaultContext()
    total = plant.CalcTotalMass(context)
    assert ride.total_mass_kg == pytest.approx(total, rel=1e-12)
    assert ride.sprung_mass_kg + ride.unsprung_mass_kg.sum() == pytest.approx(
        total, rel=1e-12
    )
    for i, c in enumerate(CORNERS):
        corner = model.corners[c]
        assert ride.unsprung_mass_kg[i] == pytest.approx(
            corner.spindle.default_mass() + corner.wheel.default_mass()
        )
        p = corner.corner_frame.CalcPoseInWorld(context).translation()
        np.testing.assert_allclose(ride.corner_xy_m[i], p[:2], atol=1e-12)
        assert ride.corner_height_m[i] == pytest.approx(p[2], abs=1e-12)
        w = plant.EvalBodyPoseInWorld(context, corner.wheel).translation()
        np.testing.assert_allclose(ride.strut_xy_m[i], w[:2], atol=1e-12)
    np.testing.assert_allclose(
        ride.strut_static_load_N,
        compute_static_loads(plant, context, model).strut_load_N,
        rtol=1e-12,
    )


def test_sprung_inertia_is_the_plants(ride, plant_and_model):
    """Sum the sprung bodies by hand (parallel-axis theorem) and compare."""
    plant, model = plant_and_model
    context = plant.CreateDefaultContext()
    unsprung = {int(model.corners[c].spindle.index()) for c in CORNERS} | {
        int(model.corners[c].wheel.index()) for c in CORNERS
    }
    mass, first, bodies = 0.0, np.zeros(3), []
    for i in range(1, plant.num_bodies()):
        if i in unsprung:
            continue
        body = plant.get_body(BodyIndex(i))
        X = plant.EvalBodyPoseInWorld(context, body)
        M = body.CalcSpatialInertiaInBodyFrame(context)
        R = X.rotation().matrix()
        com = X.translation() + R @ M.get_com()
        I_com = (
            R
            @ M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
            @ R.T
        )
        bodies.append((M.get_mass(), com, I_com))
        mass += M.get_mass()
        first += M.get_mass() * com
    cg = first / mass
    inertia = np.zeros((3, 3))
    for m, com, I_com in bodies:
        d = com - cg
        inertia += I_com + m * (d @ d * np.eye(3) - np.outer(d, d))
    assert ride.sprung_mass_kg == pytest.approx(mass, rel=1e-12)
    np.testing.assert_allclose(ride.sprung_cg_m, cg, atol=1e-9)
    np.testing.assert_allclose(
        ride.sprung_inertia_kg_m2, inertia, rtol=1e-9, atol=1e-6
    )


def test_tire_calibration_is_physical(ride):
    tire = ride.tire
    # local exponent of F ~ deflection^n: a hydroelastic cylinder stiffens
    # (the patch grows with the deflection), between linear and quadratic
    n = tire.stiffness_N_m * tire.static_deflection_m / tire.calibration_load_N
    assert 1.0 < n < 2.5
    assert 0.04 < tire.static_deflection_m < 0.08
    assert tire.damping_N_s_m == pytest.approx(0.005 * tire.stiffness_N_m)
    assert 0.0 < tire.rolling_resistance_s_m < 0.05


def _synthetic_problem(ride, u_true_N, dt, force_weight=1e-9):
    """A flat-road problem whose corner targets are the corner heave the
    ride model produces under ``u_true_N`` (N, 4)."""
    n = len(u_true_N)
    A, B, E = ride.state_space()
    Ad, Bd, _ = discretise(A, B, E, dt)
    x = np.zeros((n + 1, 14))
    for k in range(n):
        x[k + 1] = Ad @ x[k] + Bd @ u_true_N[k]
    corner = x[:, :3] @ ride.corner_heave_matrix.T
    t2 = np.arange(2 * n + 1) * 0.5 * dt
    ground = np.zeros((2 * n + 1, 4))
    ground[0::2] = corner
    ground[1::2] = 0.5 * (corner[:-1] + corner[1:])
    road = RoadInputs(
        t_s=t2,
        tire_road_m=np.zeros((2 * n + 1, 4)),
        corner_ground_m=ground,
        acceleration_m_s2=np.zeros(2 * n + 1),
        speed_m_s=np.zeros(2 * n + 1),
        grade=np.zeros(2 * n + 1),
        x_m=np.zeros(2 * n + 1),
    )
    scenario = scenario_from_dict(
        {
            "duration_s": n * dt,
            "trajopt": {
                "knot_period_s": dt,
                "force_weight": force_weight,
                "force_rate_weight": force_weight,
                # the linear model alone: no contact floor
                "limits": {"tire_contact": False},
            },
        }
    )
    scenario.optimization.equilibrium_m = float(ride.corner_height_m[0])
    return CylinderForceProblem(scenario, ride=ride, road=road)


def test_recovers_a_known_force_history(ride):
    """Corner targets made by a known (warp-free) force history: the
    optimiser returns that history."""
    dt, n = 0.01, 400
    t = np.arange(n) * dt
    # generalized forces (heave, roll, pitch) -> warp-free corner forces
    S = ride.strut_heave_matrix
    g = np.column_stack(
        [
            2e4 * np.sin(2 * np.pi * 0.7 * t) * np.sin(np.pi * t / t[-1]),
            3e4 * np.sin(2 * np.pi * 0.4 * t) * t / t[-1],
            -2e4 * np.sin(2 * np.pi * 1.1 * t) * (1 - t / t[-1]),
        ]
    )
    u_true = g @ np.linalg.pinv(S)  # min-norm: no warp component
    result = _synthetic_problem(ride, u_true, dt).solve()
    u = (
        np.column_stack(
            [result.plan[f"cylinder_force_{c}_N"][:-1] for c in CORNERS]
        )
        - ride.strut_static_load_N
    )
    # The last forces of the horizon barely move any corner before it ends
    # (a force acts on heights through two integrations), so the cost does
    # not determine them; compare all but the last 0.1 s.
    inner = slice(0, n - 10)
    err = np.sqrt(np.mean((u[inner] - u_true[inner]) ** 2))
    assert err < 0.01 * np.sqrt(np.mean(u_true**2))
    assert result.corner_height_rms_mm(1e3 * ride.corner_height_m[0]) < 0.01


@pytest.fixture(scope="module")
def ramp_plans():
    free = optimise_cylinder_forces(scenario_from_dict(RAMP))
    limited = optimise_cylinder_forces(
        scenario_from_dict(
            dict(RAMP, trajopt={"limits": {"stroke_m": 0.1524}})
        )
    )
    return free, limited


@pytest.mark.slow
def test_ramp_plan_holds_the_corners(ramp_plans, ride):
    free, _ = ramp_plans
    plan = free.plan
    assert free.corner_height_rms_mm() < 1.0
    assert plan["chassis_roll_deg"].abs().max() < 0.05
    # The right wheels climb the 355.6 mm ramp under a level chassis: the
    # strut takes the rise, and the tire's change of deflection besides
    # (it unloads by ~13 kN at the crest, ~10 mm on a 1.3 MN/m tire).
    road = plan["road_FR_mm"] - plan["road_FR_mm"].iloc[0]
    assert road.max() == pytest.approx(355.6, abs=0.1)
    i = plan["stroke_FR_mm"].idxmin()
    unloaded_mm = (
        1e3
        * (plan["tire_fz_FR_N"].iloc[0] - plan.loc[i, "tire_fz_FR_N"])
        / ride.tire.stiffness_N_m
    )
    assert plan.loc[i, "stroke_FR_mm"] == pytest.approx(
        -road[i] - unloaded_mm, abs=1.0
    )
    assert road[i] == pytest.approx(355.6, abs=1.0)


def test_stroke_limit_holds_and_costs_terrain_following(ramp_plans):
    free, limited = ramp_plans
    for c in CORNERS:
        # within the limit to the solver's tolerance (0.01 mm)
        assert limited.plan[f"stroke_{c}_mm"].abs().max() <= 152.4 + 0.01
        # >= the 4 kN floor, to the solver's tolerance
        assert limited.plan[f"tire_fz_{c}_N"].min() >= 4000.0 - 1.0
    assert limited.corner_height_rms_mm() > 10 * free.corner_height_rms_mm()
    assert limited.limits == {"stroke_m": 0.1524, "tire_contact": 4000.0}
    assert free.limits == {"tire_contact": 4000.0}


@pytest.mark.slow
def test_infeasible_stroke_limit_names_the_limit():
    """A 50 mm stroke cannot take the 355.6 mm ramp under the right wheels
    while every tire keeps contact (the chassis would have to warp)."""
    scenario = scenario_from_dict(
        dict(RAMP, trajopt={"limits": {"stroke_m": 0.05}})
    )
    with pytest.raises(TrajoptInfeasible) as info:
        optimise_cylinder_forces(scenario)
    message = str(info.value)
    assert "\n" not in message
    assert "trajopt.limits" in message
    assert "stroke_m = 50.0 mm is too small" in message
    used = float(message.split("strokes up to ")[1].split(" mm")[0])
    assert used > 50.0


def test_replay_diagram_replaces_the_air_springs():
    scenario = scenario_from_dict(
        dict(RAMP, suspension="trajopt_replay", duration_s=2.0)
    )
    with pytest.raises(ValueError, match="replays a solved plan"):
        build_diagram(scenario)  # the builder solves no QP itself
    plan = optimise_cylinder_forces(scenario)
    sd = build_diagram(scenario, plan=plan)
    names = {s.get_name() for s in sd.diagram.GetSystems()}
    assert "active_cylinders" in names and "chassis_suspension" not in names
    from sprayer_drake.sim.diagram import free_input_names

    assert free_input_names(sd.diagram) == sorted(sd.deliberately_free_inputs)
    assert sd.trajopt is plan and len(sd.trajopt.plan) == 201


@pytest.mark.slow
def test_cab_weight_trades_terrain_following_for_seat_acceleration():
    """Weighting the seat acceleration lowers the planned seat acceleration
    (all three axes) and costs corner-height error."""
    base = dict(terrain="aggressive", speed_m_s=5.36, duration_s=20.0)
    plans = [
        optimise_cylinder_forces(
            scenario_from_dict(
                dict(base, trajopt={"cab_acceleration_weight": w})
            )
        )
        for w in (0.0, 1e3)
    ]

    def seat_rms(result):
        p = result.plan[result.plan.time_s >= 5.0]
        return float(
            np.sqrt(sum(np.mean(p[f"cab_acc_{a}_m_s2"] ** 2) for a in "xyz"))
        )

    assert seat_rms(plans[1]) < 0.8 * seat_rms(plans[0])
    assert plans[1].corner_height_rms_mm() > plans[0].corner_height_rms_mm()
