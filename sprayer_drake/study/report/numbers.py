"""Numbers and words of the report: formatting, relative changes, and
what the paper's values and ours say beside each other."""

from __future__ import annotations

import math

from sprayer_drake.analysis.comfort import comfort_reaction as _reaction
from sprayer_drake.analysis.comfort_bands import BANDS_HZ, band_label
from sprayer_drake.analysis.load_readings import LOAD_READINGS
from sprayer_drake.core.document import fmt

METRIC_LABELS = {
    "max_tire_load_N": "Maximum vertical tire load [N]",
    "max_tire_dynamic_load_N": "Maximum vertical tire dynamic load "
    "(above static) [N]",
    "max_tire_load_all_N": "Maximum vertical tire load, optimization "
    "tires too [N]",
    "max_tire_dynamic_load_all_N": "Maximum vertical tire dynamic load "
    "(above static), optimization tires too [N]",
    "rms_accel_comfort_m_s2": "RMS acceleration comfort, eq. 1 [m/s²]",
    "rms_accel_comfort_kinematic_m_s2": "RMS acceleration comfort, eq. 1 "
    "on the kinematic acceleration [m/s²]",
    "boom_height_std_mm": "Boom height std, right outer sensor [mm]",
    "boom_height_std_L_outer_mm": "Boom height std, left outer sensor [mm]",
    "stroke_in_range_pct_101_6": "Stroke within ±101.6 mm [%]",
    "stroke_in_range_pct_152_4": "Stroke within ±152.4 mm [%]",
    "iso2631_av_m_s2": "ISO 2631-1 vibration total value a_v [m/s²]",
    "iso2631_av_kinematic_m_s2": "ISO 2631-1 a_v on the kinematic "
    "acceleration [m/s²]",
    "boom_height_rmsd_mm": "Boom height RMS deviation from target, right "
    "outer [mm]",
    "boom_f10_pct": "Boom height within ±10 cm of target, right outer [%]",
    "boom_f25_pct": "Boom height within ±25 cm of target, right outer [%]",
    "boom_min_clearance_mm": "Minimum boom height, right outer [mm]",
    "boom_strike_count": "Ground strikes, right outer [-]",
    "boom_strike_time_s": "Time on the ground, right outer [s]",
    "boom_contact_force_max_N": "Peak boom contact force, right outer [N]",
    "boom_breakaway_angle_max_R_deg": "Peak breakaway angle, right [deg]",
    "corner_height_rms_mm": "Corner height RMS from 1614 mm [mm]",
    "roll_peak_deg": "Peak chassis roll [deg]",
    "opt_tire_liftoff_fraction": "Share of the window with an optimization "
    "tire lifted off [-]",
    "opt_tire_liftoff_longest_s": "Longest optimization tire lift-off [s]",
}


def _companion_labels() -> dict[str, str]:
    """Labels of the readings' companions: a load reading's peak tire,
    instant and event, a comfort value's band shares."""
    out = {}
    for r in LOAD_READINGS:
        what = METRIC_LABELS[r.metric].removesuffix(" [N]")
        out[f"{r.stem}_tire"] = f"Tire of the peak: {what} [-]"
        out[f"{r.stem}_time_s"] = f"Time of the peak: {what} [s]"
        out[f"{r.stem}_event"] = f"Event of the peak: {what} [-]"
    comfort = {
        "rms_accel_comfort": "eq. 1",
        "rms_accel_comfort_kinematic": "eq. 1 (kinematic)",
        "iso2631_av": "ISO a_v",
    }
    for stem, what in comfort.items():
        for lo, hi in BANDS_HZ:
            out[f"{stem}_band_{band_label(lo, hi)}_hz_pct"] = (
                f"Share of comfort {what} in {lo:g}–{hi:g} Hz [%]"
            )
    return out


METRIC_LABELS.update(_companion_labels())
CLOSE_PCT = 10.0
"""A value within this many percent of the paper's 'agrees'."""


def pct(value: float | None) -> str:
    return "—" if value is None else f"{value:+.1f} %"


def rel_change(a: float | None, b: float | None) -> float | None:
    """(b - a) / |a| in percent; None if undefined."""
    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
        return None
    if a == 0:
        return None
    return 100.0 * (b - a) / abs(a)


def sign(x: float) -> int:
    return (x > 0) - (x < 0)


def agreement(ours: float, paper: float) -> str:
    dev = rel_change(paper, ours)
    if dev is None:
        return f"ours {fmt(ours)} vs the paper's {fmt(paper)}"
    if abs(dev) <= CLOSE_PCT:
        return (
            f"ours {fmt(ours)} vs the paper's {fmt(paper)}: agrees "
            f"within {CLOSE_PCT:g} % ({dev:+.1f} %)"
        )
    if ours > 0 and paper > 0 and (ours / paper >= 2 or paper / ours >= 2):
        ratio = ours / paper
        word = (
            f"ours is {ratio:.1f} times the paper's"
            if ratio >= 1
            else f"the paper's is {1 / ratio:.1f} times ours"
        )
        return f"ours {fmt(ours)} vs the paper's {fmt(paper)}: {word}"
    return (
        f"ours {fmt(ours)} vs the paper's {fmt(paper)}: differs by "
        f"{dev:+.1f} %"
    )


def label(metric: str) -> str:
    return METRIC_LABELS.get(metric, metric)


def comfort_reaction(a: float | None) -> str:
    """ISO 2631-1 Annex C's reading of ``a`` [m/s^2]; an em dash for none."""
    if a is None or not math.isfinite(a) or a < 0:
        return "—"
    return _reaction(a)
