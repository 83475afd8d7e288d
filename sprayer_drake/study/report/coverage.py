"""Stroke coverage: the share of time within +/-101.6 and +/-152.4 mm,
against the paper's 81.0 % / 95.4 %."""

from __future__ import annotations

from sprayer_drake.core.document import fmt
from sprayer_drake.study.report.context import (
    ReportContext,
    fr_coverage,
    why_missing,
)
from sprayer_drake.study.report.figures import COVERAGE_METRICS, paper_coverage


def write_coverage(ctx: ReportContext) -> None:
    """The coverage table and its discussion."""
    study, runs, doc = ctx.study, ctx.runs, ctx.doc
    discussion, tally = ctx.discussion, ctx.tally
    doc.h(2, "Stroke coverage (share of time within ±L)")
    rows = []
    for r in runs:
        row = [r.id]
        for m, limit in COVERAGE_METRICS.items():
            row += [
                fmt(r.metric(m)),
                fmt(fr_coverage(r, limit)),
                fmt(ctx.paper(r.id, m)),
            ]
        rows.append(row)
    doc.table(
        [
            "run",
            "±101.6 mm, all corners [%]",
            "±101.6 mm, FR [%]",
            "paper ±101.6 mm [%]",
            "±152.4 mm, all corners [%]",
            "±152.4 mm, FR [%]",
            "paper ±152.4 mm [%]",
        ],
        rows,
    )
    doc.p(
        "The metric (stroke_in_range_pct_*) pools all four corners; FR "
        "alone is shown too"
        + (
            ": the paper's shares follow its FR figure 12 and it does not "
            "say whether they pool the corners."
            if any(paper_coverage(study, r.id) for r in runs)
            else "."
        )
    )
    for r in runs:
        for m, limit in COVERAGE_METRICS.items():
            p_ = ctx.paper(r.id, m)
            if p_ is None:
                continue
            tally.total_values += 1
            ours, fr = r.metric(m), fr_coverage(r, limit)
            if ours is None:
                discussion.append(
                    f"Stroke within ±{limit:g} mm, {r.id}: the "
                    f"paper has {p_:g} %; we have no value ("
                    f"{why_missing(r, m)})."
                )
                continue
            close = abs(ours - p_) <= 0.1 * p_
            tally.close_values += close
            discussion.append(
                f"Stroke within ±{limit:g} mm, {r.id}: the paper has "
                f"{p_:g} %, we have {ours:.1f} % over all corners"
                + (f" and {fr:.1f} % at FR" if fr is not None else "")
                + f" ({ours - p_:+.1f} points over all corners: "
                + ("agrees within 10 %" if close else "differs")
                + ")."
            )
