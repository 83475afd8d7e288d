"""Run a scenario: build the diagram, advance it, return the RunLog."""

import dataclasses
import time
from typing import Callable

import numpy as np
import pandas as pd
import pydrake
from pydrake.systems.analysis import Simulator

from sprayer_drake.diagram import SprayerDiagram, build_diagram
from sprayer_drake.errors import SimulationFailed
from sprayer_drake.numerics import numerics_caveats
from sprayer_drake.runlog import make_runlog
from sprayer_drake.scenario import Scenario

CHECK_INTERVAL_S = 0.5
"""Simulated time between divergence checks (and progress reports) [s]."""
MAX_PLAUSIBLE_SPEED_M_S = 60.0
"""A body faster than this has diverged [m/s]."""

PLAN_FRAME = "trajopt_plan"
"""File stem of the replayed plan in a run directory (``.parquet``)."""

Progress = Callable[[float, float], None]
"""progress(simulated_time_s, duration_s)."""
Action = tuple[float, Callable]
"""(time_s, fn(sd, root_context)): called once the simulation reaches
time_s, e.g. to step the boom target height."""


def scenario_as_dict(scenario: Scenario) -> dict:
    """Plain-data view of a scenario (for metadata and reports)."""
    out = {}
    for f in dataclasses.fields(scenario):
        value = getattr(scenario, f.name)
        if dataclasses.is_dataclass(value):
            value = dataclasses.asdict(value)
        elif hasattr(value, "__fields__"):
            value = {g.name: getattr(value, g.name) for g in value.__fields__}
        out[f.name] = value
    return out


def run_diagram(sd: SprayerDiagram, progress: Progress | None = None,
                actions: list[Action] = ()) -> pd.DataFrame:
    """Advance a built diagram to the scenario's duration; return the RunLog.

    ``actions`` are called at their times (see :data:`Action`). Raises
    :class:`SimulationFailed` if the solver raises or the state becomes
    non-finite or implausibly fast.
    """
    duration = sd.scenario.duration_s
    simulator = Simulator(sd.diagram)
    context = simulator.get_mutable_context()
    plant_context = sd.plant.GetMyContextFromRoot(context)
    wall_start = time.perf_counter()
    if sd.visualizer is not None:
        sd.visualizer.StartRecording()
    simulator.Initialize()
    t = 0.0
    pending = sorted(actions, key=lambda a: a[0])
    while t < duration - 1e-12:
        t = min(t + CHECK_INTERVAL_S, duration)
        if pending and pending[0][0] < t:
            t = max(pending[0][0], context.get_time())
        try:
            simulator.AdvanceTo(t)
        except (RuntimeError, ValueError, ArithmeticError) as exc:
            first = str(exc).strip().splitlines()[0]
            raise SimulationFailed(first, time_s=context.get_time()) from None
        v = sd.plant.GetVelocities(plant_context)
        if not (np.all(np.isfinite(sd.plant.GetPositions(plant_context)))
                and np.all(np.isfinite(v))):
            raise SimulationFailed("state became non-finite", time_s=t)
        if np.max(np.abs(v)) > MAX_PLAUSIBLE_SPEED_M_S * 10:
            raise SimulationFailed("state diverged (implausible velocity)",
                                   time_s=t)
        while pending and pending[0][0] <= t + 1e-12:
            pending.pop(0)[1](sd, context)
        if progress is not None:
            progress(t, duration)
    wall = time.perf_counter() - wall_start
    if sd.visualizer is not None:
        sd.visualizer.StopRecording()
        sd.visualizer.PublishRecording()

    log = make_runlog(sd, context)
    log.attrs.update({
        "scenario": scenario_as_dict(sd.scenario),
        "wall_time_s": wall,
        "real_time_factor": duration / wall if wall > 0 else float("inf"),
        "drake_version": pydrake.__version__ if hasattr(
            pydrake, "__version__") else "unknown",
        "total_mass_kg": sd.total_mass_kg,
        "total_weight_N": sd.total_mass_kg * float(
            -sd.plant.gravity_field().gravity_vector()[2]),
        "static_tire_load_N": sd.static_loads.tire_load_N.tolist(),
        "static_strut_load_N": sd.static_loads.strut_load_N.tolist(),
        "numerics_caveats": numerics_caveats(sd.scenario),
    })
    if sd.trajopt is not None:
        log.attrs["trajopt"] = sd.trajopt.summary()
    return log


def simulate(scenario: Scenario, progress: Progress | None = None,
             meshcat=None, *, frames: dict | None = None) -> pd.DataFrame:
    """Build and run ``scenario``; return its RunLog (pandas DataFrame).

    With a ``Meshcat``, the run is shown there and recorded:
    ``meshcat.StaticHtml()`` afterwards is a self-contained replay.
    ``frames``, if given, receives the run's other tables by file stem
    (``trajopt_plan``: the optimised plan a ``trajopt_replay`` run
    replayed), for :func:`sprayer_drake.cli.write_run_outputs`."""
    sd = build_diagram(scenario, meshcat)
    log = run_diagram(sd, progress)
    if frames is not None and sd.trajopt is not None:
        frames[PLAN_FRAME] = sd.trajopt.plan
    return log
