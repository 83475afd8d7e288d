"""Digital elevation models as GeoTIFF (rasterio), read along a pass and
written from any terrain.

Reading (:func:`read_geotiff`) takes only the window of the raster around
the pass (plus two pixels), so a 1 km² DEM at 0.1 m is never loaded
whole. Conventions, each recorded in the terrain's provenance:

- **coordinates**: the file's CRS (rasterio); a file without one is read
  only when the terrain file says ``units: m`` (its coordinates are then
  metres in a local frame). The CRS's linear unit (metre, foot, US survey
  foot) scales the pass into it.
- **pixel centres**: a pixel's value is the height at its centre (GDAL
  reads a ``PixelIsPoint`` file with its geotransform shifted by half a
  pixel, so both conventions put the centre at the same place); the
  height between centres is bilinear, and the terrain's nodes are those
  samples.
- **vertical unit**: ``vertical_unit`` in the terrain file if given, else
  the band's unit (GDAL's unit type: metre, foot, US survey foot), else
  the vertical axis of a compound CRS, else the CRS's linear unit, the
  choice recorded (``vertical_unit_from``; ``survey_pass.vertical_unit``).
- **nodata**: the band's nodata value (and NaN) are holes. Each hole is
  filled from its edge inwards (:mod:`.holes`) before sampling; the pass
  nodes whose stencil touched one are counted (``nodata_nodes_filled``)
  and the share printed by ``terrain show``. A pass with no valid pixel
  under it is refused.
- **datum**: heights are relative to the height at the pass's start
  (``datum_offset_m``, the elevation subtracted).

Writing (:func:`write_geotiff`) puts the terrain's nodes at the pixel
centres (``AREA_OR_POINT=Area``), float32 (quantisation: half a unit in
the last place of the largest height, 6e-8 m at 1 m), band unit metre,
x east and y north, in no CRS unless one is given.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numpy as np

from sprayer_drake.core.errors import InputError
from sprayer_drake.terrain.grid import GridTerrain
from sprayer_drake.terrain.holes import fill_holes
from sprayer_drake.terrain.survey_pass import (
    SurveyPass,
    horizontal_unit,
    pass_grid,
    pass_summary,
)
from sprayer_drake.terrain.survey_pass import (
    vertical_unit as vertical_unit_of,
)

WINDOW_MARGIN_PX = 2


def _fail(path, message, field="terrain"):
    return InputError(message, source=str(path), field=field)


def _open(path: Path):
    import rasterio
    from rasterio.errors import RasterioIOError

    try:
        return rasterio.open(path)
    except RasterioIOError as exc:
        first = (str(exc).strip().splitlines() or [""])[0]
        raise _fail(path, f"not a GeoTIFF GDAL can read ({first})") from None


def read_geotiff(
    path: Path,
    survey_pass: SurveyPass,
    *,
    units: str | None = None,
    vertical_unit: str | None = None,
    source: str | None = None,
) -> GridTerrain:
    """The DEM at ``path`` along ``survey_pass`` (see the module
    docstring); ``source`` names the terrain file in errors."""
    from pyproj import CRS
    from rasterio.windows import Window
    from scipy import ndimage

    path = Path(path)
    where = source or str(path)
    with _open(path) as src:
        crs = None if src.crs is None else CRS.from_wkt(src.crs.to_wkt())
        horizontal = horizontal_unit(crs, units, path.name, where)
        grid = pass_grid(survey_pass, crs, horizontal[0], where)
        z_factor, z_from = vertical_unit_of(
            crs,
            vertical_unit,
            src.units[0] if src.units else None,
            horizontal,
            path.name,
            where,
        )
        # the pass's footprint in pixel coordinates (centres at +0.5)
        inverse = ~src.transform
        cols, rows = inverse @ (grid.east, grid.north)
        cols, rows = np.asarray(cols), np.asarray(rows)
        outside = (
            (cols < 0) | (rows < 0) | (cols > src.width) | (rows > src.height)
        )
        if outside.any():
            b = src.bounds
            raise _fail(
                where,
                f"the pass leaves the DEM: it reaches E "
                f"{grid.east.min():.1f}..{grid.east.max():.1f}, N "
                f"{grid.north.min():.1f}..{grid.north.max():.1f}, the DEM "
                f"spans E {b.left:.1f}..{b.right:.1f}, N "
                f"{b.bottom:.1f}..{b.top:.1f} ({int(outside.sum())} of its "
                f"{outside.size} nodes outside)",
                "pass",
            )
        col0 = max(0, int(math.floor(cols.min())) - WINDOW_MARGIN_PX)
        row0 = max(0, int(math.floor(rows.min())) - WINDOW_MARGIN_PX)
        col1 = min(src.width, int(math.ceil(cols.max())) + WINDOW_MARGIN_PX)
        row1 = min(src.height, int(math.ceil(rows.max())) + WINDOW_MARGIN_PX)
        window = Window(col0, row0, col1 - col0, row1 - row0)
        band = src.read(1, window=window, masked=True).astype(float)
        heights = np.ma.filled(band, np.nan)
        area_or_point = src.tags().get("AREA_OR_POINT", "Area")
        nodata = src.nodata
        crs_text = crs.to_string() if crs is not None else None
        window_cells = int(heights.size)
    holes = ~np.isfinite(heights)
    if holes.all():
        raise _fail(where, "there is no data (all nodata) under the pass")
    if holes.any():
        heights = fill_holes(heights, holes)
    r = rows - row0 - 0.5
    c = cols - col0 - 0.5
    z = ndimage.map_coordinates(heights, [r, c], order=1, mode="nearest")
    touched = ndimage.map_coordinates(
        holes.astype(float), [r, c], order=1, mode="nearest"
    )
    filled = int(np.count_nonzero(touched > 0))
    z = z * z_factor
    i0 = int(np.argmin(np.abs(grid.xs)))
    j0 = int(np.argmin(np.abs(grid.ys)))
    datum = float(z[i0, j0])
    return GridTerrain(
        f"geotiff:{path.name}",
        grid.xs,
        grid.ys,
        z - datum,
        description=f"DEM {path} along a pass",
        provenance={
            "source": str(path),
            "format": "GeoTIFF",
            "crs": crs_text,
            "horizontal_unit": horizontal[1],
            "vertical_unit_m": z_factor,
            "vertical_unit_from": z_from,
            "pixel_convention": area_or_point,
            "nodata": None if nodata is None else float(nodata),
            "nodata_nodes_filled": filled,
            "nodata_fill": "from the hole's edge inwards, each pixel the "
            "mean of its known neighbours (terrain/holes.py)",
            "datum_offset_m": datum,
            "window_cells_read": window_cells,
            "pass": pass_summary(grid),
            "frame": "x along the pass from its start, y to its left [m]",
        },
    )


def write_geotiff(
    path: Path, xs, ys, z, *, title: str, crs=None, origin=(0.0, 0.0)
) -> Path:
    """Heights ``z`` (nx, ny) [m] on the evenly spaced ``xs``, ``ys`` [m]
    as a float32 GeoTIFF: pixel centres at the nodes, x east, y north,
    shifted by ``origin`` (E, N) [m], in ``crs`` (None: none). Written to
    a temporary file beside ``path`` and moved into place."""
    import rasterio
    from rasterio.transform import from_origin

    xs, ys, z = np.asarray(xs), np.asarray(ys), np.asarray(z)
    dx, dy = float(xs[1] - xs[0]), float(ys[1] - ys[0])
    west = origin[0] + xs[0] - 0.5 * dx
    north = origin[1] + ys[-1] + 0.5 * dy
    raster = np.ascontiguousarray(z.T[::-1], dtype=np.float32)
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    os.close(fd)
    try:
        with rasterio.open(
            tmp,
            "w",
            driver="GTiff",
            height=raster.shape[0],
            width=raster.shape[1],
            count=1,
            dtype="float32",
            crs=crs,
            transform=from_origin(west, north, dx, dy),
            compress="deflate",
            tiled=True,
        ) as dst:
            dst.write(raster, 1)
            dst.update_tags(AREA_OR_POINT="Area", TITLE=title)
            dst.units = ("metre",)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
