"""The calibration's bookkeeping, without simulating: constraints rank an
infeasible evaluation after every feasible one, the confirmations are the
best distinct feasible evaluations, and the empirical profile brackets a
known optimum, and the ensemble members spread over the confidence
region."""

import math

import numpy as np
import pytest

from sprayer_drake.calibration.confirm import best_confirmed, candidates
from sprayer_drake.calibration.objective import Evaluation, score
from sprayer_drake.calibration.profile import (
    PROFILE_DELTA_J,
    accepted,
    confidence_region,
    ensemble_members,
    profiles,
    region_threshold,
    spread_members,
)
from sprayer_drake.calibration.spec import (
    INFEASIBLE_PENALTY,
    calibration_from_dict,
)

X = "drive.acceleration_m_s2"
Y = "air_spring.damping_rebound_N_s_m"


def calibration(**changes):
    data = {
        "name": "bookkeeping",
        "scenario": {"terrain": "flat", "duration_s": 1.0},
        "parameters": {
            X: {"min": 0.4, "max": 4.4, "nominal": 2.0},
            Y: {"min": 8000, "max": 40000, "nominal": 24000},
        },
        "targets": {
            "metrics": {"pitch_rms_deg": {"value": 1.0, "tolerance": 0.1}}
        },
        "constraints": {"extension_stop_episodes_FR": {"min": 2, "max": 2}},
        "fidelity": {"screen": "radial_spring", "confirm": 2},
    }
    data.update(changes)
    return calibration_from_dict(data)


def scored(c, label, x, y, pitch, episodes, tier="radial_spring"):
    e = Evaluation(label, {X: x, Y: y}, status="ok", tier=tier)
    e.metrics = {
        "pitch_rms_deg": pitch,
        "extension_stop_episodes_FR": episodes,
    }
    score(c, e, None)
    return e


def test_an_infeasible_evaluation_ranks_after_every_feasible_one():
    c = calibration()
    near_but_three = scored(c, "trial_0000", 2.0, 24000, 1.0, 3)
    far_but_two = scored(c, "trial_0001", 2.0, 24000, 2.0, 2)
    assert near_but_three.violations == {"extension_stop_episodes_FR": 1.0}
    assert not near_but_three.feasible and far_but_two.feasible
    assert far_but_two.objective == pytest.approx(100.0)  # (2-1)/0.1, squared
    assert near_but_three.objective == pytest.approx(2 * INFEASIBLE_PENALTY)
    assert far_but_two.objective < near_but_three.objective
    # a missing constraint metric is a violation, not a pass
    e = Evaluation("trial_0002", {X: 2.0, Y: 24000}, status="ok")
    e.metrics = {"pitch_rms_deg": 1.0}
    score(c, e, None)
    assert not e.feasible


def test_confirmations_are_the_best_distinct_feasible_evaluations():
    c = calibration()
    evals = [
        scored(c, "trial_0000", 1.0, 24000, 1.05, 2),
        scored(c, "refine_1_probe_00_minus", 1.0, 24000, 1.05, 2),  # same
        scored(c, "trial_0001", 3.0, 24000, 1.0, 3),  # best J, infeasible
        scored(c, "trial_0002", 2.0, 24000, 1.2, 2),
        scored(c, "trial_0003", 2.5, 24000, 1.5, 2),
    ]
    chosen = candidates(c, evals, 2)
    # equal objectives: the label decides, so one of the two is chosen
    assert [e.label for e in chosen] == [
        "refine_1_probe_00_minus",
        "trial_0002",
    ]
    # the confirmation, not the screen, decides the best
    a = scored(c, "confirm_a", 1.0, 24000, 1.3, 2, tier="hydroelastic")
    b = scored(c, "confirm_b", 2.0, 24000, 1.1, 2, tier="hydroelastic")
    failed = Evaluation("confirm_c", {X: 0.4, Y: 8000}, status="failed")
    score(c, failed, None)
    assert best_confirmed([(None, a), (None, b), (None, failed)]) is b
    assert best_confirmed([(None, failed)]) is None


def test_the_empirical_profile_brackets_a_known_optimum():
    """J = ((x - 1.3) / 0.2)^2 over a grid in x, y irrelevant: the profile
    interval in x must hold 1.3 and stop short of both ends; y's must be
    open at both ends; an infeasible or confirmed evaluation is not
    pooled."""
    c = calibration(regularisation=0.0)
    rng = np.random.default_rng(0)
    evals = []
    for i, (x, y) in enumerate(
        zip(rng.uniform(0.4, 4.4, 400), rng.uniform(8000, 40000, 400))
    ):
        pitch = 1.0 + 0.1 * (x - 1.3) / 0.2
        evals.append(scored(c, f"trial_{i:04d}", x, y, pitch, 2))
    evals.append(scored(c, "trial_9998", 3.9, 9000, 1.0 + 0.5, 3))
    evals.append(
        scored(c, "confirm_x", 3.9, 9000, 1.0, 2, tier="hydroelastic")
    )
    by = {p.parameter: p for p in profiles(c, evals)}
    lo, hi = by[X].interval
    assert lo <= 1.3 <= hi
    # sqrt(3.84) * 0.2 = 0.39 either side, widened to whole 0.4 bins
    assert 1.3 - 0.4 - 0.4 <= lo and hi <= 1.3 + 0.4 + 0.4
    assert by[X].bounded == (True, True)
    assert by[Y].bounded == (False, False)
    assert np.nanmin(by[X].lowest) < PROFILE_DELTA_J
    pool = accepted(c, evals)
    assert pool and all(abs(e.residuals["pitch_rms_deg"]) <= 1 for e in pool)
    assert all(
        math.isclose(e.objective, e.residuals["pitch_rms_deg"] ** 2)
        for e in pool
    )
    assert "confirm_x" not in {e.label for e in pool}


def test_the_ensemble_members_spread_over_the_confidence_region():
    """J = ((x - 1.3) / 0.2)^2 again, sampled densely near the optimum as a
    search does: the region is J within chi-square(2, 95 %) = 5.99 of the
    best; the members start at the best, are distinct, all inside the
    region, and reach both of its ends in x, which twenty best-J members
    would not."""
    c = calibration(regularisation=0.0)
    assert region_threshold(c) == pytest.approx(5.991, abs=1e-3)
    rng = np.random.default_rng(1)
    near = rng.normal(1.3, 0.05, 300)  # the search crowding its optimum
    spread = rng.uniform(0.4, 4.4, 300)
    evals = [
        scored(c, f"trial_{i:04d}", x, y, 1.0 + 0.1 * (x - 1.3) / 0.2, 2)
        for i, (x, y) in enumerate(
            zip(
                np.clip(np.concatenate([near, spread]), 0.4, 4.4),
                rng.uniform(8000, 40000, 600),
            )
        )
    ]
    region = confidence_region(c, evals)
    best = min(e.objective for e in evals)
    assert region[0].objective == best
    assert all(e.objective <= best + 5.991 + 1e-9 for e in region)
    assert len(region) == sum(e.objective <= best + 5.991 for e in evals)
    members = spread_members(c, region, size=20)
    assert len(members) == 20 and members[0] is region[0]
    assert len({e.label for e in members}) == 20
    assert {e.label for e in members} <= {e.label for e in region}
    xs = np.array([e.values[X] for e in members])
    region_x = np.array([e.values[X] for e in region])
    # the region ends at 1.3 -/+ sqrt(5.99) * 0.2 = 0.81 / 1.79
    assert xs.min() - region_x.min() < 0.1
    assert region_x.max() - xs.max() < 0.1
    crowded = np.array([e.values[X] for e in region[:20]])
    assert np.ptp(xs) > 2 * np.ptp(crowded)
    # fewer distinct points than asked: each once, then stop
    twins = [region[0], region[0]]
    assert spread_members(c, twins, size=5) == [region[0]]
    # the best confirmation's screened twin leads, not the best screen
    second = region[1]
    confirmed = scored(
        c,
        f"confirm_{second.label}",
        second.values[X],
        second.values[Y],
        1.0,
        2,
        tier="hydroelastic",
    )
    _, led = ensemble_members(c, evals, confirmed)
    assert led[0] is second and len(led) == 20
    assert ensemble_members(c, evals, region[0])[1][0] is region[0]


def test_a_locked_or_damaged_database_is_refused_in_one_line(
    tmp_path, monkeypatch
):
    """Another process holding optuna.db is waited for (a bounded time),
    then refused; a damaged file is refused; neither is a traceback from
    the database layer."""
    import sqlite3

    from sprayer_drake.calibration import search
    from sprayer_drake.core.errors import InputError

    c = calibration()
    monkeypatch.setattr(search, "DB_TIMEOUT_S", 0.3)
    search.open_study(c, tmp_path, resume=False)
    holder = sqlite3.connect(tmp_path / "optuna.db")
    holder.execute("BEGIN EXCLUSIVE")
    try:
        with pytest.raises(InputError) as info:
            search.open_study(c, tmp_path, resume=True)
    finally:
        holder.close()
    message = str(info.value)
    assert message.startswith(f"{tmp_path / 'optuna.db'}: is locked")
    assert "\n" not in message
    # released: it opens again, its trials intact
    assert len(search.open_study(c, tmp_path, resume=True).trials) == 1
    (tmp_path / "optuna.db").write_bytes(b"not a database" * 100)
    with pytest.raises(InputError) as info:
        search.open_study(c, tmp_path, resume=True)
    assert "is damaged" in str(info.value) and "\n" not in str(info.value)
