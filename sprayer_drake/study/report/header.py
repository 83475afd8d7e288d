"""The report's head (the study, its runs) and its tail (the definition,
the comparisons and the resolved scenarios, folded)."""

from __future__ import annotations

import yaml

from sprayer_drake.study.report.context import ReportContext

SCENARIO_SUMMARY_FIELDS = (
    "suspension",
    "terrain",
    "speed_m_s",
    "duration_s",
    "boom_control",
    "boom_target_height_m",
    "metrics_start_s",
)


def write_header(ctx: ReportContext, ensemble_runs=()) -> None:
    """Title, description and run counts (``ensemble_runs``: the
    ensemble's, counted with the others): a few lines, so that the answer
    (Table 3) comes next."""
    study, doc, out = ctx.study, ctx.doc, ctx.out
    runs = [*ctx.runs, *ensemble_runs]
    name = study.get("name") or out.name
    doc.h(1, f"Study {name}")
    if study.get("description"):
        doc.p(study["description"])
    n_ok = sum(r.status == "ok" for r in runs)
    n_failed = sum(r.status == "failed" for r in runs)
    n_missing = sum(r.status == "missing" for r in runs)
    doc.p(
        f"{len(runs)} runs: {n_ok} finished, {n_failed} failed, "
        f"{n_missing} not run. Built from the saved runs in "
        f"{out.name}/runs by sprayer_drake.study.report; "
        "paper values are from "
        "Adams, Darr & Shah, J. ASABE 66(1) 2023 (Table 3 and the text)."
    )
    reused = [r.id for r in runs if r.reused]
    if reused:
        doc.p(
            f"{len(reused)} of them reused from the run cache, not "
            "recomputed (a finished run of the same resolved scenario and "
            "code version; `cache` in their run.json): "
            + ", ".join(reused)
            + "."
        )


def write_definition(ctx: ReportContext) -> None:
    """The study as written, its comparisons and every run's resolved
    scenario, folded at the end of the report."""
    study, runs, doc = ctx.study, ctx.runs, ctx.doc
    comparisons = ctx.comparisons
    doc.h(2, "Study definition")
    doc.begin_collapsed("The study as written, and its runs")
    if study.get("source"):
        doc.p(
            f"Source: {study['source']}. The fully resolved scenarios are "
            "in study.json and each run's run.json."
        )
    doc.code(_definition_yaml(study), "yaml")
    headers = ["run", "status"] + [f for f in SCENARIO_SUMMARY_FIELDS]
    doc.table(
        headers,
        [
            [r.id, r.status]
            + [str(r.scenario.get(f, "—")) for f in SCENARIO_SUMMARY_FIELDS]
            for r in runs
        ],
    )
    if comparisons:
        how = (
            "inferred (same scenario apart from suspension)"
            if study.get("comparisons_inferred")
            else "as given in the study"
        )
        doc.p(
            "Comparisons ("
            + how
            + "): "
            + "; ".join(f"{c.baseline} → {c.variant}" for c in comparisons)
            + "."
        )
    doc.end_collapsed()
    resolved = [r for r in runs if r.scenario]
    if resolved:
        doc.begin_collapsed("The resolved scenarios, run by run")
        for r in resolved:
            doc.p(f"{r.id}:")
            doc.code(
                yaml.safe_dump(
                    r.scenario, sort_keys=False, allow_unicode=True, width=78
                ),
                "yaml",
            )
        doc.end_collapsed()


def _definition_yaml(study: dict) -> str:
    """The study as it was written (not resolved), as YAML."""
    data = {"name": study.get("name")}
    if study.get("description"):
        data["description"] = study["description"]
    if study.get("defaults"):
        data["defaults"] = study["defaults"]
    data["runs"] = []
    for r in study.get("runs", []):
        item = {"id": r["id"]}
        if r.get("description"):
            item["description"] = r["description"]
        if r.get("scenario_given"):
            item["scenario"] = r["scenario_given"]
        data["runs"].append(item)
    if study.get("comparisons") and not study.get("comparisons_inferred"):
        data["comparisons"] = study["comparisons"]
    if study.get("paper"):
        data["paper"] = study["paper"]
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=78)
