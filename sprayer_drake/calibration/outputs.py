"""What a calibration writes::

DIR/history.csv         one row per evaluation: label, kind, tier,
                        status, feasible, objective, the parameters, the
                        target and constraint metrics, the residuals
DIR/best_scenario.yaml  the base scenario with the best parameters: a
                        ready-to-use scenario file
DIR/best_terrain.yaml   with aggressive_terrain parameters: the best
                        field as a terrain file (kind: aggressive)
DIR/accepted.csv        the accepted set (every target within its
                        tolerance, feasible), best first: ``member`` and
                        the parameters, a study's ensemble members file
DIR/ensemble_members.csv  the same format: members spread over the 95 %
                        confidence region (calibration.profile)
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

from sprayer_drake.calibration.confirm import CONFIRM_PREFIX
from sprayer_drake.calibration.objective import Evaluation
from sprayer_drake.calibration.profile import (
    CONFIDENCE,
    ENSEMBLE_SIZE,
    PROFILE_DELTA_J,
    accepted,
    ensemble_members,
    profiles,
    region_threshold,
)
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
    targets += [
        c.name for c in calibration.constraints if c.name not in targets
    ]
    residuals = sorted({r for e in evaluations for r in e.residuals})
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(
        [
            "evaluation",
            "label",
            "kind",
            "tier",
            "status",
            "feasible",
            "objective",
            *params,
            *targets,
            *(f"residual:{r}" for r in residuals),
            "error",
        ]
    )
    for i, e in enumerate(evaluations):
        writer.writerow(
            [
                i,
                e.label,
                evaluation_kind(e),
                e.tier,
                e.status,
                "yes" if e.feasible else "no",
                _value(e.objective),
                *(_value(e.values[p]) for p in params),
                *(_value(e.metrics.get(t)) for t in targets),
                *(_value(e.residuals.get(r)) for r in residuals),
                e.error,
            ]
        )
    return buffer.getvalue().encode()


def members_csv(calibration: Calibration, members: list[Evaluation]) -> bytes:
    """Evaluations as an ensemble members file
    (:mod:`sprayer_drake.study.ensemble`): ``member`` (the label) and the
    parameters, in the order given."""
    params = [p.path for p in calibration.parameters]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["member", *params])
    for e in members:
        writer.writerow([e.label, *(_value(e.values[p]) for p in params)])
    return buffer.getvalue().encode()


def evaluation_kind(e: Evaluation) -> str:
    if e.label.startswith(CONFIRM_PREFIX):
        return "confirm"
    if e.label.startswith("trial_"):
        return "search"
    return "polish" if e.label.endswith("_step") else "probe"


def best_scenario_yaml(calibration: Calibration, best: Evaluation) -> str:
    mapping = calibration.scenario_mapping(
        best.values, best.label.startswith(CONFIRM_PREFIX)
    )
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
        calibration.scenario_mapping(
            best.values, best.label.startswith(CONFIRM_PREFIX)
        ),
        calibration.source,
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


def _confirmed_section(
    doc: Document, calibration: Calibration, result: CalibrationResult
) -> None:
    fid = calibration.fidelity
    assert fid is not None
    doc.h(2, "Screened and confirmed")
    doc.p(
        f"Every search trial, polish step and probe ran with the regular "
        f"tires on the {fid.screen} template; the {len(result.confirmed)} "
        "best distinct feasible ones then ran again on "
        f"{calibration.reference_tire}, the base scenario's tire. The best "
        "is the best confirmation. The two objectives are not the same "
        "function: the difference is the screen's error at that point."
    )
    names = [t.name for t in calibration.metric_targets] + [
        c.name
        for c in calibration.constraints
        if c.name not in {t.name for t in calibration.metric_targets}
    ]
    rows = []
    for screened, confirmed in result.confirmed:
        rows.append(
            [
                screened.label,
                f"{screened.objective:.4g}",
                f"{confirmed.objective:.4g}"
                if confirmed.status == "ok"
                else "failed",
                "yes" if confirmed.feasible else "no",
                *(
                    f"{fmt(screened.metrics.get(n))} → "
                    f"{fmt(confirmed.metrics.get(n))}"
                    for n in names
                ),
            ]
        )
    doc.table(
        [
            "evaluation",
            f"J ({fid.screen})",
            f"J ({calibration.reference_tire})",
            "feasible",
            *(f"{n} (screened → confirmed)" for n in names),
        ],
        rows,
    )


def _profile_section(
    doc: Document,
    calibration: Calibration,
    result: CalibrationResult,
    shown: list,
) -> None:
    pool = accepted(calibration, result.evaluations)
    doc.h(2, "Identifiability from the search")
    doc.p(
        "Not a linearisation: over every feasible evaluation of the "
        f"{calibration.tier()} tier, each parameter's empirical profile (the "
        "lowest objective in each tenth of its range) and the spread of "
        f"the accepted set ({len(pool)} evaluations with every target "
        "within its tolerance). The profile interval spans the tenths "
        f"within {PROFILE_DELTA_J} of the best objective (chi-square, one "
        "degree of freedom, 95 %); a sample's profile lies above the true "
        "one, so the interval is at least this wide. 'open' means it "
        "reaches that end of the range: the targets do not bound the "
        "parameter there."
    )
    region, members = ensemble_members(
        calibration, result.evaluations, result.best
    )
    doc.p(
        f"The {100 * CONFIDENCE:g} % confidence region (J within "
        f"{region_threshold(calibration):.2f} of the best, chi-square with "
        f"{len(calibration.parameters)} degrees of freedom) holds "
        f"{len(region)} evaluations; ensemble_members.csv holds "
        f"{len(members)} of them spread over it (the best, the one the "
        "best confirmation confirmed where there is one, then each next "
        "the farthest from those chosen; at most "
        f"{ENSEMBLE_SIZE}), a study's ensemble members file."
    )
    rows = []
    for profile, p in zip(shown, calibration.parameters):
        left, right = profile.bounded
        values = np.array([e.values[p.path] for e in pool])
        spread = np.array([e.values[p.path] for e in members])
        rows.append(
            [
                p.path,
                fmt(result.best.values[p.path]),
                f"{fmt(profile.interval[0])} … {fmt(profile.interval[1])}",
                ("bounded" if left else "open")
                + " / "
                + ("bounded" if right else "open"),
                f"{fmt(values.min())} / {fmt(float(np.median(values)))} / "
                f"{fmt(values.max())}"
                if len(values)
                else "",
                f"{fmt(spread.min())} … {fmt(spread.max())}"
                if len(spread)
                else "",
            ]
        )
    doc.table(
        [
            "parameter",
            "best",
            "95 % profile interval",
            "low / high end",
            "accepted set: min / median / max",
            "ensemble members: min … max",
        ],
        rows,
    )


def profile_figure(shown: list):
    n = len(shown)
    cols = min(3, n)
    rows = math.ceil(n / cols)
    fig = new_figure(3.4 * cols, 2.8 * rows, layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    best = min(float(np.nanmin(p.lowest)) for p in shown)
    for ax, profile in zip(axes, shown):
        centres = 0.5 * (profile.edges[:-1] + profile.edges[1:])
        ax.semilogy(centres, profile.lowest, "o-", ms=3)
        ax.axhline(best + PROFILE_DELTA_J, color="k", lw=0.8, ls="--")
        ax.set_xlabel(profile.parameter.split(".", 1)[-1], fontsize=8)
        ax.set_ylabel("lowest J")
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes[n:]:
        ax.set_visible(False)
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
    confirmed = [
        e for e in result.evaluations if e.label.startswith(CONFIRM_PREFIX)
    ]
    probed = (
        len(result.evaluations) - len(search) - len(steps) - len(confirmed)
    )
    doc.p(
        f"{len(result.evaluations)} evaluations ({len(search)} search "
        f"trials, sampler {calibration.sampler}, seed {calibration.seed}, "
        f"batches of {calibration.batch}; {len(steps)} polish steps, "
        f"{probed} central-difference probes"
        + (
            f" and {len(confirmed)} confirmations on "
            f"{calibration.reference_tire}"
            if confirmed
            else ""
        )
        + "); "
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
    if calibration.constraints:
        doc.h(2, "Constraints at the optimum")
        doc.p(
            "A candidate must meet these; one that does not is infeasible "
            "(its objective carries the penalty of the calibration file's "
            "definition, and it is never the best while a feasible one "
            f"exists). {sum(e.feasible for e in search)} of {len(search)} "
            "search trials were feasible."
        )
        doc.table(
            ["constraint", "min", "max", "best run", "met"],
            [
                [
                    c.name,
                    fmt(c.lo) if math.isfinite(c.lo) else "",
                    fmt(c.hi) if math.isfinite(c.hi) else "",
                    fmt(best.metrics.get(c.name)),
                    "yes" if not best.violations.get(c.name) else "no",
                ]
                for c in calibration.constraints
            ],
        )
    if result.confirmed:
        _confirmed_section(doc, calibration, result)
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
    shown = profiles(calibration, result.evaluations)
    if shown:
        _profile_section(doc, calibration, result, shown)
        figures.append(
            FigureEntry(
                "profiles.png",
                "Empirical profile of each parameter: the lowest objective "
                "of the feasible evaluations in each tenth of its range "
                f"(dashed: the best + {PROFILE_DELTA_J}).",
                png_bytes(profile_figure(shown)),
            )
        )
    if sens is not None:
        doc.h(2, "Sensitivity and identifiability at the optimum")
        where = (
            f"At the best screened evaluation, on the {calibration.tier()} "
            "tier (the confirmations are single runs). "
            if result.confirmed
            else ""
        )
        doc.p(
            where + f"Central differences, each parameter moved by "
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
            "accepted.csv: the accepted set, best first (a study's "
            "ensemble members file)",
            "ensemble_members.csv: members spread over the confidence "
            "region (the same format)",
            "evaluations/runs/<label>/: every run",
        ]
    )
    return doc, figures


def summary(calibration: Calibration, result: CalibrationResult) -> dict:
    best, sens = result.best, result.sensitivity
    region, members = ensemble_members(calibration, result.evaluations, best)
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
            "tier": best.tier,
            "objective": best.objective,
            "feasible": best.feasible,
            "values": best.values,
            "metrics": {
                t.name: best.metrics.get(t.name)
                for t in calibration.metric_targets
            },
            "residuals": best.residuals,
            "violations": best.violations,
        },
        "accepted": [
            e.label for e in accepted(calibration, result.evaluations)
        ],
        "confidence_region": {
            "level": CONFIDENCE,
            "delta_objective": region_threshold(calibration),
            "evaluations": len(region),
            "members": [e.label for e in members],
        },
        "profiles": {
            p.parameter: {
                "interval": list(p.interval),
                "bounded": list(p.bounded),
                "edges": p.edges.tolist(),
                "lowest": [
                    None if not np.isfinite(v) else float(v) for v in p.lowest
                ],
            }
            for p in profiles(calibration, result.evaluations)
        },
    }
    if result.confirmed:
        out["confirmed"] = [
            {
                "screened": s.label,
                "screened_objective": s.objective,
                "confirmed": c.label,
                "confirmed_status": c.status,
                "confirmed_objective": c.objective,
                "confirmed_feasible": c.feasible,
            }
            for s, c in result.confirmed
        ]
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
    atomic_write_bytes(
        out / "accepted.csv",
        members_csv(calibration, accepted(calibration, result.evaluations)),
    )
    _, members = ensemble_members(calibration, result.evaluations, result.best)
    atomic_write_bytes(
        out / "ensemble_members.csv", members_csv(calibration, members)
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
