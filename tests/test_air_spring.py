"""Units: the air spring law, the damper and the hard stops."""

import numpy as np
import pytest

from sprayer_drake.scenario import AirSpringConfig, HardStopConfig
from sprayer_drake.suspension.air_spring import (
    AirSpringLaw,
    ChassisSuspension,
    hard_stop_force_N,
)

LOADS = np.array([33000.0, 33500.0, 34000.0, 34500.0])


@pytest.fixture
def law():
    return AirSpringLaw(AirSpringConfig(), LOADS)


def test_static_force_at_nominal_equals_corner_load(law):
    np.testing.assert_allclose(
        law.spring_force_N(np.zeros(4)), LOADS, rtol=1e-12
    )


def test_spring_rate_matches_finite_difference(law):
    for s in (-0.12, -0.05, 0.0, 0.07, 0.15):
        h = 1e-6
        fd = -(
            law.spring_force_N(np.full(4, s + h))
            - law.spring_force_N(np.full(4, s - h))
        ) / (2 * h)
        np.testing.assert_allclose(
            law.spring_rate_N_m(np.full(4, s)), fd, rtol=1e-6
        )


def test_spring_is_progressive_and_soft_in_extension(law):
    s = np.array([-0.1016, 0.0, 0.1016])
    f = np.array([law.spring_force_N(np.full(4, x))[0] for x in s])
    assert f[0] - f[1] > f[1] - f[2] > 0  # stiffens in compression
    rates = [law.spring_rate_N_m(np.full(4, x))[0] for x in s]
    assert rates[0] > rates[1] > rates[2] > 0


def test_nominal_rate_is_the_closed_form(law):
    # docs/parameters.md: k0 = n*p0*A0^2/V0 - (p0 - p_atm)*A1
    c = AirSpringConfig()
    p0 = law.charge_pressure_Pa[0]
    k0 = (
        c.polytropic_exponent
        * p0
        * c.effective_area_m2**2
        / c.gas_volume_nominal_m3
        - (p0 - c.atmospheric_pressure_Pa) * c.effective_area_gradient_m
    )
    assert law.spring_rate_N_m(np.zeros(4))[0] == pytest.approx(k0)


def test_force_is_gradient_of_polytropic_gas_energy(law):
    """Conservative: the work F ds between two strokes equals the gas
    energy change (p1 V1 - p2 V2)/(n-1) minus the work on the atmosphere."""
    c = law.config
    s1, s2 = -0.09, 0.08
    s = np.linspace(s1, s2, 20001)
    f = np.array([law.spring_force_N(np.full(4, x))[0] for x in s])
    work = np.trapezoid(f, s)
    v1, v2 = law.volume_m3(s1), law.volume_m3(s2)
    p1 = law.pressure_Pa(np.full(4, s1))[0]
    p2 = law.pressure_Pa(np.full(4, s2))[0]
    n = c.polytropic_exponent
    expected = (p1 * v1 - p2 * v2) / (n - 1) - c.atmospheric_pressure_Pa * (
        v2 - v1
    )
    assert work == pytest.approx(expected, rel=1e-7)


def test_gas_volume_collapse_is_an_error(law):
    with pytest.raises(ValueError, match="zero gas volume"):
        law.spring_force_N(np.full(4, -1.0))


def test_damper_dissipates_and_is_asymmetric(law):
    c = law.config
    v = np.array([-0.5, -0.1, 0.1, 0.5])
    f = law.damper_force_N(v)
    assert np.all(f * v < 0)
    assert law.damper_force_N(np.full(4, 0.2))[0] == pytest.approx(
        -c.damping_rebound_N_s_m * 0.2
    )
    assert law.damper_force_N(np.full(4, -0.2))[0] == pytest.approx(
        c.damping_compression_N_s_m * 0.2
    )


def test_hard_stops_engage_exactly_at_travel():
    cfg = HardStopConfig()
    inside = np.linspace(-cfg.travel_m, cfg.travel_m, 1001)
    assert np.all(hard_stop_force_N(cfg, inside, np.zeros_like(inside)) == 0)
    # 1 mm beyond each stop: stiffness * 1 mm, pushing back to the inside
    f = hard_stop_force_N(
        cfg, np.array([cfg.travel_m + 1e-3, -cfg.travel_m - 1e-3]), np.zeros(2)
    )
    np.testing.assert_allclose(
        f, [-cfg.stiffness_N_m * 1e-3, cfg.stiffness_N_m * 1e-3]
    )


def test_hard_stops_are_damped_but_never_pull():
    cfg = HardStopConfig()
    s = np.array([cfg.travel_m + 1e-3, cfg.travel_m + 1e-3])
    v = np.array([0.1, -10.0])  # still going out / leaving fast
    f = hard_stop_force_N(cfg, s, v)
    assert f[0] == pytest.approx(
        -cfg.stiffness_N_m * 1e-3 - cfg.damping_N_s_m * 0.1
    )
    assert f[1] == 0.0  # would pull the strut out: clipped


def test_suspension_system_ports_and_switches(law):
    cfg = HardStopConfig()
    system = ChassisSuspension(law, cfg)
    context = system.CreateDefaultContext()
    x = np.array([-0.12, 0.0, 0.05, 0.11, 0.3, -0.2, 0.0, 0.1])
    system.GetInputPort("strut_state").FixValue(context, x)
    total = system.GetOutputPort("strut_force").Eval(context)
    parts = system.GetOutputPort("force_breakdown").Eval(context)
    np.testing.assert_allclose(total, parts[0:4] + parts[4:8] + parts[8:12])
    np.testing.assert_allclose(parts[0:4], law.spring_force_N(x[:4]))
    np.testing.assert_allclose(
        parts[8:12], hard_stop_force_N(cfg, x[:4], x[4:])
    )

    # the optimized configuration's free-floating cylinder: the damper's
    # force alone, or (damper off too) nothing at all
    damped = ChassisSuspension(
        law, cfg, air_spring_enabled=False, hard_stops_enabled=False
    )
    context = damped.CreateDefaultContext()
    damped.GetInputPort("strut_state").FixValue(context, x)
    np.testing.assert_allclose(
        damped.GetOutputPort("strut_force").Eval(context),
        law.damper_force_N(x[4:]),
    )
    assert law.damper_force_N(x[4:])[0] < 0  # extending: resisted
    free = ChassisSuspension(
        law,
        cfg,
        air_spring_enabled=False,
        hard_stops_enabled=False,
        damper_enabled=False,
    )
    context = free.CreateDefaultContext()
    free.GetInputPort("strut_state").FixValue(context, x)
    np.testing.assert_array_equal(
        free.GetOutputPort("strut_force").Eval(context), np.zeros(4)
    )


def test_the_compiled_law_gives_every_sample_of_a_run_the_same_forces(law):
    """The RunLog calls ``forces`` on all samples at once ((N, 4): each
    strut its own charge): the compiled law is the closed form of
    :class:`AirSpringLaw` there too, within and beyond the stops."""
    system = ChassisSuspension(law, HardStopConfig())
    rng = np.random.default_rng(5)
    s = rng.uniform(-0.16, 0.16, (300, 4))
    v = rng.normal(0.0, 0.4, (300, 4))
    spring, damper, stops = system.forces(s, v)
    np.testing.assert_allclose(spring, law.spring_force_N(s), rtol=1e-13)
    np.testing.assert_allclose(damper, law.damper_force_N(v), rtol=1e-13)
    np.testing.assert_array_equal(
        stops, hard_stop_force_N(HardStopConfig(), s, v)
    )
    assert np.any(stops != 0.0) and np.any(stops == 0.0)
