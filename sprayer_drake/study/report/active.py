"""The active suspension against the ideal: for each ``retained`` entry of
the study, every metric of the baseline, the ideal and each run, and the
share of the ideal's improvement each run retains,
(baseline - run) / (baseline - ideal); the cylinder sizing of every run
with cylinders; and, for a sweep of the actuator's bandwidth and delay,
the map of the retained share."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from sprayer_drake.analysis.metrics import corner_height_rms_mm
from sprayer_drake.analysis.sizing import suggest_cylinder
from sprayer_drake.core.document import FigureEntry, fmt
from sprayer_drake.core.figure import new_figure, png_bytes
from sprayer_drake.study.report.context import ReportContext
from sprayer_drake.study.report.numbers import label
from sprayer_drake.suspension.variants import variant_class

RETAINED_METRICS = (
    "corner_height_rms_mm",
    "rms_accel_comfort_m_s2",
    "iso2631_av_m_s2",
    "boom_height_std_mm",
    "max_tire_load_N",
    "roll_peak_deg",
)
"""The metrics the retained share is reported for (docs/schema.md)."""
MAP_METRIC = "corner_height_rms_mm"
SWEPT = ("active.actuator.bandwidth_Hz", "active.actuator.delay_s")
MIN_IMPROVEMENT = 0.02
"""The ideal must improve a metric by this share of the baseline's value
for a run's share of that improvement to mean something [-]."""
MAP_RANGE_PCT = (-100.0, 120.0)
"""The map's colour range [%]; the numbers in the cells are not clipped."""


def retained_share(
    baseline: float | None, ideal: float | None, run: float | None
) -> float | None:
    """(baseline - run) / (baseline - ideal) for a metric where lower is
    better, or None when undefined: a value missing, or the ideal not
    better than the baseline by :data:`MIN_IMPROVEMENT` of it (the ideal
    holds the corners, not the seat: on comfort it is often worse)."""
    if None in (baseline, ideal, run):
        return None
    gain = baseline - ideal
    if not math.isfinite(gain) or gain <= MIN_IMPROVEMENT * abs(baseline):
        return None
    return (baseline - run) / gain


def _share(value: float | None) -> str:
    return "—" if value is None else f"{100 * value:.0f} %"


def _cell(
    run, metric: str, baseline: float | None, ideal: float | None
) -> str:
    """A run's value of ``metric`` and the share it keeps."""
    value = run.metric(metric)
    if value is None:
        return "failed" if run.status == "failed" else "—"
    return f"{fmt(value)} ({_share(retained_share(baseline, ideal, value))})"


def _controller(run) -> str:
    return variant_class(run.suspension).label(run.scenario)


def write_active(ctx: ReportContext) -> list[FigureEntry]:
    """The section, if the study has ``retained`` entries; return its
    figures."""
    entries = ctx.study.get("retained") or []
    if not entries:
        return []
    doc, by_id = ctx.doc, ctx.by_id
    doc.h(2, "Active suspension: the share of the ideal's improvement kept")
    doc.p(
        "Per metric, (baseline − run) / (baseline − ideal): 100 % is "
        "the ideal's improvement, 0 % the passive baseline's value, "
        "negative worse than the baseline. The ideal is the cylinder "
        "forces of the trajectory optimisation replayed in the full "
        "model (docs/active.md). Where the ideal is not at least "
        f"{100 * MIN_IMPROVEMENT:g} % better than the baseline (it "
        "holds the corners, not the seat) no share is given: the values "
        "stand alone. A failed run has no value."
    )
    figures = []
    for entry in entries:
        base, ideal = by_id.get(entry["baseline"]), by_id.get(entry["ideal"])
        members = [by_id[r] for r in entry["runs"] if r in by_id]
        if base is None or ideal is None:
            continue
        doc.h(3, f"{base.terrain}: against {ideal.id}")
        headers = ["metric", base.id, ideal.id] + [
            f"{r.id} ({_controller(r)})" for r in members
        ]
        rows = []
        for m in RETAINED_METRICS:
            b, i = base.metric(m), ideal.metric(m)
            rows.append(
                [label(m), fmt(b), fmt(i)]
                + [_cell(r, m, b, i) for r in members]
            )
        plan = _plan_corner_rms(ideal)
        if plan is not None:
            b = base.metric(MAP_METRIC)
            rows.append(
                [
                    f"{label(MAP_METRIC)}, against the plan itself",
                    fmt(b),
                    fmt(plan),
                ]
                + [_cell(r, MAP_METRIC, b, plan) for r in members]
            )
        doc.table(headers, rows)
        if plan is not None:
            doc.p(
                f"The last row measures against the optimiser's own plan "
                f"({fmt(plan)} mm on its reduced ride model): the bound, "
                f"where the replay ({fmt(ideal.metric(MAP_METRIC))} mm) "
                "is what the full model makes of it."
            )
        _write_sizing(ctx, [ideal] + members)
        figure = _sweep_map(ctx, base, ideal)
        if figure is not None:
            figures.append(figure)
            doc.figure(figure)
    return figures


def _plan_corner_rms(ideal) -> float | None:
    """The corner-height RMS of the replayed plan itself (its saved
    ``trajopt_plan.parquet``) over the metrics window, if there is one."""
    path = ideal.folder / "trajopt_plan.parquet"
    if not path.is_file():
        return None
    return corner_height_rms_mm(pd.read_parquet(path), ideal.start_s)


def _write_sizing(ctx: ReportContext, runs) -> None:
    """The cylinder sizing (analysis/sizing.py) of every finished run with
    cylinders: the smallest standard bore at 210 bar covering the p99
    force, and what it then demands."""
    rows = []
    for run in runs:
        log = run.log()
        if (
            run.status != "ok"
            or log is None
            or not variant_class(run.suspension).struts_are_cylinders
        ):
            continue
        s = suggest_cylinder(log, start_s=run.start_s)
        sz = s.sizing
        rows.append(
            [
                run.id,
                fmt(sz.p99("force_N")),
                fmt(sz.p99("stroke_rate_mm_s")),
                f"{s.bore_mm:g}/{s.rod_mm:.0f}"
                + ("" if s.covers_p99_force else " (too small)"),
                fmt(s.pressure_p99_bar),
                fmt(s.pump_flow_p99_L_min),
                fmt(s.hydraulic_power_p99_kW),
                fmt(sz.delivered_energy_kJ_100m),
            ]
        )
    if rows:
        ctx.doc.p(
            "Cylinder sizing, p99 demand over the metrics window "
            '(docs/schema.md, "Cylinder sizing"):'
        )
        ctx.doc.table(
            [
                "run",
                "force p99 [N]",
                "stroke rate p99 [mm/s]",
                "bore/rod [mm]",
                "pressure p99 [bar]",
                "pump flow p99 [L/min]",
                "hydraulic power p99 [kW]",
                "work delivered [kJ/100 m]",
            ],
            rows,
        )


def _sweep_map(ctx: ReportContext, base, ideal) -> FigureEntry | None:
    """The retained share of :data:`MAP_METRIC` over a bandwidth x delay
    sweep on the entry's terrain (failed points: unstable, marked x)."""
    sweep = ctx.study.get("sweep") or {}
    if tuple(sweep.get("parameters") or ()) != SWEPT:
        return None
    by_id = ctx.by_id
    points = [
        (p["values"], by_id.get(p["id"])) for p in sweep.get("points") or []
    ]
    points = [
        (v, r)
        for v, r in points
        if r is not None and r.terrain == base.terrain
    ]
    if not points:
        return None
    bandwidths = sorted({v[SWEPT[0]] for v, _ in points})
    delays = sorted({v[SWEPT[1]] for v, _ in points})
    share = np.full((len(delays), len(bandwidths)), np.nan)
    failed = []
    b, i = base.metric(MAP_METRIC), ideal.metric(MAP_METRIC)
    for values, run in points:
        col = bandwidths.index(values[SWEPT[0]])
        row = delays.index(values[SWEPT[1]])
        if run.status == "failed":
            failed.append((col, row))
            continue
        value = retained_share(b, i, run.metric(MAP_METRIC))
        if value is not None:
            share[row, col] = 100 * value
    fig = new_figure(6.4, 4.2)
    ax = fig.subplots()
    image = ax.imshow(
        share,
        origin="lower",
        cmap="viridis",
        aspect="auto",
        vmin=MAP_RANGE_PCT[0],
        vmax=MAP_RANGE_PCT[1],
    )
    fig.colorbar(
        image,
        ax=ax,
        label="ideal's corner-height improvement kept [%] (colours clipped)",
    )
    for col, row in failed:
        ax.plot(col, row, "rx", markersize=14, mew=3)
    for row in range(len(delays)):
        for col in range(len(bandwidths)):
            if math.isfinite(share[row, col]):
                ax.text(
                    col,
                    row,
                    f"{share[row, col]:.0f}",
                    ha="center",
                    va="center",
                    color="w",
                )
    ax.set_xticks(range(len(bandwidths)), [f"{x:g}" for x in bandwidths])
    ax.set_yticks(range(len(delays)), [f"{1e3 * d:g}" for d in delays])
    ax.set_xlabel("actuator bandwidth [Hz]")
    ax.set_ylabel("delay [ms]")
    ax.set_title(f"{base.terrain}: x = unstable (diverged, not a result)")
    name = f"active_map_{base.terrain.partition(':')[0]}.png"
    ctx.discussion.append(
        f"Bandwidth x delay sweep on {base.terrain}: {len(failed)} of "
        f"{len(points)} points diverged (marked unstable, no values)."
    )
    return FigureEntry(
        name,
        "Share of the ideal's corner-height-RMS "
        "improvement kept over the actuator's "
        "bandwidth and delay",
        png_bytes(fig),
    )
