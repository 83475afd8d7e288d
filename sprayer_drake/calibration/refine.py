"""Polishing the search's best point: Levenberg-Marquardt steps on the
residuals, their Jacobian from central differences (the same probes that
give the sensitivities, :mod:`.sensitivity`).

A sampler finds the basin; near the optimum the objective is a sum of
squares of smooth residuals, where Gauss-Newton converges in a few steps.
Each iteration probes the current best (2 n runs), solves

    (J^T J + mu diag(J^T J) + lambda I) du = -(J^T r + lambda (u - u0))

(r the residuals, lambda the regularisation pulling toward the nominal u0,
mu a small damping), limits the step to a trust region of
:data:`TRUST_REGION` of each range and to the bounds, and evaluates the
candidate; a better candidate becomes the best, a worse one ends the
polish. The probes of the final best are the reported sensitivities.
Labels are deterministic (``refine_<k>_...``), so a resumed calibration
reuses every finished run.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from sprayer_drake.calibration.objective import Evaluation
from sprayer_drake.calibration.sensitivity import jacobian, probes
from sprayer_drake.calibration.spec import Calibration

TRUST_REGION = 0.2
"""Largest step of a parameter in one iteration [share of its range]."""
DAMPING = 1e-3
"""Levenberg-Marquardt damping, relative to each diagonal entry."""


def polish(
    calibration: Calibration,
    best: Evaluation,
    evaluate: Callable[[list[Evaluation]], None],
) -> tuple[Evaluation, list[Evaluation], str]:
    """(the final best, every evaluation the polish made, the probe prefix
    of the final best's central differences)."""
    made: list[Evaluation] = []
    params = calibration.parameters
    u0 = np.array([p.unit(p.nominal) for p in params])
    for k in range(1, calibration.refine_iterations + 2):
        prefix = f"refine_{k}_probe"
        around = probes(calibration, best.values, prefix)
        evaluate(around)
        made += around
        if k > calibration.refine_iterations:
            return best, made, prefix
        names = list(best.residuals)
        J, failed = jacobian(calibration, names, around, prefix)
        r = np.array([best.residuals[n] for n in names])
        weight = np.array(
            [
                calibration.series.weight
                if n.startswith("series:") and calibration.series
                else 1.0
                for n in names
            ]
        )
        Jw, rw = J * np.sqrt(weight)[:, None], r * np.sqrt(weight)
        u = np.array([p.unit(best.values[p.path]) for p in params])
        lam = calibration.regularisation
        info = Jw.T @ Jw
        A = info + DAMPING * np.diag(np.diag(info)) + lam * np.eye(len(u))
        g = Jw.T @ rw + lam * (u - u0)
        step = -np.linalg.lstsq(A, g, rcond=None)[0]
        step[[i for i, p in enumerate(params) if p.path in failed]] = 0.0
        step = np.clip(step, -TRUST_REGION, TRUST_REGION)
        candidate_u = np.clip(u + step, 0.0, 1.0)
        values = {
            p.path: p.value(float(c)) for p, c in zip(params, candidate_u)
        }
        candidate = Evaluation(f"refine_{k}_step", values)
        evaluate([candidate])
        made.append(candidate)
        if candidate.status != "ok" or candidate.objective >= best.objective:
            return best, made, prefix
        best = candidate
    return best, made, prefix
