"""The report's tail: every metric, the 3-D replays, run times and
versions, failed runs."""

from __future__ import annotations

import platform

from sprayer_drake.core.document import fmt
from sprayer_drake.results.provenance import versions
from sprayer_drake.results.store import REPLAY_FILE, SavedRun
from sprayer_drake.study.report.context import ReportContext
from sprayer_drake.study.report.sweep import HEADLINE

WIDE_TABLE_RUNS = 12
"""With more finished runs, 'All metrics' lists runs as rows (headline
metrics only) instead of one column per run."""


def write_runs(ctx: ReportContext) -> None:
    """All metrics, replays, times and versions, failures."""
    out, runs, doc = ctx.out, ctx.runs, ctx.doc
    discussion = ctx.discussion
    doc.h(2, "All metrics")
    done = [r for r in runs if r.metrics]
    if len(done) > WIDE_TABLE_RUNS:
        doc.p(
            f"{len(done)} finished runs: the headline metrics per run "
            "(every metric of every run is in metrics.csv)."
        )
        doc.table(
            ["run", *HEADLINE],
            [[r.id] + [fmt(r.metric(m)) for m in HEADLINE] for r in done],
        )
    elif done:
        metric_names = sorted({m for r in done for m in r.metrics})
        doc.table(
            ["metric"] + [r.id for r in done],
            [[m] + [_shown(r, m) for r in done] for m in metric_names],
        )
    else:
        doc.p("No run finished.")

    replays = [
        (f"{r.id}: 3-D replay", f"runs/{r.id}/{REPLAY_FILE}")
        for r in runs
        if (out / "runs" / r.id / REPLAY_FILE).is_file()
    ]
    if replays:
        doc.h(2, "3-D replays")
        doc.p(
            "Self-contained Meshcat pages (open offline in a browser; "
            "drag to orbit, the animation controls are under 'Open "
            "Controls')."
        )
        doc.links(replays)

    doc.h(2, "Runs: times and versions")
    rows = []
    for r in runs:
        info = r.info or r.failure or {}
        simulated = r.scenario.get("duration_s")
        rows.append(
            [
                r.id,
                r.status,
                "reused" if r.reused else "—",
                fmt(simulated),
                fmt(info.get("wall_time_s")),
                fmt(info.get("real_time_factor")),
                fmt(info.get("total_wall_time_s")),
                str(info.get("drake_version", "—")),
                str(info.get("python_version", "—")),
                str(info.get("package_version", "—")),
            ]
        )
    doc.table(
        [
            "run",
            "status",
            "run cache",
            "simulated [s]",
            "wall, simulation [s]",
            "real-time factor",
            "wall, total [s]",
            "drake",
            "python",
            "sprayer_drake",
        ],
        rows,
    )
    now = versions()
    doc.p(
        f"Report built with drake {now['drake_version']}, python "
        f"{now['python_version']}, sprayer_drake {now['package_version']} "
        f"on {platform.platform()}."
    )
    run_versions = {
        (r.info or r.failure or {}).get("drake_version")
        for r in runs
        if (r.info or r.failure)
    } - {None}
    if len(run_versions) > 1:
        discussion.append(
            "The runs were made with different Drake versions ("
            + ", ".join(sorted(run_versions))
            + "): they are "
            "not strictly comparable."
        )

    # -- failures ---------------------------------------------------------
    doc.h(2, "Failed runs")
    failed = [r for r in runs if r.status == "failed"]
    if failed:
        doc.table(
            ["run", "error type", "at t [s]", "error"],
            [
                [
                    r.id,
                    str(r.failure.get("error_type", "—")),
                    fmt(r.failure.get("time_s")),
                    str(r.failure.get("error", "—")),
                ]
                for r in failed
            ],
        )
        discussion.append(
            f"{len(failed)} run(s) failed ({', '.join(r.id for r in failed)})"
            ": every comparison that needs them is incomplete."
        )
    else:
        doc.p("None.")
    missing = [r for r in runs if r.status == "missing"]
    if missing:
        doc.p(
            "Not run (or interrupted): "
            + ", ".join(r.id for r in missing)
            + "."
        )
        discussion.append(
            f"{len(missing)} run(s) have no result yet ("
            + ", ".join(r.id for r in missing)
            + ")."
        )

    short = [
        r.id
        for r in runs
        if r.metrics and r.metrics.get("window_start_s", r.start_s) < r.start_s
    ]
    if short:
        discussion.append(
            "Too short to reach metrics_start_s, measured over "
            "their last second only: " + ", ".join(short) + "."
        )


def _shown(run: SavedRun, name: str) -> str:
    """A metric's value as the table shows it: a number formatted, a word
    (a peak's tire or event) as it is."""
    value = (run.metrics or {}).get(name)
    return value if isinstance(value, str) else fmt(run.metric(name))
