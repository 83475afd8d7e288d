"""Any terrain the toolkit builds, written for other tools: OpenCRG
(:mod:`.crg`) or GeoTIFF (:mod:`.geotiff`).

Both formats hold an evenly spaced grid. A terrain on one (ISO 8608
fields, heightmaps, ``aggressive:dx=..:dy=..``, files read from surveys)
is written node for node; one on an adaptive grid (``aggressive``, the
ramp) is sampled with ``height(x, y)`` on the ``spacing_m`` grid first
(default 0.1 x 0.2 m), so the file differs from it by that resampling:
:func:`resampling_error_m` measures how much.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sprayer_drake.core.errors import InputError
from sprayer_drake.terrain.crg import write_crg
from sprayer_drake.terrain.geotiff import write_geotiff
from sprayer_drake.terrain.grid import GRID_SPACING_M, GridTerrain

EXPORT_FORMATS = {"crg": ".crg", "geotiff": ".tif"}
UNIFORM_RTOL = 1e-9


def _uniform(lines: np.ndarray) -> bool:
    steps = np.diff(lines)
    return bool(np.allclose(steps, steps[0], rtol=UNIFORM_RTOL, atol=0))


def uniform_grid(
    terrain: GridTerrain, spacing_m: tuple[float, float] | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``xs``, ``ys``, ``z`` (nx, ny) [m] of ``terrain`` on an evenly spaced
    grid: its own if it has one and no ``spacing_m`` is asked, else
    ``height(x, y)`` sampled every ``spacing_m`` (dx, dy) over its
    extent."""
    if spacing_m is None and _uniform(terrain.xs) and _uniform(terrain.ys):
        return terrain.xs, terrain.ys, terrain.z
    dx, dy = spacing_m or GRID_SPACING_M
    e = terrain.extent
    xs = e.x_min + dx * np.arange(int(np.floor((e.x_max - e.x_min) / dx)) + 1)
    ys = e.y_min + dy * np.arange(int(np.floor((e.y_max - e.y_min) / dy)) + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    return xs, ys, terrain.height(X, Y)


def resampling_error_m(
    terrain: GridTerrain, spacing_m: tuple[float, float] | None = None
) -> float:
    """The largest |height| difference [m] between ``terrain`` and its
    :func:`uniform_grid`, at the midpoints of the uniform grid's cells
    (0 for a terrain written node for node)."""
    xs, ys, z = uniform_grid(terrain, spacing_m)
    if xs is terrain.xs:
        return 0.0
    resampled = GridTerrain("resampled", xs, ys, z)
    mx = 0.5 * (xs[1:] + xs[:-1])
    my = 0.5 * (ys[1:] + ys[:-1])
    X, Y = np.meshgrid(mx, my, indexing="ij")
    return float(np.abs(terrain.height(X, Y) - resampled.height(X, Y)).max())


def export_terrain(
    terrain: GridTerrain,
    path: Path,
    fmt: str,
    spacing_m: tuple[float, float] | None = None,
) -> Path:
    """Write ``terrain`` to ``path`` as ``fmt`` (``crg`` or ``geotiff``)."""
    if fmt not in EXPORT_FORMATS:
        raise InputError(
            f"must be one of {', '.join(EXPORT_FORMATS)}, got {fmt!r}",
            source="command line",
            field="--format",
        )
    xs, ys, z = uniform_grid(terrain, spacing_m)
    title = f"sprayer_drake terrain {terrain.name}: {terrain.description}"
    if fmt == "crg":
        return write_crg(path, xs, ys, z, title)
    return write_geotiff(path, xs, ys, z, title=title)
