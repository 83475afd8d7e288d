"""Chassis suspension force law: nonlinear air spring, damper, hard stops.

Sign convention (all four corners): stroke ``s`` [m] is the strut joint
position, 0 at nominal, positive = extension. A force ``F`` [N] along the
strut is positive when it pushes the strut apart (holds the chassis up).

Air spring (polytropic gas over a piston of stroke-dependent area)::

    A(s) = A0 + A1*s                      effective area         [m^2]
    V(s) = V0 + A0*s + A1*s**2/2          gas volume, dV/ds = A  [m^3]
    p(s) = p0 * (V0 / V(s))**n            absolute pressure      [Pa]
    F_air(s) = (p(s) - p_atm) * A(s)

The charge ``p0`` is set so that ``F_air(0)`` equals the static strut load of
the corner (the leveling valve's job on the machine). Because ``dV/ds = A``
the force is the gradient of the gas energy: the spring is conservative.

Damper: ``F_d = -c * ds/dt`` with ``c`` = rebound coefficient while the strut
extends and compression coefficient while it compresses.

Hard stops at ``|s| = travel``: ``F = -k*(s - travel) - c*ds/dt`` beyond the
extension stop (clipped so it never pulls), ``F = k*(-travel - s) - c*ds/dt``
beyond the compression stop (clipped so it never pushes the strut shut).
They engage exactly at ``+/- travel`` and are zero inside.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem


@dataclass
class AirSpringConfig:
    """Nonlinear air spring and damper acting along each strut.

    Gas law (see :mod:`sprayer_drake.suspension.air_spring`): polytropic
    gas in a volume ``V(s) = V0 + A0*s + A1*s**2/2`` over an effective area
    ``A(s) = A0 + A1*s`` (s = stroke, positive = extension). The absolute
    charge pressure at nominal stroke is derived from the static corner load,
    so the spring carries the machine at nominal stroke by construction.
    """

    effective_area_m2: float = 0.05
    """A0, effective area at nominal stroke [m^2]."""
    effective_area_gradient_m: float = -0.05
    """A1 = dA/ds [m^2/m]: a rolling-lobe piston's area grows in
    compression."""
    gas_volume_nominal_m3: float = 0.020
    """V0, gas volume (bellows + reservoir) at nominal stroke [m^3]."""
    polytropic_exponent: float = 1.3
    """n in p*V^n = const [-]; 1 = isothermal, 1.4 = adiabatic air."""
    atmospheric_pressure_Pa: float = 101325.0
    """Ambient absolute pressure [Pa]."""
    damping_compression_N_s_m: float = 8000.0
    """Damper coefficient while the strut compresses [N/(m/s)]."""
    damping_rebound_N_s_m: float = 16000.0
    """Damper coefficient while the strut extends [N/(m/s)]."""


@dataclass
class HardStopConfig:
    """Compression (air-spring bump stop) and extension (spindle) hard
    stops."""

    travel_m: float = 0.1016
    """Stops engage at stroke = +/- travel [m] (paper: +/-101.6 mm)."""
    stiffness_N_m: float = 1.0e7
    """Contact stiffness once engaged [N/m]."""
    damping_N_s_m: float = 3.0e4
    """Contact damping once engaged [N/(m/s)]; a stop only pushes."""


@dataclass(frozen=True)
class AirSpringLaw:
    """Air spring + damper of the four corners (vectorised over corners)."""

    config: AirSpringConfig
    static_load_N: np.ndarray
    """Strut force at nominal stroke per corner [N] (shape (4,))."""

    @property
    def charge_pressure_Pa(self) -> np.ndarray:
        """Absolute gas pressure at nominal stroke per corner [Pa]."""
        c = self.config
        return c.atmospheric_pressure_Pa + (
            np.asarray(self.static_load_N) / c.effective_area_m2
        )

    def area_m2(self, stroke_m):
        c = self.config
        return c.effective_area_m2 + c.effective_area_gradient_m * stroke_m

    def volume_m3(self, stroke_m):
        c = self.config
        return (
            c.gas_volume_nominal_m3
            + c.effective_area_m2 * stroke_m
            + 0.5 * c.effective_area_gradient_m * stroke_m**2
        )

    def pressure_Pa(self, stroke_m):
        """Absolute gas pressure [Pa]. Raises if the gas volume vanishes."""
        c = self.config
        volume = self.volume_m3(stroke_m)
        if np.any(volume <= 0.0):
            raise ValueError(
                "air spring compressed to zero gas volume: stroke "
                f"{1e3 * np.min(stroke_m):.2f} mm is beyond what the spring "
                "holds"
            )
        return (
            self.charge_pressure_Pa
            * (c.gas_volume_nominal_m3 / volume) ** c.polytropic_exponent
        )

    def spring_force_N(self, stroke_m):
        """Air spring force along the strut [N] at ``stroke_m`` [m]."""
        c = self.config
        return (self.pressure_Pa(stroke_m) - c.atmospheric_pressure_Pa) * (
            self.area_m2(stroke_m)
        )

    def spring_rate_N_m(self, stroke_m):
        """Local stiffness -dF/ds [N/m] (positive for a stable spring)."""
        c = self.config
        p = self.pressure_Pa(stroke_m)
        area = self.area_m2(stroke_m)
        dp_ds = -c.polytropic_exponent * p * area / self.volume_m3(stroke_m)
        return -(
            dp_ds * area
            + (p - c.atmospheric_pressure_Pa) * c.effective_area_gradient_m
        )

    def damper_force_N(self, stroke_rate_m_s):
        """Damper force along the strut [N] at ``stroke_rate_m_s`` [m/s]."""
        c = self.config
        coefficient = np.where(
            np.asarray(stroke_rate_m_s) > 0.0,
            c.damping_rebound_N_s_m,
            c.damping_compression_N_s_m,
        )
        return -coefficient * stroke_rate_m_s


def hard_stop_force_N(config: HardStopConfig, stroke_m, stroke_rate_m_s):
    """Force of the extension and compression hard stops [N]."""
    s = np.asarray(stroke_m, dtype=float)
    v = np.asarray(stroke_rate_m_s, dtype=float)
    k, c, travel = config.stiffness_N_m, config.damping_N_s_m, config.travel_m
    extension = np.minimum(0.0, -k * (s - travel) - c * v)
    compression = np.maximum(0.0, k * (-travel - s) - c * v)
    return np.where(s > travel, extension, 0.0) + np.where(
        s < -travel, compression, 0.0
    )


class ChassisSuspension(LeafSystem):
    """The four struts' force law as one Drake system.

    Input port ``strut_state`` (8): strokes [m] FL, FR, RL, RR, then stroke
    rates [m/s] in the same order.

    Output ports:
      - ``strut_force`` (4) [N]: total force along each strut (positive
        extends), fed to the strut joint actuators.
      - ``force_breakdown`` (12) [N]: air spring (4), damper (4), hard stops
        (4), for logging.

    ``air_spring_enabled``, ``damper_enabled`` and ``hard_stops_enabled``
    switch the parts off (the paper's optimization configuration disables
    the air spring and the hard stops; whether its free-floating cylinder
    keeps the damper is :attr:`OptimizationConfig.cylinder_damper
    <sprayer_drake.suspension.optimization.OptimizationConfig.cylinder_damper>`).
    """

    def __init__(
        self,
        law: AirSpringLaw,
        hard_stop: HardStopConfig,
        *,
        air_spring_enabled: bool = True,
        hard_stops_enabled: bool = True,
        damper_enabled: bool = True,
    ):
        super().__init__()
        self.law = law
        self.hard_stop = hard_stop
        self.air_spring_enabled = air_spring_enabled
        self.hard_stops_enabled = hard_stops_enabled
        self.damper_enabled = damper_enabled
        c = law.config
        self._constants = (
            c.effective_area_m2,
            c.effective_area_gradient_m,
            c.gas_volume_nominal_m3,
            c.polytropic_exponent,
            c.atmospheric_pressure_Pa,
            # one charge per strut, FL, FR, RL, RR
            np.ascontiguousarray(
                np.broadcast_to(law.charge_pressure_Pa, (4,)), dtype=float
            ),
            c.damping_rebound_N_s_m,
            c.damping_compression_N_s_m,
        )
        # numba is imported with the first suspension built, not with the
        # package (a command that only checks its input never needs it)
        from sprayer_drake.suspension.strut_law import air_spring_and_damper

        self._law: Callable[..., tuple[float, float]] = air_spring_and_damper
        self._state_port = self.DeclareVectorInputPort("strut_state", 8)
        self.DeclareVectorOutputPort("strut_force", 4, self._calc_force)
        self.DeclareVectorOutputPort(
            "force_breakdown", 12, self._calc_breakdown
        )

    def forces(self, stroke_m: np.ndarray, stroke_rate_m_s: np.ndarray):
        """(air spring, damper, hard stop) forces [N], each shape (4,) (or
        (N, 4) for N samples).

        The same expressions as :class:`AirSpringLaw` and
        :func:`hard_stop_force_N` with the constants taken out once: this
        runs every plant step."""
        s = np.ascontiguousarray(stroke_m, dtype=float)
        v = np.ascontiguousarray(stroke_rate_m_s, dtype=float)
        if v.shape != s.shape:
            v = np.ascontiguousarray(np.broadcast_to(v, s.shape))
        spring = np.empty(s.shape)
        damper = np.empty(s.shape)
        # (ravel: views of these contiguous arrays, which the law fills)
        smallest_volume, largest_stroke = self._law(
            s.ravel(),
            v.ravel(),
            *self._constants,
            self.air_spring_enabled,
            self.damper_enabled,
            spring.ravel(),
            damper.ravel(),
        )
        if smallest_volume <= 0.0:
            self.law.pressure_Pa(s)  # raises, naming the stroke
        if (
            self.hard_stops_enabled
            and largest_stroke > self.hard_stop.travel_m
        ):
            stops = hard_stop_force_N(self.hard_stop, s, v)
        else:
            stops = np.zeros(s.shape)  # inside the travel they are exactly 0
        return spring, damper, stops

    def _evaluate(self, context):
        x = self._state_port.Eval(context)
        return self.forces(x[:4], x[4:])

    def _calc_force(self, context, output: BasicVector):
        spring, damper, stops = self._evaluate(context)
        output.SetFromVector(spring + damper + stops)

    def _calc_breakdown(self, context, output: BasicVector):
        output.SetFromVector(np.concatenate(self._evaluate(context)))
