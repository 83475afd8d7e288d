"""The factorial section (:mod:`sprayer_drake.study.factorial`): what
Table 3's signs rest on.

For every reading of the three Table 3 metrics
(:mod:`sprayer_drake.analysis.readings`): a sign map (the change in each
cell on each terrain, the reference's where it was confirmed, the
screen's otherwise, and the share of terrains with the paper's sign); the
cell nearest the paper's three changes; the optimization tires' lift-off
and any rollover per cell. ``OUT/signs.csv`` holds every value, one row
per terrain, cell, tier and metric.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from sprayer_drake.analysis.readings import HEADLINE, READINGS
from sprayer_drake.core.files import atomic_write_bytes
from sprayer_drake.results.store import SavedRun
from sprayer_drake.study.factorial import SIGNS_COLUMNS
from sprayer_drake.study.report.context import ReportContext
from sprayer_drake.study.report.numbers import pct, rel_change, sign

SIGNS_FILE = "signs.csv"
TERRAIN_BASELINE = "baseline"
"""The label of a terrain's baseline run among the cells' labels."""
LIFTOFF_METRICS = ("opt_tire_liftoff_fraction", "opt_tire_liftoff_longest_s")
PAPER_METRIC = {q: rs[0].metric for q, rs in READINGS.items()}
"""The metric each quantity's published values are given under."""


def factorial_run_ids(study: dict) -> set[str]:
    """The ids of the factorial's runs in ``study.json``."""
    return {r["id"] for r in study.get("runs") or [] if r.get("factorial")}


def _cell_label(cell: dict) -> str:
    if not cell:
        return TERRAIN_BASELINE
    # sorted: study.json stores the cell's factors sorted by name
    return ", ".join(f"{k} {_level(v)}" for k, v in sorted(cell.items()))


def _level(value) -> str:
    if isinstance(value, bool):
        return "on" if value else "off"
    return f"{value:g}" if isinstance(value, float) else str(value)


def _failure(run: SavedRun) -> str:
    error = (run.failure or {}).get("error") or "failed"
    return "rolled over" if "rolled over" in error else "failed"


class _Grid:
    """The factorial's saved runs by (terrain, cell, tier)."""

    def __init__(self, ctx: ReportContext, runs: list[SavedRun]):
        by_id = {r.id: r for r in runs}
        self.runs: dict[tuple[str, str, str], SavedRun] = {}
        self.cells: list[str] = []
        self.cell_levels: dict[str, dict] = {}
        self.terrains: list[str] = []
        for entry in ctx.study.get("runs") or []:
            where = entry.get("factorial")
            if not where or entry["id"] not in by_id:
                continue
            label = _cell_label(where["cell"])
            key = (where["terrain"], label, where["tier"])
            self.runs[key] = by_id[entry["id"]]
            if where["terrain"] not in self.terrains:
                self.terrains.append(where["terrain"])
            if where["cell"] and label not in self.cells:
                self.cells.append(label)
                self.cell_levels[label] = where["cell"]

    def pair(self, terrain: str, cell: str, tier: str):
        return (
            self.runs.get((terrain, TERRAIN_BASELINE, tier)),
            self.runs.get((terrain, cell, tier)),
        )

    def best_tier(self, terrain: str, cell: str) -> str | None:
        """'reference' where the cell was confirmed there, else 'screen'
        where it was screened."""
        for tier in ("reference", "screen"):
            b, v = self.pair(terrain, cell, tier)
            if b is not None and v is not None:
                return tier
        return None

    def change(self, terrain, cell, tier, metric):
        """(change [%] or None, words for a missing one)."""
        b, v = self.pair(terrain, cell, tier)
        for run in (b, v):
            if run is None:
                return None, "not run"
            if run.status == "failed":
                return None, (
                    _failure(run) if run is v else f"baseline {_failure(run)}"
                )
            if run.status != "ok":
                return None, run.status
        assert b is not None and v is not None
        return rel_change(b.metric(metric), v.metric(metric)), ""


def write_signs(ctx: ReportContext, runs: list[SavedRun]) -> None:
    """The section and ``OUT/signs.csv`` (nothing without a factorial)."""
    spec = ctx.study.get("factorial")
    if not spec:
        return
    grid = _Grid(ctx, runs)
    atomic_write_bytes(ctx.out / SIGNS_FILE, _signs_csv(grid))
    doc = ctx.doc
    doc.h(2, "What Table 3's signs rest on")
    paper = _paper_changes(spec.get("paper") or {})
    n_ref = sum(1 for (_, _, tier) in grid.runs if tier == "reference")
    doc.p(
        f"{len(grid.cells)} cells of the optimization subsystem's open "
        f"choices on {len(grid.terrains)} terrains, each beside its "
        "terrain's baseline, screened on "
        f"{_tier_words(spec)}; {n_ref} runs confirmed on the hydroelastic "
        "reference (the quoted cells that are undamped, stiff or within "
        f"{spec.get('near_zero_points', 0):g} points of zero, and the "
        "cell nearest the paper's changes). A value is the reference's "
        "where the cell was confirmed (marked R), the screen's otherwise "
        "(S). Every value is in "
        f"{SIGNS_FILE}."
    )
    doc.links([(SIGNS_FILE, SIGNS_FILE)])
    headline = ctx.study.get("headline_readings") or {}
    for quantity, readings in READINGS.items():
        chosen = headline.get(quantity, HEADLINE[quantity].name)
        for reading in readings:
            mark = " (the headline reading)" if reading.name == chosen else ""
            doc.h(3, f"{quantity}: {reading.name}{mark}")
            doc.p(reading.words + ".")
            _sign_map(ctx, grid, reading.metric, paper.get(quantity))
    _nearest(ctx, grid, paper)
    _liftoff(ctx, grid)


def _tier_words(spec: dict) -> str:
    tire = (spec.get("screen") or {}).get("tire") or {}
    return f"the {tire.get('model', 'screening')} tire"


def _paper_changes(paper: dict) -> dict[str, float]:
    b, v = paper.get("baseline") or {}, paper.get("variant") or {}
    out = {}
    for quantity, metric in PAPER_METRIC.items():
        change = rel_change(b.get(metric), v.get(metric))
        if change is not None:
            out[quantity] = change
    return out


def _cell_text(grid: _Grid, terrain: str, cell: str, metric: str) -> str:
    tier = grid.best_tier(terrain, cell)
    if tier is None:
        return "—"
    change, why = grid.change(terrain, cell, tier, metric)
    mark = "R" if tier == "reference" else "S"
    return f"{pct(change)} {mark}" if change is not None else f"{why} {mark}"


def _sign_map(ctx, grid: _Grid, metric: str, paper: float | None) -> None:
    rows = []
    for cell in grid.cells:
        held = counted = 0
        row = [cell]
        for terrain in grid.terrains:
            row.append(_cell_text(grid, terrain, cell, metric))
            tier = grid.best_tier(terrain, cell)
            if tier is None or paper is None:
                continue
            change, _ = grid.change(terrain, cell, tier, metric)
            if change is not None:
                counted += 1
                held += sign(change) == sign(paper)
        row.append(f"{held} of {counted}" if counted else "—")
        rows.append(row)
    paper_text = pct(paper) if paper is not None else "none published"
    ctx.doc.p(f"The paper's change: {paper_text}.")
    ctx.doc.table(
        ["cell", *grid.terrains, "terrains with the paper's sign"], rows
    )


def _nearest(ctx: ReportContext, grid: _Grid, paper: dict) -> None:
    """Per terrain, the cell whose headline changes are nearest the
    paper's (least sum of squares in points), on the best tier."""
    if not paper:
        return
    rows = []
    for terrain in grid.terrains:
        best, best_d, best_changes = None, math.inf, {}
        for cell in grid.cells:
            tier = grid.best_tier(terrain, cell)
            if tier is None:
                continue
            changes = {
                q: grid.change(terrain, cell, tier, PAPER_METRIC[q])[0]
                for q in paper
            }
            if any(c is None for c in changes.values()):
                continue
            d = sum((changes[q] - paper[q]) ** 2 for q in paper)
            if d < best_d:
                best, best_d, best_changes = (cell, tier), d, changes
        if best is None:
            continue
        rows.append(
            [
                terrain,
                best[0],
                "reference" if best[1] == "reference" else "screen",
                *(pct(best_changes[q]) for q in paper),
                f"{math.sqrt(best_d):.1f}",
            ]
        )
    ctx.doc.h(3, "The cell nearest the paper's three changes")
    ctx.doc.p(
        "Paper: "
        + ", ".join(f"{q} {pct(c)}" for q, c in paper.items())
        + "; the distance is the root of the summed squared differences "
        "of the headline changes, in points."
    )
    ctx.doc.table(
        ["terrain", "cell", "tier", *paper, "distance [points]"], rows
    )


def _liftoff(ctx: ReportContext, grid: _Grid) -> None:
    rows = []
    for cell in grid.cells:
        row = [cell]
        for terrain in grid.terrains:
            tier = grid.best_tier(terrain, cell)
            _, v = grid.pair(terrain, cell, tier) if tier else (None, None)
            if v is None:
                row.append("—")
            elif v.status != "ok":
                row.append(_failure(v))
            else:
                share = v.metric(LIFTOFF_METRICS[0])
                longest = v.metric(LIFTOFF_METRICS[1])
                row.append(
                    "—"
                    if share is None or longest is None
                    else f"{100 * share:.1f} % / {longest:.2f} s"
                )
        rows.append(row)
    ctx.doc.h(3, "Lift-off and rollover per cell")
    ctx.doc.p(
        "The optimization tires' lift-off (any of them carrying less "
        "than 1 N): its share of the metrics window / its longest "
        "episode; the paper's words (P:L45, P:L68) ask for occasional "
        "and brief: under 10 % and no episode over 1 s. 'rolled over': "
        "the run stopped with the chassis past its tilt limit, a failure, "
        "not a result."
    )
    ctx.doc.table(["cell", *grid.terrains], rows)


def _signs_csv(grid: _Grid) -> bytes:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(SIGNS_COLUMNS)
    metrics = [r.metric for rs in READINGS.values() for r in rs]
    metrics += list(LIFTOFF_METRICS)
    for (terrain, cell, tier), run in sorted(grid.runs.items()):
        if cell not in grid.cell_levels:
            continue  # a terrain's baseline: the cells' reference
        b, _ = grid.pair(terrain, cell, tier)
        for metric in metrics:
            base = b.metric(metric) if b is not None else None
            value = run.metric(metric)
            change = rel_change(base, value)
            status = run.status if run.status != "failed" else _failure(run)
            writer.writerow(
                [
                    terrain,
                    cell,
                    tier,
                    metric,
                    "" if base is None else repr(base),
                    "" if value is None else repr(value),
                    "" if change is None else repr(change),
                    status,
                ]
            )
    return buffer.getvalue().encode()


def _summary_changes(rows: list[dict]):
    """{(terrain, cell): {metric: change}} of the reference rows, and the
    cells' statuses."""
    changes: dict[tuple[str, str], dict[str, float]] = {}
    status: dict[tuple[str, str], str] = {}
    for row in rows:
        if row["tier"] != "reference":
            continue
        key = (row["terrain"], row["cell"])
        status[key] = row["status"]
        if row["change_pct"] is not None:
            changes.setdefault(key, {})[row["metric"]] = row["change_pct"]
    return changes, status


def write_signs_summary(ctx: ReportContext) -> None:
    """One paragraph from a shipped ``signs.csv`` (``signs_summary``): what
    the paper's three signs need, on the reference."""
    summary = ctx.study.get("signs_summary")
    if not summary:
        return
    paper = _paper_changes(summary.get("paper") or {})
    changes, status = _summary_changes(summary["rows"])
    default = _cell_label(summary.get("defaults") or {})
    headline = {q: rs[0].metric for q, rs in READINGS.items()}

    def with_sign(values: dict, quantity: str) -> list[str]:
        return [
            r.name
            for r in READINGS[quantity]
            if r.metric in values
            and quantity in paper
            and sign(values[r.metric]) == sign(paper[quantity])
        ]

    at_default, held = [], []
    for (terrain, cell), values in changes.items():
        if cell == default:
            at_default.append(
                f"{terrain}: "
                + ", ".join(
                    f"{q} {pct(values.get(m))}" for q, m in headline.items()
                )
            )
        loads = with_sign(values, "max_tire_load")
        comforts = with_sign(values, "comfort")
        if loads and comforts and with_sign(values, "boom_height_std"):
            held.append((terrain, cell, loads, comforts))
    first = {q: rs[0].name for q, rs in READINGS.items()}
    in_headline = [
        h
        for h in held
        if first["max_tire_load"] in h[2] and first["comfort"] in h[3]
    ]
    failed = sorted(
        f"{cell} on {terrain} ({s})"
        for (terrain, cell), s in status.items()
        if s != "ok"
    )
    doc = ctx.doc
    doc.h(2, "What the paper's signs need")
    text = (
        f"From the study {summary['study']} (its {summary['file']}, "
        f"shipped beside this study; {len(status)} cells confirmed on the "
        "hydroelastic reference; `sprayer-drake study "
        f"{Path(summary['study']).stem}` reruns it). The paper's changes: "
        + ", ".join(f"{q} {pct(c)}" for q, c in paper.items())
        + f". At the defaults ({default}: the settings the paper's words "
        "support, docs/optimization.md), in the headline readings: "
        + ("; ".join(at_default) or "not confirmed")
        + ". All three of the paper's signs, on the reference: "
        + (
            "; ".join(
                f"{cell}{' (the defaults)' if cell == default else ''} on "
                f"{terrain}, with the load read as {' or '.join(loads)} "
                f"and the comfort as {' or '.join(comforts)}"
                for terrain, cell, loads, comforts in held
            )
            or "in no confirmed cell"
        )
        + "."
    )
    if failed:
        text += " Not a result: " + "; ".join(failed) + "."
    doc.p(text)
    at_defaults = [h for h in held if h[1] == default]
    if any(h[1] == default for h in in_headline):
        verdict = (
            "The paper's three signs appear at the settings its text "
            "supports, in its headline readings."
        )
    elif at_defaults:
        verdict = (
            "At the settings the paper's text supports, the paper's three "
            "signs appear only in readings other than the headline, on "
            + ", ".join(h[0] for h in at_defaults)
            + "; in the headline readings "
            + (
                "they appear only under settings the text does not support."
                if in_headline
                else "they appear in no confirmed cell."
            )
        )
    elif held:
        verdict = (
            "The paper's three signs appear only under settings its text "
            "does not support."
        )
    else:
        verdict = "The paper's three signs appear in no confirmed cell."
    doc.p(verdict)
    ctx.discussion.append(verdict)
