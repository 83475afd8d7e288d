"""Operator comfort: ISO 2631-1 beside the paper's equation 1."""

from __future__ import annotations

from sprayer_drake.study.report.context import ReportContext
from sprayer_drake.study.report.numbers import comfort_reaction, fmt

CREST_FACTOR_LIMIT = 9.0
"""ISO 2631-1 (6.2.1): above this crest factor the basic method is not
enough, and the running r.m.s. (MTVV) and the VDV are reported too."""


def _ratio(a: float | None, b: float | None) -> float | None:
    return None if a is None or not b else a / b


def write_comfort(ctx: ReportContext) -> None:
    """The comfort table and its discussion."""
    runs, doc, discussion = ctx.runs, ctx.doc, ctx.discussion
    doc.h(2, "Operator comfort: ISO 2631-1 beside the paper's equation 1")
    rows = []
    for r in runs:
        eq1, av = (
            r.metric("rms_accel_comfort_m_s2"),
            r.metric("iso2631_av_m_s2"),
        )
        rows.append(
            [
                r.id,
                fmt(eq1),
                fmt(ctx.paper(r.id, "rms_accel_comfort_m_s2")),
                fmt(av),
                fmt(r.metric("iso2631_awx_m_s2")),
                fmt(r.metric("iso2631_awy_m_s2")),
                fmt(r.metric("iso2631_awz_m_s2")),
                fmt(None if eq1 in (None, 0) or av is None else av / eq1),
                comfort_reaction(av),
                comfort_reaction(eq1),
            ]
        )
    doc.table(
        [
            "run",
            "eq. 1 (unweighted) [m/s²]",
            "paper eq. 1 [m/s²]",
            "ISO a_v [m/s²]",
            "a_wx",
            "a_wy",
            "a_wz",
            "a_v / eq. 1",
            "ISO Annex C reading of a_v",
            "Annex C reading of eq. 1",
        ],
        rows,
    )
    doc.p(
        "Equation 1 is the root sum of squares of the RMS of the zero-mean,"
        " unweighted seat accelerations (the paper's metric). a_v is the "
        "ISO 2631-1 vibration total value: frequency-weighted (Wd, Wd, Wk)"
        ", multiplying factors 1. Both are computed on what a seat "
        "accelerometer reads, the specific force (gravity's share along "
        "x and y when the cab tilts): the paper centres its series around "
        "zero, which only matters for signals that carry gravity's "
        "offset, and ISO 2631-1 measures with accelerometers "
        "(docs/schema.md, 'Comfort'). The kinematic acceleration's values"
        " are beside them."
        + (
            " The paper calls both of its equation-1 values (1.50 and "
            "2.19 m/s²) 'very uncomfortable' by ISO 2631-1."
            if any(
                ctx.paper(r.id, "rms_accel_comfort_m_s2") is not None
                for r in runs
            )
            else ""
        )
    )
    doc.table(
        [
            "run",
            "eq. 1, accelerometer [m/s²]",
            "eq. 1, kinematic",
            "a_v, accelerometer [m/s²]",
            "a_v, kinematic",
        ],
        [
            [
                r.id,
                fmt(r.metric("rms_accel_comfort_m_s2")),
                fmt(r.metric("rms_accel_comfort_kinematic_m_s2")),
                fmt(r.metric("iso2631_av_m_s2")),
                fmt(r.metric("iso2631_av_kinematic_m_s2")),
            ]
            for r in runs
        ],
    )
    peaky = [
        r
        for r in runs
        if any(
            (r.metric(f"iso2631_crest_factor_{a}") or 0) > CREST_FACTOR_LIMIT
            for a in "xyz"
        )
    ]
    if peaky:
        doc.p(
            f"Crest factors above {CREST_FACTOR_LIMIT:g} (ISO 2631-1: "
            "the basic r.m.s. method may underestimate; MTVV and VDV are "
            "given beside it):"
        )
        doc.table(
            [
                "run",
                "axis",
                "crest factor",
                "a_w [m/s²]",
                "MTVV [m/s²]",
                "MTVV / a_w",
                "VDV [m/s^1.75]",
            ],
            [
                [
                    r.id,
                    a,
                    fmt(r.metric(f"iso2631_crest_factor_{a}")),
                    fmt(r.metric(f"iso2631_aw{a}_m_s2")),
                    fmt(r.metric(f"iso2631_mtvv_{a}_m_s2")),
                    fmt(
                        _ratio(
                            r.metric(f"iso2631_mtvv_{a}_m_s2"),
                            r.metric(f"iso2631_aw{a}_m_s2"),
                        )
                    ),
                    fmt(r.metric(f"iso2631_vdv_{a}_m_s1_75")),
                ]
                for r in peaky
                for a in "xyz"
                if (r.metric(f"iso2631_crest_factor_{a}") or 0)
                > CREST_FACTOR_LIMIT
            ],
        )
    comfort_notes = []
    for r in runs:
        eq1, av = (
            r.metric("rms_accel_comfort_m_s2"),
            r.metric("iso2631_av_m_s2"),
        )
        if eq1 is None or av is None:
            continue
        comfort_notes.append(
            f"{r.id}: a_v {fmt(av)} m/s² is {100 * av / eq1:.0f} % of its "
            f"equation-1 value {fmt(eq1)} m/s² (a_v reads "
            f"'{comfort_reaction(av)}', equation 1 would read "
            f"'{comfort_reaction(eq1)}')"
            if eq1 > 0
            else f"{r.id}: equation 1 is 0"
        )
    if comfort_notes:
        discussion.append(
            "Comfort, weighted vs unweighted: "
            + "; ".join(comfort_notes)
            + "."
        )
