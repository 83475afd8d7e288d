"""The optimization tire is a tire: a reduced copy of the regular tire with
its load-deflection (paper P:L32, P:L45; issue 31), measured on the
static rig, the whole leg and the regular corner each under the same
loads."""

import numpy as np
import pytest

from sprayer_drake.machine.model import baseline_static_loads
from sprayer_drake.machine.tire_rig import load_deflection
from sprayer_drake.suspension.optimization import OPTIMIZATION_TIRE_URL

pytestmark = pytest.mark.slow  # simulations

REGULAR_URL = "package://sprayer/corner.sdf"
LEG_WEIGHT_N = 25.0 * 9.81  # fork + wheel


@pytest.fixture(scope="module")
def corner_loads():
    """The optimization tires' static loads: the struts' (the leg's own
    weight on top), rear then front."""
    strut = baseline_static_loads("package://sprayer/sprayer.sdf").strut_load_N
    return np.unique(np.round(strut + LEG_WEIGHT_N))


def test_deflects_as_the_regular_tire_at_the_corner_loads(corner_loads):
    opt = load_deflection(OPTIMIZATION_TIRE_URL, corner_loads, carrier="fork")
    regular = load_deflection(REGULAR_URL, corner_loads, carrier="spindle")
    # settled: the contact carries the load
    np.testing.assert_allclose(opt.measured_load_N, corner_loads, rtol=0.05)
    ratio = opt.deflection_m / regular.deflection_m
    assert np.all(np.abs(ratio - 1.0) < 0.10), ratio
    # a tire's deflection, not the former 2 mm of a near-rigid wheel
    assert np.all(opt.deflection_m > 0.04)


def test_follows_the_regular_tire_from_half_to_twice_the_load(corner_loads):
    loads = np.array([0.5, 1.0, 2.0]) * corner_loads.mean()
    opt = load_deflection(OPTIMIZATION_TIRE_URL, loads, carrier="fork")
    regular = load_deflection(REGULAR_URL, loads, carrier="spindle")
    ratio = opt.deflection_m / regular.deflection_m
    assert np.all(np.abs(ratio - 1.0) < 0.10), ratio
    # and stiffens with the load as a tire does (F ~ d^1.5)
    secant = loads / opt.deflection_m
    assert np.all(np.diff(secant) > 0)


def test_the_rig_refuses_a_load_below_the_models_own_weight():
    with pytest.raises(ValueError, match="own weight"):
        load_deflection(OPTIMIZATION_TIRE_URL, [100.0], carrier="fork")
