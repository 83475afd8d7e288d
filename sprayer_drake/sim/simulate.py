"""Run a scenario: build the diagram, advance it, return the RunLog.

A ``trajopt_replay`` scenario's cylinder-force plan is solved here, before
the diagram is built (the builder only wires a solved plan in)."""

import time
from collections.abc import Callable

import pandas as pd
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from sprayer_drake.core import interrupts
from sprayer_drake.core.errors import SimulationFailed
from sprayer_drake.results.provenance import package_version
from sprayer_drake.results.store import PLAN_FRAME
from sprayer_drake.scenario.config import Scenario
from sprayer_drake.scenario.load import scenario_as_dict
from sprayer_drake.scenario.terrain import (
    check_terrain_covers,
    scenario_terrain,
)
from sprayer_drake.sim.diagram import SprayerDiagram, build_diagram
from sprayer_drake.sim.numerics import numerics_caveats
from sprayer_drake.sim.plausibility import PlausibilityMonitor
from sprayer_drake.sim.runlog import make_runlog
from sprayer_drake.suspension.variants import variant_class
from sprayer_drake.trajopt.problem import optimise_cylinder_forces

CHECK_INTERVAL_S = 0.5
"""Simulated time between plausibility checks (and progress reports)
[s]."""

Progress = Callable[[float, float], None]
"""progress(simulated_time_s, duration_s)."""
Action = tuple[float, Callable]
"""(time_s, fn(sd, root_context)): called once the simulation reaches
time_s, e.g. to step the boom target height."""


def run_diagram(
    sd: SprayerDiagram,
    progress: Progress | None = None,
    actions: list[Action] = (),
    max_wall_s: float | None = None,
) -> pd.DataFrame:
    """Advance a built diagram to the scenario's duration; return the RunLog.

    ``actions`` are called at their times (see :data:`Action`). Raises
    :class:`SimulationFailed` if the solver raises, or the run stops being
    a machine on its terrain (:mod:`.plausibility`: non-finite or diverged
    state, rolled over, off the terrain, every tire off the ground), or
    outlasts ``max_wall_s`` [s] of wall time.
    """
    duration = sd.scenario.duration_s
    simulator = Simulator(sd.diagram)
    ApplySimulatorConfig(sd.scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    wall_start = time.perf_counter()
    monitor = PlausibilityMonitor(sd, max_wall_s)
    if sd.visualizer is not None:
        sd.visualizer.StartRecording()
    simulator.Initialize()
    t = 0.0
    pending = sorted(actions, key=lambda a: a[0])
    start = interrupts.mark()
    while t < duration - 1e-12:
        t = min(t + CHECK_INTERVAL_S, duration)
        if pending and pending[0][0] < t:
            t = max(pending[0][0], context.get_time())
        try:
            simulator.AdvanceTo(t)
        except (RuntimeError, ValueError, ArithmeticError) as exc:
            if interrupts.taken_since(start):
                # the interrupt, raised as the library's own error
                raise KeyboardInterrupt from exc
            first = str(exc).strip().splitlines()[0]
            raise SimulationFailed(first, time_s=context.get_time()) from None
        monitor.check(context, t)
        while pending and pending[0][0] <= t + 1e-12:
            pending.pop(0)[1](sd, context)
        if progress is not None:
            progress(t, duration)
    wall = time.perf_counter() - wall_start
    if sd.visualizer is not None:
        sd.visualizer.StopRecording()
        sd.visualizer.PublishRecording()

    log = make_runlog(sd, context)
    log.attrs.update(
        {
            "scenario": scenario_as_dict(sd.scenario),
            "wall_time_s": wall,
            "real_time_factor": duration / wall if wall > 0 else float("inf"),
            "drake_version": package_version("drake"),
            "total_mass_kg": sd.total_mass_kg,
            "total_weight_N": sd.total_mass_kg
            * float(-sd.plant.gravity_field().gravity_vector()[2]),
            "static_tire_load_N": sd.static_loads.tire_load_N.tolist(),
            "static_strut_load_N": sd.static_loads.strut_load_N.tolist(),
            "static_opt_tire_load_N": sd.variant.extra_tire_static_load_N(),
            "numerics_caveats": numerics_caveats(sd.scenario),
            "struts_are_cylinders": sd.variant.struts_are_cylinders,
            "terrain": {
                "name": sd.terrain.name,
                "description": sd.terrain.description,
                **sd.terrain.provenance,
            },
        }
    )
    if sd.trajopt is not None:
        log.attrs["trajopt"] = sd.trajopt.summary()
    return log


def simulate(
    scenario: Scenario,
    progress: Progress | None = None,
    meshcat=None,
    *,
    frames: dict | None = None,
    max_wall_s: float | None = None,
) -> pd.DataFrame:
    """Build and run ``scenario``; return its RunLog.

    The RunLog is a pandas DataFrame, one row per ``log_period_s`` sample,
    SI units named in each column (docs/schema.md: ``time_s``,
    ``stroke_FR_mm``, ``tire_fz_FR_N``, ``cab_acc_z_m_s2``...); its
    ``attrs`` hold the resolved scenario, wall time [s], real-time factor,
    Drake version, masses [kg], static loads [N] and ``numerics_caveats``.
    Pass it to :func:`~sprayer_drake.analysis.metrics.compute_metrics`.

    - ``progress(simulated_s, duration_s)`` is called every 0.5 s of
      simulated time;
    - with a ``Meshcat``, the run is shown there and recorded:
      ``meshcat.StaticHtml()`` afterwards is a self-contained replay;
    - ``frames``, if given, receives the run's other tables by file stem
      (``trajopt_plan``: the plan a ``trajopt_replay`` run replayed), for
      :func:`sprayer_drake.results.outputs.write_run_outputs`;
    - ``max_wall_s``: a wall-time budget [s]; past it the run fails.

    Raises :class:`~sprayer_drake.core.errors.SimulationFailed` if the run
    diverges, rolls over, leaves its terrain, loses every tire's contact,
    outlasts its budget or Drake's solver gives up, and
    :class:`~sprayer_drake.core.errors.InputError` for bad input found
    before the run (a model or terrain file, a terrain that does not cover
    the run's path, infeasible trajectory-optimisation limits)."""
    terrain = scenario_terrain(scenario)
    check_terrain_covers(scenario, terrain)
    plan = None
    if variant_class(scenario.suspension).needs_plan:
        plan = optimise_cylinder_forces(scenario, terrain=terrain)
    sd = build_diagram(scenario, meshcat, plan=plan, terrain=terrain)
    log = run_diagram(sd, progress, max_wall_s=max_wall_s)
    if frames is not None and sd.trajopt is not None:
        frames[PLAN_FRAME] = sd.trajopt.plan
    return log
