"""Drive: the speed profile, the controller's limits, and a flat run."""

import numpy as np
import pytest

from sprayer_drake.machine.drive import DriveController, speed_reference
from sprayer_drake.scenario import DriveConfig

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses

CONFIG = DriveConfig()
LOADED_RADIUS_M = 0.872
"""The lever of the motor torque in these tests [m]."""


def test_speed_profile_sits_then_ramps_then_holds():
    t = np.array([0.0, 4.99, 5.0, 6.0, 7.0, 7.98, 8.5, 30.0])
    v, a = speed_reference(t, CONFIG, 4.47)
    np.testing.assert_allclose(v, [0, 0, 0, 1.5, 3.0, 4.47, 4.47, 4.47])
    np.testing.assert_allclose(a[[2, 3, 4]], 1.5)
    assert a[0] == 0 and a[-1] == 0


def controller(**overrides):
    return DriveController(
        DriveConfig(**overrides), 4.47, 15650.0, 3.048, LOADED_RADIUS_M
    )


def test_torque_limit_and_power_limit():
    drive = controller()
    # huge speed error at low speed: the motor torque limit binds
    torque, integral, _ = drive.torques(6.0, np.array([0.0, 0, 0, 0]), 0.0)
    np.testing.assert_allclose(torque, CONFIG.wheel_torque_limit_N_m)
    # at 4 m/s the power limit binds first: F*v <= P
    torque, _, _ = drive.torques(30.0, np.array([3.0, 0, 0, 0]), 10.0)
    force = torque.sum() / LOADED_RADIUS_M
    assert force * 3.0 == pytest.approx(CONFIG.power_limit_W, rel=1e-9)


def test_speed_integral_does_not_wind_up_while_saturated():
    drive = controller()
    integral = 0.0
    for _ in range(500):  # 5 s stuck at 0 m/s with the reference at 4.47
        torque, integral, _ = drive.torques(20.0, np.zeros(4), integral)
    # the integral is held where the output just saturates: one step of
    # real speed lets the command leave saturation
    force_limit = 4 * CONFIG.wheel_torque_limit_N_m / LOADED_RADIUS_M
    assert (
        CONFIG.speed_kp_N_s_m * 4.47 + CONFIG.speed_ki_N_m * integral
        == pytest.approx(force_limit)
    )


def test_differential_torque_turns_back_to_the_path():
    drive = controller()
    # displaced to the left (y > 0), heading straight: turn right, i.e.
    # more torque on the left wheels (FL, RL) than on the right
    torque, _, _ = drive.torques(20.0, np.array([4.47, 0.5, 0.0, 0.0]), 0.0)
    assert torque[0] > torque[1] and torque[2] > torque[3]
    # stationary: no yaw action
    torque, _, _ = drive.torques(2.0, np.array([0.0, 0.5, 0.1, 0.0]), 0.0)
    assert torque[0] == torque[1]


def test_flat_run_holds_speed_and_line(flat_drive):
    log = flat_drive
    after = log[log["time_s"] >= 8.0]  # 3 s after the launch at 5 s
    error = (after["speed_m_s"] - 4.47).abs().max()
    assert error < 0.05
    assert log["x_m"].iloc[-1] > 100.0
    assert log["y_m"].abs().max() < 0.3
    still = log[log["time_s"] < 5.0]
    assert still["speed_m_s"].abs().max() < 0.01  # held still
    assert still["x_m"].abs().max() < 0.01


def test_boom_sensors_hold_target_in_steady_travel(flat_drive):
    steady = flat_drive[flat_drive["time_s"] >= 15.0]
    for s in ("L_outer", "L_inner", "center", "R_inner", "R_outer"):
        heights = steady[f"boom_height_{s}_mm"]
        assert (heights - 1270.0).abs().max() < 20.0, s
