"""The sweep sections of a study report (:func:`write_section`).

For a study with a ``sweep`` (:mod:`sprayer_drake.study.sweep`), from
``study.json`` and the saved runs only:

- **Sweep**: the design, its parameters, and each point's values beside the
  headline metrics (:data:`HEADLINE`); for a one-parameter grid or list, a
  figure of the headline metrics against the parameter.
- **Sensitivity** (Sobol' designs): first-order (S1) and total (ST) Sobol'
  indices of each headline metric per parameter, with the bootstrap
  confidence intervals of ``SALib.analyze.sobol``, as a table and a figure.
- **Comfort against boom stability**: ISO 2631-1 comfort
  (``iso2631_av_m_s2``, and the paper's equation 1) against the boom height
  SD at the right outer sensor for every finished run of the study, the
  Pareto front (no other run better in both) marked, and the runs that are
  not sweep points (e.g. the paper's baseline and optimized points)
  labelled.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from sprayer_drake.analysis import figures as F
from sprayer_drake.core.document import FigureEntry, fmt
from sprayer_drake.core.figure import png_bytes

HEADLINE = (
    "rms_accel_comfort_m_s2",
    "iso2631_av_m_s2",
    "boom_height_std_mm",
    "max_tire_load_N",
    "stroke_in_range_pct_101_6",
)
"""The metrics a sweep reports and analyses."""
TRADEOFF_X = "boom_height_std_mm"
TRADEOFF_Y = ("iso2631_av_m_s2", "rms_accel_comfort_m_s2")
CONF_LEVEL = 0.95
RESAMPLES = 500
MAX_POINT_ROWS = 60
"""The point table shows at most this many rows (all are in metrics.csv)."""


# --------------------------------------------------------------------------
# Numbers
# --------------------------------------------------------------------------


def sobol_indices(sweep: dict, by_id: dict, metric: str) -> dict:
    """First-order and total Sobol' indices of ``metric`` over a Sobol'
    sweep's points (in design order), with confidence half-widths:
    ``{"S1": [...], "S1_conf": [...], "ST": [...], "ST_conf": [...]}`` per
    parameter, or ``{"why": text}`` when they cannot be formed."""
    from SALib.analyze import sobol

    names = sweep["parameters"]
    y = []
    for point in sweep["points"]:
        run = by_id.get(point["id"])
        value = run.metric(metric) if run is not None else None
        y.append(math.nan if value is None else value)
    y = np.asarray(y, dtype=float)
    missing = int(np.isnan(y).sum())
    if missing:
        return {
            "why": f"{missing} of {len(y)} points have no value "
            "(failed or not run)"
        }
    if np.ptp(y) == 0:
        return {"why": "the metric does not vary over the sweep"}
    problem = {
        "num_vars": len(names),
        "names": list(names),
        "bounds": [[0.0, 1.0]] * len(names),
    }
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        result = sobol.analyze(
            problem,
            y,
            calc_second_order=False,
            num_resamples=RESAMPLES,
            conf_level=CONF_LEVEL,
            print_to_console=False,
            seed=int(sweep.get("seed") or 0),
        )
    return {
        key: [float(v) for v in result[key]]
        for key in ("S1", "S1_conf", "ST", "ST_conf")
    }


def pareto_front(points: list[tuple[str, float, float]]) -> list[str]:
    """Ids of the points (id, x, y) that no other point beats in both x
    and y (both minimised), in increasing x."""
    front, best_y = [], math.inf
    for run_id, _, y in sorted(points, key=lambda p: (p[1], p[2])):
        if y < best_y:
            front.append(run_id)
            best_y = y
    return front


# --------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------


def sobol_figure(indices: dict[str, dict], names: list[str]):
    shown = {m: v for m, v in indices.items() if "S1" in v}
    if not shown:
        return None
    fig, axes = F.stacked_figure(
        rows=len(shown), height=1.0 + 2.0 * len(shown), width=9.0
    )
    x = np.arange(len(names))
    for ax, (metric, v) in zip(axes, shown.items()):
        ax.bar(
            x - 0.2,
            v["S1"],
            0.4,
            yerr=v["S1_conf"],
            capsize=3,
            label="first order S1",
            color="tab:blue",
        )
        ax.bar(
            x + 0.2,
            v["ST"],
            0.4,
            yerr=v["ST_conf"],
            capsize=3,
            label="total ST",
            color="tab:orange",
        )
        ax.set_title(metric, fontsize=9)
        ax.set_ylabel("index [-]")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.grid(True, axis="y", alpha=0.3)
        ax.set_xticks(x, names, fontsize=8)
    axes[0].legend(fontsize=8)
    fig.suptitle(
        f"Sobol' sensitivity indices ({100 * CONF_LEVEL:.0f} % "
        "confidence intervals)",
        fontsize=11,
    )
    return fig


def parameter_figure(sweep: dict, by_id: dict):
    """Headline metrics against the one parameter of a grid/list sweep."""
    path = sweep["parameters"][0]
    xs = [p["values"][path] for p in sweep["points"]]
    if not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in xs
    ):
        return None
    metrics = [
        m
        for m in HEADLINE
        if any(
            by_id.get(p["id"]) is not None
            and by_id[p["id"]].metric(m) is not None
            for p in sweep["points"]
        )
    ]
    if not metrics:
        return None
    fig, axes = F.stacked_figure(
        rows=len(metrics), height=1.0 + 1.7 * len(metrics), width=8.0
    )
    log_x = (sweep.get("scale") or {}).get(path) == "log" or (
        min(xs) >= 0
        and max(xs) > 0
        and max(xs) / max(min(v for v in xs if v > 0), 1e-300) >= 100
    )
    for ax, metric in zip(axes, metrics):
        pts = sorted(
            (x, by_id[p["id"]].metric(m))
            for x, p, m in (
                (x, p, metric) for x, p in zip(xs, sweep["points"])
            )
            if by_id.get(p["id"]) is not None
            and by_id[p["id"]].metric(metric) is not None
        )
        px = [a for a, _ in pts]
        py = [b for _, b in pts]
        if log_x:
            ax.set_xscale(
                "symlog", linthresh=min([v for v in px if v > 0] or [1.0])
            )
        ax.plot(px, py, "o-", color="tab:blue")
        ax.set_ylabel(metric, fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel(path)
    fig.suptitle(f"Headline metrics against {path}", fontsize=11)
    return fig


def _spans_decades(values: list[float]) -> bool:
    positive = [v for v in values if v > 0]
    return (
        bool(positive)
        and min(values) >= 0
        and max(positive) / min(positive) >= 100
    )


def _scatter_sweep(fig, ax, pts, color_by, sweep_values) -> None:
    """Sweep points coloured by the parameter ``color_by``: one legend entry
    per value when there are few, else a colour bar (log10 when the values
    span decades; 0 then sits a decade below the smallest positive)."""
    values = (
        [sweep_values[p[0]].get(color_by) for p in pts]
        if color_by is not None
        else []
    )
    numeric = values and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in values
    )
    distinct = list(dict.fromkeys(values))
    if values and len(distinct) <= len(F.COLORS):
        order = (
            sorted(distinct, key=lambda v: (str(type(v)), v))
            if numeric
            else distinct
        )
        for k, value in enumerate(order):
            group = [p for p, v in zip(pts, values) if v == value]
            ax.scatter(
                [p[1] for p in group],
                [p[2] for p in group],
                s=30,
                color=F.COLORS[k],
                zorder=3,
                label=f"{color_by.split('.')[-1]} = {_value_text(value)}",
            )
        return
    if numeric:
        c = [float(v) for v in values]
        label = color_by
        if _spans_decades(c):
            floor = math.log10(min(v for v in c if v > 0)) - 1
            c = [math.log10(v) if v > 0 else floor for v in c]
            label = f"log10 {color_by}"
        sc = ax.scatter(
            [p[1] for p in pts],
            [p[2] for p in pts],
            c=c,
            cmap="viridis",
            s=28,
            zorder=3,
            label="sweep points",
        )
        fig.colorbar(sc, ax=ax).set_label(label, fontsize=7)
        return
    ax.scatter(
        [p[1] for p in pts],
        [p[2] for p in pts],
        s=28,
        zorder=3,
        color="tab:blue",
        label="sweep points",
    )


def tradeoff_figure(
    runs: list,
    sweep_ids: set[str],
    color_by: str | None,
    sweep_values: dict[str, dict],
):
    """Comfort (each of :data:`TRADEOFF_Y`) against boom height SD."""
    panels = [
        y
        for y in TRADEOFF_Y
        if any(
            r.metric(y) is not None and r.metric(TRADEOFF_X) is not None
            for r in runs
        )
    ]
    if not panels:
        return None, {}
    fig, axes = F.stacked_figure(
        rows=1, height=4.8, width=5.6 * len(panels), sharex=False
    )
    if len(panels) > 1:  # side by side
        fig.clear()
        axes = fig.subplots(1, len(panels), squeeze=False)[0]
    fronts = {}
    for ax, ymetric in zip(axes, panels):
        pts = [
            (r.id, r.metric(TRADEOFF_X), r.metric(ymetric))
            for r in runs
            if r.metric(TRADEOFF_X) is not None
            and r.metric(ymetric) is not None
        ]
        front = pareto_front(pts)
        fronts[ymetric] = front
        sweep_pts = [p for p in pts if p[0] in sweep_ids]
        if sweep_pts:
            _scatter_sweep(fig, ax, sweep_pts, color_by, sweep_values)
        by = {p[0]: p for p in pts}
        fx = [by[i][1] for i in front]
        fy = [by[i][2] for i in front]
        ax.step(
            fx,
            fy,
            where="post",
            color="tab:red",
            lw=1.2,
            label="Pareto front",
            zorder=2,
        )
        ax.scatter(
            fx, fy, s=90, facecolors="none", edgecolors="tab:red", zorder=4
        )
        for run_id, x, y in pts:
            if run_id in sweep_ids:
                continue
            ax.scatter([x], [y], marker="s", s=50, color="k", zorder=5)
            ax.annotate(
                run_id,
                (x, y),
                textcoords="offset points",
                xytext=(6, 6),
                fontsize=8,
            )
        ax.set_xlabel("boom height SD, right outer sensor [mm]")
        ax.set_ylabel(
            {
                "iso2631_av_m_s2": "ISO 2631-1 a_v [m/s²]",
                "rms_accel_comfort_m_s2": "RMS acceleration, eq. 1 [m/s²]",
            }[ymetric]
        )
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(
        "Operator comfort against boom stability (lower is better "
        "on both axes)",
        fontsize=11,
    )
    return fig, fronts


# --------------------------------------------------------------------------
# The section
# --------------------------------------------------------------------------


def _value_text(value) -> str:
    if isinstance(value, float):
        return fmt(value)
    return str(value)


def write_section(
    doc, study: dict, by_id: dict, discussion: list[str]
) -> list:
    """Add the sweep sections to ``doc``; return the figures."""

    sweep = study.get("sweep")
    if not sweep:
        return []
    entries = []

    def figure(name, fig, caption):
        if fig is None:
            return
        entry = FigureEntry(name, caption, png_bytes(fig))
        entries.append(entry)
        doc.figure(entry)

    names = sweep["parameters"]
    ids = list(dict.fromkeys(p["id"] for p in sweep["points"]))
    ok = [
        i for i in ids if by_id.get(i) is not None and by_id[i].status == "ok"
    ]
    doc.h(2, f"Sweep {sweep['id']}")
    if sweep.get("description"):
        doc.p(sweep["description"])
    design = sweep["design"]
    how = {
        "grid": "every combination of the values",
        "list": "the value lists zipped",
        "sobol": f"Saltelli/Sobol' sample (SALib, scrambled, seed "
        f"{sweep.get('seed')}), N = {sweep.get('samples')} base "
        f"samples, N·(D+2) points",
        "lhs": f"Latin hypercube (SALib, seed {sweep.get('seed')}), "
        f"{sweep.get('samples')} points",
    }[design]
    doc.p(
        f"Design {design}: {how}. {len(sweep['points'])} points, "
        f"{len(ids)} distinct runs ({len(ok)} finished)."
    )
    rows = []
    for path in names:
        if path in (sweep.get("bounds") or {}):
            lo, hi = sweep["bounds"][path]
            span = f"[{fmt(lo)}, {fmt(hi)}]"
        else:
            values = list(
                dict.fromkeys(p["values"][path] for p in sweep["points"])
            )
            span = ", ".join(_value_text(v) for v in values[:12]) + (
                f", … ({len(values)} values)" if len(values) > 12 else ""
            )
        rows.append([path, span, (sweep.get("scale") or {}).get(path, "—")])
    doc.table(["parameter", "values / range", "scale"], rows)

    point_rows = []
    for run_id in ids[:MAX_POINT_ROWS]:
        run = by_id.get(run_id)
        values = next(
            p["values"] for p in sweep["points"] if p["id"] == run_id
        )
        point_rows.append(
            [run_id, run.status if run else "missing"]
            + [_value_text(values[p]) for p in names]
            + [fmt(run.metric(m)) if run else "—" for m in HEADLINE]
        )
    doc.table(["run", "status", *names, *HEADLINE], point_rows)
    if len(ids) > MAX_POINT_ROWS:
        doc.p(
            f"First {MAX_POINT_ROWS} of {len(ids)} runs; every run is in "
            "metrics.csv."
        )
    if design in ("grid", "list") and len(names) == 1:
        figure(
            f"sweep_metrics__{sweep['id']}.png",
            parameter_figure(sweep, by_id),
            f"Headline metrics against {names[0]} (sweep {sweep['id']}).",
        )

    # -- Sobol' indices ------------------------------------------------------
    if design == "sobol":
        doc.h(2, "Sensitivity: Sobol' indices")
        doc.p(
            "First-order (S1: the share of the metric's variance due to "
            "the parameter alone) and total (ST: including all its "
            "interactions) Sobol' indices from SALib.analyze.sobol over "
            f"the sweep's points, ± the {100 * CONF_LEVEL:.0f} % bootstrap "
            f"confidence half-width ({RESAMPLES} resamples). With few "
            "samples the intervals are wide; indices slightly below 0 "
            "are estimation noise around 0."
        )
        indices = {m: sobol_indices(sweep, by_id, m) for m in HEADLINE}
        rows = []
        for metric, v in indices.items():
            if "why" in v:
                rows.append([metric, "—", "—", "—", v["why"]])
                continue
            for j, path in enumerate(names):
                rows.append(
                    [
                        metric,
                        path,
                        f"{v['S1'][j]:.3f} ± {v['S1_conf'][j]:.3f}",
                        f"{v['ST'][j]:.3f} ± {v['ST_conf'][j]:.3f}",
                        "",
                    ]
                )
        doc.table(["metric", "parameter", "S1 ± CI", "ST ± CI", "note"], rows)
        figure(
            f"sobol__{sweep['id']}.png",
            sobol_figure(indices, names),
            "First-order and total Sobol' indices of the headline "
            f"metrics, with {100 * CONF_LEVEL:.0f} % confidence "
            "intervals.",
        )
        for metric, v in indices.items():
            if "ST" not in v:
                continue
            j = int(np.argmax(v["ST"]))
            discussion.append(
                f"Sensitivity of {metric}: {names[j]} matters most (total "
                f"index {v['ST'][j]:.2f} ± {v['ST_conf'][j]:.2f}, first "
                f"order {v['S1'][j]:.2f})."
            )

    # -- comfort vs boom stability -------------------------------------------
    runs = [r for r in by_id.values() if r.status == "ok"]
    sweep_ids = set(ids)
    values = {p["id"]: p["values"] for p in sweep["points"]}
    fig, fronts = tradeoff_figure(
        runs, sweep_ids, names[0] if names else None, values
    )
    if fig is not None:
        doc.h(2, "Comfort against boom stability: the Pareto front")
        doc.p(
            "Every finished run of the study: ISO 2631-1 vibration total "
            "value a_v (and the paper's unweighted equation 1) at the seat "
            "against the boom height SD at the right outer sensor, over "
            "the metrics window. A run is on the Pareto front when no "
            "other run is better in both. Squares: the runs that are not "
            "sweep points (e.g. the paper's baseline and optimized "
            "configurations), labelled. Sweep points are coloured by "
            f"{names[0]} (log10 when it spans decades)."
        )
        figure(
            f"tradeoff__{sweep['id']}.png",
            fig,
            "Operator comfort against boom height SD; Pareto front in red.",
        )
        for ymetric, front in fronts.items():
            doc.p(
                f"Pareto front for {ymetric}: "
                + ", ".join(
                    f"{i} ({fmt(by_id[i].metric(TRADEOFF_X))} mm, "
                    f"{fmt(by_id[i].metric(ymetric))} m/s²)"
                    for i in front
                )
                + "."
            )
        front = fronts.get(TRADEOFF_Y[0]) or next(iter(fronts.values()))
        others = [r.id for r in runs if r.id not in sweep_ids]
        if others:
            discussion.append(
                "Comfort vs boom stability: "
                + "; ".join(
                    f"{i} is {'on' if i in front else 'off'} the Pareto front"
                    for i in others
                )
                + "."
            )
    return entries
