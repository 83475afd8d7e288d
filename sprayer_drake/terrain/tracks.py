"""Two measured wheel-track profiles (a profilometer, an instrumented run)
as a field that carries them.

The CSV has a header row naming ``distance_m``, ``left_m`` and
``right_m`` (distance along the pass [m], the left and right tracks'
heights [m]; other columns are ignored, ``#`` lines are comments), with
the distance strictly increasing. The tracks are put at y = ±``track_m``/2
(default: this machine's 3.048 m track, so its wheels run on them);
between them the height is linear in y, and outside them it is the
nearer track's, so the field has the measured roll input and no other
cross-slope. The profiles are kept at their own stations along x (the
grid's x lines are the distances), so nothing is resampled.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.protocol import TRACK_HALF_M
from sprayer_drake.core.yaml_io import read_text_file
from sprayer_drake.terrain.grid import FIELD_WIDTH_M, GridTerrain

COLUMNS = ("distance_m", "left_m", "right_m")
FIELD_ROWS = 3
"""Grid lines outside the tracks on either side (to the field's edge)."""


def read_wheel_tracks(
    path: Path, track_m: float = 2 * TRACK_HALF_M
) -> GridTerrain:
    """The field of the wheel-track CSV ``path`` (see the module
    docstring)."""
    path = Path(path)
    where = str(path)
    text = read_text_file(path, where, "wheel tracks")
    lines = [ln for ln in text.splitlines() if not ln.lstrip().startswith("#")]
    reader = csv.reader(io.StringIO("\n".join(lines)))
    try:
        header = [h.strip() for h in next(reader)]
    except StopIteration:
        raise InputError("is empty", source=where, field="terrain") from None
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise InputError(
            f"the header lacks {', '.join(missing)} (need "
            f"{', '.join(COLUMNS)})",
            source=where,
            field="terrain",
        )
    index = [header.index(c) for c in COLUMNS]
    rows = []
    for number, row in enumerate(reader, start=2):
        if not any(cell.strip() for cell in row):
            continue
        try:
            rows.append([float(row[i]) for i in index])
        except (ValueError, IndexError):
            raise InputError(
                f"row {number}: needs numbers in {', '.join(COLUMNS)}",
                source=where,
                field="terrain",
            ) from None
    data = np.array(rows, dtype=float).reshape(-1, 3)
    if len(data) < 2:
        raise InputError(
            "needs at least two rows", source=where, field="terrain"
        )
    if not np.all(np.isfinite(data)):
        raise InputError(
            "holds a NaN or infinite value", source=where, field="terrain"
        )
    if np.any(np.diff(data[:, 0]) <= 0):
        bad = int(np.argmax(np.diff(data[:, 0]) <= 0)) + 2
        raise InputError(
            f"data row {bad}: distance_m must increase strictly",
            source=where,
            field="terrain",
        )
    half = 0.5 * track_m
    edge = 0.5 * FIELD_WIDTH_M
    outside = np.linspace(half, edge, FIELD_ROWS + 1)[1:]
    ys = np.concatenate([-outside[::-1], [-half, half], outside])
    left, right = data[:, 1], data[:, 2]
    share_left = np.clip((ys + half) / track_m, 0.0, 1.0)
    z = right[:, None] + (left - right)[:, None] * share_left[None, :]
    return GridTerrain(
        f"tracks:{path.name}",
        data[:, 0],
        ys,
        z,
        description=f"wheel-track profiles {path}",
        provenance={
            "source": str(path),
            "format": "wheel-track profiles (CSV)",
            "frame": "x = distance_m along the pass, y to its left [m]",
            "tracks_y_m": [-half, half],
            "across": "linear between the tracks, the nearer track's "
            "height outside them",
        },
    )
