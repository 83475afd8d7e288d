"""The triangulated grid's height lookup (:mod:`.grid`), compiled: the
one implementation :meth:`~sprayer_drake.terrain.grid.GridTerrain.
height_and_slope` (sensors, boom contact, the active suspension's
preview) and the radial-spring tire's law (every spring at every step)
both call. Importing it imports numba, so :mod:`.grid` imports it at the
first lookup.

Units: metres; slopes dz/dx, dz/dy [-]. The grid's arrays are
:attr:`~sprayer_drake.terrain.grid.GridTerrain.lookup_arrays`.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def height_and_slope_at(xs, ys, inverse_dx, inverse_dy, z_flat, x, y):
    """Height [m] and slopes dz/dx, dz/dy [-] at world (x, y) [m] of the
    grid with lines ``xs`` (nx,) and ``ys`` (ny,), their inverse
    spacings, and node heights ``z_flat`` ((nx, ny) raveled): on the
    cell's lower triangle (i, j), (i+1, j), (i, j+1) or its upper one,
    split along the (i+1, j)-(i, j+1) diagonal as the mesh is; outside
    the grid, the nearest edge's height and no slope along that axis."""
    nx, ny = xs.shape[0], ys.shape[0]
    xc = min(max(x, xs[0]), xs[nx - 1])
    yc = min(max(y, ys[0]), ys[ny - 1])
    # the cell (i, j) holding the point: xs[i] <= x < xs[i + 1]
    i = min(np.searchsorted(xs, xc, side="right") - 1, nx - 2)
    j = min(np.searchsorted(ys, yc, side="right") - 1, ny - 2)
    u = (xc - xs[i]) * inverse_dx[i]
    v = (yc - ys[j]) * inverse_dy[j]
    corner = i * ny + j
    za = z_flat[corner]
    zb = z_flat[corner + ny]
    zc = z_flat[corner + ny + 1]
    zd = z_flat[corner + 1]
    if u + v <= 1.0:
        dz_du, dz_dv, origin = zb - za, zd - za, za
    else:
        dz_du, dz_dv = zc - zd, zc - zb
        origin = zc - dz_du - dz_dv
    height = origin + u * dz_du + v * dz_dv
    slope_x = dz_du * inverse_dx[i] if x == xc else 0.0
    slope_y = dz_dv * inverse_dy[j] if y == yc else 0.0
    return height, slope_x, slope_y


@njit(cache=True)
def heights_and_slopes(
    xs, ys, inverse_dx, inverse_dy, z_flat, x, y, height, slope_x, slope_y
):
    """:func:`height_and_slope_at` at every point of the flat ``x``,
    ``y``, into the flat ``height``, ``slope_x``, ``slope_y``."""
    for k in range(x.shape[0]):
        height[k], slope_x[k], slope_y[k] = height_and_slope_at(
            xs, ys, inverse_dx, inverse_dy, z_flat, x[k], y[k]
        )
