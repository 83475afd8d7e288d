"""What the booms' ground contact changes: every pair of runs that differ
only in ``boom_ground_contact``, Table 3 and the boom metrics side by side,
beside the paper's values."""

from __future__ import annotations

from sprayer_drake.study.report.context import ReportContext, twin_pairs
from sprayer_drake.study.report.numbers import fmt, label, pct, rel_change
from sprayer_drake.study.report.table3 import TABLE3_METRICS

CONTACT_FIELD = "boom_ground_contact"
CONTACT_ONLY = ("boom_contact",)
"""Scenario fields that act only with contact on: a contact-off run's
values of them do not matter to the pairing."""
DIFFERENCE_METRICS = (
    "boom_min_clearance_mm",
    "boom_breakaway_angle_max_R_deg",
)
"""Metrics whose change is shown as a difference (a relative change of a
value near zero says nothing)."""
BOOM_METRICS = (
    "boom_height_rmsd_mm",
    "boom_f10_pct",
    "boom_f25_pct",
    "boom_min_clearance_mm",
    "boom_strike_count",
    "boom_strike_time_s",
    "boom_contact_force_max_N",
    "boom_breakaway_angle_max_R_deg",
)
"""The right outer sensor's boom metrics (docs/schema.md), and the right
outer section's breakaway."""


def contact_pairs(ctx: ReportContext) -> list[tuple]:
    """(off, on) runs whose resolved scenarios differ only in
    ``boom_ground_contact`` (and the contact law's parameters, which act
    only with it on), in the study's order."""

    def rest(run):
        return {
            k: v
            for k, v in run.scenario.items()
            if k != CONTACT_FIELD and k not in CONTACT_ONLY
        }

    return twin_pairs(
        ctx.runs,
        rest,
        lambda run: run.scenario.get(CONTACT_FIELD) is False,
        lambda run: run.scenario.get(CONTACT_FIELD) is True,
    )


def write_boom_contact(ctx: ReportContext) -> None:
    """The section, if the study has such pairs."""
    pairs = contact_pairs(ctx)
    if not pairs:
        return
    doc = ctx.doc
    doc.h(2, "Boom ground contact: off (the paper's model) and on")
    doc.p(
        "Each pair of runs differs only in boom_ground_contact (and the "
        "contact law's parameters, which act only with it on). Off, the "
        "booms pass through the ground, as they most likely did in the "
        'paper\'s model (docs/parameters.md, "Boom ground contact"); on, '
        "a force law at 13 points along the booms holds them on it and "
        "the outer sections can break away."
    )
    for off, on in pairs:
        rows = []
        for m in (*TABLE3_METRICS, *BOOM_METRICS):
            a, b = off.metric(m), on.metric(m)
            paper = ctx.paper(off.id, m)
            if m in DIFFERENCE_METRICS:
                change = "—" if a is None or b is None else f"{b - a:+.4g}"
            else:
                change = pct(rel_change(a, b))
            rows.append([label(m), fmt(a), fmt(b), change, fmt(paper)])
        doc.h(3, f"{off.id} → {on.id} ({off.terrain})")
        doc.table(
            ["metric", f"off: {off.id}", f"on: {on.id}", "change", "paper"],
            rows,
        )
        a, b = (r.metric("boom_height_std_mm") for r in (off, on))
        paper = ctx.paper(off.id, "boom_height_std_mm")
        if a is not None and b is not None and paper is not None:
            closer = "off" if abs(a - paper) <= abs(b - paper) else "on"
            ctx.discussion.append(
                f"Boom height std, {off.id}: {fmt(a)} mm with the booms "
                f"passing through the ground, {fmt(b)} mm with ground "
                f"contact ({pct(rel_change(a, b))}); the paper's "
                f"{fmt(paper)} mm is closer to contact {closer}."
            )
