"""The study report, rebuilt from saved runs only.

:func:`write_report` reads ``OUT/study.json`` (if present) and
``OUT/runs/<id>/{metrics.json,run.json,log.parquet,failed.json}`` and
writes

* ``OUT/figures/*.png`` (see :mod:`sprayer_drake.analysis.figures`);
* ``OUT/report.md``, which references the figures;
* ``OUT/report.html``, self-contained (figures embedded as base64 PNG, no
  external files, no network).

Contents, one module per section, the answer first: the study in a few
lines (:mod:`.header`); the paper's Table 3 beside ours with the
baseline -> variant changes, a verdict per change (sign, ratio to the
paper's) and the event behind each peak tire load (:mod:`.table3`); runs
on a fast tire tier beside the reference tire's (:mod:`.tiers`); what the
booms' ground contact changes (:mod:`.boom_contact`); stroke coverage
against the paper's 81.0 % / 95.4 % (:mod:`.coverage`); ISO 2631-1
comfort beside the paper's equation 1 (:mod:`.comfort`); the
trajectory-optimisation cross-check (:mod:`.crosscheck`); the active
suspension against the ideal, with the cylinder sizing (:mod:`.active`);
what Table 3's signs rest on, a factorial screened and confirmed
(:mod:`.signs`); sweeps, sensitivity and the comfort vs boom trade-off
(:mod:`.sweep`); validation
against reference time series (:mod:`.validation`); the figures
(:mod:`.figures`); every metric, run times and versions, failed runs
(:mod:`.runs`); a Discussion generated from the numbers; and, folded at
the end, the study definition and the resolved scenarios
(:mod:`.header`).
"""

from __future__ import annotations

from pathlib import Path

from sprayer_drake.core.document import FigureEntry
from sprayer_drake.core.files import atomic_write_bytes
from sprayer_drake.study.report import crosscheck, sweep, validation
from sprayer_drake.study.report.active import write_active
from sprayer_drake.study.report.boom_contact import write_boom_contact
from sprayer_drake.study.report.comfort import write_comfort
from sprayer_drake.study.report.context import ReportContext
from sprayer_drake.study.report.coverage import write_coverage
from sprayer_drake.study.report.ensemble import (
    ensemble_run_ids,
    write_ensemble,
)
from sprayer_drake.study.report.figures import build_figures
from sprayer_drake.study.report.header import write_definition, write_header
from sprayer_drake.study.report.numbers import CLOSE_PCT
from sprayer_drake.study.report.runs import write_runs
from sprayer_drake.study.report.saved import load_saved
from sprayer_drake.study.report.signs import (
    factorial_run_ids,
    write_signs,
    write_signs_summary,
)
from sprayer_drake.study.report.table3 import write_table3
from sprayer_drake.study.report.tiers import write_tiers

__all__ = ["load_saved", "write_report"]


def write_report(out_dir: str | Path) -> dict[str, Path]:
    """Rebuild ``OUT/report.html``, ``OUT/report.md`` and ``OUT/figures``
    from the saved runs; return their paths (keys ``markdown``, ``html``,
    ``figures``). InputError if OUT holds no runs."""
    out = Path(out_dir)
    study, runs = load_saved(out)
    members = ensemble_run_ids(study)
    cells = factorial_run_ids(study)
    plain = [r for r in runs if r.id not in members | cells]
    member_runs = [r for r in runs if r.id in members]
    cell_runs = [r for r in runs if r.id in cells]
    ctx = ReportContext(out, study, plain)
    write_header(ctx, member_runs)
    # a study that is an ensemble alone has no run of its own to put in
    # Table 3, coverage or comfort: its ensemble section is the answer
    if plain:
        write_table3(ctx)
        write_tiers(ctx)
    write_ensemble(ctx, member_runs)
    write_signs_summary(ctx)
    write_signs(ctx, cell_runs)
    if plain:
        write_boom_contact(ctx)
        write_coverage(ctx)
        write_comfort(ctx)
    section_figures = crosscheck.write_section(
        ctx.doc, study, ctx.by_id, ctx.discussion
    )
    section_figures += sweep.write_section(
        ctx.doc, study, ctx.by_id, ctx.discussion
    )
    section_figures += validation.write_section(
        ctx.doc, study, ctx.by_id, ctx.discussion
    )
    section_figures += write_active(ctx)
    fig_dir = _write_figures(ctx, section_figures)
    # every metric, time and version: the members' or the cells' when
    # there is no other
    write_runs(
        ctx
        if plain
        else ReportContext(
            out,
            study,
            member_runs + cell_runs,
            ctx.doc,
            ctx.discussion,
            ctx.tally,
        )
    )
    _write_discussion(ctx)
    write_definition(ctx)

    name = study.get("name") or out.name
    md_path, html_path = out / "report.md", out / "report.html"
    atomic_write_bytes(md_path, ctx.doc.markdown().encode())
    atomic_write_bytes(html_path, ctx.doc.html(f"Study {name}").encode())
    return {"markdown": md_path, "html": html_path, "figures": fig_dir}


def _write_figures(
    ctx: ReportContext, section_figures: list[FigureEntry]
) -> Path:
    """The Figures section; every figure (the sections' too) written to
    ``OUT/figures``, and figures of an earlier report removed."""
    doc = ctx.doc
    doc.h(2, "Figures")
    entries = build_figures(ctx.study, ctx.runs)
    fig_dir = ctx.out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    names = {entry.name for entry in section_figures}
    for entry in section_figures:
        atomic_write_bytes(fig_dir / entry.name, entry.png)
    for entry in entries:
        atomic_write_bytes(fig_dir / entry.name, entry.png)
        names.add(entry.name)
        doc.figure(entry)
    for old in fig_dir.glob("*.png"):
        if old.name not in names:
            old.unlink()
    if not entries and ctx.study.get("sweep"):
        doc.p(
            "No time-series figure: sweep runs are summarised in the "
            "sweep section above."
        )
    elif not entries and ctx.study.get("ensemble") and not ctx.runs:
        doc.p(
            "No time-series figure: the ensemble's runs are summarised in "
            "its section above."
        )
    elif not entries:
        doc.p("No figure: no run has a saved log.")
    return fig_dir


def _write_discussion(ctx: ReportContext) -> None:
    """The Discussion: the tally in numbers, then every sentence the
    sections added."""
    doc, tally = ctx.doc, ctx.tally
    doc.h(2, "Discussion")
    summary = []
    if tally.total_sign:
        summary.append(
            f"{tally.agree_sign} of {tally.total_sign} published "
            "baseline → variant changes have our sign"
        )
    if tally.total_values:
        summary.append(
            f"{tally.close_values} of {tally.total_values} "
            f"published values are within {CLOSE_PCT:g} % of "
            "ours"
        )
    if summary:
        doc.p("In numbers: " + "; ".join(summary) + ".")
    elif not ctx.discussion:
        doc.p("The study gives no published values to compare with.")
    terrains = {r.terrain.partition(":")[0] for r in ctx.runs}
    if "aggressive" in terrains and ctx.paper_values:
        ctx.discussion.append(
            "The aggressive terrain here is designed after the paper's "
            "figure 7 (its geometry is not published; docs/terrain.md), so "
            "absolute values on it are not expected to match the paper's; "
            "the signs of the changes are the sturdier comparison."
        )
    if "aggressive_identified" in terrains and ctx.paper_values:
        ctx.discussion.append(
            "aggressive_identified is the aggressive family identified from "
            "the paper's baseline values with the machine frozen (studies/"
            "calibrate_aggressive_terrain.yaml, docs/terrain.md): the "
            "baseline's agreement there "
            "is the calibration's, not an independent check; the optimized "
            "run on it is a prediction (its values were not targets)."
        )
    doc.items(ctx.discussion)
