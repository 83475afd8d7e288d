"""The ensemble section: Table 3's changes over the members of a
parameter set (:mod:`sprayer_drake.study.ensemble`), each reading of each
quantity (:mod:`sprayer_drake.analysis.readings`, the headline first) with
the best member's value, the median and 5-95 % range, and the share of
members with the paper's sign; and ``ensemble.csv``, one row per member
and metric."""

from __future__ import annotations

import csv
import io

import numpy as np

from sprayer_drake.analysis.readings import READINGS
from sprayer_drake.core.files import atomic_write_bytes
from sprayer_drake.results.store import SavedRun
from sprayer_drake.study.ensemble import ENSEMBLE_COLUMNS, ENSEMBLE_FILE
from sprayer_drake.study.report.context import ReportContext
from sprayer_drake.study.report.figures import COVERAGE_METRICS
from sprayer_drake.study.report.numbers import fmt, label, pct, rel_change
from sprayer_drake.study.report.table3 import (
    QUANTITY_WORDS,
    headlines,
    ordered_readings,
    paper_metric,
    verdict,
)

LIFTOFF_METRICS = ("opt_tire_liftoff_fraction", "opt_tire_liftoff_longest_s")
"""The optimization tires' lift-off: the variant's value (the baseline has
no optimization tire)."""
VARIANT_METRICS = (*COVERAGE_METRICS, *LIFTOFF_METRICS)
"""The metrics whose variant value the ensemble summarises, not a
change."""
ENSEMBLE_METRICS = (
    *(r.metric for readings in READINGS.values() for r in readings),
    *VARIANT_METRICS,
)
"""The metrics the ensemble reports: every reading of Table 3's three
quantities, then the variant's stroke coverage (the paper's Table 3 gives
it for the optimized runs) and its optimization tires' lift-off."""


def ensemble_rows(
    members: list[str], pairs: dict[str, tuple[SavedRun, SavedRun]]
) -> list[dict]:
    """One row per finished member and metric, ``ENSEMBLE_COLUMNS``."""
    rows = []
    for name in members:
        if name not in pairs:
            continue
        b, v = pairs[name]
        for m in ENSEMBLE_METRICS:
            ob, ov = b.metric(m), v.metric(m)
            rows.append(
                {
                    "member": name,
                    "metric": m,
                    "baseline": ob,
                    "optimized": ov,
                    "change_pct": rel_change(ob, ov),
                }
            )
    return rows


def ensemble_csv(rows: list[dict]) -> bytes:
    buffer = io.StringIO()
    writer = csv.DictWriter(
        buffer, fieldnames=list(ENSEMBLE_COLUMNS), lineterminator="\n"
    )
    writer.writeheader()
    for row in rows:
        writer.writerow(
            {k: "" if row[k] is None else row[k] for k in ENSEMBLE_COLUMNS}
        )
    return buffer.getvalue().encode()


def ensemble_run_ids(study: dict) -> set[str]:
    """The ids of the ensemble's runs in ``study.json`` (the other report
    sections leave them out: they are summarised here)."""
    spec = study.get("ensemble")
    if not spec:
        return set()
    return {
        f"{spec['id']}_{m['member']}_{side}"
        for m in spec["members"]
        for side in ("baseline", "variant")
    }


def write_ensemble(ctx: ReportContext, runs: list[SavedRun]) -> None:
    """The section and ``OUT/ensemble.csv`` (nothing without an
    ensemble). ``runs``: the ensemble's saved runs."""
    spec = ctx.study.get("ensemble")
    if not spec:
        if ctx.study.get("ensemble_summary"):
            write_shipped_ensemble(ctx, ctx.study["ensemble_summary"])
        return
    doc = ctx.doc
    prefix = spec["id"]
    members = [m["member"] for m in spec["members"]]
    by_id = {r.id: r for r in runs}
    pairs: dict[str, tuple[SavedRun, SavedRun]] = {}
    failed: list[str] = []
    for name in members:
        b = by_id.get(f"{prefix}_{name}_baseline")
        v = by_id.get(f"{prefix}_{name}_variant")
        if b is not None and v is not None:
            if b.status == "ok" and v.status == "ok":
                pairs[name] = (b, v)
            elif "failed" in (b.status, v.status):
                failed.append(name)
    rows = ensemble_rows(members, pairs)
    atomic_write_bytes(ctx.out / ENSEMBLE_FILE, ensemble_csv(rows))
    doc.h(2, "The prediction as an ensemble")
    paper = spec.get("paper") or {}
    failures = (
        f" ({', '.join(failed)}: counted as failed, not as results)"
        if failed
        else ""
    )
    doc.p(
        f"{len(members)} members from {spec['members_file']} (best "
        f"first), each run as the baseline and as the variant: "
        f"{len(pairs)} pairs finished, {len(failed)} with a failed "
        f"run{failures}. Each member is a parameter set the calibration "
        "could not tell apart from the others; the spread is the "
        "uncertainty the unidentified parameters leave in the prediction. "
        f"Per member and metric: {ENSEMBLE_FILE}."
    )
    doc.links([(ENSEMBLE_FILE, ENSEMBLE_FILE)])
    if not pairs:
        return
    best = next(name for name in members if name in pairs)
    write_summary_table(ctx, rows, best, paper, len(pairs))


def write_shipped_ensemble(ctx: ReportContext, summary: dict) -> None:
    """The ensemble section from an ``ensemble_summary``: another study's
    measured ``ensemble.csv``, not rerun here."""
    doc, members = ctx.doc, summary["members"]
    doc.h(2, "The prediction as an ensemble")
    doc.p(
        f"Not rerun here: {len(members)} members measured by the study "
        f"{summary['study']} and shipped as {summary['file']} (both beside "
        "this study's file; one row per member and metric; `sprayer-drake "
        "study` on that study file reruns it). Each member is a "
        "parameter set the calibration could not tell apart from the "
        "others; the spread is the uncertainty the unidentified parameters "
        "leave in the prediction."
    )
    write_summary_table(
        ctx, summary["rows"], members[0], summary["paper"], len(members)
    )


def write_summary_table(
    ctx: ReportContext, rows: list[dict], best: str, paper: dict, n: int
) -> None:
    """The summary table of ``rows`` (``ensemble.csv``'s, ``n`` members,
    ``best`` first) beside the published values ``paper``, every reading
    grouped under its quantity, the headline first (a reading without
    rows, as in an ``ensemble.csv`` written before it, is left out), and
    the verdicts in the Discussion."""
    doc = ctx.doc
    heads, _ = headlines(ctx.study)
    published_b = paper.get("baseline") or {}
    published_v = paper.get("variant") or {}
    table = []
    said: dict[str, list[str]] = {}  # quantity -> its readings' verdicts
    for quantity, r, is_head in ordered_readings(heads):
        values = _values(rows, r.metric, "change_pct")
        if not len(values):
            continue
        pm = paper_metric(quantity)
        paper_value = rel_change(published_b.get(pm), published_v.get(pm))
        best_value = _best(rows, best, r.metric, "change_pct")
        lo, med, hi = np.percentile(values, [5, 50, 95])
        role = "headline" if is_head else "other reading"
        share = ""
        judged = ""
        if paper_value is not None:
            agree = np.mean(np.sign(values) == np.sign(paper_value))
            share = f"{100 * agree:.0f} %"
            judged = verdict(float(med), paper_value)
            said.setdefault(quantity, []).append(
                f"{r.name} (headline) {share}, the median's verdict "
                f"{judged} (median {pct(float(med))}, the paper "
                f"{pct(paper_value)})"
                if is_head
                else f"{r.name} {share}"
            )
        table.append(
            [
                QUANTITY_WORDS[quantity],
                f"{r.name} ({role})",
                label(r.metric) + " change",
                pct(best_value),
                pct(float(med)),
                f"{pct(float(lo))} … {pct(float(hi))}",
                share,
                "" if paper_value is None else pct(paper_value),
                judged,
            ]
        )
    for m in VARIANT_METRICS:
        values = _values(rows, m, "optimized")
        if not len(values):
            continue
        paper_value = published_v.get(m)
        lo, med, hi = np.percentile(values, [5, 50, 95])
        table.append(
            [
                "stroke coverage" if m in COVERAGE_METRICS else "lift-off",
                "—",
                label(m) + " (variant)",
                fmt(_best(rows, best, m, "optimized")),
                fmt(float(med)),
                f"{fmt(float(lo))} … {fmt(float(hi))}",
                "",
                "" if paper_value is None else fmt(paper_value),
                "",
            ]
        )
    doc.table(
        [
            "quantity",
            "reading",
            "metric",
            f"best member ({best})",
            "median",
            "5–95 %",
            "members with the paper's sign",
            "paper",
            "verdict (median)",
        ],
        table,
    )
    if said:
        ctx.discussion.append(
            f"Over the ensemble's {n} members, the share of members with "
            "the paper's sign per reading (the headline first): "
            + "; ".join(
                f"{QUANTITY_WORDS[q]}: {', '.join(parts)}"
                for q, parts in said.items()
            )
            + "."
        )


def _values(rows: list[dict], metric: str, column: str) -> np.ndarray:
    """The members' ``column`` of ``metric``, those given."""
    return np.array(
        [
            r[column]
            for r in rows
            if r["metric"] == metric and r[column] is not None
        ],
        dtype=float,
    )


def _best(
    rows: list[dict], best: str, metric: str, column: str
) -> float | None:
    """The best member's ``column`` of ``metric`` (None if not given)."""
    return next(
        (
            r[column]
            for r in rows
            if r["member"] == best and r["metric"] == metric
        ),
        None,
    )
