"""Figures of RunLogs, after the paper's (Adams, Darr & Shah 2023).

Every function takes RunLogs (pandas DataFrames with the RunLog columns,
see README "Output schema") as an ordered mapping ``label -> log``; a label
mapped to ``None`` is a configuration that is missing (not run, or failed):
the figure shows what exists and names what is missing in its title. A
function returns ``None`` when there is nothing at all to draw (no log, or
none has the needed columns).

| function | paper |
|---|---|
| :func:`stroke_figure` | figs 8, 12 (FR stroke, hard stops at +/-101.6 mm) |
| :func:`roll_figure`, :func:`pitch_figure` | figs 10, 11, 14, 15 |
| :func:`stroke_velocity_figure` | fig 13 (optimized stroke velocities) |
| :func:`boom_height_figure` | fig 16 (right outer sensor) |
| :func:`cylinder_force_figure` | the free-floating cylinder forces (text) |
| :func:`opt_tire_load_figure` | optimization tire loads, lift-off (fig 5) |
| :func:`stroke_coverage_figure` | the 81.0 % / 95.4 % of the text |

The figures are :class:`~sprayer_drake.core.figure.InlineFigure` objects
drawn with the Agg canvas (no pyplot, no GUI, no global backend change),
shown inline when a notebook cell returns one; :func:`save_png` writes one.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from sprayer_drake.analysis.metrics import metrics_window
from sprayer_drake.core.figure import new_figure, png_bytes, save_png
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.core.protocol import (
    CORNER_HEIGHT_TARGET_MM,
    EXTENDED_RANGE_MM,
    HARD_STOP_MM,
)

__all__ = [
    "boom_height_figure",
    "corner_height_error_figure",
    "cylinder_force_figure",
    "opt_tire_load_figure",
    "pitch_figure",
    "png_bytes",
    "roll_figure",
    "save_png",
    "stacked_figure",
    "stroke_corner_figure",
    "stroke_coverage",
    "stroke_coverage_figure",
    "stroke_figure",
    "stroke_velocity_figure",
]

COVERAGE_MAX_MM = 300.0
COLORS = (
    "tab:blue",
    "tab:orange",
    "tab:green",
    "tab:red",
    "tab:purple",
    "tab:brown",
    "tab:pink",
    "tab:gray",
    "tab:olive",
    "tab:cyan",
)
Logs = Mapping[str, "pd.DataFrame | None"]


def stacked_figure(
    rows: int = 1, height: float = 4.2, width: float = 9.0, sharex: bool = True
):
    """A figure of ``rows`` panels stacked vertically (``width`` x
    ``height`` inches) and its axes."""
    fig = new_figure(width, height, layout="constrained")
    axes = fig.subplots(rows, 1, sharex=sharex, squeeze=False)[:, 0]
    return fig, axes


def _present(logs: Logs, columns: tuple[str, ...] = ()) -> dict:
    """The logs that exist and have all ``columns``."""
    return {
        label: log
        for label, log in logs.items()
        if log is not None and all(c in log.columns for c in columns)
    }


def _title(base: str, logs: Logs, shown: Mapping) -> str:
    missing = [label for label in logs if label not in shown]
    if missing:
        verb = "is" if len(missing) == 1 else "are"
        base += (
            f"\n({', '.join(shown) or 'nothing'} only: "
            f"{', '.join(missing)} {verb} missing)"
        )
    return base


def _color(logs: Logs, label: str) -> str:
    return COLORS[list(logs).index(label) % len(COLORS)]


def _time_series(
    logs: Logs,
    panels: list[tuple[str, str]],
    title: str,
    hlines: Mapping[int, list[tuple[float, str]]] | None = None,
) -> Figure | None:
    """One panel per (column, y label), a line per log."""
    shown = _present(logs, tuple(c for c, _ in panels))
    if not shown:
        return None
    fig, axes = stacked_figure(len(panels), height=2.6 + 1.9 * len(panels))
    for i, (ax, (column, ylabel)) in enumerate(zip(axes, panels)):
        for label, log in shown.items():
            ax.plot(
                log["time_s"],
                log[column],
                lw=1.0,
                label=label,
                color=_color(logs, label),
            )
        for value, text in (hlines or {}).get(i, []):
            ax.axhline(value, color="k", ls="--", lw=0.8)
            ax.annotate(
                text,
                (1.0, value),
                xycoords=("axes fraction", "data"),
                xytext=(-4, 2),
                textcoords="offset points",
                ha="right",
                va="bottom",
                fontsize=8,
            )
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=9)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(_title(title, logs, shown), fontsize=11)
    return fig


def stroke_figure(
    logs: Logs,
    corner: str = "FR",
    *,
    title: str | None = None,
    stop_mm: float = HARD_STOP_MM,
) -> Figure | None:
    """Suspension stroke of one corner over time, the hard stops dashed
    (paper figs 8 and 12)."""
    column = f"stroke_{corner}_mm"
    return _time_series(
        logs,
        [(column, f"{corner} stroke [mm]\n(+ extension)")],
        title or f"{corner} suspension stroke",
        {
            0: [
                (stop_mm, f"hard stop +{stop_mm:g} mm"),
                (-stop_mm, f"hard stop -{stop_mm:g} mm"),
            ]
        },
    )


def roll_figure(logs: Logs, *, title: str | None = None) -> Figure | None:
    """Chassis roll and roll rate (paper figs 10 and 14)."""
    return _time_series(
        logs,
        [
            ("chassis_roll_deg", "roll [deg]\n(+ right side down)"),
            ("chassis_roll_rate_deg_s", "roll rate [deg/s]"),
        ],
        title or "Chassis roll and roll rate",
    )


def pitch_figure(logs: Logs, *, title: str | None = None) -> Figure | None:
    """Chassis pitch and pitch rate (paper figs 11 and 15)."""
    return _time_series(
        logs,
        [
            ("chassis_pitch_deg", "pitch [deg]\n(+ nose down)"),
            ("chassis_pitch_rate_deg_s", "pitch rate [deg/s]"),
        ],
        title or "Chassis pitch and pitch rate",
    )


def boom_height_figure(
    logs: Logs,
    sensor: str = "R_outer",
    *,
    target_mm: float | None = None,
    title: str | None = None,
) -> Figure | None:
    """Boom height at one ultrasonic sensor point above the terrain
    (paper fig 16: an outer sensor), the control target dashed."""
    lines = [(target_mm, f"target {target_mm:g} mm")] if target_mm else []
    return _time_series(
        logs,
        [(f"boom_height_{sensor}_mm", f"boom height, {sensor} [mm]")],
        title or f"Boom height at the {sensor} sensor",
        {0: lines},
    )


def _window_text(logs: Mapping, start_s: float) -> str:
    """' (t = a-b s)': the metrics window the logs are evaluated over."""
    windows = [metrics_window(log, start_s) for log in logs.values()]
    t0, t1 = min(w[0] for w in windows), max(w[1] for w in windows)
    return f" (t = {t0:g}–{t1:g} s)"


def _window(log: pd.DataFrame, start_s: float) -> pd.DataFrame:
    t0, t1 = metrics_window(log, start_s)
    return log[(log["time_s"] >= t0) & (log["time_s"] <= t1)]


def pooled(
    log: pd.DataFrame, prefix: str, suffix: str, start_s: float = 5.0
) -> np.ndarray:
    """All corners' ``prefix C suffix`` columns over the metrics window,
    pooled into one array (as the metrics pool them)."""
    w = _window(log, start_s)
    return np.concatenate(
        [w[f"{prefix}{c}{suffix}"].to_numpy() for c in CORNERS]
    )


def stroke_velocity_figure(
    logs: Logs,
    *,
    start_s: float = 5.0,
    title: str | None = None,
    bins: int = 80,
) -> Figure | None:
    """Distribution of stroke velocities, all four corners pooled, over the
    metrics window (paper fig 13); the 95th percentile of |velocity|
    marked."""
    columns = tuple(f"stroke_rate_{c}_mm_s" for c in CORNERS)
    shown = _present(logs, columns)
    if not shown:
        return None
    data = {
        label: pooled(log, "stroke_rate_", "_mm_s", start_s)
        for label, log in shown.items()
    }
    finite = np.concatenate([d[np.isfinite(d)] for d in data.values()])
    if finite.size == 0:
        return None
    lo, hi = np.percentile(finite, [0.1, 99.9])
    if not hi > lo:
        lo, hi = lo - 1.0, hi + 1.0
    edges = np.linspace(lo, hi, bins + 1)
    fig, (ax,) = stacked_figure(1, height=4.4)
    for label, d in data.items():
        d = d[np.isfinite(d)]
        weights = np.full(d.size, 100.0 / max(d.size, 1))
        color = _color(logs, label)
        ax.hist(
            np.clip(d, lo, hi),
            bins=edges,
            weights=weights,
            histtype="step",
            lw=1.4,
            color=color,
            label=label,
        )
        p95 = float(np.percentile(np.abs(d), 95)) if d.size else 0.0
        for sign in (-1, 1):
            ax.axvline(sign * p95, color=color, ls=":", lw=1.0)
        ax.plot(
            [],
            [],
            color=color,
            ls=":",
            label=f"{label}: 95 % of |v| <= {p95:.0f} mm/s",
        )
    ax.set_xlabel(
        "stroke velocity [mm/s] (+ extension; 0.1-99.9 % range,"
        " tails clipped into the end bins)"
    )
    ax.set_ylabel("share of samples [%]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle(
        _title(
            (title or "Stroke velocity distribution, all corners")
            + _window_text(shown, start_s),
            logs,
            shown,
        ),
        fontsize=11,
    )
    return fig


def _corner_grid(
    logs: Logs,
    prefix: str,
    suffix: str,
    ylabel: str,
    title: str,
    scale: float = 1.0,
    zero_line: bool = False,
) -> Figure | None:
    columns = tuple(f"{prefix}{c}{suffix}" for c in CORNERS)
    shown = _present(logs, columns)
    if not shown:
        return None
    fig = new_figure(10.0, 6.4, layout="constrained")
    axes = fig.subplots(2, 2, sharex=True, sharey=True).ravel()
    for ax, corner in zip(axes, CORNERS):
        for label, log in shown.items():
            ax.plot(
                log["time_s"],
                log[f"{prefix}{corner}{suffix}"] * scale,
                lw=0.9,
                label=label,
                color=_color(logs, label),
            )
        if zero_line:
            ax.axhline(0.0, color="k", lw=0.7)
        ax.set_title(corner, fontsize=10)
        ax.grid(True, alpha=0.3)
    for ax in axes[2:]:
        ax.set_xlabel("time [s]")
    for ax in axes[::2]:
        ax.set_ylabel(ylabel)
    axes[0].legend(fontsize=8)
    fig.suptitle(_title(title, logs, shown), fontsize=11)
    return fig


def cylinder_force_figure(
    logs: Logs, *, title: str | None = None
) -> Figure | None:
    """Force along each strut (the free-floating cylinder in the optimized
    configuration: what a real actuator would have to supply)."""
    return _corner_grid(
        logs,
        "cylinder_force_",
        "_N",
        "strut force [kN]\n(+ pushes apart)",
        title or "Cylinder force per corner",
        1e-3,
        True,
    )


def opt_tire_load_figure(
    logs: Logs, *, title: str | None = None
) -> Figure | None:
    """Vertical load on each optimization tire (``opt_tire_fz_C_N``, only
    in the optimized configuration); zero = the tire has lifted off."""
    return _corner_grid(
        logs,
        "opt_tire_fz_",
        "_N",
        "optimization tire load [kN]",
        title or "Optimization tire load per corner",
        1e-3,
        True,
    )


def stroke_coverage(
    log: pd.DataFrame, limits_mm, start_s: float = 5.0, corners=CORNERS
) -> np.ndarray:
    """Share of samples [%] (``corners`` pooled, metrics window) with
    |stroke| <= L, for each L in ``limits_mm``."""
    w = _window(log, start_s)
    s = np.abs(
        np.concatenate([w[f"stroke_{c}_mm"].to_numpy() for c in corners])
    )
    s = np.sort(s[np.isfinite(s)])
    if s.size == 0:
        return np.full(len(np.atleast_1d(limits_mm)), np.nan)
    return (
        100.0
        * np.searchsorted(s, np.asarray(limits_mm, float), side="right")
        / s.size
    )


def stroke_coverage_figure(
    logs: Logs,
    *,
    start_s: float = 5.0,
    paper: Mapping[str, Mapping[float, float]] | None = None,
    title: str | None = None,
) -> Figure | None:
    """Share of time the stroke stays within +/-L, L from 0 to 300 mm, all
    corners pooled (solid) and FR alone (dotted); 101.6 and 152.4 mm
    marked; ``paper[label] = {L_mm: percent}`` adds the paper's points."""
    columns = tuple(f"stroke_{c}_mm" for c in CORNERS)
    shown = _present(logs, columns)
    if not shown:
        return None
    limits = np.linspace(0.0, COVERAGE_MAX_MM, 601)
    fig, (ax,) = stacked_figure(1, height=4.6)
    for label, log in shown.items():
        color = _color(logs, label)
        ax.plot(
            limits,
            stroke_coverage(log, limits, start_s),
            color=color,
            lw=1.5,
            label=f"{label} (all corners)",
        )
        ax.plot(
            limits,
            stroke_coverage(log, limits, start_s, ("FR",)),
            color=color,
            lw=1.0,
            ls=":",
            label=f"{label} (FR)",
        )
        for limit_mm, pct in sorted(((paper or {}).get(label) or {}).items()):
            ax.plot(
                [limit_mm], [pct], marker="o", ls="none", color=color, mec="k"
            )
            ax.annotate(
                f"paper {pct:g} %",
                (limit_mm, pct),
                xytext=(6, -12),
                textcoords="offset points",
                fontsize=8,
            )
    for limit_mm, text in (
        (HARD_STOP_MM, "±101.6 mm (hard stops)"),
        (EXTENDED_RANGE_MM, "±152.4 mm"),
    ):
        ax.axvline(limit_mm, color="k", ls="--", lw=0.8)
        ax.annotate(
            text,
            (limit_mm, 2.0),
            xytext=(3, 0),
            textcoords="offset points",
            fontsize=8,
            rotation=90,
            va="bottom",
        )
    ax.set_xlim(0.0, COVERAGE_MAX_MM)
    ax.set_ylim(0.0, 101.0)
    ax.set_xlabel("stroke range ±L [mm]")
    ax.set_ylabel("share of time with |stroke| <= L [%]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.suptitle(
        _title(
            (title or "Stroke coverage: time within ±L")
            + _window_text(shown, start_s),
            logs,
            shown,
        ),
        fontsize=11,
    )
    return fig


def stroke_corner_figure(
    logs: Logs, *, title: str | None = None
) -> Figure | None:
    """Suspension stroke of every corner, hard stops at +/-101.6 mm."""
    fig = _corner_grid(
        logs,
        "stroke_",
        "_mm",
        "stroke [mm]\n(+ extension)",
        title or "Suspension stroke per corner",
        1.0,
        True,
    )
    if fig is not None:
        for ax in fig.axes:
            for y in (-HARD_STOP_MM, HARD_STOP_MM):
                ax.axhline(y, color="k", lw=0.6, ls="--")
    return fig


def corner_height_error_figure(
    logs: Logs,
    nominal_mm: float = CORNER_HEIGHT_TARGET_MM,
    *,
    title: str | None = None,
) -> Figure | None:
    """Each chassis corner's height above the ground beneath it, minus
    the nominal 1614 mm."""
    shifted = {
        label: None
        if log is None
        else log.assign(
            **{
                f"corner_error_{c}_mm": log[f"corner_height_{c}_mm"]
                - nominal_mm
                for c in CORNERS
                if f"corner_height_{c}_mm" in log
            }
        )
        for label, log in logs.items()
    }
    return _corner_grid(
        shifted,
        "corner_error_",
        "_mm",
        f"corner height - {nominal_mm:g} [mm]",
        title or "Chassis corner height error",
        1.0,
        True,
    )
