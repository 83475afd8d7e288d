"""The active suspension's controllers, each one Drake system.

Every controller reads the plant state through :class:`RideSensors` (the
chassis IMU's pose and rates at the struts, the four stroke sensors, and
for the LQR the terrain sensor's ground height under the corners and the
wheels) and outputs the four cylinder force commands [N] (positive extends
the strut). The command is sampled every control period downstream
(:func:`~sprayer_drake.suspension.actuator.command_delay`), so the output
is computed once per period.

- ``skyhook``: ``F = -c_sky * zdot_top``, the absolute vertical velocity of
  the strut's top (a damper to the sky);
- ``groundhook``: ``F = c_gnd * zdot_wheel``: a damper from the wheel to
  the ground (the cylinder pushes the wheel down as it rises);
- ``hybrid``: ``alpha`` skyhook + ``1 - alpha`` groundhook;
- ``lqr``: full-state feedback ``F = -K e`` designed with Drake's
  ``LinearQuadraticRegulator`` on the trajectory optimisation's ride model
  (:mod:`sprayer_drake.trajopt.ride_model`) with the air springs'
  stiffness at nominal stroke added, in coordinates relative to the ground:
  ``e`` is the sprung heave, roll and pitch fitted to the corners' height
  errors against 1614 mm, the wheel centres' height change above the
  ground, and their rates. Its cost weighs the corner-height error, the
  tire deflection (the load change), the sprung acceleration at the struts
  and the force (``ActiveControlConfig``). The ground heights come from the
  terrain itself: an ideal terrain sensor with no range, noise or latency
  of its own (the actuator's delay still applies);
- ``preview_lqr``: the discrete LQR of the same model and cost in absolute
  coordinates, plus the road: under the wheels now and ahead over the
  preview horizon, as the look-ahead terrain sensor
  (:class:`LookAheadSensor`) sees it, with its range, latency and noise
  (:class:`PreviewGains`).

Frames: world z up; the chassis IMU's rates are the floating base's
(world) angular and linear velocity; small-angle kinematics at the struts.
"""

from dataclasses import dataclass

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import DiscreteAlgebraicRiccatiEquation, RotationMatrix
from pydrake.systems.controllers import LinearQuadraticRegulator
from pydrake.systems.framework import BasicVector, LeafSystem

from sprayer_drake.core.linear_systems import discretise
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.core.protocol import CORNER_HEIGHT_TARGET_MM
from sprayer_drake.suspension.air_spring import AirSpringLaw

ACTIVE_CONTROLLERS = ("skyhook", "groundhook", "hybrid", "lqr", "preview_lqr")


@dataclass
class ActiveControlConfig:
    """The active suspension's controller (docs/active.md), one of
    ACTIVE_CONTROLLERS, with the gains of each."""

    controller: str = "lqr"
    """skyhook, groundhook, hybrid, lqr or preview_lqr."""
    semi_active: bool = False
    """Clip the force to what a variable damper can give (F * stroke rate
    <= 0)."""
    skyhook_N_s_m: float = 3.2e4
    """Skyhook: force per absolute vertical velocity of the strut's top
    [N/(m/s)]."""
    groundhook_N_s_m: float = 1.5e4
    """Groundhook: force per absolute vertical velocity of the wheel
    [N/(m/s)]."""
    hybrid_skyhook_share: float = 0.7
    """Hybrid: the skyhook's share alpha (1 - alpha groundhook) [-]."""
    lqr_corner_height_m: float = 0.005
    """LQR: a corner-height error of this costs 1 [m]."""
    lqr_tire_deflection_m: float = 0.01
    """LQR: a tire-deflection change of this costs 1 [m]."""
    lqr_acceleration_m_s2: float = 10.0
    """LQR: a seat acceleration (heave, roll and pitch at the struts) of
    this costs 1 [m/s^2]."""
    lqr_force_N: float = 2.0e4
    """LQR: a cylinder force of this costs 1 [N]."""
    preview_horizon_s: float = 0.5
    """Preview LQR: how far ahead the road enters the control [s]; a whole
    number of control periods."""
    preview_range_m: float = 3.0
    """Look-ahead terrain sensor: how far ahead of the front axle it sees
    the ground [m] (0: only under the front wheels)."""
    preview_latency_s: float = 0.02
    """Look-ahead sensor latency [s]: it sees ``speed x latency`` less far."""
    preview_noise_m: float = 0.005
    """Look-ahead sensor height noise, standard deviation [m] (a fixed
    field along the ground: the rear wheels meet what the sensor saw)."""
    preview_noise_seed: int = 0


class RideSensors:
    """What the controllers measure, from the plant state vector.

    Built from the finalized plant at its default (design) pose: the corner
    frames' positions in the chassis frame, and each wheel centre's offset
    from its corner frame at nominal stroke."""

    def __init__(self, plant, model):
        context = plant.CreateDefaultContext()
        chassis = model.chassis.body_frame()
        self._iq = model.chassis.floating_positions_start()
        self._iv = plant.num_positions() + (
            model.chassis.floating_velocities_start_in_v()
        )
        self._p_C_corner = np.array(
            [
                model.corners[c]
                .corner_frame.CalcPose(context, chassis)
                .translation()
                for c in CORNERS
            ]
        )
        self._p_C_wheel = (
            np.array(
                [
                    plant.EvalBodyPoseInWorld(
                        context, model.corners[c].wheel
                    ).translation()
                    for c in CORNERS
                ]
            )
            - plant.EvalBodyPoseInWorld(context, model.chassis).translation()
        )
        nq = plant.num_positions()
        self._stroke = [j.position_start() for j in model.strut_joints]
        self._rate = [nq + j.velocity_start() for j in model.strut_joints]

    def strokes(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Strokes [m] and stroke rates [m/s] of the four struts."""
        return x[self._stroke], x[self._rate]

    def points(self, x: np.ndarray, p_C: np.ndarray):
        """World positions (4, 3) [m] and vertical velocities (4,) [m/s] of
        chassis-fixed points ``p_C`` (4, 3) [m]."""
        iq, iv = self._iq, self._iv
        q = x[iq : iq + 4]
        R = RotationMatrix(Quaternion(q / np.linalg.norm(q))).matrix()
        r_W = p_C @ R.T
        w_W, v_W = x[iv : iv + 3], x[iv + 3 : iv + 6]
        zdot = v_W[2] + np.cross(w_W, r_W)[:, 2]
        return x[iq + 4 : iq + 7] + r_W, zdot

    def chassis_velocity(self, x: np.ndarray) -> np.ndarray:
        """The chassis frame's world velocity (3) [m/s]."""
        return x[self._iv + 3 : self._iv + 6]

    def corners(self, x):
        """Corner frames: world positions (4, 3) [m], zdot (4,) [m/s]."""
        return self.points(x, self._p_C_corner)

    def wheels(self, x):
        """Wheel centres: world positions (4, 3) and zdot (4,), the strut's
        stroke taken off its chassis-fixed nominal point (strut axis along
        the chassis z, small angles)."""
        s, v = self.strokes(x)
        p, zdot = self.points(x, self._p_C_wheel)
        p = p.copy()
        p[:, 2] -= s
        return p, zdot - v


class DampingHookController(LeafSystem):
    """Skyhook, groundhook or their blend (``skyhook_share``).

    Input ``plant_state`` [SI]; output ``force_command`` (4) [N]."""

    def __init__(
        self,
        sensors: RideSensors,
        n_state: int,
        skyhook_N_s_m: float,
        groundhook_N_s_m: float,
        skyhook_share: float,
    ):
        super().__init__()
        self.sensors = sensors
        self.gains = (
            skyhook_share * skyhook_N_s_m,
            (1.0 - skyhook_share) * groundhook_N_s_m,
        )
        self._x = self.DeclareVectorInputPort("plant_state", n_state)
        self.DeclareVectorOutputPort("force_command", 4, self._calc)

    def _calc(self, context, output: BasicVector):
        x = self._x.Eval(context)
        _, top_zdot = self.sensors.corners(x)
        _, wheel_zdot = self.sensors.wheels(x)
        c_sky, c_gnd = self.gains
        output.SetFromVector(-c_sky * top_zdot + c_gnd * wheel_zdot)


def ride_model_with_air_springs(ride, law: AirSpringLaw):
    """The ride model's (A, B) with the air springs' stiffness at nominal
    stroke acting along the struts (the cylinders' force is the input)."""
    A, B, _ = ride.state_space()
    k_air = np.asarray(law.spring_rate_N_m(np.zeros(4)), dtype=float)
    return A - B @ (k_air[:, None] * ride.stroke_matrix()), B


def lqr_gain(ride, law: AirSpringLaw, c: ActiveControlConfig) -> np.ndarray:
    """The (4, 14) state-feedback gain [N per state unit] of the LQR on the
    ride model (:func:`ride_model_with_air_springs`): cost per second
    ``|corner heave / h|^2 + |tire deflection / d|^2
    + |sprung acceleration at the struts / a|^2 + |u / F|^2``."""
    A, B = ride_model_with_air_springs(ride, law)
    corner = ride.corner_matrix() / c.lqr_corner_height_m
    tire = np.hstack([np.zeros((4, 3)), np.eye(4), np.zeros((4, 7))]) / (
        c.lqr_tire_deflection_m
    )
    S = ride.strut_heave_matrix
    acc_x = S @ A[7:10] / c.lqr_acceleration_m_s2
    acc_u = S @ B[7:10] / c.lqr_acceleration_m_s2
    C = np.vstack([corner, tire, acc_x])
    D = np.vstack([np.zeros((8, 4)), acc_u])
    Q = C.T @ C
    N = C.T @ D
    R = D.T @ D + np.eye(4) / c.lqr_force_N**2
    K, _ = LinearQuadraticRegulator(A, B, Q, R, N)
    return np.asarray(K)


class LqrController(LeafSystem):
    """``F = -K e`` (module docstring) with ``e`` measured relative to the
    ground.

    Input ``plant_state`` [SI]; output ``force_command`` (4) [N]."""

    def __init__(
        self,
        sensors: RideSensors,
        n_state: int,
        gain: np.ndarray,
        ride,
        terrain,
    ):
        super().__init__()
        self.sensors = sensors
        self.gain = np.asarray(gain)
        self.terrain = terrain
        self._fit = np.linalg.pinv(ride.corner_heave_matrix)  # (3, 4)
        self._corner_target_m = 1e-3 * CORNER_HEIGHT_TARGET_MM
        self._wheel_height_m = ride.wheel_centre_height_m
        self._x = self.DeclareVectorInputPort("plant_state", n_state)
        self.DeclareVectorOutputPort("force_command", 4, self._calc)

    def error_state(self, x: np.ndarray) -> np.ndarray:
        """The ride-model state (14) relative to the ground [m, rad, m/s,
        rad/s]."""
        corner_p, corner_zdot = self.sensors.corners(x)
        wheel_p, wheel_zdot = self.sensors.wheels(x)
        xy = np.vstack([corner_p[:, :2], wheel_p[:, :2]])
        ground, dzdx, dzdy = self.terrain.height_and_slope(xy[:, 0], xy[:, 1])
        vx, vy, _ = self.sensors.chassis_velocity(x)
        ground_rate = dzdx * vx + dzdy * vy
        corner_err = corner_p[:, 2] - ground[:4] - self._corner_target_m
        wheel_err = wheel_p[:, 2] - ground[4:] - self._wheel_height_m
        return np.concatenate(
            [
                self._fit @ corner_err,
                wheel_err,
                self._fit @ (corner_zdot - ground_rate[:4]),
                wheel_zdot - ground_rate[4:],
            ]
        )

    def _calc(self, context, output: BasicVector):
        output.SetFromVector(
            -self.gain @ self.error_state(self._x.Eval(context))
        )


ROAD_INPUTS = 12
"""The preview LQR's road vector w: ground height under the four wheels
[m], its rate [m/s], and the ground height under the four corners [m]."""


class PreviewGains:
    """The preview LQR's gains, designed on the ride model discretised at
    the control period (zero-order hold), absolute coordinates about the
    static equilibrium on flat ground (module docstring).

    ``u_k = -K x_k - sum_j G[j] w_(k+j)``, j = 0 .. N: ``K`` (4, 14) the
    discrete LQR's, ``G`` (N + 1, 4, 12) the road's. Derivation (the value
    function ``x'Px + 2 g'x``, Tomizuka's preview control with the road in
    the stage cost): ``g_k = Ac' g_(k+1) + M w_k``; the road beyond the
    horizon is held at its last previewed value, which closes the sum
    with ``(I - Ac')^-1``."""

    def __init__(
        self,
        ride,
        law: AirSpringLaw,
        c: ActiveControlConfig,
        period_s: float,
        horizon_steps: int,
    ):
        A, B = ride_model_with_air_springs(ride, law)
        _, _, E = ride.state_space()
        Ew = np.hstack([E[:, :8], np.zeros((14, 4))])
        n = A.shape[0]
        eye4, z4 = np.eye(4), np.zeros((4, 4))
        # the cost's outputs z = C x + D u + F w
        S = ride.strut_heave_matrix
        rows = [
            (
                ride.corner_matrix(),
                np.zeros((4, 4)),
                np.hstack([z4, z4, -eye4]),
                c.lqr_corner_height_m,
            ),
            (
                np.hstack([np.zeros((4, 3)), eye4, np.zeros((4, 7))]),
                np.zeros((4, 4)),
                np.hstack([-eye4, z4, z4]),
                c.lqr_tire_deflection_m,
            ),
            (S @ A[7:10], S @ B[7:10], S @ Ew[7:10], c.lqr_acceleration_m_s2),
        ]
        C = np.vstack([r[0] / r[3] for r in rows])
        D = np.vstack([r[1] / r[3] for r in rows])
        F = np.vstack([r[2] / r[3] for r in rows])
        Ad, Bd, Ed = discretise(A, B, Ew, period_s)
        Q, N = C.T @ C, C.T @ D
        R = D.T @ D + eye4 / c.lqr_force_N**2
        Rinv_Nt = np.linalg.solve(R, N.T)
        P = DiscreteAlgebraicRiccatiEquation(
            Ad - Bd @ Rinv_Nt, Bd, Q - N @ Rinv_Nt, R
        )
        H = R + Bd.T @ P @ Bd
        self.K = np.linalg.solve(H, D.T @ C + Bd.T @ P @ Ad)
        L = np.linalg.solve(H, D.T @ F + Bd.T @ P @ Ed)
        M = C.T @ F + Ad.T @ P @ Ed - self.K.T @ (D.T @ F + Bd.T @ P @ Ed)
        Gamma = np.linalg.solve(H, Bd.T)
        Act = (Ad - Bd @ self.K).T
        tail = np.linalg.solve(np.eye(n) - Act, M)
        G = [L]
        power = np.eye(n)
        for _ in range(horizon_steps):
            G.append(Gamma @ power @ M)
            power = power @ Act
        # the last previewed road held from then on
        G[-1] = (
            G[-1] + Gamma @ power @ tail
            if horizon_steps
            else (L + Gamma @ tail)
        )
        self.G = np.array(G)
        self.closed_loop_spectral_radius = float(
            np.max(np.abs(np.linalg.eigvals(Ad - Bd @ self.K)))
        )


class LookAheadSensor:
    """The look-ahead terrain sensor: ground heights [m] at any world
    (x, y) up to ``range_m`` ahead of the front axle, less ``speed x
    latency``; beyond that, the last it sees. Its noise is a fixed field
    along the ground (0.1 m cells, interpolated), so a rear wheel meets the
    same error the sensor had when the front wheel passed: the front's
    preview delayed by wheelbase / speed."""

    CELL_M = 0.1

    def __init__(
        self,
        terrain,
        range_m: float,
        latency_s: float,
        noise_m: float,
        seed: int,
    ):
        self.terrain = terrain
        self.range_m, self.latency_s, self.noise_m = (
            range_m,
            latency_s,
            noise_m,
        )
        xs = np.asarray(terrain.xs)
        self._x0 = float(xs[0])
        cells = int(np.ceil((xs[-1] - xs[0]) / self.CELL_M)) + 2
        self._noise = noise_m * np.random.default_rng(seed).standard_normal(
            (2, cells)
        )

    def heights(
        self, x: np.ndarray, y: np.ndarray, front_x_m: float, speed_m_s: float
    ) -> np.ndarray:
        """Measured ground heights at world (x, y) [m] (same shapes)."""
        seen = (
            front_x_m + self.range_m - max(speed_m_s, 0.0) * (self.latency_s)
        )
        xq = np.minimum(x, max(seen, front_x_m))
        z = self.terrain.height(xq, y)
        if self.noise_m > 0.0:
            u = (xq - self._x0) / self.CELL_M
            i = np.clip(np.floor(u).astype(int), 0, self._noise.shape[1] - 2)
            frac = u - i
            side = (np.asarray(y) < 0).astype(int)
            z = (
                z
                + (1 - frac) * self._noise[side, i]
                + frac * (self._noise[side, i + 1])
            )
        return z


class PreviewLqrController(LeafSystem):
    """The preview LQR (:class:`PreviewGains`) on the measured ride state
    and the look-ahead sensor's road.

    Input ``plant_state`` [SI]; output ``force_command`` (4) [N]. The
    road ahead is taken at constant speed along world x (the drive's
    heading), one sample per control period."""

    def __init__(
        self,
        sensors: RideSensors,
        n_state: int,
        gains: PreviewGains,
        ride,
        look_ahead: LookAheadSensor,
        period_s: float,
    ):
        super().__init__()
        self.sensors = sensors
        self.gains = gains
        self.look_ahead = look_ahead
        self.period_s = period_s
        self._fit = np.linalg.pinv(ride.corner_heave_matrix)
        self._corner_static_m = np.asarray(ride.corner_height_m)
        self._wheel_static_m = ride.wheel_centre_height_m
        self._x = self.DeclareVectorInputPort("plant_state", n_state)
        self.DeclareVectorOutputPort("force_command", 4, self._calc)

    def ride_state(self, x: np.ndarray) -> np.ndarray:
        """(the ride model's absolute state (14) about the static pose on
        flat ground at z = 0, the corners' and the wheels' world positions
        (4, 3) [m])."""
        corner_p, corner_zdot = self.sensors.corners(x)
        wheel_p, wheel_zdot = self.sensors.wheels(x)
        return (
            np.concatenate(
                [
                    self._fit @ (corner_p[:, 2] - self._corner_static_m),
                    wheel_p[:, 2] - self._wheel_static_m,
                    self._fit @ corner_zdot,
                    wheel_zdot,
                ]
            ),
            corner_p,
            wheel_p,
        )

    def road(self, x: np.ndarray, corner_p, wheel_p) -> np.ndarray:
        """w_(k+j), j = 0 .. N (N + 1, 12), from the look-ahead sensor."""
        speed = float(self.sensors.chassis_velocity(x)[0])
        steps = self.gains.G.shape[0]
        ahead = speed * self.period_s * np.arange(-1, steps + 1)
        xy = np.vstack([wheel_p[:, :2], corner_p[:, :2]])  # (8, 2)
        X = xy[:, 0][None, :] + ahead[:, None]
        Y = np.broadcast_to(xy[:, 1], X.shape)
        z = self.look_ahead.heights(X, Y, float(wheel_p[:2, 0].max()), speed)
        rate = (z[2:, :4] - z[:-2, :4]) / (2.0 * self.period_s)
        return np.hstack([z[1:-1, :4], rate, z[1:-1, 4:]])

    def _calc(self, context, output: BasicVector):
        x = self._x.Eval(context)
        state, corner_p, wheel_p = self.ride_state(x)
        w = self.road(x, corner_p, wheel_p)
        g = self.gains
        output.SetFromVector(-g.K @ state - np.einsum("jik,jk->i", g.G, w))
