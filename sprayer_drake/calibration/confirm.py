"""Screen fast, confirm on the reference: the best distinct feasible
evaluations of a calibration with ``fidelity`` run again with the base
scenario's own tire (the hydroelastic reference unless the base says
otherwise), labelled ``confirm_<label>``.

Distinct: two evaluations at the same parameter values (a polish step that
returned to a trial, a probe clipped at a bound) are confirmed once.
"""

from __future__ import annotations

from collections.abc import Callable

from sprayer_drake.calibration.objective import Evaluation
from sprayer_drake.calibration.spec import Calibration

CONFIRM_PREFIX = "confirm_"


def candidates(
    calibration: Calibration, evaluations: list[Evaluation], k: int
) -> list[Evaluation]:
    """The ``k`` best distinct screened evaluations, feasible ones first
    (then, if fewer than ``k`` are feasible, the best infeasible ones:
    the screen may be wrong about the constraint)."""
    ranked = sorted(
        (e for e in evaluations if e.status == "ok"),
        key=lambda e: (not e.feasible, e.objective, e.label),
    )
    chosen: list[Evaluation] = []
    seen: set[tuple] = set()
    for e in ranked:
        key = tuple(
            round(e.values[p.path], 12) for p in calibration.parameters
        )
        if key in seen:
            continue
        seen.add(key)
        chosen.append(e)
        if len(chosen) == k:
            break
    return chosen


def confirm(
    calibration: Calibration,
    evaluations: list[Evaluation],
    evaluate: Callable[..., None],
) -> list[tuple[Evaluation, Evaluation]]:
    """(screened, confirmed) for each candidate, in screened rank order;
    ``evaluate(batch, confirm=True)`` runs a batch on the reference."""
    assert calibration.fidelity is not None
    screened = candidates(
        calibration, evaluations, calibration.fidelity.confirm
    )
    confirmed = [
        Evaluation(f"{CONFIRM_PREFIX}{e.label}", dict(e.values))
        for e in screened
    ]
    evaluate(confirmed, confirm=True)
    return list(zip(screened, confirmed))


def best_confirmed(
    pairs: list[tuple[Evaluation, Evaluation]],
) -> Evaluation | None:
    """The confirmation with the lowest objective (None: all failed)."""
    ok = [c for _, c in pairs if c.status == "ok"]
    return min(ok, key=lambda e: (e.objective, e.label), default=None)
