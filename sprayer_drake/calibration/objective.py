"""The calibration objective of one evaluation (its definition:
:mod:`sprayer_drake.calibration.spec`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from sprayer_drake.analysis.validation import common_time_base, resample
from sprayer_drake.calibration.spec import (
    FAILED_OBJECTIVE,
    INFEASIBLE_PENALTY,
    MISSING_RESIDUAL,
    Calibration,
)


@dataclass
class Evaluation:
    """One evaluated parameter set."""

    label: str
    """The run id: ``trial_0007``, ``sensitivity_3_plus``..."""
    values: dict[str, float]
    status: str = "pending"
    """'ok' or 'failed'."""
    objective: float = math.nan
    metrics: dict = field(default_factory=dict)
    residuals: dict[str, float] = field(default_factory=dict)
    """Per target metric: (value - target) / tolerance; per series
    channel (``series:<column>``): its normalised RMS error."""
    error: str = ""
    wall_time_s: float = math.nan
    tier: str = ""
    """The tire template the run used (``fidelity``: the screen's, or the
    reference's for a confirmation)."""
    violations: dict[str, float] = field(default_factory=dict)
    """Per constraint: its distance outside the bounds (0: met)."""

    @property
    def feasible(self) -> bool:
        """Finished, and every constraint met."""
        return self.status == "ok" and not any(self.violations.values())


def metric_residuals(
    calibration: Calibration, metrics: dict
) -> dict[str, float]:
    """(value - target) / tolerance of every target metric; a metric the
    run did not produce is :data:`MISSING_RESIDUAL` off."""
    out = {}
    for target in calibration.metric_targets:
        value = metrics.get(target.name)
        if value is None or not math.isfinite(float(value)):
            out[target.name] = MISSING_RESIDUAL
        else:
            out[target.name] = (float(value) - target.value) / target.tolerance
    return out


def series_residuals(
    calibration: Calibration, log: pd.DataFrame | None
) -> dict[str, float]:
    """Normalised RMS error sqrt(mean((run - measured)^2) / var(measured))
    of every series channel on the common time base."""
    series = calibration.series
    if series is None:
        return {}
    if log is None:
        return {f"series:{c}": MISSING_RESIDUAL for c, _ in series.channels}
    ref = series.reference
    t_ref = ref["time_s"].to_numpy(float)
    base = common_time_base(log["time_s"].to_numpy(float), t_ref)
    out = {}
    for column, ref_column in series.channels:
        if column not in log.columns:
            out[f"series:{column}"] = MISSING_RESIDUAL
            continue
        run = resample(
            log["time_s"].to_numpy(float), log[column].to_numpy(float), base
        )
        measured = resample(t_ref, ref[ref_column].to_numpy(float), base)
        variance = float(np.var(measured))
        error = float(np.mean((run - measured) ** 2))
        out[f"series:{column}"] = (
            math.sqrt(error / variance) if variance > 0 else math.sqrt(error)
        )
    return out


def regularisation_term(
    calibration: Calibration, values: dict[str, float]
) -> float:
    """regularisation * sum ((p - nominal) / range)^2 (in log space for a
    log-scale parameter)."""
    if calibration.regularisation == 0:
        return 0.0
    return calibration.regularisation * sum(
        (p.unit(values[p.path]) - p.unit(p.nominal)) ** 2
        for p in calibration.parameters
    )


def objective(
    calibration: Calibration,
    residuals: dict[str, float],
    values: dict[str, float],
) -> float:
    """J of an evaluation from its residuals and parameter values."""
    weight = calibration.series.weight if calibration.series else 0.0
    total = 0.0
    for name, residual in residuals.items():
        total += (weight if name.startswith("series:") else 1.0) * residual**2
    return total + regularisation_term(calibration, values)


def score(
    calibration: Calibration, evaluation: Evaluation, log: pd.DataFrame | None
) -> None:
    """Fill the residuals and objective of a finished (or failed)
    evaluation in place."""
    if evaluation.status != "ok":
        evaluation.objective = FAILED_OBJECTIVE
        return
    evaluation.residuals = {
        **metric_residuals(calibration, evaluation.metrics),
        **series_residuals(calibration, log),
    }
    evaluation.violations = {
        c.name: c.violation(evaluation.metrics.get(c.name))
        for c in calibration.constraints
    }
    evaluation.objective = objective(
        calibration, evaluation.residuals, evaluation.values
    )
    if not evaluation.feasible:
        evaluation.objective += INFEASIBLE_PENALTY * (
            1.0 + sum(evaluation.violations.values())
        )
