"""What the trajectory optimisation sees of the terrain: the road input
under each tire and the ground under each chassis corner, along the run's
nominal path.

The machine drives straight along +x with the drive's speed profile
(:func:`sprayer_drake.core.protocol.distance_travelled_m`: still until
``drive.start_s``, then ``drive.acceleration_m_s2`` up to ``speed_m_s``).

A 0.93 m tire does not follow the ground point by point: it bridges dips
and rounds crests. The road input is the rigid-ring envelope of the ground
profile (the height of the lowest point of a circle of the tire's radius
resting on the ground, swept along x), averaged over three lines across the
tire's width.
"""

from dataclasses import dataclass

import numpy as np

from sprayer_drake.core.protocol import distance_travelled_m
from sprayer_drake.terrain.grid import GridTerrain

ENVELOPE_STEP_M = 0.02
"""Sampling of the ground under the ring when forming the envelope [m]."""


def path_distance_m(
    t_s: np.ndarray, speed_m_s: float, start_s: float, acceleration_m_s2: float
) -> np.ndarray:
    """Distance along x covered at times ``t_s`` [m]."""
    return distance_travelled_m(t_s, speed_m_s, start_s, acceleration_m_s2)


def path_speed_m_s(
    t_s: np.ndarray, speed_m_s: float, start_s: float, acceleration_m_s2: float
) -> np.ndarray:
    """Forward speed of the nominal profile at ``t_s`` [m/s]."""
    t = np.maximum(np.asarray(t_s, dtype=float) - start_s, 0.0)
    return np.minimum(acceleration_m_s2 * t, speed_m_s)


def path_acceleration_m_s2(
    t_s: np.ndarray, speed_m_s: float, start_s: float, acceleration_m_s2: float
) -> np.ndarray:
    """Forward acceleration of the nominal profile at ``t_s`` [m/s^2]."""
    t = np.asarray(t_s, dtype=float) - start_s
    ramp = speed_m_s / acceleration_m_s2
    return np.where((t > 0.0) & (t <= ramp), acceleration_m_s2, 0.0)


def ring_envelope(
    terrain: GridTerrain,
    x_m: np.ndarray,
    y_m: float,
    radius_m: float,
    width_m: float,
) -> np.ndarray:
    """Road height [m] a rigid ring of ``radius_m`` sees at centre x ``x_m``:
    max over the ground under it of h(xi) + sqrt(R^2 - (xi - x)^2) - R, the
    ground averaged over y_m and y_m +/- width/3."""
    offsets = np.arange(-radius_m, radius_m + 1e-9, ENVELOPE_STEP_M)
    lift = np.sqrt(np.maximum(radius_m**2 - offsets**2, 0.0)) - radius_m
    xi = np.asarray(x_m, dtype=float)[:, None] + offsets[None, :]
    ground = np.mean(
        [
            terrain.height(xi, np.full_like(xi, y))
            for y in (y_m - width_m / 3, y_m, y_m + width_m / 3)
        ],
        axis=0,
    )
    return np.max(ground + lift[None, :], axis=1)


@dataclass
class RoadInputs:
    """Ground seen by the ride model on the knots ``t_s`` (N+1,)."""

    t_s: np.ndarray
    tire_road_m: np.ndarray
    """(N+1, 4) road height under each tire (ring envelope) [m]."""
    corner_ground_m: np.ndarray
    """(N+1, 4) ground directly beneath each chassis corner frame [m]."""
    acceleration_m_s2: np.ndarray
    """(N+1,) nominal forward acceleration [m/s^2]."""
    speed_m_s: np.ndarray
    """(N+1,) nominal forward speed [m/s]."""
    grade: np.ndarray
    """(N+1,) grade under the machine, (mean front road - mean rear road)
    / wheelbase, + uphill [-]."""
    x_m: np.ndarray
    """(N+1,) distance travelled [m]."""


def road_inputs(
    terrain: GridTerrain,
    t_s: np.ndarray,
    *,
    initial_x_m: float,
    strut_xy_m: np.ndarray,
    corner_xy_m: np.ndarray,
    tire_radius_m: float,
    tire_width_m: float,
    speed_m_s: float,
    start_s: float,
    acceleration_m_s2: float,
) -> RoadInputs:
    """Sample the terrain along the nominal path at the knots ``t_s``."""
    s = path_distance_m(t_s, speed_m_s, start_s, acceleration_m_s2)
    x0 = initial_x_m + s
    road = np.column_stack(
        [
            ring_envelope(terrain, x0 + x, y, tire_radius_m, tire_width_m)
            for x, y in strut_xy_m
        ]
    )
    corner = np.column_stack(
        [terrain.height(x0 + x, np.full_like(x0, y)) for x, y in corner_xy_m]
    )
    front = strut_xy_m[:, 0] > np.mean(strut_xy_m[:, 0])
    wheelbase = np.mean(strut_xy_m[front, 0]) - np.mean(strut_xy_m[~front, 0])
    grade = (
        road[:, front].mean(axis=1) - road[:, ~front].mean(axis=1)
    ) / wheelbase
    return RoadInputs(
        t_s=np.asarray(t_s, float),
        tire_road_m=road,
        corner_ground_m=corner,
        acceleration_m_s2=path_acceleration_m_s2(
            t_s, speed_m_s, start_s, acceleration_m_s2
        ),
        speed_m_s=path_speed_m_s(t_s, speed_m_s, start_s, acceleration_m_s2),
        grade=grade,
        x_m=x0,
    )
