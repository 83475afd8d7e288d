"""Holes in surveyed heights (nodata pixels, grid nodes no point fell
near), filled from their edges inwards.

Each pass gives every empty node whose 3 x 3 neighbourhood holds a known
height the mean of those heights, then counts it known; passes repeat
until no node is empty (a hole k nodes across takes about k/2 passes).
This is the inverse-distance fill GIS tools use (GDAL's FillNodata) in its
simplest form: smooth, local, and never reaching past the hole's edge for
a value. Both survey readers report how many nodes it filled."""

import numpy as np


def fill_holes(z: np.ndarray, holes: np.ndarray) -> np.ndarray:
    """``z`` (2-D) with its ``holes`` (a boolean mask of the same shape)
    filled; ValueError if every node is a hole."""
    from scipy import ndimage

    if holes.all():
        raise ValueError("every node is a hole")
    z = np.where(holes, 0.0, z).astype(float)
    known = (~holes).astype(float)
    while known.min() == 0.0:
        total = ndimage.uniform_filter(z * known, 3, mode="nearest")
        weight = ndimage.uniform_filter(known, 3, mode="nearest")
        fresh = (known == 0.0) & (weight > 1e-12)
        z[fresh] = total[fresh] / weight[fresh]
        known[fresh] = 1.0
    return z
