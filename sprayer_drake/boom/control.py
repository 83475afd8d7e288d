"""Boom-height control: PID loops driving hydraulic cylinders.

The booms hang on a passive roll pendulum (the suspended centerframe), and
the tilt cylinders push between each wing and that centerframe. Tilting both
wings the same way therefore mostly counter-rotates the pendulum (the tilt
torques are internal to the suspended assembly); only the pendulum's
centring spring turns that into a world-frame roll, at the pendulum's
0.3 Hz. The controller uses the three modes the actuators really have:

- ``lift``: the centre lift holds the ``center`` sensor at the target;
- ``wing``: both wings tilted symmetrically (tips up together) hold the
  mean of the outer sensors at the centre's height, error
  ``(e_L + e_R)/2 - e_c``; the reactions cancel, so this loop is stiff;
- ``roll``: the wings tilted anti-symmetrically (left tip up, right down)
  work against the pendulum spring to level the boom, error
  ``(e_L - e_R)/2``; a slow loop (its plant is the pendulum).

with ``e_S = target - h_S`` at sensor S. At rest all three errors vanish,
so every sensor is at the target. Each PID asks for a tip rate [m/s]
(the lift's is the cylinder speed); the tilt rates are (wing +/- roll) /
lever of the outer sensor from its hinge [rad/s] (positive tilt raises the
left tip and lowers the right).

The hydraulics, not an ideal position source:

- a proportional valve: the commanded rate saturates at the pump-flow
  limit and reaches the cylinder through a first-order lag (bandwidth);
- the cylinder position is the integral of the delivered rate, and the
  oil column between it and the boom is the compliant PD joint in the SDF
  (``drake:controller_gains``, integrated implicitly by SAP), whose effort
  limit is the relief-valve force limit. This system outputs the column's
  desired state: integrated position and delivered rate.

PID (discrete, period h), per loop, derivative on the measurement y (a
target step gives no derivative kick)::

    D   <- D + h/(Tf + h) * (-kd * (y - y_prev)/h - D)
    u*   = kp e + I + D;  u = clip(u*, +/- limit)        saturation
    I   <- I + h * (ki e + k_aw (u - u*))                back-calculation

then per cylinder::

    v   <- v + h/(tau + h) * (rate command - v)          valve lag
    q_d <- clip(q_d + h v, joint limits)

Between updates the set-point the oil column follows is, by default
(``setpoint_hold: first_order``), ramped at the delivered rate:
``q_d(t) = q_k + v_k (t - t_k)``, continuous in time, as a valve-driven
cylinder moves; q_k is then where the previous ramp ended. With
``zero_order`` it is held at q_k and steps every update.

While the sensors are not yet valid (initialisation) the loops hold:
u = 0, I = D = 0, and the cylinders stay where they are.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem


@dataclass
class PidGains:
    """A PID loop on boom height error [m] giving a cylinder velocity."""

    kp_1_s: float
    """Proportional gain [1/s]: (m/s) of height rate per m of error."""
    ki_1_s2: float
    """Integral gain [1/s^2]."""
    kd: float
    """Derivative gain [-]: (m/s) per (m/s) of error rate."""
    derivative_filter_s: float = 0.05
    """Time constant of the derivative's low-pass filter [s]."""
    antiwindup_1_s: float = 5.0
    """Back-calculation gain of the anti-windup [1/s]."""


@dataclass
class BoomControllerConfig:
    """Boom-height control: centre lift and left/right tilt loops driving
    the hydraulic cylinders through proportional valves."""

    lift: PidGains = field(
        default_factory=lambda: PidGains(kp_1_s=2.0, ki_1_s2=0.5, kd=0.3)
    )
    tilt: PidGains = field(
        default_factory=lambda: PidGains(kp_1_s=1.5, ki_1_s2=0.4, kd=0.1)
    )
    """The symmetric wing loop (both tips together, relative to centre)."""
    roll: PidGains = field(
        default_factory=lambda: PidGains(kp_1_s=0.0, ki_1_s2=0.0, kd=0.0)
    )
    """The anti-symmetric loop levelling the boom against the pendulum; off
    by default: on the single ramp kp = 0.3 /s, ki = 0.05 /s^2 raised the
    right outer sensor's height SD from 973 to 1374 mm (docs/control.md)."""
    lift_speed_limit_m_s: float = 0.35
    """Lift cylinder speed at full valve opening [m/s] (pump flow limit)."""
    tilt_rate_limit_rad_s: float = 0.20
    """Tilt rate at full valve opening [rad/s] (3.4 m/s at the tip)."""
    valve_time_constant_s: float = 0.04
    """Proportional valve first-order lag [s] (4 Hz bandwidth)."""
    update_period_s: float = 0.01
    """Controller period [s] (100 Hz)."""
    setpoint_hold: str = "first_order"
    """How the cylinder position set-point moves between controller updates:
    ``first_order`` ramps it at the delivered valve rate (the oil column
    sees a continuous target, as a valve-driven cylinder does);
    ``zero_order`` holds it, stepping every update (a 100 Hz sawtooth of
    force on the 1e7 N/m oil column; docs/control.md)."""


SETPOINT_HOLDS = ("first_order", "zero_order")


LOOPS = ("lift", "wing", "roll")
CYLINDERS = ("lift", "tilt_left", "tilt_right")


@dataclass(frozen=True)
class CylinderGeometry:
    """Range of a cylinder's joint and, for a tilt, the outer sensor's
    lever from the hinge [m]."""

    q_min: float
    q_max: float
    lever_m: float = 1.0


def pid_step(
    gains: PidGains,
    limit: float,
    h: float,
    error: float,
    state: np.ndarray,
    reference: float = 0.0,
) -> tuple[float, np.ndarray]:
    """One PID update. ``state`` = (I, D, previous measurement); returns
    (u, new state). The derivative acts on the measurement
    (``reference - error``), not on the error, so a step of the reference
    gives no derivative kick."""
    integral, derivative, measured_prev = state
    measured = reference - error
    alpha = h / (gains.derivative_filter_s + h)
    derivative = derivative + alpha * (
        -gains.kd * (measured - measured_prev) / h - derivative
    )
    unsaturated = gains.kp_1_s * error + integral + derivative
    u = float(np.clip(unsaturated, -limit, limit))
    integral = integral + h * (
        gains.ki_1_s2 * error + gains.antiwindup_1_s * (u - unsaturated)
    )
    return u, np.array([integral, derivative, measured])


class BoomHeightController(LeafSystem):
    """Boom-height PID with valves and cylinders.

    Input ports: ``measured_height`` (n sensors) [m], ``valid`` (1).
    Output ports:
      - ``cylinder_desired_state`` (6): desired positions of lift [m],
        left tilt, right tilt [rad], then their rates, in ``joint_order``;
      - ``command`` (6): rate commands (lift m/s, tilts rad/s) and the
        delivered valve rates, in CYLINDERS order, for logging.
    ``target_height`` [m] is a numeric parameter of the context, so a test
    or a study can step it (:meth:`set_target`).
    """

    def __init__(
        self,
        config: BoomControllerConfig,
        sensor_names,
        geometry: dict[str, CylinderGeometry],
        target_height_m: float,
        joint_order=CYLINDERS,
        desired_velocity_sign: float = 1.0,
    ):
        super().__init__()
        self.config = config
        self.desired_velocity_sign = desired_velocity_sign
        """+1; -1 sends the desired rates negated, which undoes CENIC's
        sign of v_d in PD-controlled actuators (docs/performance.md,
        "CENIC"): the RunLog multiplies the logged rates back."""
        self.geometry = geometry
        self.joint_order = tuple(joint_order)
        self._sensor_index = {n: i for i, n in enumerate(sensor_names)}
        self._height = self.DeclareVectorInputPort(
            "measured_height", len(sensor_names)
        )
        self._valid = self.DeclareVectorInputPort("valid", 1)
        self._target = self.DeclareNumericParameter(
            BasicVector([target_height_m])
        )
        self._ramped = config.setpoint_hold == "first_order"
        # what the desired state (read at every plant step) needs, once
        self._limits = [
            (geometry[c].q_min, geometry[c].q_max) for c in CYLINDERS
        ]
        self._order = [CYLINDERS.index(j) for j in joint_order]
        # per loop: I, D, y_prev, u; per cylinder: rate command, valve rate
        # v, cylinder position q_d; then the time of the last update
        self.DeclareDiscreteState(4 * len(LOOPS) + 3 * len(CYLINDERS) + 1)
        self.DeclarePeriodicDiscreteUpdateEvent(
            config.update_period_s, 0.0, self._update
        )
        self.DeclareVectorOutputPort(
            "cylinder_desired_state",
            6,
            self._output_desired,
            prerequisites_of_calc={self.xd_ticket(), self.time_ticket()}
            if self._ramped
            else {self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "command",
            6,
            self._output_command,
            prerequisites_of_calc={self.xd_ticket()},
        )

    def set_target(self, context, target_height_m: float) -> None:
        context.get_mutable_numeric_parameter(self._target).SetAtIndex(
            0, target_height_m
        )

    def _loop_settings(self, loop: str):
        c = self.config
        gains = {"lift": c.lift, "wing": c.tilt, "roll": c.roll}[loop]
        if loop == "lift":
            return gains, c.lift_speed_limit_m_s
        lever = min(
            self.geometry["tilt_left"].lever_m,
            self.geometry["tilt_right"].lever_m,
        )
        return gains, 0.5 * c.tilt_rate_limit_rad_s * lever

    def errors(self, heights, target: float) -> dict[str, float]:
        """The three loop errors [m] from the sensor heights [m]."""
        e = {s: target - heights[i] for s, i in self._sensor_index.items()}
        return {
            "lift": e["center"],
            "wing": 0.5 * (e["L_outer"] + e["R_outer"]) - e["center"],
            "roll": 0.5 * (e["L_outer"] - e["R_outer"]),
        }

    def _split(self, context):
        x = context.get_discrete_state_vector().CopyToVector()
        n = 4 * len(LOOPS)
        return (
            x[:n].reshape(len(LOOPS), 4),
            x[n:-1].reshape(len(CYLINDERS), 3),
            x[-1],
        )

    def _ramp(self, cylinders: np.ndarray, dt: float):
        """(positions, rates) of the cylinders ``dt`` [s] after the last
        update, on the ramp at the delivered rates; a cylinder that the
        ramp takes to a joint limit rests there (rate 0)."""
        # three cylinders, at every plant step: floats, not numpy calls
        q, v = [], []
        for (_, rate, position), (lo, hi) in zip(
            cylinders.tolist(), self._limits
        ):
            free = position + dt * rate
            held = min(max(free, lo), hi)
            q.append(held)
            v.append(rate if held == free else 0.0)
        return q, v

    def _update(self, context, discrete_state):
        h = self.config.update_period_s
        tau = self.config.valve_time_constant_s
        loops, cylinders, t_last = self._split(context)
        heights = self._height.Eval(context)
        valid = self._valid.Eval(context)[0] > 0.5
        target = context.get_numeric_parameter(self._target).GetAtIndex(0)
        errors = self.errors(heights, target)
        u = {}
        for k, loop in enumerate(LOOPS):
            gains, limit = self._loop_settings(loop)
            reference = target if loop == "lift" else 0.0
            if valid:
                u[loop], loops[k, 0:3] = pid_step(
                    gains, limit, h, errors[loop], loops[k, 0:3], reference
                )
            else:
                u[loop] = 0.0
                loops[k, 0:3] = (0.0, 0.0, reference - errors[loop])
            loops[k, 3] = u[loop]
        left, right = self.geometry["tilt_left"], self.geometry["tilt_right"]
        rate = {
            "lift": u["lift"],
            "tilt_left": (u["wing"] + u["roll"]) / left.lever_m,
            "tilt_right": -(u["wing"] - u["roll"]) / right.lever_m,
        }
        t = context.get_time()
        if self._ramped:
            # the cylinders where the previous ramp has taken them by now
            cylinders[:, 2], cylinders[:, 1] = self._ramp(
                cylinders, t - t_last
            )
        for k, cylinder in enumerate(CYLINDERS):
            g = self.geometry[cylinder]
            cylinders[k, 0] = rate[cylinder]
            cylinders[k, 1] += (
                h / (tau + h) * (rate[cylinder] - cylinders[k, 1])
            )
            if self._ramped:
                continue  # the ramp from q_k starts now
            q = cylinders[k, 2] + h * cylinders[k, 1]
            if not g.q_min <= q <= g.q_max:
                q = float(np.clip(q, g.q_min, g.q_max))
                cylinders[k, 1] = 0.0
            cylinders[k, 2] = q
        discrete_state.get_mutable_vector().SetFromVector(
            np.concatenate([loops.ravel(), cylinders.ravel(), [t]])
        )

    def _output_desired(self, context, output: BasicVector):
        # at every plant step: a read-only view of the state, no copy
        x = context.get_discrete_state_vector().value()
        n = 4 * len(LOOPS)
        cylinders = x[n:-1].reshape(len(CYLINDERS), 3)
        if self._ramped:
            q, v = self._ramp(cylinders, context.get_time() - x[-1])
        else:
            q, v = cylinders[:, 2], cylinders[:, 1]
        sign = self.desired_velocity_sign
        output.SetFromVector(
            [q[i] for i in self._order] + [sign * v[i] for i in self._order]
        )

    def _output_command(self, context, output: BasicVector):
        _, cylinders, _ = self._split(context)
        output.SetFromVector(
            np.concatenate([cylinders[:, 0], cylinders[:, 1]])
        )
