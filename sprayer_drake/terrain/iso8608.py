"""ISO 8608 random fields: 2-D, isotropic, by harmonic superposition."""

import numpy as np

from sprayer_drake.core.errors import InputError
from sprayer_drake.terrain.grid import (
    FIELD_WIDTH_M,
    GRID_SPACING_M,
    GridTerrain,
)

ISO8608_N0 = 0.1
"""Reference spatial frequency [cycles/m]."""
ISO8608_WAVINESS = 2.0
ISO8608_GD_N0 = {c: 16e-6 * 4**i for i, c in enumerate("ABCDEFGH")}
"""Gd(n0) [m^3]: the geometric mean of each class (A 16e-6 ... H 262144e-6)."""
ISO8608_BAND = (0.05, 2.83)
"""Radial spatial-frequency band [cycles/m] (off-road lower limit 0.05)."""
ISO8608_LENGTH_M = 200.0
ISO8608_X0_M = -20.0


def iso8608_expected_track_psd(
    n, gd_n0: float, band=ISO8608_BAND, ky_max: float = np.inf
):
    """One-sided along-track PSD [m^3] of the isotropic band-limited field.

    The 2-D spectrum S(k) = Gd(n0)*n0^2 / (4 k^3) for k in the band makes
    every straight track's PSD Gd(n0)*(n/n0)^-2 (waviness 2), except for the
    cut-off of the cross-track wavenumbers at
    ky_lim = min(sqrt(k_max^2 - n^2), ky_max) (``ky_max``: the grid's
    cross-track Nyquist), which keeps the fraction ky_lim / sqrt(n^2 +
    ky_lim^2): 98.9 % at 0.4 cycles/m, 93.0 % at 1 cycle/m for the 0.2 m
    cross-track grid."""
    n = np.asarray(n, dtype=float)
    iso = gd_n0 * (n / ISO8608_N0) ** (-ISO8608_WAVINESS)
    ky_lim = np.minimum(np.sqrt(np.clip(band[1] ** 2 - n**2, 0, None)), ky_max)
    return np.where(n < band[1], iso * ky_lim / np.hypot(n, ky_lim), 0.0)


def iso8608(
    road_class: str,
    seed: int = 0,
    *,
    length_m: float = ISO8608_LENGTH_M,
    width_m: float = FIELD_WIDTH_M,
    spacing_m: tuple[float, float] = GRID_SPACING_M,
    x0_m: float = ISO8608_X0_M,
) -> GridTerrain:
    """A 2-D ISO 8608 field by harmonic superposition.

    h(x, y) = sum_k A_k cos(2 pi (kx x + ky y) + phi_k) over the half-plane
    of wavenumbers of the periodic grid (kx = i/L, ky = j/W), with
    A_k = 2 sqrt(S(k) dkx dky) and phases phi_k uniform on [0, 2 pi) from
    ``seed``; evaluated exactly at the grid nodes by an inverse FFT. The
    field is isotropic, so the left and right wheel tracks are correlated as
    on a real field (coherence falling with frequency), and its variance over
    the grid is exactly sum A_k^2 / 2.
    """
    if road_class not in ISO8608_GD_N0:
        raise ValueError(
            f"ISO 8608 class must be one of A-H, got '{road_class}'"
        )
    gd_n0 = ISO8608_GD_N0[road_class]
    hx, hy = spacing_m
    nx = int(round(length_m / hx))
    ny = int(round(width_m / hy))
    kx = np.fft.fftfreq(nx, hx)
    ky = np.fft.fftfreq(ny, hy)
    KX, KY = np.meshgrid(kx, ky, indexing="ij")
    k = np.hypot(KX, KY)
    half_plane = (KX > 0) | ((KX == 0) & (KY > 0))
    # leave out the Nyquist bins, whose cosines cannot carry a phase
    inside = (np.abs(KX) < 0.5 / hx) & (np.abs(KY) < 0.5 / hy)
    in_band = (
        (k >= ISO8608_BAND[0]) & (k <= ISO8608_BAND[1]) & half_plane & inside
    )
    dk = (1.0 / (nx * hx)) * (1.0 / (ny * hy))
    amplitude = np.zeros_like(k)
    amplitude[in_band] = 2.0 * np.sqrt(
        gd_n0 * ISO8608_N0**2 / (4.0 * k[in_band] ** 3) * dk
    )
    rng = np.random.default_rng(seed)
    phases = rng.uniform(0.0, 2.0 * np.pi, size=k.shape)
    spectrum = amplitude * np.exp(1j * phases)
    z = np.real(np.fft.ifft2(spectrum)) * (nx * ny)
    xs = x0_m + hx * np.arange(nx)
    ys = -0.5 * width_m + hy * np.arange(ny)
    terrain = GridTerrain(
        f"iso8608:{road_class}:seed={seed}",
        xs,
        ys,
        z,
        description=f"ISO 8608 class {road_class} (Gd(n0) = "
        f"{gd_n0 * 1e6:g}e-6 m^3, geometric mean), waviness 2, "
        f"band {ISO8608_BAND[0]}-{ISO8608_BAND[1]} cycles/m, "
        f"seed {seed}",
    )
    terrain.harmonic_amplitudes_m = amplitude[in_band]
    terrain.cross_track_nyquist = 0.5 / hy
    return terrain


def parse_iso8608_spec(spec: str) -> tuple[str, int]:
    """``iso8608:D:seed=3`` -> ("D", 3); InputError on anything else."""

    def fail(message):
        raise InputError(message, source=spec, field="terrain")

    parts = spec.split(":")
    if len(parts) < 2 or not parts[1]:
        fail("ISO 8608 spec needs a class: iso8608:<A-H>[:seed=N]")
    road_class = parts[1].upper()
    if road_class not in ISO8608_GD_N0:
        fail(f"ISO 8608 class must be one of A-H, got '{parts[1]}'")
    seed = 0
    for option in parts[2:]:
        key, _, value = option.partition("=")
        if key != "seed":
            fail(f"unknown ISO 8608 option '{option}' (only seed=N)")
        try:
            seed = int(value)
        except ValueError:
            fail(f"seed must be an integer, got '{value}'")
        if seed < 0:
            fail(f"seed must be >= 0, got {seed}")
    return road_class, seed
