"""The optimization subsystem's leg wheel: the paper's "simplified
optimization tire", a copy of the regular tire whose "geometric size
properties are substantially reduced" (P:L32) and which "still experiences
deflection, as any regular tire does" (P:L45).

Two numbers the paper leaves open choose it (``OptimizationConfig``):
the wheel's radius, and its stiffness relative to the regular tire (the
factor by which its load at any deflection exceeds the regular tire's; 1:
the regular tire's load-deflection). The section stays the regular
tire's 0.38 m. From them, on the regular tire's measured load-deflection
(``REGULAR_LOAD_N`` against ``REGULAR_DEFLECTION_M``):

- the hydroelastic modulus. Drake's pressure field in a cylinder is
  ``E d / H`` with ``H = min(radius, width / 2)``, so on flat ground a
  tire loads as ``F ~ (E / H) w sqrt(R) d^1.5``: the modulus that gives a
  wheel of radius ``r`` the regular tire's curve times ``k`` is
  ``k E_reg (H / H_reg) sqrt(R_reg / r)``;
- the static deflection under the corner's load ``F``: estimated as the
  regular tire's at ``F / k`` (for the checks of a scenario), and for the
  model measured on the static rig (:func:`measured_static_deflection_m`:
  the law above is 1-2 mm off on the meshed tires at ``k`` = 3), and
  from it each corner's follower frame (the bottom of the statically
  deflected tire), so that the corners stand at 1614 mm;
- the mesh resolution hint: the regular tire's scaled with the radius
  (the same number of facets round).

The SDF text is ``sdf/optimization_tire.sdf`` with these filled in.
"""

import functools
import math
from dataclasses import dataclass
from string import Template

import numpy as np

from sprayer_drake.core.paths import data_dir
from sprayer_drake.machine.tire_rig import TIRE_RADIUS_M, load_deflection
from sprayer_drake.machine.tires.radial_spring import (
    REGULAR_DEFLECTION_M,
    REGULAR_LOAD_N,
    measured_load,
)

REGULAR_WIDTH_M = 0.38
"""Section of the 380/90R46 tire in corner.sdf [m]; the leg keeps it."""
REGULAR_MODULUS_PA = 1.0e6
"""Hydroelastic modulus of the regular tire (corner.sdf) [Pa]."""
REGULAR_RESOLUTION_HINT_M = 0.2
"""Mesh resolution hint of the regular tire (corner.sdf) [m]."""
WHEEL_MASS_KG = 20.0
"""The leg wheel's mass [kg], whatever its size, so that every leg puts
the same weight on the ground (the fork adds 5 kg)."""
LEG_MASS_KG = WHEEL_MASS_KG + 5.0
"""Fork and wheel [kg]: what the leg adds to the strut's load on it."""
MIN_RADIUS_M = 0.05
"""The smallest leg wheel accepted [m]."""
MAX_DEFLECTION_SHARE = 0.4
"""The largest static deflection accepted, as a share of the pressure
field's depth ``min(radius, width / 2)`` [-]: the regular tire stands at
0.27 of its depth, and the flat-ground law above holds for a deflection
well inside the field."""
TEMPLATE_FILE = "optimization_tire.sdf"
CORNER_LOAD_N = 33168.0
"""The larger of the legs' static loads on the shipped machine [N]: the
front struts' 32,922 N and the leg's own weight (what a scenario's check
of the leg's size uses, :func:`check_leg`)."""


def check_leg(radius_m: float, stiffness_factor: float) -> tuple[str, str]:
    """What is wrong with a leg of these numbers, as (field, message), or
    ("", "") if nothing: the optimization block's checks."""
    if not (math.isfinite(stiffness_factor) and stiffness_factor > 0.0):
        return (
            "leg_stiffness_factor",
            f"must be > 0 (1: the regular tire's), got {stiffness_factor}",
        )
    if not (
        math.isfinite(radius_m) and MIN_RADIUS_M <= radius_m <= TIRE_RADIUS_M
    ):
        return (
            "leg_radius_m",
            f"must lie in [{MIN_RADIUS_M:g}, {TIRE_RADIUS_M:g}] m (at most "
            f"the regular tire's), got {radius_m}",
        )
    leg = LegWheel(radius_m, stiffness_factor)
    share = leg.deflection_share(CORNER_LOAD_N)
    if share > MAX_DEFLECTION_SHARE:
        depth_mm = 1e3 * pressure_depth_m(radius_m)
        return (
            "leg_radius_m",
            f"a {radius_m:g} m leg at {stiffness_factor:g}x the regular "
            f"tire's stiffness would stand {share * depth_mm:.0f} mm "
            f"deflected, {share:.0%} of its {depth_mm:.0f} mm pressure "
            f"depth (at most {MAX_DEFLECTION_SHARE:.0%}): take a larger "
            f"wheel or a stiffer leg",
        )
    return "", ""


def pressure_depth_m(radius_m: float, width_m: float = REGULAR_WIDTH_M):
    """Depth of Drake's pressure field in a cylinder tire [m]."""
    return min(radius_m, 0.5 * width_m)


def regular_deflection_m(load_N) -> np.ndarray:
    """The regular tire's static deflection under ``load_N`` [m]: its
    measured load-deflection read the other way round (log-log, extended
    as the end segments' power laws)."""
    return measured_load(
        np.asarray(load_N, dtype=float),
        np.asarray(REGULAR_DEFLECTION_M),
        np.asarray(REGULAR_LOAD_N),
    )


@dataclass(frozen=True)
class LegWheel:
    """One leg wheel, from its radius and stiffness factor."""

    radius_m: float
    """Free radius [m]."""
    stiffness_factor: float
    """Its load at any deflection over the regular tire's [-]."""
    width_m: float = REGULAR_WIDTH_M
    """Section [m] (the regular tire's)."""

    @property
    def modulus_Pa(self) -> float:
        """Hydroelastic modulus [Pa] (module docstring)."""
        depth_ratio = pressure_depth_m(self.radius_m, self.width_m) / (
            pressure_depth_m(TIRE_RADIUS_M)
        )
        return (
            self.stiffness_factor
            * REGULAR_MODULUS_PA
            * depth_ratio
            * (REGULAR_WIDTH_M / self.width_m)
            * math.sqrt(TIRE_RADIUS_M / self.radius_m)
        )

    @property
    def resolution_hint_m(self) -> float:
        """Mesh resolution hint [m]: the regular tire's, scaled."""
        return REGULAR_RESOLUTION_HINT_M * self.radius_m / TIRE_RADIUS_M

    def static_deflection_m(self, load_N) -> np.ndarray:
        """Static deflection under ``load_N`` [m]: the regular tire's at
        ``load_N / stiffness_factor``."""
        return regular_deflection_m(
            np.asarray(load_N, dtype=float) / self.stiffness_factor
        )

    def deflection_share(self, load_N: float) -> float:
        """Static deflection under ``load_N`` over the pressure depth."""
        return float(self.static_deflection_m(load_N)) / pressure_depth_m(
            self.radius_m, self.width_m
        )

    def sdf(self, standing_deflection_m: float = 0.0) -> str:
        """The leg's SDF text, its follower frame at the bottom of the tire
        statically deflected by ``standing_deflection_m`` [m]."""
        r, w, m = self.radius_m, self.width_m, WHEEL_MASS_KG
        deflection = standing_deflection_m
        text = (data_dir("sdf") / TEMPLATE_FILE).read_text()
        return Template(text).substitute(
            radius_m=f"{r:.6g}",
            width_m=f"{w:.6g}",
            follower_z_m=f"{-(r - deflection):.6g}",
            mass_kg=f"{m:.6g}",
            ixx=f"{m * (3 * r**2 + w**2) / 12:.6g}",
            iyy=f"{m * r**2 / 2:.6g}",
            modulus_Pa=f"{self.modulus_Pa:.6g}",
            resolution_hint_m=f"{self.resolution_hint_m:.6g}",
        )


@functools.lru_cache(maxsize=64)
def measured_static_deflection_m(leg: LegWheel, load_N: float) -> float:
    """The leg's static deflection under ``load_N`` [N] on flat rigid
    ground [m], measured on the static rig
    (:func:`~sprayer_drake.machine.tire_rig.load_deflection`: the leg on
    a free vertical joint with a ballast, settled), once per process and
    leg."""
    result = load_deflection(
        "optimization leg", [load_N], carrier="fork", model_text=leg.sdf()
    )
    return float(result.deflection_m[0])
