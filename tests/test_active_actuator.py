"""The active suspension's cylinders (sprayer_drake.suspension.actuator):
the valve's measured bandwidth, the transport delay, and the limits on the
total force."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Sine, TrajectorySource, VectorLogSink
from pydrake.trajectories import PiecewisePolynomial

from sprayer_drake.scenario.config import ActuatorConfig
from sprayer_drake.suspension.actuator import (
    CylinderLimits,
    command_delay,
    cylinder_areas_m2,
    valve_system,
)

PLANT_STEP_S = 0.002


def _valve_gain(bandwidth_Hz: float, frequency_Hz: float) -> float:
    """Steady-state amplitude ratio of the valve, measured by simulating a
    sine through it."""
    builder = DiagramBuilder()
    sine = builder.AddSystem(
        Sine(np.ones(4), 2 * np.pi * frequency_Hz * np.ones(4), np.zeros(4))
    )
    valve = builder.AddSystem(valve_system(bandwidth_Hz, PLANT_STEP_S))
    log = builder.AddSystem(VectorLogSink(4, PLANT_STEP_S))
    builder.Connect(sine.get_output_port(0), valve.get_input_port())
    builder.Connect(valve.get_output_port(), log.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    periods = 12
    simulator.AdvanceTo(periods / frequency_Hz + 5.0 / bandwidth_Hz)
    data = log.FindLog(simulator.get_context())
    t, y = data.sample_times(), data.data()[0]
    tail = t >= t[-1] - 4.0 / frequency_Hz
    return float(np.sqrt(2.0) * np.sqrt(np.mean(y[tail] ** 2)))


@pytest.mark.parametrize("bandwidth_Hz", [1.0, 5.0, 20.0])
def test_the_measured_minus_3_dB_bandwidth_is_within_10_percent(bandwidth_Hz):
    frequencies = bandwidth_Hz * np.array([0.6, 0.8, 1.0, 1.25, 1.6])
    gain_dB = np.array(
        [20 * np.log10(_valve_gain(bandwidth_Hz, f)) for f in frequencies]
    )
    assert np.all(np.diff(gain_dB) < 0), gain_dB
    measured = float(
        np.exp(np.interp(-3.0103, gain_dB[::-1], np.log(frequencies[::-1])))
    )
    assert abs(measured / bandwidth_Hz - 1.0) < 0.10, measured


def _delayed_step(control_period_s: float, delay_s: float, step_at_s: float):
    builder = DiagramBuilder()
    step = PiecewisePolynomial.ZeroOrderHold(
        [0.0, step_at_s, 10.0], np.repeat([[0.0, 1.0, 1.0]], 4, axis=0)
    )
    source = builder.AddSystem(TrajectorySource(step))
    delay = builder.AddSystem(command_delay(control_period_s, delay_s))
    log = builder.AddSystem(VectorLogSink(4, PLANT_STEP_S))
    builder.Connect(source.get_output_port(), delay.get_input_port())
    builder.Connect(delay.get_output_port(), log.get_input_port())
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(step_at_s + delay_s + 5 * control_period_s)
    data = log.FindLog(simulator.get_context())
    t, y = data.sample_times(), data.data()[0]
    return float(t[np.argmax(y > 0.5)])


@pytest.mark.parametrize("delay_s", [0.0, 0.01, 0.05, 0.1])
def test_the_delay_is_exact_to_one_plant_step(delay_s):
    control_period_s = 0.01
    step_at_s = 0.1031  # between two control samples
    first_sample = np.ceil(step_at_s / control_period_s) * control_period_s
    seen = _delayed_step(control_period_s, delay_s, step_at_s)
    assert abs(seen - (first_sample + delay_s)) <= PLANT_STEP_S + 1e-9


def test_a_delay_that_is_not_whole_periods_is_refused():
    with pytest.raises(ValueError, match="whole number"):
        command_delay(0.01, 0.015)


CONFIG = ActuatorConfig(
    bore_m=0.063,
    rod_m=0.036,
    supply_pressure_Pa=2e7,
    flow_max_m3_s=1e-3,
    pump_power_max_W=3e4,
    stroke_m=0.1,
    cushion_m=0.01,
)
forces = st.floats(-3e5, 3e5)
strokes = st.floats(-0.15, 0.15)
rates = st.floats(-1.5, 1.5)
quads = st.lists(st.tuples(forces, strokes, rates), min_size=4, max_size=4)


@settings(max_examples=300, deadline=None)
@given(quads, st.booleans())
def test_no_limit_is_ever_exceeded(quad, semi_active):
    f, s, v = (np.array(c) for c in zip(*quad))
    limits = CylinderLimits(CONFIG, semi_active)
    out = limits.apply(f, s, v)
    cap, annulus = cylinder_areas_m2(CONFIG)
    assert np.all(out <= 2e7 * cap + 1e-6)
    assert np.all(out >= -2e7 * annulus - 1e-6)
    # never further into an end
    assert not np.any((np.abs(s) >= 0.1) & (out * s > 0))
    # no work faster than the flow feeds the filling side, and while
    # driving no more than the orifice leaves of the supply pressure
    area = np.where(out >= 0, cap, annulus)
    driving = out * v > 0
    assert np.all(np.abs(v[driving]) * area[driving] <= 1e-3 + 1e-12)
    left = 2e7 * area * (1 - (np.abs(v) * area / 1e-3) ** 2)
    assert np.all(np.abs(out[driving]) <= left[driving] * (1 + 1e-9))
    # the end cushion: into an end no more than the room left allows
    room = np.clip((0.1 - np.abs(s)) / 0.01, 0, 1)
    into = out * s > 0
    assert np.all(np.abs(out[into]) <= 2e7 * area[into] * room[into] + 1e-6)
    assert np.maximum(out * v, 0).sum() <= 3e4 * (1 + 1e-9)
    if semi_active:
        assert np.all(out * v <= 0)
    # a limit only ever takes force away, never adds or reverses it
    assert np.all(np.abs(out) <= np.abs(f) + 1e-9)
    assert np.all(out * f >= 0)


def test_inside_every_limit_the_force_passes_unchanged():
    limits = CylinderLimits(CONFIG)
    f = np.array([1e4, -1e4, 2e4, 0.0])
    v = np.array([0.05, -0.1, -0.2, 0.3])  # 1.5 kW delivered in all
    s = np.array([0.0, 0.05, -0.05, 0.09])
    assert np.array_equal(limits.apply(f, s, v), f)


def test_the_driving_force_fades_with_speed_as_the_orifice_says():
    limits = CylinderLimits(CONFIG)
    cap, _ = cylinder_areas_m2(CONFIG)
    v_max = 1e-3 / cap
    v = np.array([0.0, 0.5, 0.9, 1.1]) * v_max
    out = limits.apply(np.full(4, 1e6), np.zeros(4), v)
    expected = 2e7 * cap * np.clip(1 - (v / v_max) ** 2, 0, 1)
    np.testing.assert_allclose(out[:3], expected[:3], rtol=1e-12)
    assert out[3] == 0.0
    # resisting, the full force is there at any speed
    assert np.all(limits.apply(np.full(4, -1e4), np.zeros(4), v) == -1e4)


def test_the_pump_power_limit_scales_the_driving_forces_together():
    import dataclasses

    limits = CylinderLimits(dataclasses.replace(CONFIG, flow_max_m3_s=1.0))
    f = np.array([6e4, 6e4, -3e4, 1e4])
    v = np.array([0.3, 0.25, 0.1, -0.2])  # 18 + 15 kW driving, 5 resisting
    out = limits.apply(f, np.zeros(4), v)
    assert np.maximum(out * v, 0).sum() == pytest.approx(3e4, rel=1e-12)
    assert out[0] / f[0] == pytest.approx(out[1] / f[1])
    assert out[2] == f[2] and out[3] == f[3]


def test_the_look_ahead_sensor_sees_its_range_less_its_latency():
    from sprayer_drake.suspension.active_control import LookAheadSensor
    from sprayer_drake.terrain.library import RAMP_FOOT_X_M, single_ramp

    terrain = single_ramp()
    sensor = LookAheadSensor(
        terrain, range_m=3.0, latency_s=0.1, noise_m=0.0, seed=0
    )
    y = np.full(5, -1.524)  # the right wheels' track
    front = RAMP_FOOT_X_M - 2.0  # the ramp 2 m ahead
    x = front + np.array([0.0, 1.0, 2.4, 2.6, 6.0])
    seen = sensor.heights(x, y, front, speed_m_s=5.0)  # sees 3 - 0.5 m
    np.testing.assert_allclose(seen[:3], terrain.height(x[:3], y[:3]))
    edge = terrain.height(np.array([front + 2.5]), y[:1])[0]
    assert edge > 0.0  # on the incline already
    np.testing.assert_allclose(seen[3:], edge)  # beyond: the last it saw


def test_the_rear_wheels_meet_the_noise_the_front_saw():
    from sprayer_drake.suspension.active_control import LookAheadSensor
    from sprayer_drake.terrain.library import flat

    sensor = LookAheadSensor(
        flat(), range_m=3.0, latency_s=0.0, noise_m=0.005, seed=3
    )
    x = np.linspace(10.0, 12.0, 400)
    y = np.full(x.shape, -1.524)
    as_front = sensor.heights(x, y, front_x_m=10.0, speed_m_s=4.0)
    as_rear = sensor.heights(x, y, front_x_m=14.0, speed_m_s=4.0)
    np.testing.assert_array_equal(as_front, as_rear)
    many = sensor.heights(
        np.linspace(0, 400, 4001),
        np.full(4001, 1.524),
        front_x_m=400.0,
        speed_m_s=0.0,
    )
    assert 0.004 < np.std(many) < 0.006
