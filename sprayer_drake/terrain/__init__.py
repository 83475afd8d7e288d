"""Terrains: one :class:`GridTerrain` serves contact (a mesh for Drake) and
sensing (an exact height query); :func:`load_terrain` builds the one a spec
names (:mod:`.specs`)."""

from sprayer_drake.terrain.grid import GridTerrain
from sprayer_drake.terrain.specs import load_terrain, validate_terrain_spec

__all__ = ["GridTerrain", "load_terrain", "validate_terrain_spec"]
