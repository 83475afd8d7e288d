"""Where in frequency a comfort value's energy lies: the share of its mean
square in each of the bands that separate a vehicle's ride modes.

==========  ==========================================================
band [Hz]   what lives there on this machine
==========  ==========================================================
0-0.5       the terraces and the long waves (the ISO weightings cut it)
0.5-2       the sprung mass on its air springs, the chassis rocking on
            the optimization legs
2-8         wheel hop, a wheel and its ballast on the tire (about 2.3 Hz
            for a free-floating cylinder), pitch and roll on stiff legs
8-20        the boom's structural modes, the tires' own rings
20-80       contact chatter, the numerical edge of a 2 ms step
==========  ==========================================================

A share is the periodogram of the zero-mean signal summed over the band,
over its whole sum (Parseval: over the mean square); a signal sampled at
500 Hz also has a share above 80 Hz, so the five need not sum to 100.
Several axes are pooled as a comfort value pools them (the paper's
equation 1 and ISO 2631-1's a_v both sum the axes' mean squares).
"""

import numpy as np

BANDS_HZ = ((0.0, 0.5), (0.5, 2.0), (2.0, 8.0), (8.0, 20.0), (20.0, 80.0))


def band_label(lo: float, hi: float) -> str:
    """``0p5_2`` for 0.5-2 Hz: a metric name's band part."""
    return f"{lo:g}_{hi:g}".replace(".", "p")


def band_shares_pct(signals, fs_hz: float) -> dict[str, float]:
    """The share of the pooled mean square of ``signals`` (a list of 1-D
    arrays of one length, sampled at ``fs_hz``) in each of
    :data:`BANDS_HZ` [%], by :func:`band_label`; {} for a signal with no
    energy or fewer than two samples."""
    arrays = [np.asarray(s, dtype=float) for s in signals]
    if not arrays or arrays[0].size < 2:
        return {}
    n = arrays[0].size
    f = np.fft.rfftfreq(n, d=1.0 / fs_hz)
    power = np.zeros(f.size)
    for x in arrays:
        spectrum = np.abs(np.fft.rfft(x - x.mean())) ** 2
        # one-sided: every bin but DC and (for an even n) Nyquist twice
        spectrum[1 : (n + 1) // 2] *= 2.0
        power += spectrum
    total = float(power.sum())
    if total <= 0.0:
        return {}
    return {
        band_label(lo, hi): float(
            100.0 * power[(f >= lo) & (f < hi)].sum() / total
        )
        for lo, hi in BANDS_HZ
    }
