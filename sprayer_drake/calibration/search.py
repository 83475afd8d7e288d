"""The search: Optuna, its trials stored in ``DIR/optuna.db`` (SQLite), so a
calibration killed partway resumes where it was.

Trials are asked and told in fixed batches of ``optimizer.batch`` (the
batch's runs go to the workers together), and the sampler of trial k is
seeded with ``seed + k``; so the trials a calibration asks depend only on
the seed and the results before them, and a resumed calibration asks the
same trials, and ends with the same result, as an uninterrupted one. The
first trial is the nominal point (the parameters' ``nominal`` values).
A trial that was asked but not told when the calibration stopped is
evaluated again on resume (its run, if it had finished, is reused).
"""

from __future__ import annotations

import contextlib
import logging
import warnings
from collections.abc import Callable
from pathlib import Path

import optuna
import sqlalchemy.exc

from sprayer_drake.calibration.objective import Evaluation
from sprayer_drake.calibration.spec import Calibration
from sprayer_drake.core.errors import InputError

DB_TIMEOUT_S = 30.0
"""How long a calibration waits for ``optuna.db`` while another process
holds it locked, before it refuses [s]."""

Evaluate = Callable[[list[Evaluation]], None]
"""Fills each evaluation's status, metrics and objective (one batch)."""


@contextlib.contextmanager
def quiet_optuna():
    """Optuna's per-trial INFO lines and experimental warnings held back
    while the calibration reports progress itself."""
    logger = logging.getLogger("optuna")
    level = logger.level
    logger.setLevel(logging.WARNING)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        try:
            yield
        finally:
            logger.setLevel(level)


def distributions(calibration: Calibration) -> dict:
    out = {}
    for p in calibration.parameters:
        if p.integer:
            out[p.path] = optuna.distributions.IntDistribution(
                int(p.lo), int(p.hi), log=p.log
            )
        else:
            out[p.path] = optuna.distributions.FloatDistribution(
                p.lo, p.hi, log=p.log
            )
    return out


def sampler_for(calibration: Calibration, trial_number: int):
    """The sampler that asks trial ``trial_number`` (seeded by it)."""
    if calibration.sampler == "cmaes":
        return optuna.samplers.CmaEsSampler(
            seed=calibration.seed,
            n_startup_trials=calibration.startup_trials,
            warn_independent_sampling=False,
        )
    return optuna.samplers.TPESampler(
        seed=calibration.seed + trial_number,
        n_startup_trials=calibration.startup_trials,
        multivariate=True,
    )


def open_study(
    calibration: Calibration, out: Path, resume: bool
) -> optuna.Study:
    """The Optuna study in ``out/optuna.db`` (a new one unless
    ``resume``)."""
    path = out / "optuna.db"
    if path.exists() and not resume:
        path.unlink()
    out.mkdir(parents=True, exist_ok=True)
    try:
        storage = optuna.storages.RDBStorage(
            f"sqlite:///{path}",
            engine_kwargs={"connect_args": {"timeout": DB_TIMEOUT_S}},
        )
        study = optuna.create_study(
            study_name=calibration.name,
            storage=storage,
            direction="minimize",
            load_if_exists=True,
            sampler=sampler_for(calibration, 0),
        )
        if not study.get_trials(deepcopy=False):
            study.enqueue_trial(calibration.nominal)
    except sqlalchemy.exc.OperationalError as exc:
        if "locked" not in str(exc):
            raise
        raise InputError(
            f"is locked by another process (waited {DB_TIMEOUT_S:g} s): "
            "is another calibration running into this folder?",
            source=str(path),
        ) from None
    except sqlalchemy.exc.DatabaseError:
        raise InputError(
            "is damaged (not an SQLite database Optuna can read): move it "
            "away and calibrate into another --out; the finished runs "
            "under evaluations/runs are reused from the run cache",
            source=str(path),
        ) from None
    return study


def label(trial_number: int) -> str:
    return f"trial_{trial_number:04d}"


def search(
    calibration: Calibration,
    study: optuna.Study,
    evaluate: Evaluate,
    on_batch: Callable[[int, int], None] = lambda done, total: None,
) -> None:
    """Ask, evaluate and tell until the calibration's trials are done."""
    space = distributions(calibration)
    state = optuna.trial.TrialState
    while True:
        trials = study.get_trials(deepcopy=False)
        told = [t for t in trials if t.state in (state.COMPLETE, state.FAIL)]
        if len(told) >= calibration.trials:
            return
        batch = [t for t in trials if t.state == state.RUNNING]
        wanted = min(calibration.batch, calibration.trials - len(told))
        while len(batch) < wanted:
            study.sampler = sampler_for(
                calibration, len(study.get_trials(deepcopy=False))
            )
            batch.append(study.ask(space))
        evaluations = [
            Evaluation(label(t.number), dict(t.params)) for t in batch
        ]
        evaluate(evaluations)
        for t, e in zip(batch, evaluations):
            # a failed run is told its penalty, so the sampler avoids it
            study.tell(t.number, e.objective)
        on_batch(len(told) + len(batch), calibration.trials)
