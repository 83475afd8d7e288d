"""Whole-body vibration of the seated operator: ISO 2631-1:1997, comfort.

What is implemented
-------------------
The frequency weightings of ISO 2631-1:1997 for the seat surface of a seated
person, ``"Wk"`` (vertical, z) and ``"Wd"`` (horizontal, x and y), and the
quantities the standard evaluates from a weighted acceleration a_w(t):

* :func:`weighted_rms` -- a_w, the r.m.s. of a_w(t) (clause 6.1);
* :func:`vibration_total_value` -- a_v, the root sum of squares of the
  axis values with multiplying factors k (equation 10);
* :func:`vdv` -- the fourth-power vibration dose value (6.3.2, equation 5);
* :func:`crest_factor` -- peak over r.m.s. (6.2.1);
* :func:`mtvv` -- the maximum transient vibration value, the largest running
  r.m.s. with integration time tau = 1 s (6.3.1, equations 2 to 4);
* :func:`comfort_reaction` -- the likely reactions of Annex C.

All accelerations are in m/s^2, frequencies in Hz, times in s.

The weightings
--------------
Each weighting is the analogue transfer function the standard defines
(Annex A, repeated in ISO 8041), W(s) = Hh Hl Ht Hs with s = j 2 pi f,
omega_i = 2 pi f_i:

* band-limiting high-pass ``Hh = 1 / (1 + sqrt(2) w1/s + (w1/s)^2)``;
* band-limiting low-pass ``Hl = 1 / (1 + sqrt(2) s/w2 + (s/w2)^2)``;
* acceleration-velocity transition
  ``Ht = (1 + s/w3) / (1 + s/(Q4 w4) + (s/w4)^2)``;
* upward step
  ``Hs = (w5/w6)^2 (1 + s/(Q5 w5) + (s/w5)^2) / (1 + s/(Q6 w6) + (s/w6)^2)``.

A parameter given as infinity removes its terms (Wd has no upward step).

Method: weighting in the frequency domain
-----------------------------------------
:func:`weighted_acceleration` multiplies the FFT of the record by the exact
W(j 2 pi f) at the FFT bin frequencies and transforms back. It does not use
a bilinear-transformed IIR filter, whose frequency warping distorts the
response towards the Nyquist frequency: near f2 = 100 Hz the error is large
for sample rates of a few hundred hertz, and a bilinear stage cannot
represent f2 at all when fs < 200 Hz. Here the analogue response is met
exactly at every bin up to fs/2. Content above fs/2 cannot be in a sampled
record, so nothing is done about it; sample at 250 Hz or more to cover the
standard's 0.5 Hz to 80 Hz evaluation range with margin.

Edge handling. The record is treated as the whole excitation, with the
vibration at rest before it: its mean is removed, it is zero-padded by
:data:`PAD_S` seconds (plus the FFT's rounding up) so that the product of
the transforms is a linear, not circular, convolution, and only the first
``len(acc)`` samples are returned. The result is then what a causal
analogue weighting filter starting from rest would output -- which suits a
simulation that starts from static equilibrium -- and no response wraps
around from the end of the record to its start. It also means that a
signal switched on abruptly at t = 0 (a test sine, say) shows the
filter's switch-on transient in its first seconds. With
``edge="periodic"`` the record is instead taken as one period of a
periodic signal (circular convolution, no padding), which is exact for a
steady periodic signal holding a whole number of periods and wrong for a
transient near either end.

To evaluate part of a run (after an initialisation period, say), weight
the whole run and take the statistics of the slice of a_w(t), rather than
weighting the slice: a slice does not start from rest.

Removing the mean changes nothing in the steady state, because W(0) = 0
(the 0.4 Hz band-limiting high-pass removes DC); what it removes is the
spurious step at t = 0 that a constant offset (gravity in a z accelerometer
signal, a sensor bias) would otherwise put through the high-pass and that
would decay over several seconds.

Known pitfalls
--------------
* Upward-step gain: the factor in Hs is (w5/w6)^2 = (2.37/3.35)^2 = 0.50,
  so that Hs -> 1 at high frequency (and 0.5 at low frequency). Leaving
  the factor out doubles |Wk| at every frequency (2.1 instead of 1.054 at
  6.3 Hz); inverting it, (w6/w5)^2, quadruples it. The tests check |Wk|
  against the tabulated weighting factors of the standard's Table 3.
* Multiplying factors: for comfort, seated, at the seat surface,
  kx = ky = kz = 1 (clause 8, comfort). The 1.4 on x and y belongs to the
  health assessment (clause 7), which also uses the worst axis rather than
  the vector sum; it is not used for comfort.
* The running r.m.s. of :func:`mtvv` is linear by default (equation 2); the
  exponential form (equation 3) is available and reads slightly differently.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import fft as sp_fft

PAD_S = 10.0
"""Zero padding appended before the FFT [s].

The slowest pole of Wk and Wd is the 0.4 Hz band-limiting high-pass
(Q = 1/sqrt(2)), whose impulse response decays as exp(-1.78 t/s): down
to 2e-8 of its start after 10 s, so the wrap-around left is negligible.
"""

# Parameters of ISO 2631-1:1997 Annex A / ISO 8041 Table 3 [Hz]; Q's are
# dimensionless. The band-limiting Q's are 1/sqrt(2) (Butterworth).
_PARAMS = {
    "Wk": dict(
        f1=0.4,
        f2=100.0,
        f3=12.5,
        f4=12.5,
        q4=0.63,
        f5=2.37,
        q5=0.91,
        f6=3.35,
        q6=0.91,
    ),
    "Wd": dict(
        f1=0.4,
        f2=100.0,
        f3=2.0,
        f4=2.0,
        q4=0.63,
        f5=math.inf,
        q5=1.0,
        f6=math.inf,
        q6=1.0,
    ),
}

WEIGHTINGS = tuple(_PARAMS)
"""Names accepted as ``weighting``: "Wk" (vertical seat), "Wd" (horizontal
seat)."""

# Annex C, likely reactions to a_v [m/s^2] in public transport.
# (lower, upper, reaction); the bands overlap as the standard prints them.
_REACTIONS = (
    (-math.inf, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)

_EDGES = ("zero", "periodic")
_RUNNING_RMS = ("linear", "exponential")


# ----------------------------------------------------------------- checks


def _check_weighting(weighting) -> dict:
    if weighting not in _PARAMS:
        raise ValueError(
            f"unknown weighting {weighting!r}: expected one of "
            f"{', '.join(map(repr, WEIGHTINGS))}"
        )
    return _PARAMS[weighting]


def _check_positive(value, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return v


def _check_factor(value, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v < 0.0:
        raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    return v


def _check_signal(acc, name: str = "acc") -> np.ndarray:
    try:
        x = np.asarray(acc, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of numbers") from None
    if x.ndim != 1:
        raise ValueError(
            f"{name} must be one-dimensional, got shape {x.shape}"
        )
    if x.size == 0:
        raise ValueError(f"{name} is empty")
    if not np.all(np.isfinite(x)):
        bad = int(np.flatnonzero(~np.isfinite(x))[0])
        raise ValueError(
            f"{name} has a non-finite sample (first at index {bad})"
        )
    return x


# -------------------------------------------------------------- weighting


def _inv_omega(f_hz: float) -> float:
    """1/omega [s/rad], 0 for an infinite corner frequency."""
    return 0.0 if math.isinf(f_hz) else 1.0 / (2.0 * math.pi * f_hz)


def _quadratic(s: np.ndarray, inv_w: float, q: float) -> np.ndarray:
    """1 + s/(Q w) + (s/w)^2, which is 1 when w is infinite."""
    return 1.0 + s * inv_w / q + (s * inv_w) ** 2


def _response(f: np.ndarray, p: dict) -> np.ndarray:
    s = 2j * np.pi * f
    w1 = 2.0 * math.pi * p["f1"]
    # Hh as s^2 / (s^2 + sqrt(2) w1 s + w1^2): same function, finite at f = 0.
    hh = s**2 / (s**2 + math.sqrt(2.0) * w1 * s + w1**2)
    hl = 1.0 / _quadratic(s, _inv_omega(p["f2"]), 1.0 / math.sqrt(2.0))
    ht = (1.0 + s * _inv_omega(p["f3"])) / _quadratic(
        s, _inv_omega(p["f4"]), p["q4"]
    )
    if math.isinf(p["f5"]) and math.isinf(p["f6"]):
        hs = 1.0
    else:
        gain = (p["f5"] / p["f6"]) ** 2  # (w5/w6)^2, NOT (w6/w5)^2
        hs = (
            gain
            * _quadratic(s, _inv_omega(p["f5"]), p["q5"])
            / _quadratic(s, _inv_omega(p["f6"]), p["q6"])
        )
    return hh * hl * ht * hs


def weighting_response(f_hz, weighting: str):
    """Complex frequency response W(j 2 pi f) of an ISO 2631-1 weighting.

    Parameters
    ----------
    f_hz : float or array_like
        Frequencies [Hz]; any finite real values (W(-f) is the complex
        conjugate of W(f), and W(0) = 0).
    weighting : {"Wk", "Wd"}
        "Wk": vertical (z) at the seat surface; "Wd": horizontal (x, y).

    Returns
    -------
    complex or numpy.ndarray of complex
        W, dimensionless, the shape of ``f_hz``. |W| is the weighting
        factor the standard tabulates (Table 3), e.g. |Wk(1 Hz)| = 0.482,
        |Wk(6.3 Hz)| = 1.054, |Wd(1 Hz)| = 1.011.

    Raises
    ------
    ValueError
        Unknown weighting, or a non-finite or non-numeric frequency.
    """
    p = _check_weighting(weighting)
    try:
        f = np.asarray(f_hz, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            "f_hz must be a number or a sequence of numbers"
        ) from None
    if not np.all(np.isfinite(f)):
        raise ValueError("f_hz must be finite")
    w = _response(f, p)
    return w[()] if w.ndim == 0 else w


# ------------------------------------------------------ weighted signal


def _weighted(x: np.ndarray, fs: float, p: dict, edge: str) -> np.ndarray:
    n = x.size
    x = x - x.mean()
    if edge == "zero":
        nfft = sp_fft.next_fast_len(n + math.ceil(PAD_S * fs), real=True)
    else:
        nfft = n
    f = sp_fft.rfftfreq(nfft, d=1.0 / fs)
    spectrum = sp_fft.rfft(x, nfft) * _response(f, p)
    return sp_fft.irfft(spectrum, nfft)[:n]


def _prepare(acc, fs, weighting, edge):
    p = _check_weighting(weighting)
    fs = _check_positive(fs, "fs")
    x = _check_signal(acc)
    if edge not in _EDGES:
        raise ValueError(
            f"unknown edge {edge!r}: expected one of "
            f"{', '.join(map(repr, _EDGES))}"
        )
    return x, fs, p


def weighted_acceleration(
    acc, fs: float, weighting: str, *, edge: str = "zero"
) -> np.ndarray:
    """Frequency-weighted acceleration time history a_w(t) [m/s^2].

    The mean of ``acc`` is removed, the record is transformed with an FFT,
    multiplied by the exact W(j 2 pi f) of :func:`weighting_response` at
    the bin frequencies and transformed back (see the module docstring for
    why this, rather than a bilinear IIR filter).

    Parameters
    ----------
    acc : array_like, shape (n,)
        Acceleration samples at a uniform rate [m/s^2].
    fs : float
        Sample rate [Hz], > 0.
    weighting : {"Wk", "Wd"}
        Weighting to apply.
    edge : {"zero", "periodic"}, keyword-only
        "zero" (default): the vibration is at rest before the record;
        the record is zero-padded by :data:`PAD_S` so that the weighting is
        a linear convolution, as by a causal analogue filter starting from
        rest, with no wrap-around. A signal switched on abruptly at t = 0
        then shows the weighting's switch-on transient. "periodic": the
        record is one period of a periodic signal (circular convolution);
        exact in steady state for whole periods, wrong near the ends for a
        transient.

    Returns
    -------
    numpy.ndarray, shape (n,)
        a_w(t) [m/s^2] at the sample times of ``acc``.

    Raises
    ------
    ValueError
        Unknown weighting or edge, fs not finite and > 0, ``acc`` empty,
        not one-dimensional, or with a non-finite sample.
    """
    x, fs, p = _prepare(acc, fs, weighting, edge)
    return _weighted(x, fs, p, edge)


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(a * a)))


def weighted_rms(
    acc, fs: float, weighting: str, *, edge: str = "zero"
) -> float:
    """Weighted r.m.s. acceleration a_w [m/s^2] (ISO 2631-1, equation 1).

    The r.m.s. of :func:`weighted_acceleration` over the whole record (same
    parameters). For a steady sine of amplitude A at f it is |W(f)| A/sqrt(2).
    """
    return _rms(weighted_acceleration(acc, fs, weighting, edge=edge))


def vibration_total_value(
    ax,
    ay,
    az,
    fs: float,
    kx: float = 1.0,
    ky: float = 1.0,
    kz: float = 1.0,
    *,
    edge: str = "zero",
) -> float:
    """Vibration total value a_v [m/s^2] at the seat (ISO 2631-1, eq. 10).

    a_v = sqrt(kx^2 awx^2 + ky^2 awy^2 + kz^2 awz^2), where awx and awy are
    the Wd-weighted and awz the Wk-weighted r.m.s. of the three axes
    (:func:`weighted_rms`).

    Parameters
    ----------
    ax, ay, az : array_like, shape (n,)
        Simultaneous accelerations at the seat surface [m/s^2]: fore-aft x,
        lateral y, vertical z; the same length.
    fs : float
        Sample rate [Hz], > 0.
    kx, ky, kz : float
        Multiplying factors (finite, >= 0). The defaults 1, 1, 1 are the
        comfort factors for a seated person at the seat surface (clause 8).
        Do not use the health factors kx = ky = 1.4 (clause 7) here: they
        belong to the health assessment, which takes the largest axis
        value, not this sum.
    edge : {"zero", "periodic"}, keyword-only
        Edge handling, as in :func:`weighted_acceleration`.

    Returns
    -------
    float
        a_v [m/s^2], the value compared with Annex C
        (:func:`comfort_reaction`).
    """
    kx = _check_factor(kx, "kx")
    ky = _check_factor(ky, "ky")
    kz = _check_factor(kz, "kz")
    axes = [
        _check_signal(a, name)
        for a, name in ((ax, "ax"), (ay, "ay"), (az, "az"))
    ]
    if len({a.size for a in axes}) != 1:
        raise ValueError(
            "ax, ay and az must have the same length, got "
            f"{', '.join(str(a.size) for a in axes)}"
        )
    awx = weighted_rms(axes[0], fs, "Wd", edge=edge)
    awy = weighted_rms(axes[1], fs, "Wd", edge=edge)
    awz = weighted_rms(axes[2], fs, "Wk", edge=edge)
    return math.sqrt((kx * awx) ** 2 + (ky * awy) ** 2 + (kz * awz) ** 2)


def vdv(acc, fs: float, weighting: str, *, edge: str = "zero") -> float:
    """Vibration dose value [m/s^1.75] (ISO 2631-1, equation 5).

    VDV = (integral of a_w(t)^4 dt over the record)^(1/4), the integral a
    sum of samples times 1/fs. For a steady sine of amplitude A at f over
    T seconds it is (3 T/8)^(1/4) |W(f)| A. Parameters as in
    :func:`weighted_acceleration`.
    """
    a = weighted_acceleration(acc, fs, weighting, edge=edge)
    return vdv_of_weighted(a, fs)


def vdv_of_weighted(aw, fs: float) -> float:
    """VDV [m/s^1.75] of an already weighted acceleration ``aw`` [m/s^2]
    sampled at ``fs`` [Hz] (for evaluating a slice of a weighted run)."""
    fs_v = _check_positive(fs, "fs")
    a = np.asarray(aw, dtype=float)
    return float((np.sum(a**4) / fs_v) ** 0.25)


def crest_factor(
    acc, fs: float, weighting: str, *, edge: str = "zero"
) -> float:
    """Crest factor, max |a_w(t)| / a_w, dimensionless (ISO 2631-1, 6.2.1).

    sqrt(2) for a steady sine; above 9 the standard's basic (r.m.s.)
    method may underestimate the effect and VDV or MTVV should be reported
    too. Parameters as in :func:`weighted_acceleration`.

    Raises
    ------
    ValueError
        As :func:`weighted_acceleration`, and if a_w is 0 (e.g. a
        constant signal), for which the ratio is undefined.
    """
    return crest_factor_of_weighted(
        weighted_acceleration(acc, fs, weighting, edge=edge)
    )


def crest_factor_of_weighted(aw) -> float:
    """max |aw| / rms(aw) of an already weighted acceleration ``aw``."""
    a = np.asarray(aw, dtype=float)
    rms = _rms(a)
    if rms == 0.0:
        raise ValueError("crest factor undefined: the weighted r.m.s. is 0")
    return float(np.max(np.abs(a)) / rms)


def _running_ms_linear(a2: np.ndarray, m: int) -> np.ndarray:
    """Mean of a2 over every full window of m samples (cumulative sum)."""
    c = np.concatenate(([0.0], np.cumsum(a2)))
    return np.maximum((c[m:] - c[:-m]) / m, 0.0)


def _running_ms_exponential(
    a2: np.ndarray, fs: float, tau_s: float
) -> np.ndarray:
    """Exponentially averaged a2, from rest, unit gain at DC."""
    # scipy.signal takes 1.2 s to import, and the default (linear)
    # running r.m.s. of every run's metrics does not need it
    from scipy.signal import lfilter

    decay = math.exp(-1.0 / (fs * tau_s))
    return lfilter([1.0 - decay], [1.0, -decay], a2)


def running_rms(
    acc,
    fs: float,
    weighting: str,
    tau_s: float = 1.0,
    *,
    method: str = "linear",
    edge: str = "zero",
) -> np.ndarray:
    """Running r.m.s. of the weighted acceleration [m/s^2] (ISO 2631-1, 6.3.1).

    Parameters
    ----------
    acc, fs, weighting, edge
        As in :func:`weighted_acceleration`.
    tau_s : float
        Integration time tau [s], > 0; the standard recommends 1 s.
    method : {"linear", "exponential"}, keyword-only
        "linear" (equation 2, default): r.m.s. over the preceding
        tau seconds (round(tau fs) samples); only full windows are returned,
        so the record must hold at least one, and element i is the window
        ending at sample i + round(tau fs) - 1. "exponential" (equation 3):
        a first-order average with time constant tau, started from rest,
        one value per sample.

    Returns
    -------
    numpy.ndarray
        a_w(t0) [m/s^2].

    Raises
    ------
    ValueError
        As :func:`weighted_acceleration`; tau_s not finite and > 0; unknown
        method; a linear window longer than the record.
    """
    tau_s = _check_positive(tau_s, "tau_s")
    if method not in _RUNNING_RMS:
        raise ValueError(
            f"unknown method {method!r}: expected one of "
            f"{', '.join(map(repr, _RUNNING_RMS))}"
        )
    x, fs, p = _prepare(acc, fs, weighting, edge)
    a2 = _weighted(x, fs, p, edge) ** 2
    if method == "exponential":
        return np.sqrt(_running_ms_exponential(a2, fs, tau_s))
    m = max(1, round(tau_s * fs))
    if m > a2.size:
        raise ValueError(
            f"record of {a2.size} samples ({a2.size / fs:g} s) is shorter "
            f"than the integration time tau = {tau_s:g} s ({m} samples)"
        )
    return np.sqrt(_running_ms_linear(a2, m))


def mtvv_of_weighted(aw, fs: float, tau_s: float = 1.0) -> float:
    """MTVV [m/s^2] of an already weighted acceleration ``aw`` sampled at
    ``fs`` [Hz]: the largest linear running r.m.s. over ``tau_s`` [s] (the
    record's r.m.s. if it is shorter than that)."""
    a2 = np.asarray(aw, dtype=float) ** 2
    m = max(1, round(_check_positive(tau_s, "tau_s") * fs))
    if m > a2.size:
        return _rms(np.sqrt(a2))
    return float(np.sqrt(np.max(_running_ms_linear(a2, m))))


def mtvv(
    acc,
    fs: float,
    weighting: str,
    tau_s: float = 1.0,
    *,
    method: str = "linear",
    edge: str = "zero",
) -> float:
    """Maximum transient vibration value [m/s^2] (ISO 2631-1, equation 4).

    The largest value of :func:`running_rms` (same parameters): with the
    default linear integration over tau = 1 s, the largest r.m.s. of a_w
    over any 1 s of the record. About a_w for a stationary signal, above it
    for a record with a transient or shock.
    """
    return float(
        np.max(
            running_rms(acc, fs, weighting, tau_s, method=method, edge=edge)
        )
    )


# -------------------------------------------------------------- Annex C


def comfort_reaction(a_v: float) -> str:
    """Likely comfort reaction to a vibration total value (ISO 2631-1 Annex C).

    The Annex C bands [m/s^2]: below 0.315 "not uncomfortable";
    0.315 to 0.63 "a little uncomfortable"; 0.5 to 1 "fairly
    uncomfortable"; 0.8 to 1.6 "uncomfortable"; 1.25 to 2.5 "very
    uncomfortable"; above 2 "extremely uncomfortable".

    The bands overlap on purpose (reactions depend on many factors), so
    every band that contains the value is reported, mildest first, joined
    by " / ": ``comfort_reaction(0.55)`` is
    ``"a little uncomfortable / fairly uncomfortable"``. The printed limits
    count as inside their band (0.63 is still "a little uncomfortable"),
    except the two open ends: 0.315 is not "not uncomfortable" and 2 is not
    "extremely uncomfortable".

    Parameters
    ----------
    a_v : float
        Vibration total value (or weighted r.m.s.) [m/s^2], finite, >= 0.

    Returns
    -------
    str
        The reaction, or reactions joined by " / ".

    Raises
    ------
    ValueError
        a_v not a finite number >= 0.
    """
    v = _check_factor(a_v, "a_v")
    return " / ".join(
        name for lo, hi, name in _REACTIONS if _in_band(v, lo, hi)
    )


def _in_band(v: float, lo: float, hi: float) -> bool:
    """lo <= v <= hi, with the open-ended bands strict at their one limit
    ("less than 0.315", "greater than 2")."""
    if math.isinf(lo):
        return v < hi
    if math.isinf(hi):
        return v > lo
    return lo <= v <= hi
