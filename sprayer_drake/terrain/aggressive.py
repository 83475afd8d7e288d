"""The paper's aggressive terraced field (its figure 7; the geometry is not
published): a family with named parameters
(:class:`~sprayer_drake.terrain.aggressive_config.AggressiveFieldConfig`),
whose defaults are the field designed here (docs/terrain.md).

A rolling field of three undulations fading in after a level start, and
two skewed terraces crossed near 17.5 s and 27.5 s at 5.36 m/s. By default
on an adaptive grid (:func:`~sprayer_drake.terrain.grid.adaptive_grid_lines`):
short cells only where the surface curves.
"""

import dataclasses
import functools
import math

import numpy as np

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.protocol import distance_travelled_m
from sprayer_drake.terrain.aggressive_config import (
    AggressiveFieldConfig,
    Terrace,
)
from sprayer_drake.terrain.grid import (
    FIELD_WIDTH_M,
    GRID_SPACING_M,
    MESH_HALF_WIDTH_M,
    GridTerrain,
    adaptive_grid_lines,
)

DESIGNED = AggressiveFieldConfig()
"""The designed field (docs/terrain.md): the family's defaults."""
AGGRESSIVE_SPEED_M_S = DESIGNED.placement_speed_m_s
TERRACE_CROSSING_S = tuple(t.crossing_s for t in DESIGNED.terraces)
"""The paper's terrace crossings; the chassis frame passes each crest."""
TERRACE_SKEW_DEG = tuple(t.skew_deg for t in DESIGNED.terraces)
"""Angle of each terrace ridge to the y axis: left wheels meet the first
terrace first, right wheels the second, so both excite roll and pitch."""
TERRACE_LEVEL_M = 1.0
"""Level ground before and after each terrace's cross-section [m]: its
cubic meets the field with zero slope."""
AGGRESSIVE_X_M = (-20.0, 200.0)
MIN_SPACING_M = 0.05
"""Finest uniform grid of the field [m] (0.05 x 0.05 m is 3.5 million
nodes; finer runs out of memory before it helps)."""


def terrace_profile(terrace: Terrace) -> tuple[np.ndarray, np.ndarray]:
    """The cross-section's points (u [m] from the crest centre along the
    travel, height [m]): for the designed terraces a 0.2 m deep channel, a
    4 m front slope rising 0.7 m (17.5 %), a 1 m crest 0.5 m above the
    field and a 5 m back slope (10 %): a steep narrow-base terrace, the
    aggressive end of Iowa practice."""
    half = 0.5 * terrace.crest_length_m
    foot = -half - terrace.front_slope_length_m
    floor_start = foot - terrace.channel_length_m
    channel_top = floor_start - terrace.channel_slope_length_m
    back_foot = half + terrace.back_slope_length_m
    u = [
        channel_top - TERRACE_LEVEL_M,
        channel_top,
        floor_start,
        foot,
        -half,
        half,
        back_foot,
        back_foot + TERRACE_LEVEL_M,
    ]
    z = [
        0.0,
        0.0,
        -terrace.channel_depth_m,
        -terrace.channel_depth_m,
        terrace.crest_height_m,
        terrace.crest_height_m,
        0.0,
        0.0,
    ]
    return np.array(u), np.array(z)


def terrace_crest_x_m(config: AggressiveFieldConfig = DESIGNED) -> np.ndarray:
    """x of each terrace crest on the centreline (y = 0) [m]."""
    return distance_travelled_m(
        np.array([t.crossing_s for t in config.terraces]),
        config.placement_speed_m_s,
    )


def aggressive_height(
    x, y, *, terraces: bool = True, config: AggressiveFieldConfig = DESIGNED
) -> np.ndarray:
    """The field's design surface [m] at (x, y) [m] (sampled onto the
    grid); ``terraces=False`` gives the rolling field alone."""
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    z = np.zeros_like(x)
    for wave_config in config.undulations:
        wave = np.sin(
            2 * np.pi * x / wave_config.wavelength_x_m + wave_config.phase_rad
        )
        if wave_config.wavelength_y_m:
            wave = wave * np.cos(2 * np.pi * y / wave_config.wavelength_y_m)
        z += wave_config.amplitude_m * wave
    a = config.level_start_m
    b = config.level_start_m + config.fade_in_m
    s = np.clip((x - a) / (b - a), 0.0, 1.0)
    z *= s * s * (3 - 2 * s)
    if not terraces:
        return z
    # scipy.interpolate: 0.5 s to import, for the fields that have terraces
    from scipy.interpolate import PchipInterpolator

    for crest, terrace in zip(terrace_crest_x_m(config), config.terraces):
        profile = PchipInterpolator(
            *terrace_profile(terrace), extrapolate=False
        )
        alpha = np.radians(terrace.skew_deg)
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


def _key(config: AggressiveFieldConfig) -> tuple:
    return dataclasses.astuple(config)


_CONFIGS: dict[tuple, AggressiveFieldConfig] = {}


@functools.lru_cache(maxsize=8)
def _aggressive_adaptive_xs(
    hx: float, strip: tuple, tolerance_m: float, key: tuple
) -> np.ndarray:
    """The adaptive x lines (about 1 s to find: once per process and
    field). The level start's end is always a line, so the start stays
    exactly level across the whole width, not only in the strip the lines
    are chosen for."""
    config = _CONFIGS[key]
    candidates = np.round(
        np.arange(AGGRESSIVE_X_M[0], AGGRESSIVE_X_M[1] + hx / 2, hx), 9
    )
    level_end = config.level_start_m
    pieces = [
        candidates[candidates <= level_end],
        candidates[candidates >= level_end],
    ]
    height = functools.partial(aggressive_height, config=config)
    first, second = (
        adaptive_grid_lines(height, c, np.array(strip), tolerance_m)
        for c in pieces
    )
    return np.concatenate([first, second[1:]])


def aggressive(
    spacing_m: tuple[float, float] | None = None,
    tolerance_m: float = AGGRESSIVE_TOLERANCE_M,
    config: AggressiveFieldConfig | None = None,
    name: str | None = None,
) -> GridTerrain:
    """The terraced field of ``config`` (default: the designed field).

    By default on an adaptive grid: y lines every
    :data:`AGGRESSIVE_STRIP_DY_M` in the contact strip, x lines chosen from
    the 0.1 m candidates by :func:`adaptive_grid_lines` so the strip is
    within ``tolerance_m`` of the design surface (short cells only where
    the surface curves). With ``spacing_m`` (along x, along y) [m]: a
    uniform grid (the fine reference uses the former default, 0.1 x 0.2).
    """
    config = config or DESIGNED
    if spacing_m is not None:
        hx, hy = spacing_m
        xs = np.arange(AGGRESSIVE_X_M[0], AGGRESSIVE_X_M[1] + hx / 2, hx)
        ys = np.arange(-0.5 * FIELD_WIDTH_M, 0.5 * FIELD_WIDTH_M + hy / 2, hy)
        default_name = f"aggressive:dx={hx:g}:dy={hy:g}"
    else:
        hx, hy = GRID_SPACING_M
        hw = MESH_HALF_WIDTH_M
        strip = np.linspace(
            -hw, hw, int(round(2 * hw / AGGRESSIVE_STRIP_DY_M)) + 1
        )
        outside = np.round(
            np.arange(hw + hy, 0.5 * FIELD_WIDTH_M + hy / 2, hy), 9
        )
        ys = np.concatenate([-outside[::-1], strip, outside])
        key = _key(config)
        _CONFIGS[key] = config
        xs = _aggressive_adaptive_xs(hx, tuple(strip), tolerance_m, key).copy()
        default_name = "aggressive"
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    crests = ", ".join(f"{c:.1f}" for c in terrace_crest_x_m(config))
    return GridTerrain(
        name or default_name,
        xs,
        ys,
        aggressive_height(X, Y, config=config),
        description=f"rolling field with two skewed terraces, crests at "
        f"x = {crests} m on the centreline",
    )


def check_aggressive_config(
    config: AggressiveFieldConfig,
) -> tuple[str, str] | None:
    """The first fault of ``config`` as (dotted field, what is wrong), or
    None: lengths and wavelengths must be positive and finite, depths and
    heights finite (a crest may be negative: a ditch), the channel depth
    >= 0, skews within +/-60 deg."""

    def finite(value):
        return math.isfinite(value)

    for name in ("long_wave", "medium_wave", "short_wave"):
        wave = getattr(config, name)
        if not finite(wave.amplitude_m) or not finite(wave.phase_rad):
            return f"{name}.amplitude_m", "must be finite"
        if not (finite(wave.wavelength_x_m) and wave.wavelength_x_m > 0):
            return (
                f"{name}.wavelength_x_m",
                f"must be > 0 m, got {wave.wavelength_x_m}",
            )
        if not (finite(wave.wavelength_y_m) and wave.wavelength_y_m >= 0):
            return (
                f"{name}.wavelength_y_m",
                f"must be >= 0 m (0: none), got {wave.wavelength_y_m}",
            )
    for name in ("first_terrace", "second_terrace"):
        terrace = getattr(config, name)
        for length in (
            "crest_length_m",
            "front_slope_length_m",
            "back_slope_length_m",
            "channel_length_m",
            "channel_slope_length_m",
        ):
            value = getattr(terrace, length)
            if not (finite(value) and value > 0):
                return f"{name}.{length}", f"must be > 0 m, got {value}"
        if not (
            finite(terrace.channel_depth_m) and terrace.channel_depth_m >= 0
        ):
            return (
                f"{name}.channel_depth_m",
                f"must be >= 0 m, got {terrace.channel_depth_m}",
            )
        if not finite(terrace.crest_height_m):
            return f"{name}.crest_height_m", "must be finite"
        if not (finite(terrace.skew_deg) and abs(terrace.skew_deg) <= 60):
            return (
                f"{name}.skew_deg",
                f"must lie in [-60, 60] deg, got {terrace.skew_deg}",
            )
        if not (finite(terrace.crossing_s) and terrace.crossing_s > 0):
            return (
                f"{name}.crossing_s",
                f"must be > 0 s, got {terrace.crossing_s}",
            )
    if not (finite(config.level_start_m) and config.level_start_m >= 0):
        return "level_start_m", f"must be >= 0 m, got {config.level_start_m}"
    if not (finite(config.fade_in_m) and config.fade_in_m > 0):
        return "fade_in_m", f"must be > 0 m, got {config.fade_in_m}"
    if not (
        finite(config.placement_speed_m_s) and config.placement_speed_m_s > 0
    ):
        return (
            "placement_speed_m_s",
            f"must be > 0 m/s, got {config.placement_speed_m_s}",
        )
    crests = terrace_crest_x_m(config)
    if np.any(crests > AGGRESSIVE_X_M[1] - 20.0):
        return (
            "first_terrace.crossing_s",
            f"puts a crest beyond the field (x > "
            f"{AGGRESSIVE_X_M[1] - 20.0:g} m)",
        )
    return None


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
        if not MIN_SPACING_M <= spacing[key] <= 5.0:
            fail(f"{key} must lie in [{MIN_SPACING_M:g}, 5] m, got {value}")
    return spacing["dx"], spacing["dy"]
