"""The booms meet the ground: a contact force law at points along the booms.

The tires touch a Drake mesh that covers only the contact strip
(|y| <= 2.4 m); the booms reach ±18.3 m. Rather than make the tires pay for
a full-width mesh, each boom contact point feels a force law against the
terrain's own exact ``height(x, y)``:

- gap ``g = (z - height(x, y)) * n_z`` along the normal ``n`` of the
  terrain triangle beneath, negative when the point is below the ground;
- normal force ``f_n = max(0, -k g - c dg/dt)`` while ``g < 0`` (a spring
  and a damper that never pull);
- regularised Coulomb friction ``-mu f_n v_t / max(|v_t|, v_s)`` against
  the point's slip velocity ``v_t`` in the terrain's tangent plane.

:class:`BoomGroundContact` applies these forces to the plant as
externally applied spatial forces, from the state at the start of each
step. The forces and gaps are functions of the state alone, so a run's log
computes them afterwards from the logged states
(:meth:`BoomGroundContact.contact_from_states`), with no extra Python call
per logged step.

Contact points are the boom-height sensor points (the lowest parts of the
wings, so the first to touch) and the SDF's ``boom_contact_<P>`` frames; a
point belongs to the sensor its name starts with (``R_outer_tip`` to
``R_outer``, ``center_frame`` to ``center``).
"""

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import (
    GeometryInstance,
    IllustrationProperties,
    Rgba,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce, SpatialVelocity
from pydrake.multibody.plant import (
    ExternallyAppliedSpatialForce,
    MultibodyPlant,
)
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import LeafSystem

from sprayer_drake.boom.kinematics import point_kinematics
from sprayer_drake.boom.sensors import SensorMount
from sprayer_drake.machine.model import SprayerModel
from sprayer_drake.terrain.grid import GridTerrain


@dataclass
class BoomContactConfig:
    """The booms' contact with the ground (docs/parameters.md, "Boom
    ground contact"): a compliant, damped normal force and regularised
    Coulomb friction at each boom contact point, against the terrain's own
    height across the full width."""

    stiffness_N_m: float = 5.0e6
    """Normal stiffness per contact point [N/m]: soil and boom structure
    in series."""
    damping_N_s_m: float = 3.0e4
    """Normal damping per contact point [N/(m/s)] (acts only while in
    contact, never pulls)."""
    friction: float = 0.5
    """Soil-steel Coulomb friction coefficient [-]."""
    slip_regularisation_m_s: float = 0.5
    """Slip speed below which friction ramps linearly to zero [m/s]."""


CEILING_TILE_M = 1.0
"""Tile of the terrain's height ceiling [m]: a point above its tile's
highest node is clear, and the exact law is evaluated only for the rest."""
MARKER_RADIUS_M = 0.12
"""Radius of the illustration sphere at each contact point [m]."""
MARKER_COLOUR = Rgba(0.9, 0.1, 0.1, 1.0)


@dataclass(frozen=True)
class ContactPoint:
    """A boom point that can touch the ground."""

    name: str
    body_index: int
    p_BP: np.ndarray
    """Position of the point in the body frame [m]."""


def contact_points(
    model: SprayerModel, mounts: list[SensorMount]
) -> list[ContactPoint]:
    """The sensor points of the wings and the SDF's ``boom_contact_*``
    frames, sensor points first. The centre sensor is left out: it sits
    above the suspended centerframe's lowest point, which is a contact
    point of its own (``center_frame``)."""
    points = [
        ContactPoint(m.name, m.body_index, m.p_BS)
        for m in mounts
        if m.name != "center"
    ]
    for name, frame in sorted(model.contact_frames.items()):
        points.append(
            ContactPoint(
                name,
                int(frame.body().index()),
                frame.GetFixedPoseInBodyFrame().translation().copy(),
            )
        )
    return points


def show_contact_points(
    plant: MultibodyPlant, scene_graph, points: list[ContactPoint]
) -> None:
    """Add a red illustration sphere at each contact point to the (finalized)
    plant's bodies in ``scene_graph``, so Meshcat and replays show where the
    booms can touch."""
    source = plant.get_source_id()
    for p in points:
        frame = plant.GetBodyFrameIdOrThrow(BodyIndex(p.body_index))
        instance = GeometryInstance(
            RigidTransform(p.p_BP),
            Sphere(MARKER_RADIUS_M),
            f"boom_contact_{p.name}",
        )
        illustration = IllustrationProperties()
        illustration.AddProperty("phong", "diffuse", MARKER_COLOUR)
        instance.set_illustration_properties(illustration)
        scene_graph.RegisterGeometry(source, frame, instance)


def contact_forces(
    p_W: np.ndarray,
    v_W: np.ndarray,
    terrain: GridTerrain,
    config: BoomContactConfig,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The force law (module docstring) at points ``p_W`` moving at
    ``v_W`` (both (..., 3), world frame [m], [m/s]).

    Returns the force on each point (..., 3) [N, world frame], the normal
    force (...) [N] and the point's height above the terrain beneath it
    (...) [m], negative when below."""
    ground, slope_x, slope_y = terrain.height_and_slope(
        p_W[..., 0], p_W[..., 1]
    )
    height = p_W[..., 2] - ground
    n = np.stack([-slope_x, -slope_y, np.ones_like(slope_x)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    gap = height * n[..., 2]
    # the terrain is still: dg/dt is the point's velocity along the normal
    gap_rate = np.einsum("...i,...i->...", v_W, n)
    f_n = np.where(
        gap < 0.0,
        np.maximum(
            0.0, -config.stiffness_N_m * gap - config.damping_N_s_m * gap_rate
        ),
        0.0,
    )
    v_t = v_W - gap_rate[..., None] * n
    slip = np.maximum(
        np.linalg.norm(v_t, axis=-1), config.slip_regularisation_m_s
    )
    f_t = -(config.friction * f_n / slip)[..., None] * v_t
    return f_n[..., None] * n + f_t, f_n, height


class BoomGroundContact(LeafSystem):
    """Ground-contact forces on the boom contact points.

    Input ports ``body_poses`` and ``body_spatial_velocities`` (the plant's,
    world frame). Output port ``spatial_forces``: a list of
    ``ExternallyAppliedSpatialForce`` for the plant's
    ``applied_spatial_force`` input, one per contact point that touches
    the ground.
    """

    def __init__(
        self,
        points: list[ContactPoint],
        terrain: GridTerrain,
        config: BoomContactConfig,
    ):
        super().__init__()
        self.points = tuple(points)
        self.names = tuple(p.name for p in points)
        self._terrain = terrain
        self._config = config
        self._bodies = [p.body_index for p in points]
        self._p_BP = np.array([p.p_BP for p in points])
        self._unique = sorted(set(self._bodies))
        self._slot = [self._unique.index(b) for b in self._bodies]
        self._ceiling = terrain.ceiling(CEILING_TILE_M)
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", Value([RigidTransform()])
        )
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", Value([SpatialVelocity()])
        )
        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: Value([ExternallyAppliedSpatialForce()]),
            self._calc_forces,
        )

    def _calc_forces(self, context, output) -> None:
        # hot path (every step): the points' positions, and a tile ceiling
        # that clears almost all of them without the exact law
        poses = self._poses.Eval(context)
        X = np.array([poses[b].GetAsMatrix34() for b in self._unique])
        X = X[self._slot]
        p_BP_W = (X[:, :, :3] @ self._p_BP[:, :, None])[:, :, 0]
        p_W = X[:, :, 3] + p_BP_W
        near = np.flatnonzero(p_W[:, 2] <= self._ceiling(p_W[:, 0], p_W[:, 1]))
        forces = []
        if near.size:
            velocities = self._velocities.Eval(context)
            V = np.array(
                [velocities[self._bodies[i]].get_coeffs() for i in near]
            )
            v_W = V[:, 3:] + np.cross(V[:, :3], p_BP_W[near])
            f_W, f_n, _ = contact_forces(
                p_W[near], v_W, self._terrain, self._config
            )
            for i, f, fn in zip(near, f_W, f_n):
                if fn > 0.0:
                    applied = ExternallyAppliedSpatialForce()
                    applied.body_index = BodyIndex(int(self._bodies[i]))
                    applied.p_BoBq_B = self._p_BP[i]
                    applied.F_Bq_W = SpatialForce(np.zeros(3), f)
                    forces.append(applied)
        output.set_value(forces)

    def contact_from_states(
        self, plant: MultibodyPlant, x: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Normal force [N] and height above the terrain [m] of each point,
        shapes (N, n), for N plant states ``x`` (N, nx): what the force law
        gave in a context with those states."""
        p_W, v_W = point_kinematics(plant, self._bodies, self._p_BP, x)
        _, f_n, height = contact_forces(p_W, v_W, self._terrain, self._config)
        return f_n, height
