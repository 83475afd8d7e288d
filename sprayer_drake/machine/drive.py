"""Hydrostatic four-wheel drive: speed profile, speed control, straight-line
keeping, torque and power limits.

The machine has no steered corners in this model, so it keeps its line the
way a skid-steered machine would: by differential torque, more on the right
wheels to turn left and vice versa. On a four-wheel machine the tires'
lateral grip resists yaw strongly, so the correction is slow and the
machine mostly runs straight by itself; the law only trims the heading and
the lateral offset from the path y = 0.

Speed law (per update, total traction force)::

    F = M a_ref + kp (v_ref - v) + ki * integral(v_ref - v)

Yaw law (yaw moment from differential force dF per wheel, M_z = 2 T dF
with T the track)::

    psi_ref = -k_y * y
    M_z = k_psi (psi_ref - psi) - k_r r

Wheel torque = (F/4 -/+ dF) * loaded radius (left/right), clipped to the
motor torque limit; F is first clipped so that F * v <= the power limit.
The loaded radius is the wheel-centre height of the machine at its design
pose (the plant's, :func:`sprayer_drake.sim.diagram.build_diagram` passes
it).
Before ``start_s`` the reference is 0: the drive holds the machine still.
"""

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from sprayer_drake.core.protocol import (
    ASSUMED_ACCELERATION_M_S2,
    INITIALISATION_S,
)


@dataclass
class DriveConfig:
    """Hydrostatic four-wheel drive: speed profile, speed and yaw control.

    Speed profile: stationary (held) until ``start_s``, then a ramp at
    ``acceleration_m_s2`` to the scenario's ``speed_m_s``. Straight-line
    keeping by differential torque (right vs left wheels), the only yaw
    input a machine without steered corners has.
    """

    start_s: float = INITIALISATION_S
    """End of the stationary initialisation [s] (paper: 5 s)."""
    acceleration_m_s2: float = ASSUMED_ACCELERATION_M_S2
    """Launch acceleration [m/s^2] (the terrains are placed with it)."""
    speed_kp_N_s_m: float = 1.5e5
    """Proportional gain, traction force per speed error [N/(m/s)]."""
    speed_ki_N_m: float = 1.0e5
    """Integral gain, traction force per integrated speed error [N/m]."""
    heading_kp_N_m_rad: float = 1.5e5
    """Yaw moment per heading error [N*m/rad]."""
    yaw_rate_kd_N_m_s_rad: float = 2.4e5
    """Yaw moment per yaw rate [N*m/(rad/s)]."""
    lateral_gain_rad_m: float = 0.1
    """Heading correction per lateral offset from the path y = 0 [rad/m]."""
    wheel_torque_limit_N_m: float = 2.0e4
    """Per-wheel motor torque limit [N*m]."""
    power_limit_W: float = 2.0e5
    """Traction power limit at the wheels [W] (258 kW engine, ~80 %)."""
    update_period_s: float = 0.01
    """Drive controller period [s] (100 Hz)."""


def speed_reference(t, config: DriveConfig, speed_m_s: float):
    """(v_ref [m/s], a_ref [m/s^2]) of the paper's profile at time ``t``."""
    t = np.asarray(t, dtype=float)
    ramp = np.clip(
        (t - config.start_s) * config.acceleration_m_s2, 0.0, speed_m_s
    )
    accelerating = (t >= config.start_s) & (ramp < speed_m_s)
    return ramp, np.where(accelerating, config.acceleration_m_s2, 0.0)


class DriveController(LeafSystem):
    """Wheel torques that follow the speed profile and keep the line.

    Input port ``chassis_motion`` (4): forward speed [m/s], lateral position
    y [m], heading psi [rad], yaw rate r [rad/s], from :class:`ChassisMotion`.
    Output port ``wheel_torque`` (4) [N*m]: FL, FR, RL, RR motor torques,
    positive drives forward; held between updates (zero-order hold).
    Output port ``speed_reference`` (1) [m/s].
    Discrete state: integral of the speed error [m], the held torques.
    """

    def __init__(
        self,
        config: DriveConfig,
        speed_m_s: float,
        total_mass_kg: float,
        track_m: float,
        loaded_radius_m: float,
    ):
        """``speed_m_s`` the set speed [m/s], ``total_mass_kg`` the mass
        the launch accelerates [kg], ``track_m`` the track [m],
        ``loaded_radius_m`` the lever of the motor torque [m]."""
        super().__init__()
        self.config = config
        self.speed_m_s = speed_m_s
        self.mass = total_mass_kg
        self.track = track_m
        self.loaded_radius_m = loaded_radius_m
        self._motion = self.DeclareVectorInputPort("chassis_motion", 4)
        # state: [speed error integral, torque FL, FR, RL, RR, v_ref]
        self._state = self.DeclareDiscreteState(6)
        self.DeclarePeriodicDiscreteUpdateEvent(
            config.update_period_s, 0.0, self._update
        )
        self.DeclareVectorOutputPort(
            "wheel_torque",
            4,
            self._output_torque,
            prerequisites_of_calc={self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "speed_reference",
            1,
            self._output_reference,
            prerequisites_of_calc={self.xd_ticket()},
        )

    def torques(self, t: float, motion: np.ndarray, integral: float):
        """(wheel torques (4,), new speed-error integral) at time t."""
        c = self.config
        v, y, psi, r = motion[0], motion[1], motion[2], motion[3]
        v_ref, a_ref = speed_reference(t, c, self.speed_m_s)
        error = float(v_ref) - v
        integral = integral + error * c.update_period_s
        force = (
            self.mass * float(a_ref)
            + c.speed_kp_N_s_m * error
            + c.speed_ki_N_m * integral
        )
        max_force = 4.0 * c.wheel_torque_limit_N_m / self.loaded_radius_m
        if abs(v) > 1e-3:
            max_force = min(max_force, c.power_limit_W / abs(v))
        clipped = float(np.clip(force, -max_force, max_force))
        if clipped != force and c.speed_ki_N_m > 0:
            # anti-windup: keep the integral where it just saturates
            integral = (
                clipped - self.mass * float(a_ref) - c.speed_kp_N_s_m * error
            ) / c.speed_ki_N_m
        if float(v_ref) > 0.0:
            psi_ref = -c.lateral_gain_rad_m * y
            yaw_moment = (
                c.heading_kp_N_m_rad * (psi_ref - psi)
                - c.yaw_rate_kd_N_m_s_rad * r
            )
        else:
            yaw_moment = 0.0
        delta = yaw_moment / (2.0 * self.track)
        per_wheel = clipped / 4.0
        forces = np.array(
            [
                per_wheel - delta,
                per_wheel + delta,
                per_wheel - delta,
                per_wheel + delta,
            ]
        )
        torque = np.clip(
            forces * self.loaded_radius_m,
            -c.wheel_torque_limit_N_m,
            c.wheel_torque_limit_N_m,
        )
        return torque, integral, float(v_ref)

    def _update(self, context, discrete_state):
        x = context.get_discrete_state_vector().CopyToVector()
        torque, integral, v_ref = self.torques(
            context.get_time(), self._motion.Eval(context), x[0]
        )
        discrete_state.get_mutable_vector().SetFromVector(
            np.concatenate([[integral], torque, [v_ref]])
        )

    def _output_torque(self, context, output: BasicVector):
        output.SetFromVector(
            context.get_discrete_state_vector().CopyToVector()[1:5]
        )

    def _output_reference(self, context, output: BasicVector):
        output.SetFromVector(
            context.get_discrete_state_vector().CopyToVector()[5:6]
        )


def chassis_motion(q: np.ndarray, v: np.ndarray, iq: int, iv: int):
    """(forward speed, y, heading, yaw rate) of a floating chassis from the
    plant's q, v (quaternion w x y z then position; angular then linear
    velocity, both in world) with the chassis' start indices iq, iv."""
    w, x, y, z = q[iq : iq + 4] / np.linalg.norm(q[iq : iq + 4])
    heading = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    forward = np.array(
        [1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)]
    )
    velocity = v[iv + 3 : iv + 6]
    return np.array([float(forward @ velocity), q[iq + 5], heading, v[iv + 2]])


class ChassisMotion(LeafSystem):
    """Plant state -> ``chassis_motion`` (4) for the drive controller."""

    def __init__(self, plant, chassis):
        super().__init__()
        self._nq = plant.num_positions()
        self._iq = chassis.floating_positions_start()
        self._iv = chassis.floating_velocities_start_in_v()
        self._state = self.DeclareVectorInputPort(
            "plant_state", plant.num_multibody_states()
        )
        self.DeclareVectorOutputPort("chassis_motion", 4, self._calc)

    def _calc(self, context, output: BasicVector):
        x = self._state.Eval(context)
        output.SetFromVector(
            chassis_motion(x[: self._nq], x[self._nq :], self._iq, self._iv)
        )
