"""What the targets say about each parameter at the optimum: central
finite differences of every residual with respect to every parameter (in
units of the parameter's range), and from them the parameters' correlation
and which of them the targets identify.

With J[r, i] = d residual_r / d u_i (u_i the parameter on [0, 1] across
its bounds, residuals in tolerances), the Gauss-Newton information is
J^T J; its inverse is the parameters' covariance in range units per unit
residual, whose square roots are their standard errors and whose
normalisation is the correlation matrix. A parameter whose column of J is
(nearly) zero, or a combination along a near-zero singular value, is not
identifiable from these targets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sprayer_drake.calibration.objective import Evaluation
from sprayer_drake.calibration.spec import Calibration

IDENTIFIABLE_SE = 0.1
"""A parameter is called identified when its standard error is below this
share of its range (one tolerance of residual)."""


@dataclass
class Sensitivity:
    parameters: list[str]
    residuals: list[str]
    jacobian: np.ndarray
    """(residuals, parameters): d residual / d (share of range)."""
    standard_error: np.ndarray
    """Per parameter, in shares of its range (inf: not identifiable)."""
    correlation: np.ndarray
    singular_values: np.ndarray
    failed: list[str]

    def identified(self) -> list[bool]:
        return [bool(se < IDENTIFIABLE_SE) for se in self.standard_error]


def probes(
    calibration: Calibration,
    best: dict[str, float],
    prefix: str = "sensitivity",
) -> list[Evaluation]:
    """The evaluations of the central differences around ``best``:
    ``<prefix>_<i>_minus`` / ``_plus``, each one parameter moved by the
    step (a share of its range; clipped at the bounds)."""
    out = []
    for i, p in enumerate(calibration.parameters):
        u = p.unit(best[p.path])
        for side, du in (
            ("minus", -calibration.sensitivity_step),
            ("plus", calibration.sensitivity_step),
        ):
            values = dict(best)
            values[p.path] = p.value(float(np.clip(u + du, 0.0, 1.0)))
            out.append(Evaluation(f"{prefix}_{i:02d}_{side}", values))
    return out


def jacobian(
    calibration: Calibration,
    names: list[str],
    evaluated: list[Evaluation],
    prefix: str = "sensitivity",
) -> tuple[np.ndarray, list[str]]:
    """(d residual / d share of range, the parameters whose probes
    failed) from the probes of :func:`probes`."""
    J = np.zeros((len(names), len(calibration.parameters)))
    failed = []
    by_label = {e.label: e for e in evaluated}
    for i, p in enumerate(calibration.parameters):
        minus = by_label[f"{prefix}_{i:02d}_minus"]
        plus = by_label[f"{prefix}_{i:02d}_plus"]
        du = p.unit(plus.values[p.path]) - p.unit(minus.values[p.path])
        if minus.status != "ok" or plus.status != "ok" or du == 0:
            failed.append(p.path)
            continue
        for r, name in enumerate(names):
            J[r, i] = (
                plus.residuals.get(name, np.nan)
                - minus.residuals.get(name, np.nan)
            ) / du
    return np.nan_to_num(J), failed


def sensitivity(
    calibration: Calibration,
    best: Evaluation,
    evaluated: list[Evaluation],
    prefix: str = "sensitivity",
) -> Sensitivity:
    """The Jacobian and what follows from it (see the module docstring)."""
    names = list(best.residuals)
    params = [p.path for p in calibration.parameters]
    J, failed = jacobian(calibration, names, evaluated, prefix)
    info = J.T @ J
    singular = np.linalg.svd(J, compute_uv=False) if J.size else np.array([])
    cov = np.linalg.pinv(info)
    diag = np.diag(cov).copy()
    column = np.linalg.norm(J, axis=0)
    scale = max(float(singular.max()) if singular.size else 0.0, 1e-300)
    unidentified = (column <= 1e-9 * scale) | (diag <= 0)
    se = np.where(unidentified, np.inf, np.sqrt(np.clip(diag, 0, None)))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.sqrt(np.outer(diag, diag))
    corr[~np.isfinite(corr)] = 0.0
    np.fill_diagonal(corr, 1.0)
    return Sensitivity(params, names, J, se, corr, singular, failed)
