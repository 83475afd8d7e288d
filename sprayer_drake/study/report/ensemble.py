"""The ensemble section: Table 3's changes over the members of a
parameter set (:mod:`sprayer_drake.study.ensemble`), each with the best
member's value, the median and 5-95 % range, and the share of members
with the paper's sign; and ``ensemble.csv``, one row per member and
metric."""

from __future__ import annotations

import csv
import io

import numpy as np

from sprayer_drake.core.files import atomic_write_bytes
from sprayer_drake.results.store import SavedRun
from sprayer_drake.study.ensemble import ENSEMBLE_COLUMNS, ENSEMBLE_FILE
from sprayer_drake.study.report.context import ReportContext
from sprayer_drake.study.report.figures import COVERAGE_METRICS
from sprayer_drake.study.report.numbers import fmt, label, pct, rel_change
from sprayer_drake.study.report.table3 import TABLE3_METRICS, verdict

ENSEMBLE_METRICS = (*TABLE3_METRICS, *COVERAGE_METRICS)
"""The metrics the ensemble reports (coverage: the variant's value, the
paper's Table 3 gives it for the optimized runs)."""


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
    ``best`` first) beside the published values ``paper``, and the
    verdicts in the Discussion."""
    doc = ctx.doc
    table = []
    verdicts: list[str] = []
    for m in ENSEMBLE_METRICS:
        coverage = m in COVERAGE_METRICS
        values = np.array(
            [
                r["optimized" if coverage else "change_pct"]
                for r in rows
                if r["metric"] == m
                and r["optimized" if coverage else "change_pct"] is not None
            ],
            dtype=float,
        )
        if not len(values):
            continue
        pb = (paper.get("baseline") or {}).get(m)
        pv = (paper.get("variant") or {}).get(m)
        paper_value = pv if coverage else rel_change(pb, pv)
        best_row = next(
            r for r in rows if r["member"] == best and r["metric"] == m
        )
        best_value = best_row["optimized" if coverage else "change_pct"]
        lo, med, hi = np.percentile(values, [5, 50, 95])
        show = fmt if coverage else pct
        if coverage or paper_value is None:
            agree = ""
        else:
            share = np.mean(np.sign(values) == np.sign(paper_value))
            agree = f"{100 * share:.0f} %"
        if not coverage and paper_value is not None:
            verdicts.append(
                f"{label(m)}: {verdict(float(med), paper_value)} "
                f"(median {pct(float(med))}, the paper {pct(paper_value)})"
            )
        table.append(
            [
                label(m) + (" (variant)" if coverage else " change"),
                show(best_value),
                show(float(med)),
                f"{show(float(lo))} … {show(float(hi))}",
                agree,
                "" if paper_value is None else show(paper_value),
                ""
                if coverage or paper_value is None
                else verdict(float(med), paper_value),
            ]
        )
    doc.table(
        [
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
    if verdicts:
        ctx.discussion.append(
            f"Over the ensemble's {n} members: " + "; ".join(verdicts) + "."
        )
