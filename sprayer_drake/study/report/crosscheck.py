"""The trajectory-optimisation cross-check in a study report.

For each ``crosscheck`` entry of a study (see
:class:`sprayer_drake.study.comparisons.CrossCheck`) it compares, per
corner, the cylinder force and the stroke of

- (a) the paper's prismatic method (an ``optimized`` run; its cylinder force
  is the force the optimization joint carries),
- (b) the trajectory optimisation (the plan saved with the replay run,
  ``runs/<id>/trajopt_plan.parquet``),
- (c) the plan's replay in the full model (the ``trajopt_replay`` run),

by correlation and RMS difference over the metrics window, and again after
a zero-phase low-pass of both signals (:data:`LOW_PASS_HZ`), with the share
of each signal's variance above :data:`HIGH_BAND_HZ`: the evidence of where
two answers differ. It reports how well each holds the corners at 1614 mm,
what each limit of the constrained plans costs in terrain following, the
comfort against boom stability of every run, and the solve times.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.signal import butter, filtfilt, welch

from sprayer_drake.analysis import figures as F
from sprayer_drake.analysis.metrics import corner_height_rms_mm, rms
from sprayer_drake.core.document import FigureEntry, fmt
from sprayer_drake.core.figure import png_bytes
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.results.store import PLAN_FILE

LOW_PASS_HZ = 5.0
"""Low-pass corner of the second comparison [Hz]: above the sprung and
wheel-hop modes' content that a cylinder must supply (<= 2 Hz sprung,
7.3 Hz wheel hop), below the prismatic joint's rattle."""
HIGH_BAND_HZ = 2.0
"""Variance above this share is 'high-frequency' in the evidence [Hz]."""
SERIES = (
    ("cylinder_force", "_N", "cylinder force", "N"),
    ("stroke", "_mm", "stroke", "mm"),
)


def read_plan(folder: Path) -> pd.DataFrame | None:
    path = Path(folder) / PLAN_FILE
    return pd.read_parquet(path) if path.is_file() else None


def on_grid(t: np.ndarray, frame: pd.DataFrame, column: str) -> np.ndarray:
    """``frame[column]`` interpolated onto times ``t``."""
    return np.interp(t, frame["time_s"].to_numpy(), frame[column].to_numpy())


def low_pass(
    x: np.ndarray, fs_hz: float, cutoff_hz: float = LOW_PASS_HZ
) -> np.ndarray:
    """Zero-phase second-order Butterworth low-pass."""
    b, a = butter(2, cutoff_hz / (0.5 * fs_hz))
    return filtfilt(b, a, x)


def high_band_share(
    x: np.ndarray, fs_hz: float, above_hz: float = HIGH_BAND_HZ
) -> tuple[float, float]:
    """(share of the variance above ``above_hz``, frequency of the largest
    spectral peak above it [Hz]) of ``x`` (Welch)."""
    f, p = welch(
        x - np.mean(x), fs=fs_hz, nperseg=min(len(x), max(256, int(8 * fs_hz)))
    )
    total = np.trapezoid(p, f)
    high = f > above_hz
    if total <= 0 or not high.any():
        return 0.0, float("nan")
    return (
        float(np.trapezoid(p[high], f[high]) / total),
        float(f[high][np.argmax(p[high])]),
    )


def correlation(x: np.ndarray, y: np.ndarray) -> float:
    if np.std(x) == 0 or np.std(y) == 0:
        return float("nan")
    return float(np.corrcoef(x, y)[0, 1])


@dataclass
class Pair:
    """One comparison of two signals on a common time grid."""

    r: float
    rms_difference: float
    r_low_pass: float
    rms_difference_low_pass: float


def compare(x: np.ndarray, y: np.ndarray, fs_hz: float) -> Pair:
    xl, yl = low_pass(x, fs_hz), low_pass(y, fs_hz)
    return Pair(
        correlation(x, y), rms(x - y), correlation(xl, yl), rms(xl - yl)
    )


def window(frame: pd.DataFrame, start_s: float) -> pd.DataFrame:
    return frame[frame["time_s"] >= start_s]


def corner_rms_mm(frame: pd.DataFrame | None, start_s: float) -> float | None:
    """RMS over the corners of (corner height - 1614 mm) from start_s; None
    without a frame."""
    return None if frame is None else corner_height_rms_mm(frame, start_s)


def series_table(
    a: pd.DataFrame, b: pd.DataFrame, c: pd.DataFrame, start_s: float
) -> dict:
    """{(quantity, corner): {"ab": Pair, "ac": Pair, "bc": Pair,
    "high_a": (share, f), "high_b": ...}} on (a)'s samples from start_s."""
    wa = window(a, start_s)
    t = wa["time_s"].to_numpy()
    fs = 1.0 / float(np.median(np.diff(t)))
    out = {}
    for stem, unit, _, _ in SERIES:
        for corner in CORNERS:
            column = f"{stem}_{corner}{unit}"
            xa = wa[column].to_numpy()
            xb = on_grid(t, b, column)
            xc = on_grid(t, c, column)
            out[(stem, corner)] = {
                "ab": compare(xa, xb, fs),
                "ac": compare(xa, xc, fs),
                "bc": compare(xb, xc, fs),
                "high_a": high_band_share(xa, fs),
                "high_b": high_band_share(xb, fs),
                "high_c": high_band_share(xc, fs),
            }
    return out


def _trajopt_info(run) -> dict:
    return (run.info or {}).get("trajopt") or {}


def _limits_text(info: dict) -> str:
    limits = {
        k: v
        for k, v in (info.get("limits") or {}).items()
        if k != "tire_contact"
    }
    if not limits:
        return "none (tires keep contact)"
    parts = []
    for name, value in limits.items():
        if name == "stroke_m":
            parts.append(f"stroke ±{1e3 * value:g} mm")
        elif name == "stroke_rate_m_s":
            parts.append(f"stroke rate ±{value:g} m/s")
        elif name == "force_max_N":
            parts.append(f"force ≤ {value / 1e3:g} kN")
        elif name == "force_min_N":
            parts.append(f"force ≥ {value / 1e3:g} kN")
        elif name == "pushes_only":
            parts.append("pushes only")
    return ", ".join(parts)


def write_section(
    doc, study: dict, by_id: dict, discussion: list[str]
) -> list:
    """Add the cross-check section(s) to ``doc``; return the figures."""

    entries = []
    checks = study.get("crosscheck") or []
    if not checks:
        return entries
    doc.h(2, "Trajectory-optimisation cross-check")
    doc.p(
        "(a) the paper's prismatic method (optimization subsystem, its "
        "cylinder force is the force the 1e8 N/m optimization joint "
        "carries); (b) the ideal cylinder forces from the trajectory "
        "optimisation of the reduced ride model (Drake MathematicalProgram,"
        " docs/trajopt.md); (c) those forces replayed as active cylinders "
        "in the full hydroelastic model, with a light stroke feedback. "
        f"Correlations r and RMS differences over the metrics window; the "
        f"'< {LOW_PASS_HZ:g} Hz' columns compare both signals after the "
        f"same zero-phase {LOW_PASS_HZ:g} Hz low-pass; 'var > "
        f"{HIGH_BAND_HZ:g} Hz' is the share of each signal's variance "
        f"above {HIGH_BAND_HZ:g} Hz."
    )
    for check in checks:
        a, c = by_id.get(check["prismatic"]), by_id.get(check["replay"])
        if a is None or c is None or a.log() is None or c.log() is None:
            doc.p(
                f"{check['prismatic']} / {check['replay']}: not both "
                "finished; no comparison."
            )
            continue
        b = read_plan(c.folder)
        if b is None:
            doc.p(f"{c.id}: no {PLAN_FILE}; no comparison.")
            continue
        start = max(a.start_s, c.start_s)
        terrain = a.terrain
        doc.h(3, f"{terrain}: {a.id} (a), the plan of {c.id} (b), {c.id} (c)")
        table = series_table(a.log(), b, c.log(), start)
        for stem, _, label, u in SERIES:
            rows = []
            for corner in CORNERS:
                row = table[(stem, corner)]
                ab, ac, bc = row["ab"], row["ac"], row["bc"]
                rows.append(
                    [
                        corner,
                        fmt(ab.r),
                        fmt(ab.r_low_pass),
                        fmt(ab.rms_difference),
                        fmt(ac.r),
                        fmt(bc.r),
                        fmt(bc.rms_difference),
                        f"{100 * row['high_a'][0]:.0f} %",
                        f"{100 * row['high_b'][0]:.0f} %",
                    ]
                )
            doc.p(f"{label.capitalize()} per corner:")
            doc.table(
                [
                    "corner",
                    "r(a,b)",
                    f"r(a,b) < {LOW_PASS_HZ:g} Hz",
                    f"RMS(a−b) [{u}]",
                    "r(a,c)",
                    "r(b,c)",
                    f"RMS(b−c) [{u}]",
                    f"(a) var > {HIGH_BAND_HZ:g} Hz",
                    f"(b) var > {HIGH_BAND_HZ:g} Hz",
                ],
                rows,
            )
        discussion.extend(_explain_forces(table, a, b, c, start, terrain))

        info = _trajopt_info(c)
        rms_a, rms_b, rms_c = (
            corner_rms_mm(a.log(), start),
            corner_rms_mm(b, start),
            corner_rms_mm(c.log(), start),
        )
        doc.p(
            f"Corner height error RMS (all corners, against 1614 mm): "
            f"(a) {fmt(rms_a)} mm, (b) plan {fmt(rms_b)} mm, (c) replay "
            f"{fmt(rms_c)} mm. Plan: {fmt(info.get('n_variables'))} "
            f"variables at a {1e3 * info.get('knot_period_s', 0):g} ms "
            f"knot spacing, built in {fmt(info.get('build_s'))} s, solved "
            f"by {info.get('solver', '?')} in {fmt(info.get('solve_s'))} s."
            + _feedback_text(c.log(), start)
        )
        discussion.append(
            f"{terrain}: the replay holds the corners at {fmt(rms_c)} mm RMS "
            f"from 1614 mm (plan {fmt(rms_b)} mm, prismatic method "
            f"{fmt(rms_a)} mm)"
            + (
                "; the plan's own error is the terrain's twist, which a "
                "rigid chassis on four corners cannot follow"
                if rms_b is not None and rms_b > 1.0
                else ""
            )
            + "."
        )

        limited = [
            by_id[i]
            for i in check.get("limited") or []
            if i in by_id and by_id[i].status == "ok"
        ]
        if limited:
            rows = []
            for run in [c] + limited:
                plan = read_plan(run.folder)
                p_rms = corner_rms_mm(plan, start)
                r_rms = corner_rms_mm(run.log(), start)
                rows.append(
                    [
                        run.id,
                        _limits_text(_trajopt_info(run)),
                        fmt(p_rms),
                        fmt(
                            None
                            if p_rms is None or rms_b is None
                            else p_rms - rms_b
                        ),
                        fmt(r_rms),
                        fmt(run.metric("rms_accel_comfort_m_s2")),
                        fmt(run.metric("boom_height_std_mm")),
                        fmt(_max_abs(run.log(), "stroke", "_mm", start)),
                        fmt(
                            _max_abs(run.log(), "cylinder_force", "_N", start)
                        ),
                    ]
                )
            doc.p("What each limit costs (constrained plans, each replayed):")
            doc.table(
                [
                    "run",
                    "limits",
                    "plan corner RMS [mm]",
                    "cost: + RMS vs (b) [mm]",
                    "replay corner RMS [mm]",
                    "comfort eq. 1 [m/s²]",
                    "boom SD R_outer [mm]",
                    "max |stroke| [mm]",
                    "max |force| [N]",
                ],
                rows,
            )

        runs = [
            by_id[i]
            for i in [check.get("baseline"), a.id, c.id]
            + list(check.get("limited") or [])
            if i in by_id
        ]
        doc.p("Comfort against boom stability (with the metrics window):")
        doc.table(
            [
                "run",
                "suspension",
                "comfort eq. 1 [m/s²]",
                "ISO 2631 a_v [m/s²]",
                "boom SD R_outer [mm]",
                "roll RMS [°]",
                "max tire load [N]",
            ],
            [
                [
                    r.id,
                    r.suspension,
                    fmt(r.metric("rms_accel_comfort_m_s2")),
                    fmt(r.metric("iso2631_av_m_s2")),
                    fmt(r.metric("boom_height_std_mm")),
                    fmt(r.metric("roll_rms_deg")),
                    fmt(r.metric("max_tire_load_N")),
                ]
                for r in runs
            ],
        )

        logs = {f"(a) {a.id}": a.log(), "(b) plan": b, f"(c) {c.id}": c.log()}
        key = f"crosscheck_{terrain}"
        for kind, fig, caption in (
            (
                "force",
                F.cylinder_force_figure(
                    logs, title=f"Cylinder force on {terrain}: (a), (b), (c)"
                ),
                f"Cylinder force per corner on {terrain}: prismatic "
                "method, trajectory optimisation, replay.",
            ),
            (
                "stroke",
                F.stroke_corner_figure(
                    logs, title=f"Stroke on {terrain}: (a), (b), (c)"
                ),
                f"Stroke per corner on {terrain}.",
            ),
            (
                "corner_height",
                F.corner_height_error_figure(
                    logs, title=f"Corner height error on {terrain}"
                ),
                f"Chassis corner height above the ground beneath it, "
                f"minus 1614 mm, on {terrain}.",
            ),
        ):
            if fig is None:
                continue
            entry = FigureEntry(f"{kind}__{key}.png", caption, png_bytes(fig))
            entries.append(entry)
            doc.figure(entry)
    return entries


def _max_abs(log, stem, unit, start_s):
    if log is None:
        return None
    w = window(log, start_s)
    return float(max(w[f"{stem}_{c}{unit}"].abs().max() for c in CORNERS))


def _feedback_text(log: pd.DataFrame, start_s: float) -> str:
    w = window(log, start_s)
    if "cylinder_feedback_force_FL_N" not in w:
        return ""
    fb = np.concatenate([w[f"cylinder_feedback_force_{c}_N"] for c in CORNERS])
    ff = np.concatenate(
        [
            w[f"cylinder_feedforward_force_{c}_N"]
            - w[f"cylinder_feedforward_force_{c}_N"].mean()
            for c in CORNERS
        ]
    )
    return (
        f" In the replay the stroke feedback supplies "
        f"{rms(fb):.0f} N RMS against the plan's "
        f"{rms(ff):.0f} N RMS force variation."
    )


def _explain_forces(table, a, b, c, start_s, terrain) -> list[str]:
    """Evidence where (a) and (b) forces disagree (r < 0.9)."""
    out = []
    rs = [table[("cylinder_force", k)]["ab"] for k in CORNERS]
    low = [p.r for p in rs]
    if all(r >= 0.9 for r in low):
        out.append(
            f"{terrain}: (a) and (b) cylinder forces correlate with "
            f"r = {min(low):.2f}-{max(low):.2f} per corner."
        )
        return out
    filt = [p.r_low_pass for p in rs]
    high_a = [table[("cylinder_force", k)]["high_a"] for k in CORNERS]
    share = ", ".join(f"{100 * h[0]:.0f} %" for h in high_a)
    peaks = ", ".join(f"{h[1]:.1f}" for h in high_a)
    text = (
        f"{terrain}: (a) and (b) cylinder forces correlate with r = "
        f"{min(low):.2f}-{max(low):.2f} only. Of (a)'s force variance, "
        f"{share} (FL, FR, RL, RR) lies above {HIGH_BAND_HZ:g} Hz "
        f"(largest peaks at {peaks} Hz), against "
        + ", ".join(
            f"{100 * table[('cylinder_force', k)]['high_b'][0]:.0f} %"
            for k in CORNERS
        )
        + " of (b)'s"
    )
    if all(r >= 0.9 for r in filt):
        text += (
            f"; below {LOW_PASS_HZ:g} Hz they agree (r = "
            f"{min(filt):.2f}-{max(filt):.2f}). So (a) is the one that "
            "is wrong above a few hertz: the 1e8 N/m optimization joint "
            "on the stiff optimization tire rattles on the terrain mesh,"
            " a force no cylinder supplies and no ride mode needs; the "
            "ideal force is the smooth part both methods share."
        )
    else:
        lift = a.metric("opt_tire_liftoff_s")
        rms_b = corner_rms_mm(b, start_s)
        text += (
            f"; after a {LOW_PASS_HZ:g} Hz low-pass r = "
            f"{min(filt):.2f}-{max(filt):.2f}, so they differ in "
            "substance, not only in rattle. The terrain twists under the"
            " four corners: the plan, which keeps a rigid chassis and "
            "every tire on the ground, cannot hold them (its own "
            f"corner error is {rms_b:.1f} mm RMS), while (a) holds them"
            " by loading some optimization joints far beyond the "
            "machine's weight and lifting others off"
            + (
                f" (optimization tires off the ground for {lift:.1f} s)"
                if lift is not None
                else ""
            )
            + ". (a)'s forces there are the method's artefact, not a "
            "cylinder force a real machine could use."
        )
    out.append(text)
    return out
