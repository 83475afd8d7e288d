"""LiDAR or photogrammetry point clouds (LAS, LAZ through laspy and its
lazrs backend) gridded onto a pass.

- **Which points**: with ``ground: classified`` (the default) the points
  of ASPRS class 2 (ground). A cloud with none is refused: one whose
  points are all class 0 or 1 (never classified, unclassified) can be
  gridded whole with ``ground: all``; one classified without ground
  (vegetation, buildings only) cannot.
- **Gridding**: a node's height is the mean of the chosen points within
  half a spacing of it (the cell centred on it). The cloud is read in
  chunks of :data:`CHUNK_POINTS`, so its size does not bound memory.
- **Empty nodes**: counted and reported (``empty_nodes``, their share),
  then filled from each hole's edge inwards (:mod:`.holes`). More than
  :data:`MOST_EMPTY_SHARE` of the pass empty is refused: the cloud is too
  sparse for the spacing or misses the pass.
- **Units and frame**: the CRS from the file's VLRs (pyproj); its linear
  unit scales the pass. z is in the CRS's vertical unit if it is compound,
  else ``vertical_unit`` if given, else the horizontal one, recorded.
  A cloud without a CRS needs ``units: m``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sprayer_drake.core.errors import InputError, brief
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

GROUND_CLASS = 2
UNCLASSIFIED = (0, 1)
GROUND_MODES = ("classified", "all")
CHUNK_POINTS = 2_000_000
MOST_EMPTY_SHARE = 0.5


def _fail(where, message, field="terrain"):
    return InputError(message, source=str(where), field=field)


def _crs_of(header, path, where):
    try:
        return header.parse_crs()
    except Exception as exc:  # laspy raises its own or pyproj's errors
        raise _fail(
            where, f"{path.name}: its CRS cannot be read ({exc})"
        ) from None


def read_point_cloud(
    path: Path,
    survey_pass: SurveyPass,
    *,
    ground: str = "classified",
    units: str | None = None,
    vertical_unit: str | None = None,
    source: str | None = None,
) -> GridTerrain:
    """The cloud at ``path`` gridded along ``survey_pass`` (see the
    module docstring)."""
    import laspy

    path = Path(path)
    where = source or str(path)
    if ground not in GROUND_MODES:
        raise _fail(
            where,
            f"must be one of {', '.join(GROUND_MODES)}, got {brief(ground)}",
            "ground",
        )
    try:
        reader = laspy.open(path)
    except (laspy.LaspyException, OSError, ValueError) as exc:
        raise _fail(
            where, f"{path.name}: not a LAS/LAZ file ({exc})"
        ) from None
    with reader:
        header = reader.header
        crs = _crs_of(header, path, where)
        horizontal = horizontal_unit(crs, units, path.name, where)
        z_factor, z_from = vertical_unit_of(
            crs, vertical_unit, None, horizontal, path.name, where
        )
        grid = pass_grid(survey_pass, crs, horizontal[0], where)
        xs, ys = grid.xs, grid.ys
        dx, dy = xs[1] - xs[0], ys[1] - ys[0]
        total = np.zeros(len(xs) * len(ys))
        count = np.zeros(len(xs) * len(ys))
        classes: set[int] = set()
        n_points = n_used = 0
        margin = max(dx, dy)
        e_lo, e_hi = grid.east.min() - margin, grid.east.max() + margin
        n_lo, n_hi = grid.north.min() - margin, grid.north.max() + margin
        try:
            for chunk in reader.chunk_iterator(CHUNK_POINTS):
                n_points += len(chunk)
                cls = np.asarray(chunk.classification)
                classes.update(np.unique(cls).tolist())
                keep = cls == GROUND_CLASS if ground == "classified" else None
                e = np.asarray(chunk.x)
                n = np.asarray(chunk.y)
                near = (e >= e_lo) & (e <= e_hi) & (n >= n_lo) & (n <= n_hi)
                if keep is not None:
                    near &= keep
                if not near.any():
                    continue
                x, y = grid.pass_coordinates(e[near], n[near])
                i = np.rint((x - xs[0]) / dx).astype(int)
                j = np.rint((y - ys[0]) / dy).astype(int)
                inside = (i >= 0) & (i < len(xs)) & (j >= 0) & (j < len(ys))
                cell = i[inside] * len(ys) + j[inside]
                z = np.asarray(chunk.z)[near][inside] * z_factor
                total += np.bincount(cell, z, minlength=total.size)
                count += np.bincount(cell, minlength=count.size)
                n_used += int(inside.sum())
        except (
            laspy.LaspyException,
            OSError,
            ValueError,
            RuntimeError,
        ) as exc:
            first = (str(exc).strip().splitlines() or [""])[0]
            raise _fail(
                where,
                f"{path.name}: cannot read its points (truncated or "
                f"damaged? {first})",
            ) from None
    if n_points < header.point_count:
        raise _fail(
            where,
            f"{path.name}: holds {n_points} of the {header.point_count} "
            "points its header declares (truncated?)",
        )
    if ground == "classified" and GROUND_CLASS not in classes:
        if classes <= set(UNCLASSIFIED):
            raise _fail(
                where,
                f"{path.name} has no ground-classified points (class 2): "
                "it is unclassified; give ground: all to grid every point",
                "ground",
            )
        listed = ", ".join(map(str, sorted(classes)))
        raise _fail(
            where,
            f"{path.name} has no ground points (class 2) among its "
            f"classified points (classes {listed})",
            "ground",
        )
    filled = count > 0
    empty = int((~filled).sum())
    share = empty / filled.size
    if share > MOST_EMPTY_SHARE:
        raise _fail(
            where,
            f"{share:.0%} of the pass's {filled.size} nodes hold no "
            f"{'ground ' if ground == 'classified' else ''}point: the cloud "
            f"misses the pass or is sparser than spacing_m ({dx:g} x "
            f"{dy:g} m); choose a coarser spacing_m",
            "pass",
        )
    heights = np.full(filled.size, np.nan)
    heights[filled] = total[filled] / count[filled]
    z = fill_holes(
        heights.reshape(len(xs), len(ys)), ~filled.reshape(len(xs), len(ys))
    )
    i0 = int(np.argmin(np.abs(xs)))
    j0 = int(np.argmin(np.abs(ys)))
    datum = float(z[i0, j0])
    return GridTerrain(
        f"pointcloud:{path.name}",
        xs,
        ys,
        z - datum,
        description=f"point cloud {path} along a pass",
        provenance={
            "source": str(path),
            "format": f"LAS {header.version} ({path.suffix.lstrip('.')})",
            "crs": None if crs is None else crs.to_string(),
            "horizontal_unit": horizontal[1],
            "vertical_unit_m": z_factor,
            "vertical_unit_from": z_from,
            "points": n_points,
            "points_gridded": n_used,
            "classes": sorted(int(c) for c in classes),
            "ground": "class 2"
            if ground == "classified"
            else "every point (ground: all)",
            "empty_nodes": empty,
            "empty_share": share,
            "empty_fill": "from the hole's edge inwards, each node the "
            "mean of its known neighbours (terrain/holes.py)",
            "datum_offset_m": datum,
            "pass": pass_summary(grid),
            "frame": "x along the pass from its start, y to its left [m]",
        },
    )
