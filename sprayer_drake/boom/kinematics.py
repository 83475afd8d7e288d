"""Where points fixed on the plant's bodies are, and how fast they move,
over a run's logged states: evaluated after the run, vectorised over
samples, instead of a Python call per step during it."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex


def point_kinematics(
    plant: MultibodyPlant,
    bodies,
    p_BP: np.ndarray,
    states: np.ndarray,
    with_velocities: bool = True,
) -> tuple[np.ndarray, np.ndarray | None]:
    """World positions [m] and (``with_velocities``) velocities [m/s] of
    the points ``p_BP`` (n, 3), each fixed on the body of the same index in
    ``bodies`` (n), shapes (N, n, 3), for N samples of ``states``: plant
    states (N, nx), or positions (N, nq) when ``with_velocities`` is
    false."""
    context = plant.CreateDefaultContext()
    unique = sorted(set(int(b) for b in bodies))
    slot = [unique.index(int(b)) for b in bodies]
    handles = [plant.get_body(BodyIndex(b)) for b in unique]
    X = np.empty((len(states), len(unique), 3, 4))
    V = np.zeros((len(states), len(unique), 6))
    for i, si in enumerate(states):
        if with_velocities:
            plant.SetPositionsAndVelocities(context, si)
        else:
            plant.SetPositions(context, si)
        for k, body in enumerate(handles):
            X[i, k] = plant.EvalBodyPoseInWorld(context, body).GetAsMatrix34()
            if with_velocities:
                V[i, k] = plant.EvalBodySpatialVelocityInWorld(
                    context, body
                ).get_coeffs()
    X = X[:, slot]  # (N, n, 3, 4): each point's body pose
    p_BP_W = np.einsum("nkij,kj->nki", X[..., :3], np.asarray(p_BP))
    p_W = X[..., 3] + p_BP_W
    if not with_velocities:
        return p_W, None
    V = V[:, slot]
    w, v = V[..., :3], V[..., 3:]
    return p_W, v + np.cross(w, p_BP_W)
