"""The terrain a scenario means: its spec, with its aggressive field's
parameters."""

from sprayer_drake.scenario.config import Scenario
from sprayer_drake.terrain.grid import GridTerrain
from sprayer_drake.terrain.specs import load_terrain


def scenario_terrain(scenario: Scenario) -> GridTerrain:
    """The terrain of ``scenario`` (``terrain`` with
    ``aggressive_terrain``); InputError for a bad terrain file."""
    return load_terrain(scenario.terrain, scenario.aggressive_terrain)
