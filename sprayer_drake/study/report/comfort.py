"""Operator comfort: ISO 2631-1 beside the paper's equation 1."""

from __future__ import annotations

from sprayer_drake.study.report.context import ReportContext
from sprayer_drake.study.report.numbers import comfort_reaction, fmt


def write_comfort(ctx: ReportContext) -> None:
    """The comfort table and its discussion."""
    runs, doc, discussion = ctx.runs, ctx.doc, ctx.discussion
    doc.h(2, "Operator comfort: ISO 2631-1 beside the paper's equation 1")
    rows = []
    for r in runs:
        eq1, av = r.metric("rms_accel_comfort_m_s2"), r.metric(
            "iso2631_av_m_s2")
        rows.append([r.id, fmt(eq1),
                     fmt(ctx.paper(r.id, "rms_accel_comfort_m_s2")),
                     fmt(av), fmt(r.metric("iso2631_awx_m_s2")),
                     fmt(r.metric("iso2631_awy_m_s2")),
                     fmt(r.metric("iso2631_awz_m_s2")),
                     fmt(None if eq1 in (None, 0) or av is None
                         else av / eq1),
                     comfort_reaction(av), comfort_reaction(eq1)])
    doc.table(["run", "eq. 1 (unweighted) [m/s²]", "paper eq. 1 [m/s²]",
               "ISO a_v [m/s²]", "a_wx", "a_wy", "a_wz", "a_v / eq. 1",
               "ISO Annex C reading of a_v", "Annex C reading of eq. 1"],
              rows)
    doc.p("Equation 1 is the root sum of squares of the RMS of the zero-mean,"
          " unweighted cab accelerations (the paper's metric). a_v is the "
          "ISO 2631-1 vibration total value: frequency-weighted (Wd, Wd, Wk)"
          ", multiplying factors 1."
          + (" The paper calls both of its equation-1 values (1.50 and "
             "2.19 m/s²) 'very uncomfortable' by ISO 2631-1." if any(
                 ctx.paper(r.id, "rms_accel_comfort_m_s2") is not None
                 for r in runs) else ""))
    comfort_notes = []
    for r in runs:
        eq1, av = r.metric("rms_accel_comfort_m_s2"), r.metric(
            "iso2631_av_m_s2")
        if eq1 is None or av is None:
            continue
        comfort_notes.append(
            f"{r.id}: a_v {fmt(av)} m/s² is {100 * av / eq1:.0f} % of its "
            f"equation-1 value {fmt(eq1)} m/s² (a_v reads "
            f"'{comfort_reaction(av)}', equation 1 would read "
            f"'{comfort_reaction(eq1)}')" if eq1 > 0 else
            f"{r.id}: equation 1 is 0")
    if comfort_notes:
        discussion.append("Comfort, weighted vs unweighted: "
                          + "; ".join(comfort_notes) + ".")
