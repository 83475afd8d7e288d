"""The paper's run protocol, and the machine facts a terrain is placed with.

The machine (chassis frame at x = 0, front axle at x = 2.0 m, rear at
-2.0 m) sits still for :data:`INITIALISATION_S`, then accelerates at
:data:`ASSUMED_ACCELERATION_M_S2` to its set speed and holds it. The drive's
default profile and the terrains' placement use these same numbers (one
source); :func:`distance_travelled_m` is that profile's distance.
"""

import numpy as np

INITIALISATION_S = 5.0
"""Stationary initialisation before the launch (paper) [s]; also where the
metrics window starts."""
ASSUMED_ACCELERATION_M_S2 = 1.5
"""A firm launch of a loaded self-propelled sprayer (0-16 km/h in ~3 s)
[m/s^2]."""
FRONT_AXLE_X_M = 2.0
"""Front axle ahead of the chassis frame (sdf/sprayer.sdf) [m]."""
TRACK_HALF_M = 1.524
"""Wheel track half-width (sdf/sprayer.sdf) [m]."""
CORNER_HEIGHT_TARGET_MM = 1614.0
"""The chassis corner height above the ground the paper's optimization
subsystem holds (its Table 1) [mm]."""
HARD_STOP_MM = 101.6
"""The paper's suspension travel to the hard stops, +/- [mm]."""
EXTENDED_RANGE_MM = 152.4
"""The paper's second stroke range, +/- [mm]."""


def distance_travelled_m(
    t_s,
    speed_m_s,
    start_s=INITIALISATION_S,
    acceleration_m_s2=ASSUMED_ACCELERATION_M_S2,
):
    """Distance covered by time ``t_s`` [s] with the paper's speed profile
    [m]: still until ``start_s``, then ``acceleration_m_s2`` up to
    ``speed_m_s`` [m/s]."""
    t = np.maximum(np.asarray(t_s, dtype=float) - start_s, 0.0)
    t_ramp = speed_m_s / acceleration_m_s2
    return np.where(
        t <= t_ramp,
        0.5 * acceleration_m_s2 * t**2,
        0.5 * speed_m_s * t_ramp + speed_m_s * (t - t_ramp),
    )


def is_whole_multiple(value: float, of: float) -> bool:
    """Whether ``value`` is a whole number of ``of`` (within 1e-6 of one):
    a period against the step or period that runs it."""
    ratio = value / of
    return abs(ratio - round(ratio)) < 1e-6
