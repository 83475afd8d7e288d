"""The paper's Table 3 beside ours: tire load, comfort and boom height per
comparison, with the baseline -> variant changes and their signs."""

from __future__ import annotations

from sprayer_drake.analysis.peak_events import attribute_peak
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.study.report.context import ReportContext, why_missing
from sprayer_drake.study.report.figures import COVERAGE_METRICS
from sprayer_drake.study.report.numbers import (
    CLOSE_PCT,
    agreement,
    fmt,
    label,
    pct,
    rel_change,
    sign,
)
from sprayer_drake.study.report.tiers import tier_pairs

TABLE3_METRICS = (
    "max_tire_load_N",
    "rms_accel_comfort_m_s2",
    "boom_height_std_mm",
)


def write_table3(ctx: ReportContext) -> None:
    """Table 3 per comparison and per run, and the numerics caveats."""
    runs, doc, discussion = ctx.runs, ctx.doc, ctx.discussion
    by_id, paper, tally = ctx.by_id, ctx.paper_values, ctx.tally
    # a run and its twin on another tire tier are the Tire tiers
    # section's, not a suspension change beside the paper's
    tier_twins = {(a.id, b.id) for a, b in tier_pairs(ctx)}
    comparisons = [
        c for c in ctx.comparisons if (c.baseline, c.variant) not in tier_twins
    ]
    if tier_twins and not comparisons and not paper:
        return
    doc.h(2, "Table 3 beside the paper: tire load, comfort, boom height")
    doc.p(
        "Each value baseline → variant; the verdict is whether our change "
        "has the paper's sign, and its size against the paper's."
    )
    if not comparisons:
        doc.p(
            "The study has no baseline → variant comparison, so no "
            "relative change can be formed; the Table 3 metrics per run:"
        )
    for c in comparisons:
        b, v = by_id[c.baseline], by_id[c.variant]
        extra = [
            m
            for m in {**paper.get(b.id, {}), **paper.get(v.id, {})}
            if m not in TABLE3_METRICS and m not in COVERAGE_METRICS
        ]
        rows = []
        for m in (*TABLE3_METRICS, *extra):
            ob, ov = b.metric(m), v.metric(m)
            pb, pv = ctx.paper(b.id, m), ctx.paper(v.id, m)
            oc, pc = rel_change(ob, ov), rel_change(pb, pv)
            rows.append(
                [
                    label(m),
                    f"{fmt(ob)} → {fmt(ov)}",
                    f"{fmt(pb)} → {fmt(pv)}",
                    pct(oc),
                    pct(pc),
                    verdict(oc, pc),
                ]
            )
            # Discussion, per metric with published values.
            if pb is None and pv is None:
                continue
            parts = []
            if pc is not None:
                tally.total_sign += 1
                if oc is None:
                    missing = [
                        why_missing(r, m)
                        for r, o in ((b, ob), (v, ov))
                        if o is None
                    ]
                    parts.append(
                        f"the paper goes {fmt(pb)} → {fmt(pv)} "
                        f"({pct(pc)}); ours cannot be formed ("
                        + "; ".join(missing or ["zero baseline"])
                        + ")"
                    )
                else:
                    agrees = sign(oc) == sign(pc)
                    tally.agree_sign += agrees
                    if agrees:
                        direction = "the same direction"
                    elif sign(oc) == 0:
                        direction = "ours does not change"
                    elif sign(pc) == 0:
                        direction = "the paper's does not change, ours does"
                    else:
                        direction = "the opposite direction"
                    text = (
                        f"the paper goes {fmt(pb)} → {fmt(pv)} "
                        f"({pct(pc)}), we go {fmt(ob)} → {fmt(ov)} "
                        f"({pct(oc)}): {direction}"
                    )
                    if agrees and pc != 0:
                        text += (
                            f", our change is {abs(oc / pc):.2f} times "
                            "the paper's"
                        )
                    if 0 < abs(oc) < 1.0:
                        text += (
                            " (our change is below 1 %, i.e. practically none)"
                        )
                    parts.append(text)
            for run, o, p_ in ((b, ob, pb), (v, ov, pv)):
                if p_ is None:
                    continue
                tally.total_values += 1
                if o is None:
                    parts.append(
                        f"{run.id}: no value of ours ({why_missing(run, m)})"
                    )
                    continue
                dev = rel_change(p_, o)
                tally.close_values += dev is not None and abs(dev) <= CLOSE_PCT
                parts.append(f"{run.id}: {agreement(o, p_)}")
            discussion.append(
                f"{label(m)}, {b.id} → {v.id}: " + "; ".join(parts) + "."
            )
        doc.h(3, f"{b.id} → {v.id} ({b.terrain})")
        if any(
            ctx.paper(r.id, m) is not None
            for r in (b, v)
            for m in (
                *TABLE3_METRICS,
                *extra,
            )
        ):
            doc.table(
                [
                    "metric",
                    "ours",
                    "paper",
                    "our change",
                    "paper change",
                    "verdict",
                ],
                rows,
            )
        else:
            doc.p("The paper gives no values for these two runs.")
            doc.table(
                ["metric", "ours", "our change"],
                [[row[0], row[1], row[3]] for row in rows],
            )
    doc.p("All Table 3 metrics per run (ours, paper in parentheses):")
    doc.table(
        ["run"] + [label(m) for m in TABLE3_METRICS],
        [
            [r.id]
            + [
                fmt(r.metric(m))
                + (
                    f" ({fmt(ctx.paper(r.id, m))})"
                    if ctx.paper(r.id, m) is not None
                    else ""
                )
                for m in TABLE3_METRICS
            ]
            for r in runs
        ],
    )
    write_peak_events(ctx)
    flagged: dict[str, list[str]] = {}  # caveat -> the runs it is on
    for r in runs:
        for c in (r.info or {}).get("numerics_caveats", []):
            flagged.setdefault(c, []).append(r.id)
    if flagged:
        doc.p(
            "Numerics: the measured convergence studies do not cover "
            "every run's settings:"
        )
        doc.items([f"{', '.join(ids)}: {c}" for c, ids in flagged.items()])
    doc.p(
        "Windows: metrics use t >= metrics_start_s (5 s: the end of the "
        "stationary initialisation); the paper does not state its window. "
        "Changes are (variant - baseline) / |baseline|."
    )


def verdict(ours: float | None, paper: float | None) -> str:
    """One line on a change against the paper's: its sign held or missed,
    and the ratio of the sizes where the signs agree."""
    if ours is None or paper is None:
        return "—"
    if sign(ours) != sign(paper):
        return "sign missed"
    if paper == 0:
        return "no change, as the paper's"
    return f"sign held, {abs(ours / paper):.2f} × the paper's"


def write_peak_events(ctx: ReportContext) -> None:
    """Each run's largest tire load with its tire, instant and event
    (:mod:`sprayer_drake.analysis.peak_events`); the optimization tires'
    beside it where the run has them."""
    rows = []
    for r in ctx.runs:
        log, info = r.log(), r.info or {}
        static = info.get("static_tire_load_N")
        if log is None or static is None:
            continue
        window = log[log["time_s"] >= r.start_s]
        if window.empty:
            continue
        cylinders = bool(info.get("struts_are_cylinders"))
        sets = [("regular", "tire_fz", static)]
        if all(f"opt_tire_fz_{c}_N" in log.columns for c in CORNERS):
            sets.append(
                ("optimization", "opt_tire_fz", info["static_strut_load_N"])
            )
        for which, prefix, loads in sets:
            peak = attribute_peak(
                window, loads, struts_are_cylinders=cylinders, prefix=prefix
            )
            rows.append(
                [
                    r.id,
                    which,
                    peak.tire,
                    f"{peak.time_s:.2f}",
                    fmt(peak.load_N),
                    fmt(peak.dynamic_load_N),
                    peak.event,
                ]
            )
    if not rows:
        return
    ctx.doc.p(
        "What made each run's largest tire load: the tire, the instant and "
        "the event (a stop impact: that strut on its hard stop within "
        "0.25 s; a roll transfer: the axle's load change more one-sided "
        "than common; else a ballast bounce on free-floating struts, a "
        'heave otherwise; docs/optimization.md, "Peak events"). Dynamic '
        "is the load above the tire's static load."
    )
    ctx.doc.table(
        ["run", "tires", "tire", "t [s]", "load", "dynamic", "event"], rows
    )
