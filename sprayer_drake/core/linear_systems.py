"""Linear time-invariant systems: the exact zero-order-hold
discretisation shared by the trajectory optimisation and the preview
controller."""

import numpy as np
import scipy.linalg


def discretise(A, B, E, dt):
    """Exact zero-order-hold discretisation of ``xdot = A x + B u + E w``
    over ``dt`` [s]: (Ad, Bd, Ed) with u and w held over the step."""
    n, m = A.shape[0], B.shape[1] + E.shape[1]
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = np.hstack([B, E])
    Phi = scipy.linalg.expm(M * dt)
    G = Phi[:n, n:]
    return Phi[:n, :n], G[:, : B.shape[1]], G[:, B.shape[1] :]
