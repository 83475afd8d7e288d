"""The paper's Table 3 beside ours: tire load, comfort and boom height per
comparison, with the baseline -> variant changes and their signs.

Each of Table 3's three quantities has several readings
(:mod:`sprayer_drake.analysis.readings`): the headline (the first, or the
study's ``headline_readings`` choice) is set beside the paper's values and
counted in the Discussion's tally; every other reading is shown below it
with its own change, set beside the paper's one change for the quantity.
"""

from __future__ import annotations

from sprayer_drake.analysis.comfort_bands import band_label
from sprayer_drake.analysis.peak_events import attribute_peak
from sprayer_drake.analysis.readings import (
    HEADLINE,
    READINGS,
    Reading,
    check_reading,
    reading,
)
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.results.store import SavedRun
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

TABLE3_METRICS = tuple(HEADLINE[q].metric for q in READINGS)
"""The metrics the paper's values are given under: each quantity's first
reading (``max_tire_load_N``, ``rms_accel_comfort_m_s2``,
``boom_height_std_mm``)."""
QUANTITY_WORDS = {
    "max_tire_load": "max tire load",
    "comfort": "comfort",
    "boom_height_std": "boom height SD",
}
"""Each Table 3 quantity in a few words, for the report."""
SHOWN_BANDS = ((0.5, 2.0), (2.0, 8.0))
"""The comfort bands shown beside a comfort reading: the sprung mass's
and the wheel hop's (:mod:`sprayer_drake.analysis.comfort_bands`)."""


def headlines(study: dict) -> tuple[dict[str, Reading], list[str]]:
    """Per Table 3 quantity, its headline reading (the study's
    ``headline_readings`` choice, else the first), and what is wrong with
    choices that were set aside."""
    chosen = study.get("headline_readings") or {}
    if not isinstance(chosen, dict):
        return dict(HEADLINE), [f"headline_readings: {chosen!r} ignored"]
    out = dict(HEADLINE)
    problems = []
    for quantity, name in chosen.items():
        problem = check_reading(str(quantity), str(name))
        if problem:
            problems.append(problem)
        else:
            out[quantity] = reading(quantity, str(name))
    return out, problems


def ordered_readings(
    heads: dict[str, Reading],
) -> list[tuple[str, Reading, bool]]:
    """(quantity, reading, is headline) of every reading, grouped by
    quantity, each quantity's headline first."""
    out = []
    for quantity, readings in READINGS.items():
        head = heads[quantity]
        out.append((quantity, head, True))
        out += [(quantity, r, False) for r in readings if r != head]
    return out


def paper_metric(quantity: str) -> str:
    """The metric name the paper's values of ``quantity`` are given under
    (its one number applies to every reading)."""
    return HEADLINE[quantity].metric


def reading_label(r: Reading) -> str:
    """A reading in the report: its metric's label, its name and the
    paper's words it reads."""
    return f"{label(r.metric)} — {r.name}: {r.words}"


def reading_detail(quantity: str, r: Reading, b: SavedRun, v: SavedRun) -> str:
    """Baseline → variant of what lies behind a reading's value: the
    peak's tire, instant and event of a load reading, the shares of the
    0.5-2 and 2-8 Hz bands of a comfort reading; '' for others."""
    if quantity == "max_tire_load":
        stem = r.metric.removesuffix("_N")
        return " → ".join(_peak(run, stem) for run in (b, v))
    if quantity == "comfort":
        stem = r.metric.removesuffix("_m_s2")
        parts = []
        for lo, hi in SHOWN_BANDS:
            name = f"{stem}_band_{band_label(lo, hi)}_hz_pct"
            sb, sv = b.metric(name), v.metric(name)
            if sb is None and sv is None:
                continue
            parts.append(f"{lo:g}–{hi:g} Hz {_share(sb)} → {_share(sv)} %")
        return ", ".join(parts)
    return ""


def _peak(run: SavedRun, stem: str) -> str:
    """'FL at 12.34 s (stop impact)' from a run's peak companions."""
    metrics = run.metrics or {}
    tire = metrics.get(f"{stem}_tire")
    time_s = run.metric(f"{stem}_time_s")
    event = metrics.get(f"{stem}_event")
    if tire is None and time_s is None and event is None:
        return "—"
    when = "" if time_s is None else f" at {time_s:.2f} s"
    what = "" if event is None else f" ({event})"
    return f"{tire or '?'}{when}{what}"


def _share(value: float | None) -> str:
    return "—" if value is None else f"{value:.0f}"


def write_table3(ctx: ReportContext) -> None:
    """Table 3 per comparison and per run, and the numerics caveats."""
    runs, doc = ctx.runs, ctx.doc
    by_id, paper = ctx.by_id, ctx.paper_values
    heads, problems = headlines(ctx.study)
    # a run and its twin on another tire tier are the Tire tiers
    # section's, not a suspension change beside the paper's
    tier_twins = {(a.id, b.id) for a, b in tier_pairs(ctx)}
    comparisons = [
        c for c in ctx.comparisons if (c.baseline, c.variant) not in tier_twins
    ]
    if tier_twins and not comparisons and not paper:
        return
    doc.h(2, "Table 3 beside the paper: tire load, comfort, boom height")
    chosen = [
        f"{QUANTITY_WORDS[q]}: {r.name}"
        for q, r in heads.items()
        if r != HEADLINE[q]
    ]
    doc.p(
        "Each value baseline → variant; the verdict is whether our change "
        "has the paper's sign, and its size against the paper's. Each "
        "quantity is read in several ways (analysis/readings.py); the "
        "headline reading"
        + (
            f" (chosen by the study: {', '.join(chosen)})"
            if chosen
            else " (the first of each)"
        )
        + " is set beside the paper's values, every other reading below "
        "it beside the paper's one change for that quantity."
    )
    if problems:
        doc.p(
            "headline_readings set aside (the first reading is the "
            "headline instead): " + "; ".join(problems) + "."
        )
    if not comparisons:
        doc.p(
            "The study has no baseline → variant comparison, so no "
            "relative change can be formed; the Table 3 metrics per run:"
        )
    shown = {r.metric for r in heads.values()} | set(TABLE3_METRICS)
    for c in comparisons:
        b, v = by_id[c.baseline], by_id[c.variant]
        extra = [
            m
            for m in {**paper.get(b.id, {}), **paper.get(v.id, {})}
            if m not in shown and m not in COVERAGE_METRICS
        ]
        # (our metric, the paper's metric, the row's label, the reading)
        lines = [
            (r.metric, paper_metric(q), reading_label(r), r.name)
            for q, r in heads.items()
        ] + [(m, m, label(m), "") for m in extra]
        rows = [
            _headline_row(ctx, b, v, ours_m, paper_m, text, name)
            for ours_m, paper_m, text, name in lines
        ]
        doc.h(3, f"{b.id} → {v.id} ({b.terrain})")
        if any(
            ctx.paper(r.id, paper_m) is not None
            for r in (b, v)
            for _, paper_m, _, _ in lines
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
        _write_readings(ctx, heads, b, v)
    doc.p(
        "All Table 3 metrics per run, the headline readings (ours, paper "
        "in parentheses):"
    )
    doc.table(
        ["run"] + [label(r.metric) for r in heads.values()],
        [
            [r.id]
            + [
                fmt(r.metric(h.metric))
                + (
                    f" ({fmt(ctx.paper(r.id, paper_metric(q)))})"
                    if ctx.paper(r.id, paper_metric(q)) is not None
                    else ""
                )
                for q, h in heads.items()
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


def _headline_row(
    ctx: ReportContext,
    b: SavedRun,
    v: SavedRun,
    m: str,
    paper_m: str,
    text: str,
    name: str,
) -> list[str]:
    """One row of a comparison's headline table (our ``m``, of the reading
    ``name`` if it is one, beside the paper's ``paper_m``), and its
    sentence and counts in the Discussion."""
    tally = ctx.tally
    ob, ov = b.metric(m), v.metric(m)
    pb, pv = ctx.paper(b.id, paper_m), ctx.paper(v.id, paper_m)
    oc, pc = rel_change(ob, ov), rel_change(pb, pv)
    row = [
        text,
        f"{fmt(ob)} → {fmt(ov)}",
        f"{fmt(pb)} → {fmt(pv)}",
        pct(oc),
        pct(pc),
        verdict(oc, pc),
    ]
    # Discussion, per metric with published values.
    if pb is None and pv is None:
        return row
    parts = []
    if pc is not None:
        tally.total_sign += 1
        if oc is None:
            missing = [
                why_missing(r, m) for r, o in ((b, ob), (v, ov)) if o is None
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
            sentence = (
                f"the paper goes {fmt(pb)} → {fmt(pv)} "
                f"({pct(pc)}), we go {fmt(ob)} → {fmt(ov)} "
                f"({pct(oc)}): {direction}"
            )
            if agrees and pc != 0:
                sentence += (
                    f", our change is {abs(oc / pc):.2f} times the paper's"
                )
            if 0 < abs(oc) < 1.0:
                sentence += " (our change is below 1 %, i.e. practically none)"
            parts.append(sentence)
    for run, o, p_ in ((b, ob, pb), (v, ov, pv)):
        if p_ is None:
            continue
        tally.total_values += 1
        if o is None:
            parts.append(f"{run.id}: no value of ours ({why_missing(run, m)})")
            continue
        dev = rel_change(p_, o)
        tally.close_values += dev is not None and abs(dev) <= CLOSE_PCT
        parts.append(f"{run.id}: {agreement(o, p_)}")
    which = f", the {name} reading" if name else ""
    ctx.discussion.append(
        f"{label(m)}{which}, {b.id} → {v.id}: " + "; ".join(parts) + "."
    )
    return row


def _write_readings(
    ctx: ReportContext, heads: dict[str, Reading], b: SavedRun, v: SavedRun
) -> None:
    """A comparison's every reading of each quantity, the headline first:
    ours baseline → variant, our change beside the paper's one change for
    the quantity, the verdict, and what lies behind the values (a load
    reading's peaks, a comfort reading's band shares). Not counted in the
    Discussion's tally: a sentence there per comparison."""
    rows, missing, said = [], [], []
    for quantity, r, is_head in ordered_readings(heads):
        ob, ov = b.metric(r.metric), v.metric(r.metric)
        if ob is None and ov is None:
            missing.append(f"{r.name} ({r.metric})")
            continue
        pm = paper_metric(quantity)
        oc = rel_change(ob, ov)
        pc = rel_change(ctx.paper(b.id, pm), ctx.paper(v.id, pm))
        rows.append(
            [
                QUANTITY_WORDS[quantity],
                f"{r.name} ({'headline' if is_head else 'other reading'})",
                f"{fmt(ob)} → {fmt(ov)}",
                pct(oc),
                pct(pc),
                verdict(oc, pc),
                reading_detail(quantity, r, b, v),
            ]
        )
        if not is_head and pc is not None:
            said.append(
                f"{QUANTITY_WORDS[quantity]} {r.name} {pct(oc)} "
                f"({verdict(oc, pc)}; the paper {pct(pc)})"
            )
    if not rows:
        return
    ctx.doc.p(
        "Every reading of each quantity, the headline first (the paper "
        "gives one change per quantity; the readings are our ways of "
        "reading its words). Behind a load reading: the peak's tire, "
        "instant and event (opt_ an optimization tire); behind a comfort "
        "reading: the share of its mean square in the 0.5–2 Hz (the "
        "sprung mass) and 2–8 Hz (wheel hop) bands, baseline → variant."
    )
    ctx.doc.table(
        [
            "quantity",
            "reading",
            "ours",
            "our change",
            "paper change",
            "verdict",
            "behind it (baseline → variant)",
        ],
        rows,
    )
    if missing:
        ctx.doc.p(
            "Readings with no value in either run (a dynamic load needs "
            "the run's static tire loads; a run saved before a reading "
            f"was added has none): {', '.join(missing)}."
        )
    if said:
        ctx.discussion.append(
            f"Other readings, {b.id} → {v.id} (beside the paper's change "
            "for the quantity; not in the tally): " + "; ".join(said) + "."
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
                (
                    "optimization",
                    "opt_tire_fz",
                    info.get("static_opt_tire_load_N")
                    or info["static_strut_load_N"],
                )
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
