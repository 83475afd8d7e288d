"""The paper's aggressive terraced field (its figure 7; the geometry is not
published, so it is designed here: docs/terrain.md).

A rolling field of three undulations fading in after a level start, and
two skewed terraces crossed near 17.5 s and 27.5 s at 5.36 m/s. By default
on an adaptive grid (:func:`~sprayer_drake.terrain.grid.adaptive_grid_lines`):
short cells only where the surface curves.
"""

import functools

import numpy as np
from scipy.interpolate import PchipInterpolator

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.protocol import distance_travelled_m
from sprayer_drake.terrain.grid import (
    FIELD_WIDTH_M,
    GRID_SPACING_M,
    MESH_HALF_WIDTH_M,
    GridTerrain,
    adaptive_grid_lines,
)

AGGRESSIVE_SPEED_M_S = 5.36
TERRACE_CROSSING_S = (17.5, 27.5)
"""The paper's terrace crossings; the chassis frame passes each crest."""
TERRACE_SKEW_DEG = (25.0, -20.0)
"""Angle of each terrace ridge to the y axis: left wheels meet the first
terrace first, right wheels the second, so both excite roll and pitch."""
TERRACE_PROFILE = ((-9.0, 0.0), (-8.0, 0.0), (-5.5, -0.20), (-4.5, -0.20),
                   (-0.5, 0.50), (0.5, 0.50), (5.5, 0.0), (6.5, 0.0))
"""Cross-section (distance u from the crest centre along the travel
direction's normal to the ridge [m], height [m]): a 0.2 m deep channel on the
approach side, a 4 m front slope rising 0.7 m (17.5 %), a 1 m crest 0.5 m
above the field, a 5 m back slope (10 %). Shape-preserving cubic between the
points (the level end points make it meet the field with zero slope). A
steep narrow-base terrace, the aggressive end of Iowa practice."""
UNDULATIONS = ((0.25, 45.0, 0.0, 0.3), (0.10, 17.0, 30.0, 1.1),
               (0.06, 9.0, 12.0, 2.0))
"""Rolling field: (amplitude [m], wavelength along x [m], wavelength along y
[m] (0 = none), phase [rad]) of each undulation."""
AGGRESSIVE_LEVEL_START_M = (8.0, 20.0)
"""The undulations fade in between these x [m]: the machine initialises on
level ground, as in the paper's 5 s stationary start."""
AGGRESSIVE_X_M = (-20.0, 200.0)


def terrace_crest_x_m() -> np.ndarray:
    """x of each terrace crest on the centreline (y = 0) [m]."""
    return distance_travelled_m(np.array(TERRACE_CROSSING_S),
                                AGGRESSIVE_SPEED_M_S)


def aggressive_height(x, y, *, terraces: bool = True) -> np.ndarray:
    """The aggressive field's design surface [m] (sampled onto the grid);
    ``terraces=False`` gives the rolling field alone."""
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    z = np.zeros_like(x)
    for amplitude, lx, ly, phase in UNDULATIONS:
        wave = np.sin(2 * np.pi * x / lx + phase)
        if ly:
            wave = wave * np.cos(2 * np.pi * y / ly)
        z += amplitude * wave
    a, b = AGGRESSIVE_LEVEL_START_M
    s = np.clip((x - a) / (b - a), 0.0, 1.0)
    z *= s * s * (3 - 2 * s)
    if not terraces:
        return z
    u_pts, z_pts = np.array(TERRACE_PROFILE).T
    profile = PchipInterpolator(u_pts, z_pts, extrapolate=False)
    for crest, skew in zip(terrace_crest_x_m(), TERRACE_SKEW_DEG):
        alpha = np.radians(skew)
        # crest line x = crest - y tan(alpha); u: along x from it at fixed y
        u = (x - crest) + y * np.tan(alpha)
        z += np.nan_to_num(profile(u * np.cos(alpha)), nan=0.0)
    return z


AGGRESSIVE_TOLERANCE_M = 0.0005
"""Largest height error of the aggressive field's grid against its design
surface inside the contact strip [m] (checked on 400,000 random points: 0.76
mm max, 0.16 mm RMS; see docs/terrain.md). 2 mm with 0.4 m y lines is
enough for the regular tires, not for the small, stiff optimization tires
(docs/performance.md)."""
AGGRESSIVE_STRIP_DY_M = 0.2
"""Spacing of the aggressive grid's y lines inside the contact strip [m]
(as outside it, :data:`GRID_SPACING_M`'s 0.2 m)."""


@functools.lru_cache(maxsize=4)
def _aggressive_adaptive_xs(hx: float, strip: tuple, tolerance_m: float
                            ) -> np.ndarray:
    """The adaptive x lines (about 1 s to find: once per process). The
    level start's end (x = 8 m) is always a line, so the start stays exactly
    level across the whole width, not only in the strip the lines are
    chosen for."""
    candidates = np.round(np.arange(AGGRESSIVE_X_M[0],
                                    AGGRESSIVE_X_M[1] + hx / 2, hx), 9)
    level_end = AGGRESSIVE_LEVEL_START_M[0]
    pieces = [candidates[candidates <= level_end],
              candidates[candidates >= level_end]]
    first, second = (adaptive_grid_lines(aggressive_height, c,
                                         np.array(strip), tolerance_m)
                     for c in pieces)
    return np.concatenate([first, second[1:]])


def aggressive(spacing_m: tuple[float, float] | None = None,
               tolerance_m: float = AGGRESSIVE_TOLERANCE_M) -> GridTerrain:
    """The benchmark terraced field (see the constants above).

    By default on an adaptive grid: y lines every
    :data:`AGGRESSIVE_STRIP_DY_M` in the contact strip, x lines chosen from
    the 0.1 m candidates by :func:`adaptive_grid_lines` so the strip is
    within ``tolerance_m`` of the design surface (short cells only where
    the surface curves). With ``spacing_m`` (along x, along y) [m]: a
    uniform grid (the fine reference uses the former default, 0.1 x 0.2).
    """
    if spacing_m is not None:
        hx, hy = spacing_m
        xs = np.arange(AGGRESSIVE_X_M[0], AGGRESSIVE_X_M[1] + hx / 2, hx)
        ys = np.arange(-0.5 * FIELD_WIDTH_M, 0.5 * FIELD_WIDTH_M + hy / 2, hy)
        name = f"aggressive:dx={hx:g}:dy={hy:g}"
    else:
        hx, hy = GRID_SPACING_M
        hw = MESH_HALF_WIDTH_M
        strip = np.linspace(-hw, hw, int(round(2 * hw /
                                               AGGRESSIVE_STRIP_DY_M)) + 1)
        outside = np.round(np.arange(hw + hy, 0.5 * FIELD_WIDTH_M + hy / 2,
                                     hy), 9)
        ys = np.concatenate([-outside[::-1], strip, outside])
        xs = _aggressive_adaptive_xs(hx, tuple(strip), tolerance_m).copy()
        name = "aggressive"
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    crests = ", ".join(f"{c:.1f}" for c in terrace_crest_x_m())
    return GridTerrain(
        name, xs, ys, aggressive_height(X, Y),
        description=f"rolling field with two skewed terraces, crests at "
                    f"x = {crests} m on the centreline")


def parse_aggressive_spec(spec: str) -> tuple[float, float]:
    """``aggressive:dx=0.2:dy=0.4`` -> (0.2, 0.4) [m]; the library's grid
    for an option left out; InputError on anything else."""
    def fail(message):
        raise InputError(message, source=spec, field="terrain")

    spacing = dict(zip(("dx", "dy"), GRID_SPACING_M))
    for option in spec.split(":")[1:]:
        key, _, value = option.partition("=")
        if key not in spacing:
            fail(f"unknown aggressive option '{option}' (dx=<m>, dy=<m>)")
        try:
            spacing[key] = float(value)
        except ValueError:
            fail(f"{key} must be a number of metres, got '{value}'")
        if not 0.0 < spacing[key] <= 5.0:
            fail(f"{key} must lie in (0, 5] m, got {value}")
    return spacing["dx"], spacing["dy"]
