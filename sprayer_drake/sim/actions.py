"""Actions for :func:`sprayer_drake.sim.simulate.run_diagram`: things done
to a running diagram at a given time (see
:data:`sprayer_drake.sim.simulate.Action`)."""

from collections.abc import Sequence

import numpy as np
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce


def push_at_frame(frame_name: str, force_W_N: Sequence[float]):
    """An action that applies the force ``force_W_N`` [N] (world frame,
    3 components) at the origin of the model's frame ``frame_name``
    (e.g. ``"boom_right_tip"``) from now on, through the plant's otherwise
    free applied-spatial-force input; ``[0, 0, 0]`` releases it. Only one
    push is held at a time: a later push replaces it."""
    force = np.asarray(force_W_N, dtype=float)
    if force.shape != (3,):
        raise ValueError(
            f"push_at_frame: force_W_N must have 3 components "
            f"[N], got {force.shape}"
        )

    def act(sd, context):
        plant = sd.plant
        frame = plant.GetFrameByName(frame_name, sd.model.instance)
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = frame.body().index()
        applied.p_BoBq_B = frame.GetFixedPoseInBodyFrame().translation()
        applied.F_Bq_W = SpatialForce(np.zeros(3), force)
        plant.get_applied_spatial_force_input_port().FixValue(
            plant.GetMyMutableContextFromRoot(context), [applied]
        )

    return act
