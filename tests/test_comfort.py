"""Units: ISO 2631-1 comfort evaluation on synthetic signals (pure numpy)."""

import math

import numpy as np
import pytest

from sprayer_drake.analysis.comfort import (
    comfort_reaction,
    crest_factor,
    mtvv,
    running_rms,
    vdv,
    vibration_total_value,
    weighted_acceleration,
    weighted_rms,
    weighting_response,
)

# ISO 2631-1:1997 Table 3, weighting factors x 1000 at the nominal
# one-third-octave band centres 0.1 Hz to 80 Hz. The standard is not freely
# available; the values are taken from public copies of the table that agree
# with each other: the `weights` dictionaries of an "ISO2631Analyzer" Python
# script ("Exact frequency weightings from ISO 2631-1 Tables 3 and 4") and
# the `wk`/`wd` arrays of a C# whole-body-vibration class (0.5 Hz to 80 Hz),
# both found in public GitHub code. The Wk factors above 80 Hz are from a
# third copy (a Python script quoting "ISO2631 Tabela 3").
# The table was computed at the nominal frequencies (1.25 Hz, not 1.2589 Hz):
# there the transfer function reproduces it within 0.33 %, while at the
# exact band centres the differences reach 1.8 % (0.16 Hz).
NOMINAL_HZ = [
    0.1,
    0.125,
    0.16,
    0.2,
    0.25,
    0.315,
    0.4,
    0.5,
    0.63,
    0.8,
    1.0,
    1.25,
    1.6,
    2.0,
    2.5,
    3.15,
    4.0,
    5.0,
    6.3,
    8.0,
    10.0,
    12.5,
    16.0,
    20.0,
    25.0,
    31.5,
    40.0,
    50.0,
    63.0,
    80.0,
]
TABLE3_WK = [
    31.2,
    48.6,
    79.0,
    121,
    182,
    263,
    352,
    418,
    459,
    477,
    482,
    484,
    494,
    531,
    631,
    804,
    967,
    1039,
    1054,
    1036,
    988,
    902,
    768,
    636,
    513,
    405,
    314,
    246,
    186,
    132,
]
TABLE3_WD = [
    62.4,
    97.3,
    158,
    243,
    365,
    530,
    713,
    853,
    944,
    992,
    1011,
    1008,
    968,
    890,
    776,
    642,
    512,
    409,
    323,
    253,
    212,
    161,
    125,
    100,
    80.0,
    63.2,
    49.4,
    38.8,
    29.5,
    21.1,
]
TABLE3_WK_HIGH = {
    100.0: 88.7,
    125.0: 54.0,
    160.0: 28.5,
    200.0: 15.2,
    250.0: 7.9,
    315.0: 3.98,
    400.0: 1.95,
}
# Wd at 10 Hz is printed as 212 in the public copies, but the transfer
# function gives 201.7 and the neighbours (253 at 8 Hz, 161 at 12.5 Hz)
# follow the function to 0.06 %: a misprint, checked separately below
# rather than by loosening the tolerance for everything.
WD_10HZ_MISPRINT = 212
TABLE_REL = 0.004  # the table's own rounding is up to 0.3 %


def _table(values):
    return [(f, w) for f, w in zip(NOMINAL_HZ, values)]


@pytest.mark.parametrize(
    "f, factor", _table(TABLE3_WK) + sorted(TABLE3_WK_HIGH.items())
)
def test_wk_reproduces_table_3(f, factor):
    assert abs(weighting_response(f, "Wk")) == pytest.approx(
        factor / 1000, rel=TABLE_REL
    )


@pytest.mark.parametrize(
    "f, factor",
    [(f, w) for f, w in _table(TABLE3_WD) if w != WD_10HZ_MISPRINT],
)
def test_wd_reproduces_table_3(f, factor):
    assert abs(weighting_response(f, "Wd")) == pytest.approx(
        factor / 1000, rel=TABLE_REL
    )


def test_wd_at_10_hz_is_the_function_not_the_misprint():
    w = abs(weighting_response(10.0, "Wd"))
    assert w == pytest.approx(0.2017, abs=5e-5)
    assert w / (WD_10HZ_MISPRINT / 1000) < 0.96


def test_upward_step_gain_is_w5_over_w6_squared():
    # With the gain left out |Wk| doubles (about 2.1 at 6.3 Hz); inverted,
    # it quadruples. The plateau of Wk is about 1.05, never 2.
    assert abs(weighting_response(6.3, "Wk")) == pytest.approx(
        1.054, rel=0.002
    )
    plateau = np.abs(weighting_response(np.linspace(4.0, 10.0, 61), "Wk"))
    assert plateau.max() < 1.06


def test_response_is_zero_at_dc_conjugate_at_negative_f_and_keeps_shape():
    w = weighting_response(np.array([[0.0, 1.0], [-1.0, 5.0]]), "Wk")
    assert w.shape == (2, 2)
    assert w[0, 0] == 0
    assert w[1, 0] == pytest.approx(np.conj(w[0, 1]))
    assert isinstance(weighting_response(1.0, "Wd"), complex)


# ------------------------------------------------------------ sine tests


def _sine(f, fs, duration_s, amplitude=1.0, phase=0.0):
    t = np.arange(round(duration_s * fs)) / fs
    return amplitude * np.sin(2 * np.pi * f * t + phase)


# (weighting, f [Hz], fs [Hz], duration [s]): whole periods, long enough
# that the switch-on transient of the default zero-padded weighting stays
# well under 0.5 % of the r.m.s.
SINES = [
    ("Wk", 0.5, 50.0, 200.0),
    ("Wd", 0.5, 50.0, 200.0),
    ("Wk", 1.0, 100.0, 100.0),
    ("Wd", 1.0, 100.0, 100.0),
    ("Wk", 6.3, 200.0, 100.0),
    ("Wd", 2.0, 200.0, 60.0),
    ("Wk", 16.0, 200.0, 60.0),
    ("Wd", 16.0, 200.0, 60.0),
    ("Wk", 80.0, 500.0, 60.0),
    ("Wd", 80.0, 500.0, 60.0),
]


@pytest.mark.parametrize("weighting, f, fs, duration_s", SINES)
def test_weighted_rms_of_a_sine(weighting, f, fs, duration_s):
    a = 1.7
    expected = abs(weighting_response(f, weighting)) * a / math.sqrt(2)
    x = _sine(f, fs, duration_s, a, phase=0.3)
    assert weighted_rms(x, fs, weighting) == pytest.approx(expected, rel=0.005)
    assert weighted_rms(x, fs, weighting, edge="periodic") == pytest.approx(
        expected, rel=1e-9
    )


@pytest.mark.parametrize("weighting", ["Wk", "Wd"])
def test_80_hz_at_500_hz_is_not_warped(weighting):
    # Wk by a bilinear transform (no pre-warping) at fs = 500 Hz would be
    # 14 % low at 80 Hz: its response there is the analogue one at
    # (fs/pi) tan(pi f/fs) = 82.9 Hz. The FFT weighting is exact, in
    # magnitude and phase, sample by sample.
    fs, f = 500.0, 80.0
    t = np.arange(round(4 * fs)) / fs
    w = weighting_response(f, weighting)
    expected = abs(w) * np.sin(2 * np.pi * f * t + np.angle(w))
    a = weighted_acceleration(
        np.sin(2 * np.pi * f * t), fs, weighting, edge="periodic"
    )
    assert a == pytest.approx(expected, abs=1e-9)


def test_mean_is_removed():
    fs = 100.0
    x = _sine(3.0, fs, 30.0, 0.8)
    assert weighted_acceleration(x - 9.81, fs, "Wk") == pytest.approx(
        weighted_acceleration(x, fs, "Wk"), abs=1e-9
    )


def test_weighted_acceleration_has_the_input_length():
    x = _sine(2.0, 100.0, 12.345)
    assert weighted_acceleration(x, 100.0, "Wd").shape == x.shape


def test_vibration_total_value_combines_the_axes():
    fs, duration_s = 200.0, 20.0
    ax = _sine(1.0, fs, duration_s, 1.0)
    ay = _sine(2.0, fs, duration_s, 0.5)
    az = _sine(5.0, fs, duration_s, 2.0)
    awx = abs(weighting_response(1.0, "Wd")) * 1.0 / math.sqrt(2)
    awy = abs(weighting_response(2.0, "Wd")) * 0.5 / math.sqrt(2)
    awz = abs(weighting_response(5.0, "Wk")) * 2.0 / math.sqrt(2)
    assert vibration_total_value(
        ax, ay, az, fs, edge="periodic"
    ) == pytest.approx(math.sqrt(awx**2 + awy**2 + awz**2), rel=1e-9)
    assert vibration_total_value(
        ax, ay, az, fs, kx=1.4, ky=1.4, kz=0.5, edge="periodic"
    ) == pytest.approx(
        math.sqrt((1.4 * awx) ** 2 + (1.4 * awy) ** 2 + (0.5 * awz) ** 2),
        rel=1e-9,
    )
    per_axis = [
        weighted_rms(ax, fs, "Wd"),
        weighted_rms(ay, fs, "Wd"),
        weighted_rms(az, fs, "Wk"),
    ]
    assert vibration_total_value(ax, ay, az, fs) == pytest.approx(
        math.sqrt(sum(v * v for v in per_axis)), rel=1e-12
    )


@pytest.mark.parametrize("weighting, f", [("Wk", 5.0), ("Wd", 1.0)])
def test_vdv_of_a_sine(weighting, f):
    fs, duration_s, a = 200.0, 60.0, 1.3
    expected = (
        (3 / 8 * duration_s) ** 0.25
        * abs(weighting_response(f, weighting))
        * a
    )
    x = _sine(f, fs, duration_s, a)
    assert vdv(x, fs, weighting, edge="periodic") == pytest.approx(
        expected, rel=1e-6
    )
    assert vdv(x, fs, weighting) == pytest.approx(expected, rel=0.005)


@pytest.mark.parametrize("weighting, f", [("Wk", 5.0), ("Wd", 2.0)])
def test_crest_factor_of_a_sine(weighting, f):
    x = _sine(f, 1000.0, 10.0)
    assert crest_factor(
        x, 1000.0, weighting, edge="periodic"
    ) == pytest.approx(math.sqrt(2), rel=1e-3)


def test_crest_factor_of_a_shock_is_high():
    fs = 200.0
    x = np.zeros(round(30 * fs))
    x[round(15 * fs)] = 50.0
    assert crest_factor(x, fs, "Wk") > 9


def test_mtvv_of_a_stationary_sine_is_the_rms():
    fs = 200.0
    x = _sine(4.0, fs, 30.0)
    rms = weighted_rms(x, fs, "Wk", edge="periodic")
    assert mtvv(x, fs, "Wk", edge="periodic") == pytest.approx(rms, rel=1e-6)
    # The exponential average ripples at 2f: about 1 % at 4 Hz, tau = 1 s.
    assert mtvv(
        x, fs, "Wk", method="exponential", edge="periodic"
    ) == pytest.approx(rms, rel=0.02)
    # From rest, the switch-on transient adds a little.
    assert mtvv(x, fs, "Wk") == pytest.approx(rms, rel=0.01)


def test_mtvv_of_a_burst_exceeds_the_rms():
    fs, a, f = 200.0, 1.0, 4.0
    x = np.zeros(round(60 * fs))
    start = round(30 * fs)
    x[start : start + round(2 * fs)] = _sine(f, fs, 2.0, a)
    burst_rms = abs(weighting_response(f, "Wk")) * a / math.sqrt(2)
    rms = weighted_rms(x, fs, "Wk")
    assert rms == pytest.approx(burst_rms * math.sqrt(2 / 60), rel=0.05)
    assert mtvv(x, fs, "Wk") == pytest.approx(burst_rms, rel=0.05)
    assert mtvv(x, fs, "Wk", method="exponential") > 3 * rms


def test_running_rms_linear_has_one_value_per_full_window():
    fs = 100.0
    x = _sine(2.0, fs, 5.0)
    assert running_rms(x, fs, "Wk", tau_s=1.0).shape == (401,)
    assert running_rms(x, fs, "Wk", method="exponential").shape == (500,)


# ------------------------------------------------------------- Annex C


@pytest.mark.parametrize(
    "a_v, reaction",
    [
        (0.0, "not uncomfortable"),
        (0.2, "not uncomfortable"),
        (0.315, "a little uncomfortable"),
        (0.55, "a little uncomfortable / fairly uncomfortable"),
        (0.7, "fairly uncomfortable"),
        (0.9, "fairly uncomfortable / uncomfortable"),
        (1.1, "uncomfortable"),
        (1.3, "uncomfortable / very uncomfortable"),
        (2.0, "very uncomfortable"),
        (2.2, "very uncomfortable / extremely uncomfortable"),
        (3.0, "extremely uncomfortable"),
    ],
)
def test_comfort_reaction(a_v, reaction):
    assert comfort_reaction(a_v) == reaction


# --------------------------------------------------------------- errors

GOOD = np.sin(np.linspace(0.0, 20.0, 400))


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: weighting_response(1.0, "Wb"), "unknown weighting"),
        (lambda: weighting_response(1.0, "wk"), "unknown weighting"),
        (lambda: weighting_response(np.inf, "Wk"), "finite"),
        (lambda: weighted_rms(GOOD, 100.0, "Wz"), "unknown weighting"),
        (lambda: weighted_rms(GOOD, 0.0, "Wk"), "fs"),
        (lambda: weighted_rms(GOOD, -100.0, "Wk"), "fs"),
        (lambda: weighted_rms(GOOD, np.nan, "Wk"), "fs"),
        (lambda: weighted_rms([], 100.0, "Wk"), "empty"),
        (lambda: weighted_rms([0.0, np.nan, 1.0], 100.0, "Wk"), "non-finite"),
        (lambda: vdv([0.0, 1.0, np.inf], 100.0, "Wd"), "non-finite"),
        (
            lambda: weighted_rms(np.ones((4, 4)), 100.0, "Wk"),
            "one-dimensional",
        ),
        (lambda: weighted_rms(["a", "b"], 100.0, "Wk"), "numbers"),
        (lambda: weighted_rms(GOOD, 100.0, "Wk", edge="reflect"), "edge"),
        (
            lambda: vibration_total_value(GOOD, GOOD, GOOD[:-1], 100.0),
            "same length",
        ),
        (
            lambda: vibration_total_value(GOOD, GOOD, GOOD, 100.0, kx=-1.0),
            "kx",
        ),
        (lambda: vibration_total_value(GOOD, [], GOOD, 100.0), "ay is empty"),
        (lambda: mtvv(GOOD, 100.0, "Wk", tau_s=0.0), "tau_s"),
        (lambda: mtvv(GOOD, 100.0, "Wk", tau_s=10.0), "shorter than"),
        (lambda: mtvv(GOOD, 100.0, "Wk", method="peak"), "method"),
        (lambda: crest_factor(np.full(100, 3.0), 100.0, "Wk"), "undefined"),
        (lambda: comfort_reaction(-0.1), "a_v"),
        (lambda: comfort_reaction(np.nan), "a_v"),
    ],
)
def test_bad_input_raises_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()
