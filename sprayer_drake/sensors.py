"""Boom-height geometry: where each ultrasonic sensor point is above the
terrain directly beneath it.

Drake has no ray cast, so the height is answered from the terrain's own
``height(x, y)`` at the sensor point's (x, y): the vertical distance an
ultrasonic sensor pointing straight down would report on locally flat
ground.
"""

import numpy as np
from pydrake.common.value import Value
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, LeafSystem

from sprayer_drake.terrain import GridTerrain


class BoomHeightGeometry(LeafSystem):
    """True boom height at each sensor point [m] (no sampling, no noise).

    Input port ``body_poses`` (the plant's vector of body poses in world).
    Output port ``boom_height`` (n): sensor z minus terrain height beneath.
    Evaluated only when something (a logger, a sensor model) asks for it.
    """

    def __init__(self, plant: MultibodyPlant, frames: dict, terrain: GridTerrain):
        super().__init__()
        self.names = tuple(frames)
        self._terrain = terrain
        self._bodies = [int(frames[n].body().index()) for n in self.names]
        self._p_BS = np.array([
            frames[n].GetFixedPoseInBodyFrame().translation()
            for n in self.names])
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", Value([RigidTransform()]))
        self.DeclareVectorOutputPort("boom_height", len(self.names),
                                     self._calc)

    def sensor_positions_W(self, context) -> np.ndarray:
        """World positions of the sensor points [m], shape (n, 3)."""
        poses = self._poses.Eval(context)
        return np.array([poses[b].multiply(p) for b, p in
                         zip(self._bodies, self._p_BS)])

    def _calc(self, context, output: BasicVector):
        p = self.sensor_positions_W(context)
        output.SetFromVector(p[:, 2] - self._terrain.height(p[:, 0], p[:, 1]))
