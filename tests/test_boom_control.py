"""Boom-height control: PID units, sensors, the step response, the ramp."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, VectorLogSink

from sprayer_drake.boom.control import pid_step
from sprayer_drake.boom.sensors import UltrasonicSensors
from sprayer_drake.scenario import PidGains, SensorConfig

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

H = 0.01


def run_pid(gains, limit, errors, reference=None, state=None):
    state = np.zeros(3) if state is None else np.asarray(state, float)
    out = []
    for k, e in enumerate(errors):
        r = 0.0 if reference is None else reference[k]
        u, state = pid_step(gains, limit, H, e, state, r)
        out.append((u, *state))
    return np.array(out)


def test_p_and_i_and_saturation():
    gains = PidGains(kp_1_s=2.0, ki_1_s2=1.0, kd=0.0, antiwindup_1_s=0.0)
    out = run_pid(gains, 10.0, np.full(100, 0.1))
    # u = kp e + ki * integral: after 1 s the integral term is 0.1
    assert out[0, 0] == pytest.approx(0.2)
    assert out[-1, 0] == pytest.approx(0.2 + 0.099, rel=1e-9)
    out = run_pid(gains, 0.15, np.full(10, 0.1))
    assert np.all(out[:, 0] == 0.15)  # clipped at the limit


def test_back_calculation_stops_windup():
    """1 s saturated, then the error reverses: with anti-windup the output
    leaves saturation at once; without, the wound-up integral holds it."""
    errors = np.concatenate([np.full(100, 1.0), np.full(50, -0.1)])
    wound = run_pid(PidGains(1.0, 2.0, 0.0, antiwindup_1_s=0.0), 0.2, errors)
    held = run_pid(PidGains(1.0, 2.0, 0.0, antiwindup_1_s=20.0), 0.2, errors)
    assert wound[100, 0] == 0.2  # still saturated
    assert held[100, 0] < 0.2
    assert held[99, 1] < 0.5 * wound[99, 1]


def test_derivative_is_filtered_and_on_the_measurement():
    gains = PidGains(0.0, 0.0, kd=1.0, derivative_filter_s=0.05)
    # a measurement ramping at 0.5 m/s: D tends to -kd * 0.5
    t = np.arange(200) * H
    measured = 0.5 * t
    out = run_pid(gains, 10.0, -measured)
    assert out[-1, 0] == pytest.approx(-0.5, rel=1e-6)
    # first-order filter, alpha = h/(Tf + h): the ramp's rate enters from
    # the second sample on, so D_k = -0.5 (1 - (1 - alpha)^k)
    alpha = H / (0.05 + H)
    for k in (1, 5, 20):
        assert -out[k, 0] / 0.5 == pytest.approx(
            1 - (1 - alpha) ** k, rel=1e-9
        )
    # a step of the reference alone (1.27 -> 1.0 m, measurement steady at
    # 1.27 m) gives no derivative kick
    reference = np.where(np.arange(20) < 10, 1.27, 1.0)
    out = run_pid(
        gains, 10.0, reference - 1.27, reference, state=[0.0, 0.0, 1.27]
    )
    assert np.all(out[:, 0] == 0.0)


def sensor_outputs(config, truth_fn, duration):
    """Drive UltrasonicSensors with a known truth(t) (a clock ramp)."""
    from pydrake.systems.primitives import Integrator

    builder = DiagramBuilder()
    clock = builder.AddSystem(Integrator(1))  # x(t) = t
    one = builder.AddSystem(ConstantVectorSource([1.0]))
    builder.Connect(one.get_output_port(), clock.get_input_port())
    sensors = builder.AddSystem(UltrasonicSensors(1, config))
    builder.Connect(
        clock.get_output_port(), sensors.GetInputPort("true_height")
    )
    measured = builder.AddSystem(VectorLogSink(1, 0.001))
    valid = builder.AddSystem(VectorLogSink(1, 0.001))
    builder.Connect(
        sensors.GetOutputPort("measured_height"), measured.get_input_port()
    )
    builder.Connect(sensors.GetOutputPort("valid"), valid.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)
    context = simulator.get_context()
    m = measured.FindLog(context)
    return (m.sample_times(), m.data()[0], valid.FindLog(context).data()[0])


def test_sensor_samples_with_latency_and_initialises():
    config = SensorConfig(
        sample_period_s=0.02, latency_s=0.04, initialisation_s=0.5
    )
    t, measured, valid = sensor_outputs(config, None, 1.0)
    # the truth is t itself: between samples a reading shows the sample
    # taken two periods (40 ms) before the last update (log instants that
    # coincide with an update are left out)
    phase = np.mod(t, 0.02)
    between = (t > 0.1) & (phase > 0.002) & (phase < 0.018)
    last_update = np.floor(t[between] / 0.02) * 0.02
    np.testing.assert_allclose(
        measured[between], last_update - 0.04, atol=1e-9
    )
    assert np.all(valid[t < 0.5 - 1e-9] == 0)
    assert np.all(valid[t >= 0.5 + 1e-9] == 1)


def test_sensor_noise_is_seeded():
    config = SensorConfig(
        sample_period_s=0.02, latency_s=0.0, noise_std_m=0.01, noise_seed=4
    )
    _, a, _ = sensor_outputs(config, None, 1.0)
    _, b, _ = sensor_outputs(config, None, 1.0)
    np.testing.assert_array_equal(a, b)
    t, clean, _ = sensor_outputs(
        SensorConfig(sample_period_s=0.02, latency_s=0.0), None, 1.0
    )
    noise = (a - clean)[t > 0.1]
    assert 0.005 < noise.std() < 0.02


def rise_and_overshoot(log, sensor, start=1270.0, end=1000.0, step_s=6.0):
    t = log["time_s"].to_numpy()
    h = log[f"boom_height_{sensor}_mm"].to_numpy()
    after = t >= step_s
    tt, hh = t[after] - step_s, h[after]
    fraction = (start - hh) / (start - end)
    rise = tt[np.argmax(fraction >= 0.9)] - tt[np.argmax(fraction >= 0.1)]
    overshoot = 100.0 * (end - hh.min()) / (start - end)
    settled = hh[tt > 6.0]
    return rise, overshoot, settled


def test_boom_target_step_response(boom_step):
    """1270 -> 1000 mm standing still: documented in docs/control.md as
    centre rise 1.55 s / overshoot 2.2 %, outer rise 0.56 s / 4.4 %."""
    for sensor, max_rise in (
        ("center", 2.0),
        ("L_outer", 1.0),
        ("R_outer", 1.0),
    ):
        rise, overshoot, settled = rise_and_overshoot(boom_step, sensor)
        assert rise < max_rise, sensor
        assert overshoot < 10.0, sensor
        assert np.abs(settled - 1000.0).max() < 5.0, sensor


def test_boom_control_lowers_ramp_height_variation(ramp_control_on_off):
    from sprayer_drake.analysis.metrics import compute_metrics

    on = compute_metrics(ramp_control_on_off[True])
    off = compute_metrics(ramp_control_on_off[False])
    assert on["boom_height_std_mm"] < off["boom_height_std_mm"]
    assert on["boom_height_std_center_mm"] < off["boom_height_std_center_mm"]


def cylinder_setpoints(hold: str, duration: float = 0.1, period=0.001):
    """The lift cylinder's desired position, sampled every ``period``, for
    the controller alone fed a constant 0.3 m error (sensors valid)."""
    from sprayer_drake.boom.control import (
        BoomHeightController,
        CylinderGeometry,
    )
    from sprayer_drake.scenario import BoomControllerConfig

    config = BoomControllerConfig(setpoint_hold=hold)
    geometry = {
        c: CylinderGeometry(-1.0, 1.0, 5.0)
        for c in ("lift", "tilt_left", "tilt_right")
    }
    builder = DiagramBuilder()
    controller = builder.AddSystem(
        BoomHeightController(
            config,
            ["L_outer", "L_inner", "center", "R_inner", "R_outer"],
            geometry,
            1.27,
        )
    )
    heights = builder.AddSystem(ConstantVectorSource(np.full(5, 0.97)))
    valid = builder.AddSystem(ConstantVectorSource([1.0]))
    builder.Connect(
        heights.get_output_port(), controller.GetInputPort("measured_height")
    )
    builder.Connect(valid.get_output_port(), controller.GetInputPort("valid"))
    log = builder.AddSystem(VectorLogSink(6, period))
    builder.Connect(
        controller.GetOutputPort("cylinder_desired_state"),
        log.get_input_port(),
    )
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)
    data = log.FindLog(simulator.get_context())
    return data.sample_times(), data.data()[0], data.data()[3]


def test_first_order_hold_ramps_the_cylinder_setpoint():
    """The default set-point moves continuously at the delivered rate
    between the 10 ms updates (the oil column sees no 100 Hz steps); the
    zero-order hold steps every update. Both reach the same positions at
    the update instants but one update late."""
    t, q, v = cylinder_setpoints("first_order")
    steps = np.abs(np.diff(q))
    assert steps.max() < 1.5 * np.abs(v).max() * 0.001  # no jump: a ramp
    assert steps.max() > 0.0
    # the slope of the set-point is the rate it reports (within the one
    # sample a logger lags an update by)
    slope = np.diff(q) / 0.001
    agree = np.isclose(slope, v[1:], rtol=1e-6, atol=1e-9)
    assert agree.mean() > 0.8
    t0, q0, _ = cylinder_setpoints("zero_order")
    jumps = np.abs(np.diff(q0))
    assert jumps.max() > 5 * steps.max()  # the ZOH's 10 ms staircase
    held = jumps[jumps > 0]
    assert len(held) <= len(t0) // 10 + 1
