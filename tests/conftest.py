"""Shared, session-scoped simulations (each costs seconds: run them once).

``make test`` runs the suite on two pytest-xdist workers; each fixture
here is computed once for the whole session, by the first worker that
needs it, and read back by the other (:func:`once_per_session`)."""

import fcntl
import os
import pickle

import pytest

from sprayer_drake.machine.tires import RadialSpringTireConfig
from sprayer_drake.results.cache import OFF, RUN_CACHE_ENV
from sprayer_drake.scenario import Scenario, default_plant_config
from sprayer_drake.sim.simulate import simulate

SETTLE_S = 3.0
"""The acceptance settle time from the initial pose [s]."""
SETTLE_WINDOW_S = 0.25
"""Settled values are means over the last quarter second [s]."""
FAST_TIRE = RadialSpringTireConfig()
"""The fast tire tier, for the fixtures whose subject is a controller, not
the tire (docs/performance.md, "A fast tire tier"): the reference tire's
own tests keep the hydroelastic default."""


def once_per_session(make):
    """Wrap a session fixture's body so that, under pytest-xdist, it runs
    in one worker and the others load its pickled value: the workers share
    the session's base temporary folder, and a file lock (``flock``) makes
    the second worker wait for the first instead of computing it again.
    Without xdist it simply calls ``make``."""

    def fixture(tmp_path_factory):
        if "PYTEST_XDIST_WORKER" not in os.environ:
            return make()
        root = tmp_path_factory.getbasetemp().parent
        path = root / f"{make.__name__}.pickle"
        with open(root / f"{make.__name__}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            if path.exists():
                return pickle.loads(path.read_bytes())
            value = make()
            path.write_bytes(pickle.dumps(value))
            return value

    # (not functools.wraps: pytest must see this signature, not make's)
    fixture.__name__, fixture.__doc__ = make.__name__, make.__doc__
    return fixture


@pytest.fixture(scope="session", autouse=True)
def no_run_cache():
    """The run cache off for the whole suite (the CLI's subprocesses
    inherit it): no test writes into ~/.cache, and each test simulates
    what it simulated before the cache existed. tests/test_cache.py turns
    it on, in a folder of its own, test by test."""
    before = os.environ.get(RUN_CACHE_ENV)
    os.environ[RUN_CACHE_ENV] = OFF
    yield
    if before is None:
        os.environ.pop(RUN_CACHE_ENV, None)
    else:
        os.environ[RUN_CACHE_ENV] = before


def settle_run(time_step: float):
    plant = default_plant_config()
    plant.time_step = time_step
    return simulate(
        Scenario(
            terrain="flat",
            duration_s=SETTLE_S + SETTLE_WINDOW_S,
            plant=plant,
            log_period_s=time_step,
        )
    )


@pytest.fixture(scope="session")
@once_per_session
def settled_flat():
    """Baseline on flat ground, the default time step."""
    return settle_run(default_plant_config().time_step)


@pytest.fixture(scope="session")
@once_per_session
def settled_flat_half_step():
    """The same run at half the time step."""
    return settle_run(0.5 * default_plant_config().time_step)


@pytest.fixture(scope="session")
@once_per_session
def flat_drive():
    """Baseline on flat ground at 4.47 m/s for 30 s (about 105 m), boom
    height control on; the fast tire tier (the subject is the drive)."""
    return simulate(
        Scenario(
            terrain="flat", duration_s=30.0, speed_m_s=4.47, tire=FAST_TIRE
        )
    )


def boom_step_run(new_target_m=1.0, step_s=6.0, duration_s=16.0):
    """Standing still (drive start moved past the end), step the boom
    target from 1.27 m to ``new_target_m`` at ``step_s``; the fast tire
    tier (the subject is the boom control)."""
    from sprayer_drake.scenario import DriveConfig
    from sprayer_drake.sim.diagram import build_diagram
    from sprayer_drake.sim.simulate import run_diagram

    built = build_diagram(
        Scenario(
            terrain="flat",
            duration_s=duration_s,
            drive=DriveConfig(start_s=1e3),
            tire=FAST_TIRE,
        )
    )

    def step(sd, context):
        controller = sd.diagram.GetSubsystemByName("boom_height_controller")
        controller.set_target(
            controller.GetMyMutableContextFromRoot(context), new_target_m
        )

    return run_diagram(built, actions=[(step_s, step)])


@pytest.fixture(scope="session")
@once_per_session
def boom_step():
    return boom_step_run()


@pytest.fixture(scope="session")
@once_per_session
def ramp_control_on_off():
    """The single ramp at 4.47 m/s for 25 s, boom control on and off."""
    return {
        on: simulate(
            Scenario(
                terrain="single_ramp",
                duration_s=25.0,
                speed_m_s=4.47,
                boom_control=on,
            )
        )
        for on in (True, False)
    }


@pytest.fixture(scope="session")
@once_per_session
def settled_flat_optimized():
    """The optimized configuration standing on flat ground."""
    return simulate(
        Scenario(
            suspension="optimized",
            terrain="flat",
            duration_s=SETTLE_S + SETTLE_WINDOW_S,
        )
    )


@pytest.fixture(scope="session")
@once_per_session
def ramp_optimized():
    """The optimized configuration on the single ramp at 4.47 m/s."""
    return simulate(
        Scenario(
            suspension="optimized",
            terrain="single_ramp",
            duration_s=25.0,
            speed_m_s=4.47,
        )
    )
