"""Run-wide switches read from the environment.

``SPRAYER_DRAKE_FAST=1`` asks notebooks and examples for a short horizon
(the notebook tests set it so the whole suite stays within minutes).

``SPRAYER_DRAKE_RUNS_PER_WORKER=N`` (default :data:`RUNS_PER_WORKER`):
a local study worker is replaced by a fresh process after N runs. Drake
1.58's Python bindings keep every finished run's diagram alive (about
4.2 MB a run on the paper's machine: docs/reliability.md), so a worker
that never restarts grows without bound over a long sweep.
"""

import os

from sprayer_drake.core.errors import InputError

FAST_ENV = "SPRAYER_DRAKE_FAST"
RUNS_PER_WORKER_ENV = "SPRAYER_DRAKE_RUNS_PER_WORKER"
RUNS_PER_WORKER = 50
"""Runs a local worker process does before it is replaced: at 4.2 MB a
run it then holds at most about 0.2 GB more than a fresh one, and the
fresh process's start (about 3 s) costs 4 % of fifty 1.4 s runs, nothing
against the paper's 35 s ones."""


def runs_per_worker() -> int:
    """The ``SPRAYER_DRAKE_RUNS_PER_WORKER`` setting (InputError for one
    that is not a whole number >= 1)."""
    text = os.environ.get(RUNS_PER_WORKER_ENV, "").strip()
    if not text:
        return RUNS_PER_WORKER
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise InputError(
            f"must be a whole number of runs >= 1, got {text!r}",
            source="environment",
            field=RUNS_PER_WORKER_ENV,
        )
    return value


def fast() -> bool:
    """True when SPRAYER_DRAKE_FAST is set to anything but '', '0', 'false'."""
    return os.environ.get(FAST_ENV, "").strip().lower() not in (
        "",
        "0",
        "false",
    )


def horizon(full_s: float, fast_s: float) -> float:
    """``fast_s`` in fast mode, else ``full_s`` [s]."""
    return fast_s if fast() else full_s
