"""Tire tiers: every pair of runs that differ only in their tire models,
the reference (hydroelastic) and the other tier, every headline metric
and the wall time side by side (``studies/tire_tiers.yaml``)."""

from __future__ import annotations

from sprayer_drake.results.store import SavedRun
from sprayer_drake.study.report.context import ReportContext, twin_pairs
from sprayer_drake.study.report.numbers import fmt, label, pct, rel_change

REFERENCE_TIER = "hydroelastic"
AGREEMENT_PCT = 5.0
"""A headline metric agrees when the tiers are within this [%]."""
HEADLINE_METRICS = (
    "max_tire_load_N",
    "rms_accel_comfort_m_s2",
    "iso2631_av_m_s2",
    "boom_height_std_mm",
    "stroke_in_range_pct_101_6",
    "stroke_in_range_pct_152_4",
    "extension_stop_episodes_FR",
    "roll_peak_deg",
    "opt_tire_liftoff_s",
)
"""The metrics the issue of the fast tier names (docs/performance.md)."""
COUNT_METRICS = ("extension_stop_episodes_FR",)
"""Shown as a difference: an episode count's relative change says little."""


def tiers(run: SavedRun) -> tuple[str, str]:
    """(regular tires', optimization tires') model of a run's scenario."""

    def model(tire) -> str:
        if isinstance(tire, dict):
            return str(tire.get("model", REFERENCE_TIER))
        return str(tire or REFERENCE_TIER)

    optimization = run.scenario.get("optimization") or {}
    return model(run.scenario.get("tire")), model(optimization.get("tire"))


def _without_tires(run: SavedRun) -> dict:
    rest = {k: v for k, v in run.scenario.items() if k != "tire"}
    if isinstance(rest.get("optimization"), dict):
        rest["optimization"] = {
            k: v for k, v in rest["optimization"].items() if k != "tire"
        }
    return rest


def tier_pairs(ctx: ReportContext) -> list[tuple[SavedRun, SavedRun]]:
    """(reference, other) runs whose resolved scenarios differ only in the
    tire models, the reference's all hydroelastic, in the study's order."""
    return twin_pairs(
        ctx.runs,
        _without_tires,
        lambda run: set(tiers(run)) == {REFERENCE_TIER},
        lambda run: set(tiers(run)) != {REFERENCE_TIER},
    )


def _tier_label(run: SavedRun) -> str:
    regular, optimization = tiers(run)
    if run.metric("opt_tire_liftoff_s") is None:
        return regular  # no optimization tires
    return f"{regular}/{optimization}"


def _wall_s(run: SavedRun) -> float | None:
    value = (run.info or {}).get("wall_time_s")
    return float(value) if value is not None else None


def write_tiers(ctx: ReportContext) -> None:
    """The section, if the study has such pairs."""
    pairs = tier_pairs(ctx)
    if not pairs:
        return
    doc = ctx.doc
    doc.h(2, "Tire tiers: each run on the reference tire and on a fast one")
    doc.p(
        "Each pair of runs differs only in the tire models (the regular "
        "tires' and the optimization tires'). The hydroelastic tire is the "
        "reference; a headline metric agrees when the two are within "
        f"{AGREEMENT_PCT:g} %. The wall time is the run's simulation alone "
        "(two runs at a time share this machine's two cores)."
    )
    rows, summary = [], []
    for reference, other in pairs:
        apart = []
        for m in HEADLINE_METRICS:
            a, b = reference.metric(m), other.metric(m)
            if a is None and b is None:
                continue
            if m in COUNT_METRICS:
                change = "—" if a is None or b is None else f"{b - a:+.0f}"
                off = a != b
            else:
                c = rel_change(a, b)
                change = pct(c)
                off = c is not None and abs(c) > AGREEMENT_PCT
            if off:
                apart.append(f"{label(m)} {change}")
            rows.append([other.id, label(m), fmt(a), fmt(b), change])
        wall_ref, wall = _wall_s(reference), _wall_s(other)
        speed = (
            f"{wall_ref / wall:.1f}×" if wall_ref is not None and wall else "—"
        )
        summary.append(
            [
                other.id,
                _tier_label(other),
                fmt(wall_ref),
                fmt(wall),
                speed,
                str(len(apart)),
            ]
        )
        ctx.discussion.append(
            f"Tire tiers, {other.id} against {reference.id}: "
            + (
                f"every headline metric within {AGREEMENT_PCT:g} %"
                if not apart
                else f"{len(apart)} headline "
                + ("metric" if len(apart) == 1 else "metrics")
                + f" more than {AGREEMENT_PCT:g} % apart ({'; '.join(apart)})"
            )
            + f"; {speed} faster."
        )
    doc.table(
        [
            "run",
            "tiers (regular/optimization)",
            "reference wall [s]",
            "wall [s]",
            "faster",
            f"metrics > {AGREEMENT_PCT:g} % apart",
        ],
        summary,
    )
    doc.table(["run", "metric", "reference", "fast tier", "change"], rows)
