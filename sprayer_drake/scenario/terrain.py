"""The terrain a scenario means: its spec, with its aggressive field's
parameters."""

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.protocol import (
    FRONT_AXLE_X_M,
    TRACK_HALF_M,
    distance_travelled_m,
)
from sprayer_drake.scenario.config import Scenario
from sprayer_drake.terrain.grid import GridTerrain
from sprayer_drake.terrain.specs import load_terrain

WHEEL_CLEARANCE_M = 1.0
"""Terrain the wheels need beyond their centres, along and across the
travel (a 0.93 m tire, 0.19 m half-width, and a margin) [m]."""


def scenario_terrain(scenario: Scenario) -> GridTerrain:
    """The terrain of ``scenario`` (``terrain`` with
    ``aggressive_terrain``); InputError for a bad terrain file."""
    return load_terrain(scenario.terrain, scenario.aggressive_terrain)


def path_extent_m(scenario: Scenario) -> tuple[float, float]:
    """(first, last) x of the wheel centres over the run [m]: still until
    ``drive.start_s``, then the launch to the set speed, for the
    scenario's duration (the drive follows that profile closely)."""
    travelled = float(
        distance_travelled_m(
            scenario.duration_s,
            scenario.speed_m_s,
            scenario.drive.start_s,
            scenario.drive.acceleration_m_s2,
        )
    )
    x0 = scenario.initial_x_m
    return x0 - FRONT_AXLE_X_M, x0 + travelled + FRONT_AXLE_X_M


def check_terrain_covers(scenario: Scenario, terrain: GridTerrain) -> None:
    """InputError (field ``terrain``) unless the terrain lies under the
    wheels for the whole run: a run that drives off its terrain is not a
    result."""
    first, last = path_extent_m(scenario)
    e = terrain.extent
    need = (
        first - WHEEL_CLEARANCE_M,
        last + WHEEL_CLEARANCE_M,
        -(TRACK_HALF_M + WHEEL_CLEARANCE_M),
        TRACK_HALF_M + WHEEL_CLEARANCE_M,
    )
    if (
        e.x_min > need[0]
        or e.x_max < need[1]
        or e.y_min > need[2]
        or e.y_max < need[3]
    ):
        raise InputError(
            f"does not cover the run's path: the wheels go over x "
            f"{need[0]:.1f}..{need[1]:.1f} m, y {need[2]:.1f}..{need[3]:.1f}"
            f" m in {scenario.duration_s:g} s at {scenario.speed_m_s:g} m/s,"
            f" the terrain spans x {e.x_min:g}..{e.x_max:g} m, y "
            f"{e.y_min:g}..{e.y_max:g} m (a shorter duration_s, a lower "
            "speed_m_s or a longer terrain)",
            source=scenario.terrain,
            field="terrain",
        )
