"""Shared, session-scoped simulations (each costs seconds: run them once)."""

import pytest

from sprayer_drake.scenario import Scenario, default_plant_config
from sprayer_drake.simulate import simulate

SETTLE_S = 3.0
"""The acceptance settle time from the initial pose [s]."""
SETTLE_WINDOW_S = 0.25
"""Settled values are means over the last quarter second [s]."""


def settle_run(time_step: float):
    plant = default_plant_config()
    plant.time_step = time_step
    return simulate(Scenario(terrain="flat", duration_s=SETTLE_S + SETTLE_WINDOW_S,
                             plant=plant, log_period_s=time_step))


@pytest.fixture(scope="session")
def settled_flat():
    """Baseline on flat ground, default 2 ms step."""
    return settle_run(0.002)


@pytest.fixture(scope="session")
def settled_flat_half_step():
    """The same run at half the time step."""
    return settle_run(0.001)
