"""The air spring and damper of :mod:`.air_spring`, compiled.

:meth:`~sprayer_drake.suspension.air_spring.ChassisSuspension.forces`
runs at every plant step on four struts, where some twenty numpy calls on
four-element arrays cost 20 us warm and about twice that inside a run;
one compiled loop costs about 2 us. The RunLog calls the same function on
every sample of a run at once. Importing this module imports numba, so
:class:`~sprayer_drake.suspension.air_spring.ChassisSuspension` imports it
when it is built.

Units: strokes [m] (positive extends), stroke rates [m/s], forces [N]
along the strut (positive pushes it apart).
"""

import math

from numba import njit


@njit(cache=True)
def air_spring_and_damper(
    stroke_m,
    stroke_rate_m_s,
    area_m2,
    area_gradient_m,
    volume_m3,
    polytropic_exponent,
    atmospheric_Pa,
    charge_Pa,
    rebound_N_s_m,
    compression_N_s_m,
    spring_on,
    damper_on,
    spring_N,
    damper_N,
):
    """Fill ``spring_N`` and ``damper_N`` (flat, as the flat ``stroke_m``
    and ``stroke_rate_m_s``) with the air spring's and the damper's force
    (zeros for a part that is off), exactly the expressions of
    :mod:`.air_spring`'s docstring. ``charge_Pa`` (m,) is each strut's
    charge: the flat arrays run through the struts in turn (sample-major
    (N, m) arrays raveled). Returns (the smallest gas volume
    [m^3] met, +inf if the spring is off; the largest ``|stroke|`` [m]):
    the caller raises for a volume at or below zero and adds the hard
    stops beyond their travel."""
    A0, A1, V0, n = area_m2, area_gradient_m, volume_m3, polytropic_exponent
    smallest = math.inf
    largest = 0.0
    for i in range(stroke_m.shape[0]):
        s = stroke_m[i]
        v = stroke_rate_m_s[i]
        largest = max(largest, abs(s))
        if spring_on:
            volume = V0 + A0 * s + 0.5 * A1 * s**2
            smallest = min(smallest, volume)
            p0 = charge_Pa[i % charge_Pa.shape[0]]
            pressure = p0 * (V0 / volume) ** n
            spring_N[i] = (pressure - atmospheric_Pa) * (A0 + A1 * s)
        else:
            spring_N[i] = 0.0
        if damper_on:
            damper_N[i] = (
                -(rebound_N_s_m if v > 0.0 else compression_N_s_m) * v
            )
        else:
            damper_N[i] = 0.0
    return smallest, largest
