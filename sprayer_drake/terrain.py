"""Terrain: one object serves contact (geometry for Drake) and sensing (an
exact, vectorised height query).

World frame: x forward, y left, z up; ``height(x, y)`` is the terrain
surface's z [m]. Terrain geometry is rigid-hydroelastic, so compliant tires
make hydroelastic contact with it (never point contact on a convex hull).

Specs understood by :func:`load_terrain`:

- ``flat``: level ground at z = 0.
"""

from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    ProximityProperties,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant

from sprayer_drake.errors import InputError

TERRAIN_FRICTION = 0.8
"""Tire-soil Coulomb friction of the terrain surface [-] (see parameters.md);
Drake combines it with the tire's as 2*mu1*mu2/(mu1+mu2)."""
TERRAIN_POINT_STIFFNESS_N_M = 1.0e9
"""Point-contact stiffness of the terrain [N/m]: effectively rigid, so with
point contact the tire's own stiffness governs (series combination)."""


def terrain_proximity_properties() -> ProximityProperties:
    """Rigid hydroelastic terrain with no dissipation of its own.

    SAP adds the two geometries' relaxation times, and a geometry without one
    counts 0.1 s; the terrain's is set to 0 so that the tire's decides.
    """
    props = ProximityProperties()
    AddRigidHydroelasticProperties(props)
    AddContactMaterial(
        dissipation=0.0,
        point_stiffness=TERRAIN_POINT_STIFFNESS_N_M,
        friction=CoulombFriction(TERRAIN_FRICTION, TERRAIN_FRICTION),
        properties=props)
    props.AddProperty("material", "relaxation_time", 0.0)
    return props


@dataclass(frozen=True)
class Extent:
    """Rectangle the terrain covers [m]."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float


class Terrain(ABC):
    """A terrain: a name, an extent, a height function, contact geometry."""

    name: str
    extent: Extent

    @abstractmethod
    def height(self, x, y) -> np.ndarray:
        """Surface height z [m] at world (x, y) [m]; numpy arrays in/out."""

    @abstractmethod
    def register(self, plant: MultibodyPlant) -> None:
        """Add the terrain's collision and visual geometry to the world."""


class FlatTerrain(Terrain):
    """Level ground at z = 0, as a large rigid-hydroelastic box."""

    name = "flat"
    THICKNESS_M = 1.0

    def __init__(self, extent: Extent = Extent(-100.0, 1000.0, -40.0, 40.0)):
        self.extent = extent

    def height(self, x, y):
        return np.zeros(np.broadcast(np.asarray(x), np.asarray(y)).shape)

    def register(self, plant: MultibodyPlant) -> None:
        e = self.extent
        box = Box(e.x_max - e.x_min, e.y_max - e.y_min, self.THICKNESS_M)
        X_WB = RigidTransform([0.5 * (e.x_min + e.x_max),
                               0.5 * (e.y_min + e.y_max),
                               -0.5 * self.THICKNESS_M])
        world = plant.world_body()
        plant.RegisterCollisionGeometry(
            world, X_WB, box, "terrain", terrain_proximity_properties())
        plant.RegisterVisualGeometry(
            world, X_WB, box, "terrain_visual", [0.55, 0.45, 0.3, 1.0])


NAMED_TERRAINS = {"flat": FlatTerrain}


def validate_terrain_spec(spec: str) -> None:
    """Raise InputError unless ``spec`` names a terrain this module builds."""
    _terrain_factory(spec)


def load_terrain(spec: str) -> Terrain:
    """Return the terrain a spec names (see the module docstring)."""
    return _terrain_factory(spec)()


def _terrain_factory(spec: str):
    if not isinstance(spec, str) or not spec.strip():
        raise InputError("terrain spec must be a non-empty string",
                         field="terrain")
    spec = spec.strip()
    if spec in NAMED_TERRAINS:
        return NAMED_TERRAINS[spec]
    looks_like_file = ("/" in spec or spec.endswith((".yaml", ".yml", ".csv")))
    if looks_like_file:
        if not Path(spec).is_file():
            raise InputError("terrain file does not exist", source=spec,
                             field="terrain")
        raise InputError("terrain files are not supported yet (only named "
                         "terrains)", source=spec, field="terrain")
    raise InputError(
        f"unknown terrain '{spec}' (known: {', '.join(NAMED_TERRAINS)})",
        field="terrain")
