"""Validation statistics: a computed signal against a measured one.

For one channel, on a common time base (:func:`common_time_base`):

- the criteria of Adams & Darr, "Validation Principles of Agricultural
  Machine Multibody Dynamics Models", J. ASABE 65(4), 2022: Pearson's
  correlation r > 0.7; a two-sample t-test of the means and a two-sample
  F-test of the variances, both not rejecting equality at the 5 % level;
  and the standard deviation of the absolute error below 25 % of the
  measured signal's standard deviation;
- Sprague & Geers' magnitude, phase and comprehensive errors, and
  Russell's magnitude, phase and comprehensive errors, with the run as the
  computed signal m and the reference as the measured one r
  (psi_mm = int m^2, psi_rr = int r^2, psi_mr = int m r)::

      SG:      M = sqrt(psi_mm / psi_rr) - 1
               P = arccos(psi_mr / sqrt(psi_mm psi_rr)) / pi
               C = sqrt(M^2 + P^2)
      Russell: m = (psi_mm - psi_rr) / sqrt(psi_mm psi_rr)
               RM = sign(m) log10(1 + |m|),  RP = P
               RC = sqrt(pi / 4 (RM^2 + RP^2))

- the lag that best aligns the two (largest cross-correlation within
  +/- ``max_lag_s``): reported, never applied.

The t-test is Welch's (unequal variances; the F-test judges the variances
separately). Both tests assume independent samples; a time series is
autocorrelated, so they reject more often than 5 % would suggest (the
published criteria apply them this way, and so does this module).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

DEFAULT_MAX_LAG_S = 2.0
"""Largest lag searched for the alignment report [s]."""
PEARSON_MIN = 0.7
SIGNIFICANCE = 0.05
ERROR_SD_RATIO_MAX = 0.25
VALIDATION_COLUMNS = (
    "channel",
    "pearson_r",
    "t_test_p",
    "f_test_p",
    "error_sd_ratio",
    "sg_magnitude",
    "sg_phase",
    "sg_comprehensive",
    "russell_comprehensive",
    "lag_s",
    "passes_adams_darr",
)
"""The columns of ``validation.csv``, in order."""


@dataclass(frozen=True)
class ChannelValidation:
    """One channel's statistics (:data:`VALIDATION_COLUMNS`)."""

    channel: str
    pearson_r: float
    t_test_p: float
    f_test_p: float
    error_sd_ratio: float
    sg_magnitude: float
    sg_phase: float
    sg_comprehensive: float
    russell_comprehensive: float
    lag_s: float
    passes_adams_darr: bool
    russell_magnitude: float = 0.0
    russell_phase: float = 0.0
    samples: int = 0

    def row(self) -> dict:
        """The ``validation.csv`` row."""
        values = asdict(self)
        return {column: values[column] for column in VALIDATION_COLUMNS}


def common_time_base(t_run: np.ndarray, t_ref: np.ndarray) -> np.ndarray:
    """Times [s] where both signals exist: their overlap, at the larger of
    the two median sample periods (neither is interpolated finer than it
    was sampled)."""
    t_run, t_ref = np.asarray(t_run, float), np.asarray(t_ref, float)
    start, end = max(t_run[0], t_ref[0]), min(t_run[-1], t_ref[-1])
    if not end > start:
        raise ValueError(
            f"the run ({t_run[0]:g}..{t_run[-1]:g} s) and the "
            f"reference ({t_ref[0]:g}..{t_ref[-1]:g} s) do not "
            "overlap in time"
        )
    period = max(
        float(np.median(np.diff(t_run))), float(np.median(np.diff(t_ref)))
    )
    n = int(math.floor((end - start) / period + 1e-9)) + 1
    return start + period * np.arange(n)


def resample(
    t: np.ndarray, values: np.ndarray, base: np.ndarray
) -> np.ndarray:
    """``values`` (sampled at ``t``) linearly interpolated at ``base``."""
    return np.interp(base, np.asarray(t, float), np.asarray(values, float))


def _inner_products(
    computed: np.ndarray, measured: np.ndarray, measure: str
) -> tuple[float, float, float]:
    """(m·m, r·r, m·r) of the computed and measured signals; ValueError
    naming ``measure`` if either is identically zero."""
    m, r = np.asarray(computed, float), np.asarray(measured, float)
    psi_mm, psi_rr, psi_mr = m @ m, r @ r, m @ r
    if psi_rr == 0 or psi_mm == 0:
        raise ValueError(
            f"{measure} needs two signals that are not identically zero"
        )
    return psi_mm, psi_rr, psi_mr


def sprague_geers(
    computed: np.ndarray, measured: np.ndarray
) -> tuple[float, float, float]:
    """(M, P, C) of Sprague & Geers (uniformly sampled signals)."""
    psi_mm, psi_rr, psi_mr = _inner_products(
        computed, measured, "Sprague-Geers"
    )
    magnitude = math.sqrt(psi_mm / psi_rr) - 1.0
    cosine = float(np.clip(psi_mr / math.sqrt(psi_mm * psi_rr), -1.0, 1.0))
    phase = math.acos(cosine) / math.pi
    return magnitude, phase, math.hypot(magnitude, phase)


def russell(
    computed: np.ndarray, measured: np.ndarray
) -> tuple[float, float, float]:
    """(RM, RP, RC) of Russell's error measures."""
    psi_mm, psi_rr, psi_mr = _inner_products(
        computed, measured, "Russell's error"
    )
    ratio = (psi_mm - psi_rr) / math.sqrt(psi_mm * psi_rr)
    magnitude = math.copysign(math.log10(1.0 + abs(ratio)), ratio)
    cosine = float(np.clip(psi_mr / math.sqrt(psi_mm * psi_rr), -1.0, 1.0))
    phase = math.acos(cosine) / math.pi
    return (
        magnitude,
        phase,
        math.sqrt(math.pi / 4.0 * (magnitude**2 + phase**2)),
    )


def best_lag_s(
    computed: np.ndarray,
    measured: np.ndarray,
    period_s: float,
    max_lag_s: float,
) -> float:
    """The delay [s] of the computed signal behind the measured one that
    maximises their (biased) cross-correlation, within +/- ``max_lag_s``
    (positive: the run lags the reference); of a periodic signal's
    candidates a period apart, the one nearest zero."""
    m = np.asarray(computed, float) - np.mean(computed)
    r = np.asarray(measured, float) - np.mean(measured)
    k_max = min(int(round(max_lag_s / period_s)), len(m) - 2)
    if k_max <= 0 or not (np.any(m) and np.any(r)):
        return 0.0
    best, best_k = None, 0
    for k in sorted(range(-k_max, k_max + 1), key=abs):  # ties: the least
        a, b = (m[k:], r[: len(r) - k]) if k >= 0 else (m[:k], r[-k:])
        value = float(a @ b)  # biased: more overlap weighs more
        if best is None or value > best * (1 + 1e-12):
            best, best_k = value, k
    return best_k * period_s


def f_test_p(a: np.ndarray, b: np.ndarray) -> float:
    """Two-sided p of the F-test that ``a`` and ``b`` have equal variance."""
    va, vb = np.var(a, ddof=1), np.var(b, ddof=1)
    if va == 0 and vb == 0:
        return 1.0
    if va == 0 or vb == 0:
        return 0.0
    from scipy import stats  # 0.5 s to import: only where it is used

    f = va / vb
    dfa, dfb = len(a) - 1, len(b) - 1
    return float(
        min(1.0, 2.0 * min(stats.f.cdf(f, dfa, dfb), stats.f.sf(f, dfa, dfb)))
    )


def t_test_p(a: np.ndarray, b: np.ndarray) -> float:
    """Two-sided p of Welch's t-test that ``a`` and ``b`` have equal
    means."""
    if np.var(a) == 0 and np.var(b) == 0:
        return 1.0 if np.mean(a) == np.mean(b) else 0.0
    from scipy import stats

    return float(stats.ttest_ind(a, b, equal_var=False).pvalue)


def validate_channel(
    channel: str,
    computed: np.ndarray,
    measured: np.ndarray,
    period_s: float,
    max_lag_s: float = 2.0,
) -> ChannelValidation:
    """Every statistic of one channel; ``computed`` and ``measured`` are on
    the same uniform time base of ``period_s`` [s]."""
    m, r = np.asarray(computed, float), np.asarray(measured, float)
    if len(m) != len(r) or len(m) < 3:
        raise ValueError("the signals need the same length, at least 3")
    if np.std(m) == 0 or np.std(r) == 0:
        pearson = float("nan")
    else:
        pearson = float(np.corrcoef(m, r)[0, 1])
    sd_r = float(np.std(r, ddof=1))
    ratio = (
        float(np.std(np.abs(m - r), ddof=1)) / sd_r
        if sd_r > 0
        else float("inf")
    )
    sg_m, sg_p, sg_c = sprague_geers(m, r)
    r_m, r_p, r_c = russell(m, r)
    p_t, p_f = t_test_p(m, r), f_test_p(m, r)
    passes = bool(
        pearson > PEARSON_MIN
        and p_t > SIGNIFICANCE
        and p_f > SIGNIFICANCE
        and ratio < ERROR_SD_RATIO_MAX
    )
    return ChannelValidation(
        channel=channel,
        pearson_r=pearson,
        t_test_p=p_t,
        f_test_p=p_f,
        error_sd_ratio=ratio,
        sg_magnitude=sg_m,
        sg_phase=sg_p,
        sg_comprehensive=sg_c,
        russell_comprehensive=r_c,
        lag_s=best_lag_s(m, r, period_s, max_lag_s),
        passes_adams_darr=passes,
        russell_magnitude=r_m,
        russell_phase=r_p,
        samples=len(m),
    )
