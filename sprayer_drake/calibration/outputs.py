"""What a calibration writes::

DIR/history.csv         one row per evaluation: label, kind, status,
                        objective, the parameters, the target metrics,
                        the residuals
DIR/best_scenario.yaml  the base scenario with the best parameters: a
                        ready-to-use scenario file
DIR/best_terrain.yaml   with aggressive_terrain parameters: the best
                        field as a terrain file (kind: aggressive)
DIR/calibration.json    the best values, residuals, sensitivities
DIR/report.html, report.md, figures/*.png
"""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import yaml

from sprayer_drake.calibration.objective import Evaluation
from sprayer_drake.calibration.result import CalibrationResult
from sprayer_drake.calibration.spec import Calibration
from sprayer_drake.core.document import Document, FigureEntry, fmt
from sprayer_drake.core.figure import new_figure, png_bytes
from sprayer_drake.core.files import atomic_write_bytes
from sprayer_drake.scenario.load import resolved_scenario, scenario_from_dict

AGGRESSIVE_PREFIX = "aggressive_terrain."


def _value(value) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return repr(float(value)) if isinstance(value, float) else str(value)


def history_csv(
    calibration: Calibration, evaluations: list[Evaluation]
) -> bytes:
    """``history.csv``: every evaluation, search trials first."""
    params = [p.path for p in calibration.parameters]
    targets = [t.name for t in calibration.metric_targets]
    residuals = sorted({r for e in evaluations for r in e.residuals})
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(
        [
            "evaluation",
            "label",
            "kind",
            "status",
            "objective",
            *params,
            *targets,
            *(f"residual:{r}" for r in residuals),
            "error",
        ]
    )
    for i, e in enumerate(evaluations):
        kind = (
            "search"
            if e.label.startswith("trial_")
            else "polish"
            if e.label.endswith("_step")
            else "probe"
        )
        writer.writerow(
            [
                i,
                e.label,
                kind,
                e.status,
                _value(e.objective),
                *(_value(e.values[p]) for p in params),
                *(_value(e.metrics.get(t)) for t in targets),
                *(_value(e.residuals.get(r)) for r in residuals),
                e.error,
            ]
        )
    return buffer.getvalue().encode()


def best_scenario_yaml(calibration: Calibration, best: Evaluation) -> str:
    mapping = calibration.scenario_mapping(best.values)
    header = (
        f"# {calibration.name}: the best of the calibration "
        f"(objective {best.objective:.6g}, {best.label}).\n"
    )
    return header + yaml.safe_dump(mapping, sort_keys=False)


def best_terrain_yaml(
    calibration: Calibration, best: Evaluation
) -> str | None:
    """The best aggressive field as a terrain file, if the calibration
    identifies aggressive_terrain parameters."""
    if not any(
        p.path.startswith(AGGRESSIVE_PREFIX) for p in calibration.parameters
    ):
        return None
    scenario = scenario_from_dict(
        calibration.scenario_mapping(best.values), calibration.source
    )
    field = resolved_scenario(scenario)["aggressive_terrain"]
    return (
        f"# {calibration.name}: the identified aggressive field "
        f"(objective {best.objective:.6g}, {best.label}).\n"
        + yaml.safe_dump({"kind": "aggressive", **field}, sort_keys=False)
    )


def convergence_figure(evaluations: list[Evaluation]):
    search = [e for e in evaluations if e.label.startswith("trial_")]
    fig = new_figure(8.0, 3.8, layout="constrained")
    ax = fig.subplots()
    j = np.array([e.objective for e in search])
    ok = np.array([e.status == "ok" for e in search])
    n = np.arange(len(search))
    ax.semilogy(n[ok], j[ok], "o", ms=4, color="tab:blue", label="evaluation")
    if (~ok).any():
        ax.semilogy(n[~ok], j[~ok], "x", color="tab:red", label="failed")
    best = np.minimum.accumulate(np.where(ok, j, np.inf))
    ax.semilogy(n, best, "k-", lw=1.2, label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel("objective J")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Calibration convergence", fontsize=10)
    return fig


def parameter_figure(
    calibration: Calibration, evaluations: list[Evaluation], best: Evaluation
):
    search = [
        e
        for e in evaluations
        if e.label.startswith("trial_") and e.status == "ok"
    ]
    n = len(calibration.parameters)
    cols = min(3, n)
    rows = math.ceil(n / cols)
    fig = new_figure(3.4 * cols, 2.8 * rows, layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    for ax, p in zip(axes, calibration.parameters):
        ax.semilogy(
            [e.values[p.path] for e in search],
            [e.objective for e in search],
            "o",
            ms=3,
        )
        ax.axvline(best.values[p.path], color="k", lw=0.8)
        ax.axvline(p.nominal, color="tab:gray", lw=0.8, ls="--")
        if p.log:
            ax.set_xscale("log")
        ax.set_xlabel(p.path.split(".", 1)[-1], fontsize=8)
        ax.set_ylabel("J")
        ax.grid(True, alpha=0.3)
    for ax in axes[n:]:
        ax.set_visible(False)
    fig.suptitle(
        "Objective against each parameter (solid: best, dashed: nominal)",
        fontsize=10,
    )
    return fig


def correlation_figure(sens):
    n = len(sens.parameters)
    fig = new_figure(1.2 * n + 3.0, 1.0 * n + 1.8, layout="constrained")
    ax = fig.subplots()
    image = ax.imshow(sens.correlation, vmin=-1, vmax=1, cmap="RdBu_r")
    fig.colorbar(image, ax=ax, label="correlation")
    short = [p.split(".", 1)[-1] for p in sens.parameters]
    ax.set_xticks(range(n), short, rotation=45, ha="right", fontsize=7)
    ax.set_yticks(range(n), short, fontsize=7)
    for i in range(n):
        for k in range(n):
            ax.text(
                k,
                i,
                f"{sens.correlation[i, k]:.2f}",
                ha="center",
                va="center",
                fontsize=7,
            )
    ax.set_title("Parameter correlation at the optimum", fontsize=10)
    return fig


def report_document(
    calibration: Calibration, result: CalibrationResult
) -> tuple[Document, list]:
    best, sens = result.best, result.sensitivity
    doc = Document()
    doc.h(1, f"Calibration {calibration.name}")
    if calibration.description:
        doc.p(calibration.description)
    search = [e for e in result.evaluations if e.label.startswith("trial_")]
    steps = [e for e in result.evaluations if e.label.endswith("_step")]
    doc.p(
        f"{len(result.evaluations)} evaluations ({len(search)} search "
        f"trials, sampler {calibration.sampler}, seed {calibration.seed}, "
        f"batches of {calibration.batch}; {len(steps)} polish steps and "
        f"{len(result.evaluations) - len(search) - len(steps)} "
        "central-difference probes); "
        f"{result.failed} failed (penalised, kept in history.csv). "
        f"This process simulated {result.simulated} and reused "
        f"{result.reused} from the run cache (same resolved scenario and "
        "code; the rest were kept from before in evaluations/runs). "
        f"Wall time of this process {result.elapsed_s:.0f} s. Best: "
        f"{best.label}, objective {best.objective:.4g}."
    )
    doc.h(2, "Targets at the optimum")
    rows = [
        [
            t.name,
            fmt(t.value),
            fmt(t.tolerance),
            fmt(best.metrics.get(t.name)),
            f"{best.residuals.get(t.name, float('nan')):+.2f}",
            "within" if abs(best.residuals.get(t.name, 99)) <= 1 else "off",
        ]
        for t in calibration.metric_targets
    ]
    rows += [
        [name, "", "", "", f"{value:.3f} (NRMSE)", ""]
        for name, value in best.residuals.items()
        if name.startswith("series:")
    ]
    doc.table(
        [
            "target",
            "value",
            "tolerance",
            "best run",
            "residual [tolerances]",
            "within tolerance",
        ],
        rows,
    )
    doc.h(2, "Parameters")
    prows = []
    for i, p in enumerate(calibration.parameters):
        value = best.values[p.path]
        at_bound = min(p.unit(value), 1 - p.unit(value)) < 0.02
        se = (
            ""
            if sens is None
            else (
                "not identifiable"
                if not np.isfinite(sens.standard_error[i])
                else f"{100 * sens.standard_error[i]:.1f} % of range"
            )
        )
        prows.append(
            [
                p.path,
                fmt(p.lo),
                fmt(p.hi),
                fmt(p.nominal),
                fmt(value),
                "yes" if at_bound else "",
                se,
            ]
        )
    doc.table(
        [
            "parameter",
            "min",
            "max",
            "nominal",
            "best",
            "at a bound",
            "standard error (1 tolerance)",
        ],
        prows,
    )
    figures = [
        FigureEntry(
            "convergence.png",
            "Objective of every trial and the best so far.",
            png_bytes(convergence_figure(result.evaluations)),
        ),
        FigureEntry(
            "parameters.png",
            "Objective against each parameter.",
            png_bytes(parameter_figure(calibration, result.evaluations, best)),
        ),
    ]
    if steps:
        running = min(e.objective for e in search if e.status == "ok")
        words = []
        for e in steps:
            accepted = e.status == "ok" and e.objective < running
            words.append(
                f"{e.label}: J = {e.objective:.4g} ("
                + ("accepted" if accepted else "rejected")
                + ")"
            )
            running = min(running, e.objective) if accepted else running
        doc.p(
            "Polish (Levenberg-Marquardt on the residuals), from the "
            f"search's best J = "
            f"{min(e.objective for e in search if e.status == 'ok'):.4g}: "
            + "; ".join(words)
            + "."
        )
    if sens is not None:
        doc.h(2, "Sensitivity and identifiability at the optimum")
        doc.p(
            f"Central differences, each parameter moved by "
            f"{100 * calibration.sensitivity_step:g} % of its range: "
            "d residual / d (share of range), residuals in tolerances "
            "(series: NRMSE). Singular values of that Jacobian: "
            + ", ".join(f"{v:.3g}" for v in sens.singular_values)
            + "."
            + (
                f" The probes of {', '.join(sens.failed)} failed: their "
                "columns are zero."
                if sens.failed
                else ""
            )
        )
        doc.table(
            ["residual"] + [p.split(".", 1)[-1] for p in sens.parameters],
            [
                [name] + [f"{v:+.3g}" for v in sens.jacobian[r]]
                for r, name in enumerate(sens.residuals)
            ],
        )
        identified = [
            p for p, ok in zip(sens.parameters, sens.identified()) if ok
        ]
        loose = [
            p for p, ok in zip(sens.parameters, sens.identified()) if not ok
        ]
        doc.p(
            "Identified (standard error below 10 % of the range for one "
            "tolerance of residual): "
            + (", ".join(identified) or "none")
            + ". Not identified by these targets: "
            + (", ".join(loose) or "none")
            + "."
        )
        figures.append(
            FigureEntry(
                "correlation.png",
                "Parameter correlation at the optimum (from "
                "the Gauss-Newton information J^T J).",
                png_bytes(correlation_figure(sens)),
            )
        )
    doc.h(2, "Figures")
    for entry in figures:
        doc.figure(entry)
    doc.h(2, "Files")
    doc.items(
        [
            "history.csv: every evaluation",
            "best_scenario.yaml: the best scenario",
            "calibration.json: the numbers of this report",
            "evaluations/runs/<label>/: every run",
        ]
    )
    return doc, figures


def summary(calibration: Calibration, result: CalibrationResult) -> dict:
    best, sens = result.best, result.sensitivity
    out = {
        "name": calibration.name,
        "source": calibration.source,
        "evaluations": len(result.evaluations),
        "failed": result.failed,
        "elapsed_s": result.elapsed_s,
        "simulated": result.simulated,
        "reused_from_cache": result.reused,
        "best": {
            "label": best.label,
            "objective": best.objective,
            "values": best.values,
            "metrics": {
                t.name: best.metrics.get(t.name)
                for t in calibration.metric_targets
            },
            "residuals": best.residuals,
        },
    }
    if sens is not None:
        out["sensitivity"] = {
            "parameters": sens.parameters,
            "residuals": sens.residuals,
            "jacobian": sens.jacobian.tolist(),
            "standard_error": [
                None if not np.isfinite(v) else float(v)
                for v in sens.standard_error
            ],
            "correlation": sens.correlation.tolist(),
            "singular_values": sens.singular_values.tolist(),
            "identified": sens.identified(),
            "failed": sens.failed,
        }
    return out


def write_outputs(calibration: Calibration, result: CalibrationResult) -> None:
    out = result.out
    doc, figures = report_document(calibration, result)
    for entry in figures:
        atomic_write_bytes(out / "figures" / entry.name, entry.png)
    atomic_write_bytes(
        out / "history.csv", history_csv(calibration, result.evaluations)
    )
    atomic_write_bytes(
        out / "best_scenario.yaml",
        best_scenario_yaml(calibration, result.best).encode(),
    )
    terrain = best_terrain_yaml(calibration, result.best)
    if terrain is not None:
        atomic_write_bytes(out / "best_terrain.yaml", terrain.encode())
    atomic_write_bytes(
        out / "calibration.json",
        (
            json.dumps(
                summary(calibration, result),
                indent=2,
                sort_keys=True,
                default=float,
            )
            + "\n"
        ).encode(),
    )
    atomic_write_bytes(out / "report.md", doc.markdown().encode())
    atomic_write_bytes(
        out / "report.html",
        doc.html(f"Calibration {calibration.name}").encode(),
    )
