"""Where the time goes: the aggressive run, baseline and optimized, against
the single-tire floor.

For each configuration (aggressive terrain, 5.36 m/s, the scenario
defaults otherwise) this prints

- the whole-process real-time factor: build + 5 s stationary start-up +
  the timed window + RunLog, simulated seconds over wall seconds;
- the stepping real-time factor over the timed window (default t = 5 ...
  25 s: the launch and 20 s of driving, both terraces);
- the in-process breakdown of the window:
  - contact geometry: ``QueryObject.ComputeContactSurfaces`` (the
    plant's own representation) timed on the live context at every 0.5 s
    of the window (repeated, best of the repeats), times the number of steps;
  - each Python LeafSystem: wall time inside its callbacks (exclusive of
    nested callbacks), from a profile hook on the methods' code
    (``callback_timer.py``: nothing is wrapped or replaced);
  - logging: the window with the loggers at the scenario's log period
    minus the same window with the loggers at a 10 s period (a second run);
  - contact solver and the rest of Drake's step: what is left;
- the single-tire floor: one compliant-hydroelastic tire (``corner.sdf``)
  rolled over the same terrain mesh at the same speed, along the right
  wheel track, for the same window, in the same process, with its own
  contact geometry sampled the same way;
- the ratio full model / (number of tires x single tire): 4 tires in the
  baseline, 8 in the optimized configuration (4 regular + 4 optimization
  tires, each counted as one regular tire);
- the cost per contact polygon and step of the geometry and of the rest,
  full model against the floor: where the ratio's excess over 1 is.

Every figure is the best of ``--repeat`` runs (the other core of this
2-core machine may be busy); the repeats interleave the floor and the
full-model runs, so the ratio's two sides see the same spells of a shared
host.

    python benchmarks/speed.py [--start 5] [--end 25] [--repeat 2]
        [--config baseline,optimized] [--set plant.time_step=0.004 ...]
"""

import argparse
import time
from types import SimpleNamespace

import numpy as np
from callback_timer import CallbackTimer
from pydrake.systems.analysis import Simulator

from sprayer_drake.boom import control as boom_control
from sprayer_drake.boom import sensors
from sprayer_drake.core.protocol import (
    FRONT_AXLE_X_M,
    TRACK_HALF_M,
    distance_travelled_m,
)
from sprayer_drake.machine import contact as tire_loads
from sprayer_drake.machine import drive
from sprayer_drake.machine.tire_rig import run_tire_rig
from sprayer_drake.machine.tires import tire_template
from sprayer_drake.scenario import load_scenario
from sprayer_drake.sim.diagram import build_diagram
from sprayer_drake.sim.runlog import make_runlog
from sprayer_drake.suspension import air_spring
from sprayer_drake.suspension.variants import variant_class
from sprayer_drake.terrain import load_terrain

PYTHON_SYSTEMS = {
    "chassis_suspension": (
        air_spring.ChassisSuspension,
        ("_calc_force", "_calc_breakdown"),
    ),
    "tire_loads": (tire_loads.TireLoads, ("_calc",)),
    "boom_height_geometry": (sensors.BoomHeightGeometry, ("_calc",)),
    "ultrasonic_sensors": (
        sensors.UltrasonicSensors,
        ("_sample", "_output_measured", "_output_valid"),
    ),
    "chassis_motion": (drive.ChassisMotion, ("_calc",)),
    "drive_controller": (
        drive.DriveController,
        ("_update", "_output_torque", "_output_reference"),
    ),
    "boom_height_controller": (
        boom_control.BoomHeightController,
        ("_update", "_output_desired", "_output_command"),
    ),
}
SAMPLE_PERIOD_S = 0.5
GEOMETRY_REPEATS = 20


TIMERS = CallbackTimer(
    {
        name: [(cls, m) for m in methods]
        for name, (cls, methods) in PYTHON_SYSTEMS.items()
    }
)
"""Exclusive wall time per Python system (a callback's nested callbacks,
e.g. the sensors pulling the boom geometry, count for the nested one)."""


def contact_surfaces(sd, root_context):
    """The contact surfaces of ``sd`` (anything with ``plant`` and
    ``scene_graph``) at the live context."""
    sg_context = sd.scene_graph.GetMyContextFromRoot(root_context)
    query = sd.scene_graph.get_query_output_port().Eval(sg_context)
    return query.ComputeContactSurfaces(
        sd.plant.get_contact_surface_representation()
    )


def contact_geometry_s(sd, root_context) -> float:
    """Best-of-repeats wall time of one ComputeContactSurfaces call [s]."""
    best = np.inf
    for _ in range(GEOMETRY_REPEATS):
        t0 = time.perf_counter()
        contact_surfaces(sd, root_context)
        best = min(best, time.perf_counter() - t0)
    return best


def count_contact(sd, root_context):
    surfaces = contact_surfaces(sd, root_context)
    regular = {g for c in sd.model.corners.values() for g in c.tire_geometries}
    faces = sum(s.num_faces() for s in surfaces)
    on_regular = sum(
        s.num_faces()
        for s in surfaces
        if s.id_M() in regular or s.id_N() in regular
    )
    return len(surfaces), faces, on_regular


def advance_sampled(simulator, end, sample) -> float:
    """Advance ``simulator`` to ``end`` in SAMPLE_PERIOD_S chunks, calling
    ``sample(context)`` after each; return the stepping wall time [s] (the
    sampling not included)."""
    context = simulator.get_mutable_context()
    window = 0.0
    t = context.get_time()
    while t < end - 1e-9:
        t = min(t + SAMPLE_PERIOD_S, end)
        t0 = time.perf_counter()
        simulator.AdvanceTo(t)
        window += time.perf_counter() - t0
        sample(context)
    return window


def run_floor(terrain, x0, seconds, scenario):
    """The single-tire floor: stepping wall time [s], mean geometry call
    [s] and mean contact polygons of the rig over ``seconds``."""
    geometry, faces = [], []

    def advance(simulator):
        diagram = simulator.get_system()
        rig = SimpleNamespace(
            plant=diagram.GetSubsystemByName("plant"),
            scene_graph=diagram.GetSubsystemByName("scene_graph"),
        )

        def sample(context):
            geometry.append(contact_geometry_s(rig, context))
            faces.append(
                sum(s.num_faces() for s in contact_surfaces(rig, context))
            )

        return advance_sampled(simulator, seconds, sample)

    run = run_tire_rig(
        terrain,
        x_start_m=x0,
        y_m=-TRACK_HALF_M,
        speed_m_s=5.36,
        duration_s=seconds,
        plant_config=scenario.plant,
        tire_hint_m=tire_template(scenario.tire).rig_resolution_hint_m(),
        advance=advance,
    )
    return run.wall_s, float(np.mean(geometry)), float(np.mean(faces))


def run_full(overrides, start, end, logged=True):
    """One aggressive run to ``end``; the window [start, end] timed."""
    overrides = dict(overrides)
    overrides.setdefault("terrain", "aggressive")
    overrides.setdefault("speed_m_s", 5.36)
    overrides["duration_s"] = end
    if not logged:
        overrides["log_period_s"] = 10.0
    scenario = load_scenario(None, overrides)
    t_process = time.perf_counter()
    sd = build_diagram(scenario)
    simulator = Simulator(sd.diagram)
    context = simulator.get_mutable_context()
    simulator.Initialize()
    build_s = time.perf_counter() - t_process
    simulator.AdvanceTo(start)
    TIMERS.reset()
    if logged:
        TIMERS.enable()
    geometry_per_call = []
    faces = []
    sampling = [0.0]

    def sample(context):
        if not logged:
            return
        TIMERS.disable()
        t0 = time.perf_counter()
        geometry_per_call.append(contact_geometry_s(sd, context))
        faces.append(count_contact(sd, context)[1:])
        sampling[0] += time.perf_counter() - t0
        TIMERS.enable()

    window = advance_sampled(simulator, end, sample)
    TIMERS.disable()
    t0 = time.perf_counter()
    if logged:
        make_runlog(sd, context)
    runlog_s = time.perf_counter() - t0
    # the geometry sampling is not part of the run
    process = time.perf_counter() - t_process - sampling[0]
    steps = round((end - start) / scenario.plant.time_step)
    n_tires = 4 + 4 * variant_class(scenario.suspension).has_optimization_tires
    return dict(
        scenario=scenario,
        build_s=build_s,
        window_s=window,
        process_s=process,
        runlog_s=runlog_s,
        steps=steps,
        geometry_s=float(np.mean(geometry_per_call)) * steps
        if geometry_per_call
        else 0.0,
        geometry_call_s=float(np.mean(geometry_per_call))
        if geometry_per_call
        else 0.0,
        faces=np.mean(faces, axis=0) if faces else np.zeros(2),
        python=dict(TIMERS.total),
        calls=dict(TIMERS.calls),
        n_tires=n_tires,
        steps_per_s=1.0 / scenario.plant.time_step,
    )


def best(runs, key):
    return min(runs, key=lambda r: r[key])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--start", type=float, default=5.0)
    ap.add_argument("--end", type=float, default=25.0)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--config", default="baseline,optimized")
    ap.add_argument(
        "--set", nargs="*", default=[], help="scenario overrides, dotted=value"
    )
    ap.add_argument("--no-floor", action="store_true")
    ap.add_argument(
        "--logged-only",
        action="store_true",
        help="skip the run without loggers (no logging row)",
    )
    args = ap.parse_args()
    overrides = {}
    for item in args.set:
        key, value = item.split("=", 1)
        try:
            value = (
                float(value) if "." in value or "e" in value else int(value)
            )
        except ValueError:
            pass
        overrides[key] = value
    seconds = args.end - args.start
    print(
        f"aggressive terrain, 5.36 m/s; timed window t = {args.start:g} .. "
        f"{args.end:g} s ({seconds:g} s simulated); best of {args.repeat};"
        f" overrides {overrides or 'none'}"
    )

    # Repeats interleave the floor and the full-model runs, so a slow
    # spell of the (shared) host weighs on both sides of the ratio alike.
    configs = args.config.split(",")
    floor_runs = []
    logged = {c: [] for c in configs}
    bare = {c: [] for c in configs}
    if not args.no_floor:
        # the floor rolls on the same terrain as the full model
        floor_scenario = load_scenario(
            None, {"terrain": "aggressive", **overrides}
        )
        terrain = load_terrain(floor_scenario.terrain)
        x0 = FRONT_AXLE_X_M + float(distance_travelled_m(args.start, 5.36))
    for _ in range(args.repeat):
        if not args.no_floor:
            floor_runs.append(run_floor(terrain, x0, seconds, floor_scenario))
        for config in configs:
            o = dict(overrides, suspension=config)
            logged[config].append(run_full(o, args.start, args.end))
            if not args.logged_only:
                bare[config].append(
                    run_full(o, args.start, args.end, logged=False)
                )

    floor = None
    if floor_runs:
        wall, floor_call_s, floor_faces = min(floor_runs)
        floor = wall / seconds
        steps_per_s = 1.0 / floor_scenario.plant.time_step
        floor_rest = floor - floor_call_s * steps_per_s
        print(
            f"single-tire floor (corner.sdf on the aggressive mesh, "
            f"x {x0:.1f} .. {x0 + 5.36 * seconds:.1f} m, "
            f"{floor_scenario.plant.time_step * 1e3:g} ms): {floor:.3f} s "
            f"wall per simulated s; {floor_faces:.0f} contact polygons; "
            f"geometry {floor_call_s * steps_per_s:.3f} s/s, the rest "
            f"{floor_rest:.3f} s/s"
        )

    for config in configs:
        r = best(logged[config], "window_s")
        r_bare = best(bare[config], "window_s") if bare[config] else None
        p = best(logged[config], "process_s")
        per_s = r["window_s"] / seconds
        python_s = sum(r["python"].values())
        logging_s = (r["window_s"] - r_bare["window_s"]) if r_bare else None
        bare_per_s = r_bare["window_s"] / seconds if r_bare else None
        s = r["scenario"]
        print(
            f"\n{config}: time step {s.plant.time_step * 1e3:g} ms, log "
            f"period {s.log_period_s * 1e3:g} ms, {r['n_tires']} tires, "
            f"{r['faces'][0]:.0f} contact polygons (mean; "
            f"{r['faces'][1]:.0f} on the regular tires)"
        )
        print(
            f"  whole process (build {p['build_s']:.1f} s + 0 .. "
            f"{args.end:g} s + RunLog {p['runlog_s']:.1f} s): "
            f"{p['process_s']:.1f} s wall, real-time factor "
            f"{args.end / p['process_s']:.2f}"
        )
        print(
            f"  window: {r['window_s']:.2f} s wall, {per_s:.3f} s per "
            f"simulated s, real-time factor {1 / per_s:.2f}"
            + (
                f"; without loggers {bare_per_s:.3f} s/s"
                f" (RTF {1 / bare_per_s:.2f})"
                if r_bare
                else ""
            )
        )
        print("  breakdown per simulated s:")
        rows = [("contact geometry (ComputeContactSurfaces)", r["geometry_s"])]
        for name in PYTHON_SYSTEMS:
            if name in r["python"]:
                rows.append(
                    (
                        f"python {name} ({r['calls'][name] / seconds:.0f}"
                        f" calls/s)",
                        r["python"][name],
                    )
                )
        if logging_s is not None:
            rows.append(
                (
                    "logging (with - without loggers; noise can make "
                    "it negative)",
                    logging_s,
                )
            )
        rest = (
            r["window_s"]
            - r["geometry_s"]
            - python_s
            - max(logging_s or 0.0, 0.0)
        )
        rows.append(("contact solver + rest of Drake step (the rest)", rest))
        for label, value in rows:
            print(
                f"    {label:62s} {value / seconds:6.3f} s "
                f"({100 * value / r['window_s']:4.1f} %)"
            )
        print(
            f"    (python total {python_s / seconds:.3f} s/s; logging "
            f"overlaps the python rows that loggers pull)"
        )
        if floor is not None:
            tires_floor = r["n_tires"] * floor
            print(
                f"  full model / ({r['n_tires']} x single tire) = "
                f"{per_s:.3f} / {tires_floor:.3f} = "
                f"{per_s / tires_floor:.2f}"
                + (
                    f"; without loggers {bare_per_s:.3f} / "
                    f"{tires_floor:.3f} = {bare_per_s / tires_floor:.2f}"
                    if r_bare
                    else ""
                )
            )
            # per contact polygon and step: the same geometry work in both,
            # the rest grows with the tree the polygons' Jacobians span
            polygons = r["faces"][0]
            full_rest_us = rest / r["steps"] / polygons * 1e6
            rig_rest_us = floor_rest / steps_per_s / floor_faces * 1e6
            full_geo_us = r["geometry_call_s"] / polygons * 1e6
            rig_geo_us = floor_call_s / floor_faces * 1e6
            print(
                f"  per contact polygon and step, full model / floor: "
                f"geometry {full_geo_us:.2f} / {rig_geo_us:.2f} us "
                f"({full_geo_us / rig_geo_us:.2f}x), the rest "
                f"{full_rest_us:.2f} / {rig_rest_us:.2f} us "
                f"({full_rest_us / rig_rest_us:.2f}x; the floor's rest "
                f"holds its own 100 Hz tire-load callback and loggers)"
            )


if __name__ == "__main__":
    main()
