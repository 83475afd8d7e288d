"""The named terrains: flat ground and the paper's single ramp (here), its
aggressive terraced field (:mod:`.aggressive`) and ISO 8608 random fields
(:mod:`.iso8608`); :data:`NAMED_TERRAINS` lists those a spec can name.

Placement assumes the paper's run (:mod:`sprayer_drake.core.protocol`): the
machine sits still for 5 s, then accelerates at 1.5 m/s^2 to its set speed.
"""

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform

from sprayer_drake.core.protocol import FRONT_AXLE_X_M, distance_travelled_m
from sprayer_drake.terrain.aggressive import aggressive
from sprayer_drake.terrain.grid import (
    FIELD_WIDTH_M,
    MESH_HALF_WIDTH_M,
    GridTerrain,
    terrain_proximity_properties,
)


def flat() -> GridTerrain:
    """Level ground at z = 0 over x in [-100, 1000] m."""
    xs = [-100.0, 1000.0]
    ys = [
        -0.5 * FIELD_WIDTH_M,
        -MESH_HALF_WIDTH_M,
        MESH_HALF_WIDTH_M,
        0.5 * FIELD_WIDTH_M,
    ]
    return GridTerrain(
        "flat", xs, ys, np.zeros((2, 4)), description="level ground at z = 0"
    )


class FlatBoxTerrain(GridTerrain):
    """Flat ground whose contact geometry is a rigid Box (1 m thick) instead
    of a mesh: for point-contact comparisons (a point-contact query against
    a mesh would use its convex hull)."""

    THICKNESS_M = 1.0

    def register(self, plant) -> None:
        e = self.extent
        box = Box(e.x_max - e.x_min, e.y_max - e.y_min, self.THICKNESS_M)
        # pydrake's stubs type p (an Eigen vector) as ndarray[float64[3, 1]],
        # which no list or array matches.
        X_WB = RigidTransform(  # type: ignore[call-overload]
            [
                0.5 * (e.x_min + e.x_max),
                0.5 * (e.y_min + e.y_max),
                -0.5 * self.THICKNESS_M,
            ]
        )
        world = plant.world_body()
        plant.RegisterCollisionGeometry(
            world, X_WB, box, "terrain", terrain_proximity_properties()
        )
        plant.RegisterVisualGeometry(
            world, X_WB, box, "terrain_visual", [0.55, 0.45, 0.3, 1.0]
        )


def flat_box() -> FlatBoxTerrain:
    """Level ground at z = 0 as a rigid Box (see FlatBoxTerrain)."""
    f = flat()
    return FlatBoxTerrain(
        "flat_box",
        f.xs,
        f.ys,
        f.z,
        description="level ground at z = 0, a rigid box",
    )


# The single ramp (paper figure 1)
RAMP_HEIGHT_M = 0.3556
RAMP_LENGTH_M = 10.0892
RAMP_ANGLE_DEG = 6.6
RAMP_RUN_M = RAMP_HEIGHT_M / np.tan(np.radians(RAMP_ANGLE_DEG))
"""Horizontal length of each incline: 3.0734 m."""
RAMP_PLATEAU_M = RAMP_LENGTH_M - 2 * RAMP_RUN_M
"""Flat top: 3.9424 m."""
RAMP_SPEED_M_S = 4.47
RAMP_CONTACT_TIME_S = 11.0
RAMP_FOOT_X_M = float(
    FRONT_AXLE_X_M + distance_travelled_m(RAMP_CONTACT_TIME_S, RAMP_SPEED_M_S)
)
"""Where the up-incline starts: under the FR wheel centre 11 s into the run
(20.16 m travelled after 5 s still and a 1.5 m/s^2 launch to 4.47 m/s)."""
RAMP_Y_M = (-2.05, -1.00)
"""Lateral extent: under the right wheels (tire y -1.714 .. -1.334 m) with
0.33 m margin inboard and outboard; the right mainframe corners (y -0.55 m)
and the left side stay on flat ground."""
RAMP_SIDE_M = 0.02
"""The ramp's side walls: a 20 mm lateral taper (no tire comes near)."""


def single_ramp() -> GridTerrain:
    """The paper's single ramp (figure 1): 355.6 mm high, 10,089.2 mm long,
    6.6 deg inclines, under the right-side wheels only."""
    x0 = RAMP_FOOT_X_M
    xs = np.array(
        [
            -100.0,
            x0,
            x0 + RAMP_RUN_M,
            x0 + RAMP_RUN_M + RAMP_PLATEAU_M,
            x0 + RAMP_LENGTH_M,
            1000.0,
        ]
    )
    profile = np.array([0.0, 0.0, RAMP_HEIGHT_M, RAMP_HEIGHT_M, 0.0, 0.0])
    y_out, y_in = RAMP_Y_M
    ys = np.array(
        [
            -0.5 * FIELD_WIDTH_M,
            -MESH_HALF_WIDTH_M,
            y_out - RAMP_SIDE_M,
            y_out,
            y_in,
            y_in + RAMP_SIDE_M,
            MESH_HALF_WIDTH_M,
            0.5 * FIELD_WIDTH_M,
        ]
    )
    on_ramp = (ys >= y_out) & (ys <= y_in)
    z = np.outer(profile, on_ramp.astype(float))
    return GridTerrain(
        "single_ramp",
        xs,
        ys,
        z,
        description=(
            f"trapezoid ramp {RAMP_HEIGHT_M * 1e3:.1f} mm high, "
            f"{RAMP_LENGTH_M * 1e3:.1f} mm long, {RAMP_ANGLE_DEG} deg,"
            f" foot at x = {x0:.2f} m, y {y_out}..{y_in} m"
        ),
    )


# A bank under the right boom tip: the scripted obstacle of a boom strike
BANK_FACE_X_M = 8.0
"""Where the bank's face starts [m]: 4.3 m ahead of the right outer
sensor at the start (x 3.7 m, initial_x_m 0)."""
BANK_HEIGHT_M = 2.0
BANK_FACE_RUN_M = 2.0
"""The face rises 2.0 m over 2.0 m of travel (45 deg)."""
BANK_TOP_M = 1.0
BANK_INNER_Y_M = -16.0
"""The bank lies outboard of y = -16.0 m (out to the field's edge): under
the right outer section (the breakaway hinge is at y -15.3 m, the outer
sensor at -16.8 m, the tip at -18.3 m) and clear of the main wing."""


def boom_strike_bank() -> GridTerrain:
    """Flat ground with a 2.0 m bank under the right boom's outer section
    (45 deg face from x = 8.0 m, 1.0 m flat top, 45 deg back down): a boom
    strike and a breakaway, with the main wing and the wheels on flat
    ground."""
    x0 = BANK_FACE_X_M
    xs = np.array(
        [
            -100.0,
            x0,
            x0 + BANK_FACE_RUN_M,
            x0 + BANK_FACE_RUN_M + BANK_TOP_M,
            x0 + 2 * BANK_FACE_RUN_M + BANK_TOP_M,
            1000.0,
        ]
    )
    profile = np.array([0.0, 0.0, BANK_HEIGHT_M, BANK_HEIGHT_M, 0.0, 0.0])
    ys = np.array(
        [
            -0.5 * FIELD_WIDTH_M,
            BANK_INNER_Y_M - 0.05,
            BANK_INNER_Y_M,
            -MESH_HALF_WIDTH_M,
            MESH_HALF_WIDTH_M,
            0.5 * FIELD_WIDTH_M,
        ]
    )
    z = np.outer(profile, (ys <= BANK_INNER_Y_M - 0.05).astype(float))
    return GridTerrain(
        "boom_strike_bank",
        xs,
        ys,
        z,
        description=(
            f"flat, with a {BANK_HEIGHT_M:g} m bank (45 deg faces) "
            f"from x = {x0:g} m outboard of y = {BANK_INNER_Y_M:g} m"
            ", under the right boom's outer section"
        ),
    )


NAMED_TERRAINS = {
    "flat": flat,
    "flat_box": flat_box,
    "single_ramp": single_ramp,
    "aggressive": aggressive,
    "boom_strike_bank": boom_strike_bank,
}
"""Terrains a spec names by a word, each a function of no arguments."""
