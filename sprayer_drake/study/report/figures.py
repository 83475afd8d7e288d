"""The report's time-series figures: one set per comparison (and per
terrain for the other runs), after the paper's figures."""

from __future__ import annotations

import re

from sprayer_drake.analysis import figures as F
from sprayer_drake.core.document import FigureEntry
from sprayer_drake.core.figure import png_bytes
from sprayer_drake.results.store import SavedRun
from sprayer_drake.suspension.variants import variant_class

PAPER_FIGURES = {
    "single_ramp": {"stroke": "8", "roll": "10", "pitch": "11"},
    "aggressive": {
        "stroke": "12",
        "roll": "14",
        "pitch": "15",
        "velocity": "13",
        "boom": "16",
    },
}
COVERAGE_METRICS = {
    "stroke_in_range_pct_101_6": 101.6,
    "stroke_in_range_pct_152_4": 152.4,
}
"""The stroke-coverage metrics and their range +/- [mm]."""


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_") or "x"


def _groups(
    study: dict, runs: list[SavedRun]
) -> list[tuple[str, str, list[SavedRun], str]]:
    """(key, heading, runs, terrain): each comparison, then the remaining
    runs grouped by terrain. Sweep points are left out (the sweep section
    summarises them) unless they are in a comparison."""
    by_id = {r.id: r for r in runs}
    groups = []
    used = {r["id"] for r in study.get("runs", []) if "sweep" in r}
    for c in study.get("comparisons") or []:
        b, v = by_id.get(c["baseline"]), by_id.get(c["variant"])
        if b is None or v is None:
            continue
        used.update((b.id, v.id))
        groups.append(
            (
                _safe(f"{b.id}_vs_{v.id}"),
                f"{b.id} vs {v.id} ({b.terrain})",
                [b, v],
                b.terrain,
            )
        )
    rest: dict[str, list[SavedRun]] = {}
    for r in runs:
        if r.id not in used and r.status in ("ok", "failed"):
            rest.setdefault(r.terrain, []).append(r)
    for terrain, members in rest.items():
        groups.append(
            (
                _safe(f"runs_{terrain}"),
                f"{', '.join(m.id for m in members)} ({terrain})",
                members,
                terrain,
            )
        )
    return groups


def paper_coverage(study: dict, run_id: str) -> dict[float, float]:
    values = (study.get("paper") or {}).get(run_id) or {}
    return {
        limit: values[m]
        for m, limit in COVERAGE_METRICS.items()
        if m in values
    }


def build_figures(study: dict, runs: list[SavedRun]) -> list[FigureEntry]:
    entries = []
    for key, heading, members, terrain in _groups(study, runs):
        logs = {m.id: m.log() for m in members}
        if not any(log is not None for log in logs.values()):
            continue
        cfg = " vs ".join(dict.fromkeys(m.suspension for m in members))
        refs = PAPER_FIGURES.get(terrain, {})
        start = min(m.start_s for m in members)

        def ref(kind, refs=refs):
            return f" (cf. paper fig. {refs[kind]})" if kind in refs else ""

        targets = {
            m.scenario.get("boom_target_height_m")
            for m in members
            if m.scenario.get("boom_control", False)
        }
        target_mm = (
            1e3 * targets.pop()
            if len(targets) == 1 and None not in targets
            else None
        )
        specs = [
            (
                "stroke_FR",
                F.stroke_figure(
                    logs,
                    "FR",
                    title=f"FR suspension stroke on {terrain}: {cfg}",
                ),
                f"FR suspension stroke on {terrain}, {cfg}; hard stops at "
                f"±101.6 mm{ref('stroke')}.",
            ),
            (
                "roll",
                F.roll_figure(
                    logs,
                    title=f"Chassis roll and roll rate on {terrain}: {cfg}",
                ),
                f"Chassis roll and roll rate on {terrain}{ref('roll')}.",
            ),
            (
                "pitch",
                F.pitch_figure(
                    logs,
                    title=f"Chassis pitch and pitch rate on {terrain}: {cfg}",
                ),
                f"Chassis pitch and pitch rate on {terrain}{ref('pitch')}.",
            ),
            (
                "stroke_velocity",
                F.stroke_velocity_figure(
                    logs,
                    start_s=start,
                    title=f"Stroke velocities, all corners, on {terrain}",
                ),
                f"Distribution of stroke velocities over all four corners on "
                f"{terrain}, over the metrics window{ref('velocity')}.",
            ),
            (
                "boom_height_R_outer",
                F.boom_height_figure(
                    logs,
                    "R_outer",
                    target_mm=target_mm,
                    title="Boom height at the right outer sensor "
                    f"on {terrain}",
                ),
                f"Boom height at the right outer sensor on {terrain}"
                + (f", target {target_mm:g} mm" if target_mm else "")
                + f"{ref('boom')}.",
            ),
            (
                "cylinder_force",
                F.cylinder_force_figure(
                    logs,
                    title=f"Strut (cylinder) force per corner on {terrain}",
                ),
                f"Force along each strut on {terrain}: air spring + damper + "
                "hard stop in the baseline, the free-floating cylinder's "
                "force in the optimized configuration.",
            ),
            (
                "opt_tire_load",
                F.opt_tire_load_figure(
                    {
                        m.id: m.log()
                        for m in members
                        if variant_class(m.suspension).has_optimization_tires
                    },
                    title=f"Optimization tire load per corner on {terrain}",
                ),
                f"Vertical load on the optimization tires on {terrain} "
                "(zero: lifted off, the method's weakness; paper fig. 5).",
            ),
            (
                "stroke_coverage",
                F.stroke_coverage_figure(
                    logs,
                    start_s=start,
                    paper={m.id: paper_coverage(study, m.id) for m in members},
                    title=f"Stroke coverage on {terrain}",
                ),
                f"Share of time with |stroke| <= L on {terrain} over the "
                "metrics window, all corners "
                "pooled (solid) and FR alone (dotted); dots: the paper's "
                "values.",
            ),
        ]
        for kind, fig, caption in specs:
            if fig is None:
                continue
            entries.append(
                FigureEntry(
                    f"{kind}__{key}.png",
                    f"{heading}: {caption}",
                    png_bytes(fig),
                )
            )
    return entries
