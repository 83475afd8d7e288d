"""Identifiability from the whole search, not from one linearisation:

- the **empirical profile** of each parameter: its range cut into
  :data:`PROFILE_BINS` bins, and in each the lowest objective of any
  feasible evaluation whose value falls in it. Reading J as a chi-square
  (residuals in tolerances, a tolerance taken as one standard deviation),
  the bins within :data:`PROFILE_DELTA_J` of the best form the parameter's
  95 % profile interval. It is drawn from a sample, so each bin's value is
  an upper bound of the true profile there and the interval a lower bound
  of its width: a bin the search never visited well can only look worse
  than it is.
- the **accepted set**: the feasible evaluations whose every metric
  residual is within one tolerance. Its spread per parameter is the
  multi-start answer to "how well do the targets pin this down".
- the **confidence region**: the feasible evaluations whose J lies within
  chi-square(n parameters, 95 %) of the best, the sampled likelihood-ratio
  region; and from it :data:`ENSEMBLE_SIZE` **members spread over it**
  (the best, then each next the one farthest, in shares of the ranges,
  from those chosen), the pool a prediction ensemble is run on. A search
  samples densely near its optimum, so the region's evaluations are not a
  posterior sample; spreading the members over it is what keeps an
  ensemble from being twenty copies of the best point.

Only evaluations of one tier are pooled (the screen's with ``fidelity``):
the two tiers' objectives are not the same function.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sprayer_drake.calibration.confirm import CONFIRM_PREFIX
from sprayer_drake.calibration.objective import Evaluation
from sprayer_drake.calibration.spec import Calibration

PROFILE_BINS = 10
CONFIDENCE = 0.95
"""The confidence region's level."""
ENSEMBLE_SIZE = 20
"""Members spread over the confidence region (``ensemble_members.csv``)."""
PROFILE_DELTA_J = 3.84
"""chi-square(1) at 95 %: the profile interval's height above the best."""


@dataclass
class Profile:
    parameter: str
    edges: np.ndarray
    """PROFILE_BINS + 1 bin edges across the bounds (log-spaced for a
    log-scale parameter)."""
    lowest: np.ndarray
    """The lowest J in each bin (nan: no feasible evaluation there)."""
    interval: tuple[float, float]
    """The span of the bins within PROFILE_DELTA_J of the best."""

    @property
    def bounded(self) -> tuple[bool, bool]:
        """Whether the interval stops short of each end of the range (a
        bin above the threshold lies beyond it)."""
        inside = np.isfinite(self.lowest) & (
            self.lowest <= np.nanmin(self.lowest) + PROFILE_DELTA_J
        )
        idx = np.flatnonzero(inside)
        return bool(idx[0] > 0), bool(idx[-1] < len(self.lowest) - 1)


def pooled(
    calibration: Calibration, evaluations: list[Evaluation]
) -> list[Evaluation]:
    """The feasible evaluations of the calibration's screening tier."""
    tier = calibration.tier()
    return [
        e
        for e in evaluations
        if e.feasible
        and e.tier == tier
        and not e.label.startswith(CONFIRM_PREFIX)
        and math.isfinite(e.objective)
    ]


def profiles(
    calibration: Calibration, evaluations: list[Evaluation]
) -> list[Profile]:
    pool = pooled(calibration, evaluations)
    if not pool:
        return []
    best = min(e.objective for e in pool)
    out = []
    for p in calibration.parameters:
        units = np.array([p.unit(e.values[p.path]) for e in pool])
        j = np.array([e.objective for e in pool])
        index = np.clip(
            (units * PROFILE_BINS).astype(int), 0, PROFILE_BINS - 1
        )
        lowest = np.full(PROFILE_BINS, np.nan)
        for b in range(PROFILE_BINS):
            if np.any(index == b):
                lowest[b] = j[index == b].min()
        edges = np.array(
            [p.value(u) for u in np.linspace(0.0, 1.0, PROFILE_BINS + 1)]
        )
        inside = np.flatnonzero(
            np.isfinite(lowest) & (lowest <= best + PROFILE_DELTA_J)
        )
        out.append(
            Profile(
                p.path,
                edges,
                lowest,
                (float(edges[inside[0]]), float(edges[inside[-1] + 1])),
            )
        )
    return out


def accepted(
    calibration: Calibration, evaluations: list[Evaluation]
) -> list[Evaluation]:
    """The pooled evaluations with every metric residual within one
    tolerance, best first."""
    names = [t.name for t in calibration.metric_targets]
    return sorted(
        (
            e
            for e in pooled(calibration, evaluations)
            if all(abs(e.residuals.get(n, math.inf)) <= 1.0 for n in names)
        ),
        key=lambda e: (e.objective, e.label),
    )


def region_threshold(calibration: Calibration) -> float:
    """J above the best that bounds the confidence region:
    chi-square(n parameters) at :data:`CONFIDENCE`."""
    from scipy.stats import chi2

    return float(chi2.ppf(CONFIDENCE, len(calibration.parameters)))


def confidence_region(
    calibration: Calibration, evaluations: list[Evaluation]
) -> list[Evaluation]:
    """The pooled evaluations within :func:`region_threshold` of the
    best, best first."""
    pool = pooled(calibration, evaluations)
    if not pool:
        return []
    best = min(e.objective for e in pool)
    limit = best + region_threshold(calibration)
    return sorted(
        (e for e in pool if e.objective <= limit),
        key=lambda e: (e.objective, e.label),
    )


def spread_members(
    calibration: Calibration,
    region: list[Evaluation],
    size: int = ENSEMBLE_SIZE,
) -> list[Evaluation]:
    """``size`` members of ``region`` (best first) spread over it: the
    best, then repeatedly the evaluation farthest from those chosen
    (Euclidean, each parameter in shares of its range; ties by J)."""
    if not region:
        return []
    units = np.array(
        [
            [p.unit(e.values[p.path]) for p in calibration.parameters]
            for e in region
        ]
    )
    chosen = [0]
    distance = np.linalg.norm(units - units[0], axis=1)
    while len(chosen) < min(size, len(region)):
        nxt = int(np.argmax(distance))  # first (best J) among ties
        if distance[nxt] <= 0:
            break  # the rest coincide with chosen points
        chosen.append(nxt)
        distance = np.minimum(
            distance, np.linalg.norm(units - units[nxt], axis=1)
        )
    return [region[i] for i in chosen]


def ensemble_members(
    calibration: Calibration,
    evaluations: list[Evaluation],
    best: Evaluation | None = None,
    size: int = ENSEMBLE_SIZE,
) -> tuple[list[Evaluation], list[Evaluation]]:
    """The confidence region and the members spread over it. With
    ``best`` a confirmation (``confirm_<label>``), the screened evaluation
    it confirmed leads the spread, if it lies in the region: the
    calibration's best is the ensemble's first member."""
    region = confidence_region(calibration, evaluations)
    if best is not None and best.label.startswith(CONFIRM_PREFIX):
        label = best.label[len(CONFIRM_PREFIX) :]
        lead = [e for e in region if e.label == label]
        region = lead + [e for e in region if e.label != label]
    return region, spread_members(calibration, region, size)
