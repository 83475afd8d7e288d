"""What a terrain says about the ride: the ISO 8608 class of each wheel
track, the track-to-track roll input, and the slope statistics.

Per wheel track (y = ±1.524 m, this machine's), sampled with
``height(x, y)`` every :data:`SAMPLE_DX_M` along x:

- the profile is **detrended** (its least-squares straight line removed:
  the field's grade is a slope, not roughness);
- its one-sided displacement **PSD** Gd(n) [m³] by Welch's method (Hann
  windows of :data:`WELCH_SEGMENT_M`, half overlapping);
- fitted over the **band** ``band`` [cycles/m] (default 0.05–1: ISO
  8608's off-road lower limit up to where a 0.2 m cross-track grid still
  carries 93 % of the isotropic field's power):
  - the **waviness** w and level by a least-squares line in log–log;
  - the **level at w = 2** (the standard's classification),
    Gd(n0) = Σ G(n) / Σ (n/n0)^-2 over the band's bins (a ratio of sums,
    free of the bias a fit in logarithms has with few Welch segments);
- the **class**: the ISO 8608 class whose range (geometric mean ×/÷ 2)
  holds that level.

The **roll input** is the left track minus the right: its RMS [mm] and
the angle it tilts the axle by [deg] (RMS and largest). **Slopes**: the
grade along the pass (the mean of the tracks' fitted lines, and the
largest local grade over 5 m) and the cross-slope (the fitted plane's
dz/dy over the pass's width) [%].
"""

from __future__ import annotations

import dataclasses

import numpy as np

from sprayer_drake.core.protocol import TRACK_HALF_M
from sprayer_drake.terrain.grid import GridTerrain
from sprayer_drake.terrain.iso8608 import (
    ISO8608_GD_N0,
    ISO8608_N0,
)

SAMPLE_DX_M = 0.1
WELCH_SEGMENT_M = 51.2
"""Welch segment length [m] (512 samples: 0.0195 cycles/m resolution)."""
ANALYSIS_BAND = (0.05, 1.0)
LOCAL_GRADE_M = 5.0
"""Base length of the local grade [m]."""


@dataclasses.dataclass
class TrackRoughness:
    """One wheel track's PSD and its ISO 8608 fit."""

    side: str
    y_m: float
    n: np.ndarray
    """Spatial frequencies [cycles/m]."""
    psd_m3: np.ndarray
    """One-sided displacement PSD [m³]."""
    band: tuple[float, float]
    gd_n0_m3: float
    """Level at n0 = 0.1 cycles/m for waviness 2 [m³]."""
    iso_class: str
    fitted_gd_n0_m3: float
    fitted_waviness: float
    rms_mm: float
    """RMS of the detrended profile [mm]."""


@dataclasses.dataclass
class TerrainRoughness:
    x_range_m: tuple[float, float]
    tracks: list[TrackRoughness]
    roll_input_rms_mm: float
    roll_angle_rms_deg: float
    roll_angle_max_deg: float
    grade_pct: float
    grade_local_max_pct: float
    cross_slope_pct: float
    cross_slope_max_pct: float

    def summary(self) -> dict:
        """Numbers only (for JSON and the command line)."""
        return {
            "x_range_m": list(self.x_range_m),
            "tracks": {
                t.side: {
                    "y_m": t.y_m,
                    "iso8608_class": t.iso_class,
                    "gd_n0_m3": t.gd_n0_m3,
                    "fitted_gd_n0_m3": t.fitted_gd_n0_m3,
                    "fitted_waviness": t.fitted_waviness,
                    "band_cycles_per_m": list(t.band),
                    "rms_mm": t.rms_mm,
                }
                for t in self.tracks
            },
            "roll_input_rms_mm": self.roll_input_rms_mm,
            "roll_angle_rms_deg": self.roll_angle_rms_deg,
            "roll_angle_max_deg": self.roll_angle_max_deg,
            "grade_pct": self.grade_pct,
            "grade_local_max_pct": self.grade_local_max_pct,
            "cross_slope_pct": self.cross_slope_pct,
            "cross_slope_max_pct": self.cross_slope_max_pct,
        }


def iso_class_of(gd_n0_m3: float) -> str:
    """The ISO 8608 class whose range holds ``gd_n0_m3`` (A below 32e-6,
    H above 131072e-6 m³)."""
    for road_class, mean in ISO8608_GD_N0.items():
        if gd_n0_m3 < 2.0 * mean:
            return road_class
    return "H"


def detrended(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    return z - np.polyval(np.polyfit(x, z, 1), x)


def track_psd(z: np.ndarray, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Welch one-sided PSD [m³] of a detrended profile sampled every
    ``dx`` [m]; frequencies [cycles/m]."""
    from scipy.signal import welch

    segment = min(len(z), int(round(WELCH_SEGMENT_M / dx)))
    return welch(z, fs=1.0 / dx, nperseg=segment, detrend=False)


def fit_iso8608(n, psd, band=ANALYSIS_BAND):
    """(Gd(n0) at waviness 2, fitted Gd(n0), fitted waviness) over
    ``band``; ValueError if it holds fewer than 3 bins."""
    inside = (n >= band[0]) & (n <= band[1]) & (psd > 0)
    if inside.sum() < 3:
        raise ValueError(
            f"the band {band[0]:g}-{band[1]:g} cycles/m holds "
            f"{int(inside.sum())} frequency bins: the profile is too short"
        )
    shape = (n[inside] / ISO8608_N0) ** -2.0
    level = float(psd[inside].sum() / shape.sum())
    slope, intercept = np.polyfit(
        np.log(n[inside] / ISO8608_N0), np.log(psd[inside]), 1
    )
    return level, float(np.exp(intercept)), float(-slope)


def analyse_terrain(
    terrain: GridTerrain,
    x_range: tuple[float, float] | None = None,
    band: tuple[float, float] = ANALYSIS_BAND,
    track_half_m: float = TRACK_HALF_M,
) -> TerrainRoughness:
    """The roughness of ``terrain`` between ``x_range`` [m] (default: its
    whole length from x = 0, or from its start if that is later)."""
    e = terrain.extent
    x0, x1 = x_range or (max(e.x_min, 0.0), e.x_max)
    x = np.arange(x0, x1 + 1e-9, SAMPLE_DX_M)
    if len(x) < 64:
        raise ValueError(
            f"x {x0:g}..{x1:g} m is too short to analyse (at least 6.4 m)"
        )
    band = (band[0], min(band[1], 0.5 / SAMPLE_DX_M))
    tracks = []
    profiles = {}
    for side, y in (("left", track_half_m), ("right", -track_half_m)):
        z = terrain.height(x, np.full_like(x, y))
        profiles[side] = z
        flat = detrended(x, z)
        n, psd = track_psd(flat, SAMPLE_DX_M)
        level, fitted, waviness = fit_iso8608(n, psd, band)
        tracks.append(
            TrackRoughness(
                side,
                y,
                n,
                psd,
                band,
                level,
                iso_class_of(level),
                fitted,
                waviness,
                float(np.sqrt(np.mean(flat**2)) * 1e3),
            )
        )
    roll = profiles["left"] - profiles["right"]
    angle = np.degrees(np.arctan2(roll, 2 * track_half_m))
    mean_track = 0.5 * (profiles["left"] + profiles["right"])
    grade = np.polyfit(x, mean_track, 1)[0]
    step = max(1, int(round(LOCAL_GRADE_M / SAMPLE_DX_M)))
    local = (mean_track[step:] - mean_track[:-step]) / (x[step:] - x[:-step])
    ys = np.linspace(e.y_min, e.y_max, 41)
    X, Y = np.meshgrid(x[::10], ys, indexing="ij")
    Z = terrain.height(X, Y)
    # the cross-slope: dz/dy of the plane fitted to each cross-section
    cross = np.polyfit(ys, Z.T, 1)[0]
    return TerrainRoughness(
        (float(x0), float(x1)),
        tracks,
        float(np.sqrt(np.mean(roll**2)) * 1e3),
        float(np.sqrt(np.mean(angle**2))),
        float(np.abs(angle).max()),
        float(grade * 100),
        float(np.abs(local).max() * 100) if len(local) else 0.0,
        float(np.mean(cross) * 100),
        float(np.abs(cross).max() * 100),
    )


def roughness_figure(result: TerrainRoughness, title: str):
    """Each track's PSD over the ISO 8608 class boundaries (waviness 2,
    grey; each class's letter on its geometric mean)."""
    from sprayer_drake.core.figure import new_figure

    fig = new_figure(8, 5.5, layout="constrained")
    ax = fig.subplots()
    n = np.logspace(np.log10(0.01), np.log10(5.0), 50)
    for road_class, mean in ISO8608_GD_N0.items():
        upper = 2.0 * mean * (n / ISO8608_N0) ** -2.0
        ax.loglog(n, upper, color="0.6", lw=0.8)
        ax.text(
            n[3],
            mean * (n[3] / ISO8608_N0) ** -2.0,
            road_class,
            color="0.4",
            fontsize=9,
            va="center",
        )
    for track in result.tracks:
        keep = track.n > 0
        ax.loglog(
            track.n[keep],
            track.psd_m3[keep],
            lw=1.0,
            label=f"{track.side} track (y = {track.y_m:+.3f} m): class "
            f"{track.iso_class}, Gd(n0) = {track.gd_n0_m3 * 1e6:.0f}e-6 m³, "
            f"fitted w = {track.fitted_waviness:.2f}",
        )
    lo, hi = result.tracks[0].band
    ax.axvspan(lo, hi, color="C2", alpha=0.07, lw=0, label="fitted band")
    # the class lines' span: below it lies only the grid's cut-off
    ax.set_ylim(0.5 * ISO8608_GD_N0["A"] * (n[-1] / ISO8608_N0) ** -2.0, 10.0)
    ax.set_xlim(n[0], n[-1])
    ax.set_xlabel("spatial frequency n [cycles/m]")
    ax.set_ylabel("displacement PSD Gd(n) [m³]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.2)
    ax.legend(fontsize=8, loc="lower left")
    return fig
