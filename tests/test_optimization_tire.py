"""The optimization tire is a tire: a reduced copy of the regular tire with
its load-deflection times the leg's stiffness factor (paper P:L32, P:L45;
issue 31, issue 42), measured on the static rig, the leg and the regular
corner each under the same loads; and the leg's size and stiffness, which
the paper leaves open, as scenario fields with their checks."""

import numpy as np
import pytest

from sprayer_drake.machine.model import baseline_static_loads
from sprayer_drake.machine.tire_rig import load_deflection
from sprayer_drake.suspension.optimization import (
    OptimizationConfig,
    leg_wheel,
)
from sprayer_drake.suspension.optimization_leg import (
    LEG_MASS_KG,
    LegWheel,
    check_leg,
)

REGULAR_URL = "package://sprayer/corner.sdf"
HALF_DIAMETER_LEG = leg_wheel(OptimizationConfig())  # the default
SMALL_LEG = LegWheel(0.2, 1.0)


def leg_deflection(leg: LegWheel, loads):
    return load_deflection("leg", loads, carrier="fork", model_text=leg.sdf())


@pytest.fixture(scope="module")
def corner_loads():
    """The optimization tires' static loads: the struts' (the leg's own
    weight on top), rear then front."""
    strut = baseline_static_loads("package://sprayer/sprayer.sdf").strut_load_N
    return np.unique(np.round(strut + LEG_MASS_KG * 9.81))


@pytest.mark.slow
@pytest.mark.parametrize("leg", [SMALL_LEG, HALF_DIAMETER_LEG])
def test_deflects_as_the_regular_tire_at_the_corner_loads(leg, corner_loads):
    opt = leg_deflection(leg, corner_loads)
    regular = load_deflection(REGULAR_URL, corner_loads, carrier="spindle")
    # settled: the contact carries the load
    np.testing.assert_allclose(opt.measured_load_N, corner_loads, rtol=0.05)
    ratio = opt.deflection_m / regular.deflection_m
    assert np.all(np.abs(ratio - 1.0) < 0.10), ratio
    # a tire's deflection, not the former 2 mm of a near-rigid wheel
    assert np.all(opt.deflection_m > 0.04)


@pytest.mark.slow
@pytest.mark.parametrize(
    "leg, softer_at_twice",
    # the deflection at twice the corner load over the regular tire's, at
    # most: the half-diameter wheel measured 1.08 (0.4.0), the 0.2 m one
    # 1.15 (100 mm deflected on a 200 mm radius: its patch's chord leaves
    # the parabola of the law F ~ sqrt(R) d^1.5 that sized its modulus)
    [(HALF_DIAMETER_LEG, 1.10), (SMALL_LEG, 1.20)],
)
def test_follows_the_regular_tire_from_half_to_twice_the_load(
    leg, softer_at_twice, corner_loads
):
    loads = np.array([0.5, 1.0, 2.0]) * corner_loads.mean()
    opt = leg_deflection(leg, loads)
    regular = load_deflection(REGULAR_URL, loads, carrier="spindle")
    ratio = opt.deflection_m / regular.deflection_m
    assert np.all(np.abs(ratio[:2] - 1.0) < 0.10), ratio
    assert 0.9 < ratio[2] < softer_at_twice, ratio
    # and stiffens with the load as a tire does (F ~ d^1.5)
    secant = loads / opt.deflection_m
    assert np.all(np.diff(secant) > 0)


@pytest.mark.slow
@pytest.mark.parametrize("factor", [3.0, 10.0])
def test_a_stiffer_leg_carries_factor_times_the_load_at_a_deflection(
    factor, corner_loads
):
    """k times stiffer: under F the leg deflects as the same wheel at 1x
    under F / k (a hydroelastic load is linear in the modulus)."""
    load = float(corner_loads.max())
    stiff = leg_deflection(LegWheel(0.2, factor), [load])
    soft = leg_deflection(LegWheel(0.2, 1.0), [load / factor])
    # the two settle to within 2 % of their loads (the rig's 2 s): 1.3 %
    # in deflection at F ~ d^1.5
    np.testing.assert_allclose(
        stiff.deflection_m, soft.deflection_m, rtol=0.02
    )


def test_the_rig_refuses_a_load_below_the_models_own_weight():
    with pytest.raises(ValueError, match="own weight"):
        leg_deflection(SMALL_LEG, [100.0])


@pytest.mark.parametrize(
    "radius, factor, field, words",
    [
        (0.2, 0.0, "leg_stiffness_factor", "must be > 0"),
        (0.2, -1.0, "leg_stiffness_factor", "must be > 0"),
        (0.2, float("nan"), "leg_stiffness_factor", "must be > 0"),
        (0.04, 10.0, "leg_radius_m", "must lie in [0.05, 0.931]"),
        (1.0, 1.0, "leg_radius_m", "at most the regular tire's"),
        # 51 mm deflected on a 50 mm wheel: no tire
        (0.05, 1.0, "leg_radius_m", "pressure depth"),
    ],
)
def test_a_leg_that_is_no_tire_is_refused(radius, factor, field, words):
    name, message = check_leg(radius, factor)
    assert name == field
    assert words in message


@pytest.mark.parametrize(
    "radius, factor", [(0.2, 1.0), (0.4655, 1.0), (0.2, 3.0), (0.05, 10.0)]
)
def test_the_studied_legs_are_accepted(radius, factor):
    assert check_leg(radius, factor) == ("", "")


@pytest.mark.parametrize(
    "fields, field",
    [
        ({"leg_stiffness_factor": 0.0}, "optimization.leg_stiffness_factor"),
        ({"leg_stiffness_factor": -2.0}, "optimization.leg_stiffness_factor"),
        ({"leg_radius_m": 0.95}, "optimization.leg_radius_m"),
        ({"leg_radius_m": 0.049}, "optimization.leg_radius_m"),
    ],
)
def test_a_scenario_with_no_tire_for_a_leg_is_one_line(
    tmp_path, fields, field
):
    """Bad input exits 2 with one line naming the file and the field, and
    writes nothing."""
    import yaml
    from cli_helpers import run_cli_here, write

    path = write(
        tmp_path,
        yaml.safe_dump({"suspension": "optimized", "optimization": fields}),
    )
    out = tmp_path / "out"
    result = run_cli_here(
        "simulate", "--scenario", str(path), "--out", str(out)
    )
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith(f"sprayer-drake: error: {path}: {field}:")
    assert result.stderr.count("\n") == 1
    assert not out.exists()
