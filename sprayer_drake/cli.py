"""Command line: ``sprayer-drake simulate ...``.

Exit codes: 0 success, 1 the simulation failed (diverged or the solver
gave up; nothing is written), 2 bad input (one line on stderr, nothing
written).
"""

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

from sprayer_drake.errors import InputError, SimulationFailed
from sprayer_drake.files import atomic_write_bytes

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2), no usage dump."""

    def error(self, message):
        raise InputError(message, source="command line")


def write_run_outputs(out: Path, log, metrics: dict, run_info: dict,
                      frames: dict | None = None) -> None:
    """``log.parquet``, ``metrics.json`` and ``run.json`` into ``out``, and
    each of ``frames`` (stem -> DataFrame) as ``<stem>.parquet`` first.

    ``metrics.json`` holds only deterministic numbers (same scenario, same
    file); wall times and versions go to ``run.json``, written last (its
    presence marks the run complete).
    """
    import io

    for stem, frame in [*(frames or {}).items(), ("log", log)]:
        buffer = io.BytesIO()
        frame.to_parquet(buffer, index=False)
        atomic_write_bytes(out / f"{stem}.parquet", buffer.getvalue())
    atomic_write_bytes(out / "metrics.json",
                        (json.dumps(metrics, indent=2, sort_keys=True)
                         + "\n").encode())
    atomic_write_bytes(out / "run.json",
                        (json.dumps(run_info, indent=2, sort_keys=True,
                                    default=str) + "\n").encode())


def _summary(log, metrics: dict, out: Path) -> str:
    heights = "/".join(f"{metrics[f'corner_height_mean_{c}_mm']:.1f}"
                       for c in ("FL", "FR", "RL", "RR"))
    strokes = "/".join(f"{metrics[f'stroke_mean_{c}_mm']:+.1f}"
                       for c in ("FL", "FR", "RL", "RR"))
    load_kN = sum(metrics.get(f"{kind}tire_fz_mean_{c}_N", 0.0)
                  for kind in ("", "opt_") for c in ("FL", "FR", "RL", "RR")
                  ) / 1e3
    weight_kN = log.attrs["total_weight_N"] / 1e3
    s = log.attrs["scenario"]
    return (f"{s['suspension']} on {s['terrain']}: {s['duration_s']:g} s "
            f"simulated in {log.attrs['wall_time_s']:.1f} s "
            f"(real-time factor {log.attrs['real_time_factor']:.2f}); "
            f"corners FL/FR/RL/RR {heights} mm, strokes {strokes} mm, "
            f"tire loads {load_kN:.1f} kN for {weight_kN:.1f} kN weight "
            f"(t {metrics['window_start_s']:g}-{metrics['window_end_s']:g} s)"
            f" -> {out}")


def _cmd_simulate(args) -> int:
    from sprayer_drake.metrics import compute_metrics
    from sprayer_drake.scenario import load_scenario
    from sprayer_drake.simulate import simulate

    overrides = {}
    if args.boom_control is not None:
        args.boom_control = args.boom_control == "on"
    for name, key in (("suspension", "suspension"), ("terrain", "terrain"),
                      ("duration", "duration_s"), ("speed", "speed_m_s"),
                      ("boom_control", "boom_control"),
                      ("boom_target", "boom_target_height_m"),
                      ("time_step", "plant.time_step"),
                      ("log_period", "log_period_s"),
                      ("contact_model", "plant.contact_model")):
        value = getattr(args, name)
        if value is not None:
            overrides[key] = value
    scenario = load_scenario(args.scenario, overrides)
    meshcat = None
    if args.replay:
        from sprayer_drake.replay import replay_meshcat
        meshcat = replay_meshcat(scenario)
    frames = {}
    try:
        log = simulate(scenario, meshcat=meshcat, frames=frames)
    except SimulationFailed as exc:
        print(f"sprayer-drake: {exc}; nothing written", file=sys.stderr)
        return EXIT_FAILED
    metrics = compute_metrics(log, scenario.metrics_start_s)
    out = Path(args.out)
    write_run_outputs(out, log, metrics, dict(log.attrs), frames)
    if meshcat is not None:
        atomic_write_bytes(out / "replay.html", meshcat.StaticHtml().encode())
    print(_summary(log, metrics, out))
    for caveat in log.attrs["numerics_caveats"]:
        print(f"sprayer-drake: note: {caveat}", file=sys.stderr)
    return EXIT_OK


def _cmd_terrain_show(args) -> int:
    from sprayer_drake.terrain import load_terrain
    from sprayer_drake.terrain_plot import plot_terrain

    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise InputError("--out must name a .png file", source="command line",
                         field="--out")
    terrain = load_terrain(args.spec)
    x_range = None
    if args.x_range is not None:
        x_range = tuple(args.x_range)
        if not x_range[0] < x_range[1]:
            raise InputError("--x-range needs MIN < MAX",
                             source="command line", field="--x-range")
    with tempfile.TemporaryDirectory(dir=out.parent if out.parent.exists()
                                     else None) as tmp:
        plot_terrain(terrain, Path(tmp) / out.name, x_range)
        out.parent.mkdir(parents=True, exist_ok=True)
        os.replace(Path(tmp) / out.name, out)
    e = terrain.extent
    print(f"{terrain.name}: x {e.x_min:g}..{e.x_max:g} m, y {e.y_min:g}.."
          f"{e.y_max:g} m, height {terrain.z.min() * 1e3:.0f}.."
          f"{terrain.z.max() * 1e3:.0f} mm -> {out}")
    return EXIT_OK


def make_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="sprayer-drake",
        description="Self-propelled sprayer suspension and boom studies on "
                    "Drake (after Adams, Darr & Shah, J. ASABE 2023).")
    sub = parser.add_subparsers(dest="command", required=True,
                                parser_class=_Parser)

    sim = sub.add_parser(
        "simulate", help="run one scenario, write log.parquet + metrics.json",
        description="Run one scenario and write OUT/log.parquet (the RunLog, "
                    "one row per sample), OUT/metrics.json (named scalars, "
                    "deterministic) and OUT/run.json (wall time, versions, "
                    "the full scenario). Options override the scenario file.")
    sim.add_argument("--scenario", metavar="FILE",
                     help="scenario YAML (fields of sprayer_drake.Scenario); "
                          "default: the built-in defaults")
    sim.add_argument("--suspension", metavar="NAME",
                     help="baseline (air springs, hard stops), optimized "
                          "(the paper's optimization subsystem) or "
                          "trajopt_replay (the cylinder forces of the "
                          "trajectory optimisation, replayed) "
                          "(default: baseline)")
    sim.add_argument("--terrain", metavar="SPEC",
                     help="terrain: flat, single_ramp, aggressive, "
                          "iso8608:<A-H>[:seed=N], or a terrain .yaml / "
                          "heightmap .csv file (default: flat)")
    sim.add_argument("--duration", type=float, metavar="SECONDS",
                     help="simulated time in s (default: 5)")
    sim.add_argument("--speed", type=float, metavar="M_S",
                     help="set travel speed in m/s, reached after the 5 s "
                          "stationary start (default: 4.47)")
    sim.add_argument("--boom-control", choices=("on", "off"),
                     help="boom height control (default: on)")
    sim.add_argument("--boom-target", type=float, metavar="M",
                     help="boom height control target in m (default: 1.27)")
    sim.add_argument("--time-step", type=float, metavar="SECONDS",
                     help="plant time step in s (default: 0.002)")
    sim.add_argument("--log-period", type=float, metavar="SECONDS",
                     help="RunLog sample period in s, a multiple of the time "
                          "step (default: 0.002)")
    sim.add_argument("--contact-model", choices=("hydroelastic", "point"),
                     help="tire-terrain contact model (default: hydroelastic)")
    sim.add_argument("--replay", action="store_true",
                     help="also write DIR/replay.html: a self-contained 3-D "
                          "replay (Meshcat, works offline, no server)")
    sim.add_argument("--out", required=True, metavar="DIR",
                     help="output folder (created if missing)")
    sim.set_defaults(func=_cmd_simulate)

    terrain = sub.add_parser("terrain", help="terrain tools")
    terrain_sub = terrain.add_subparsers(dest="terrain_command", required=True,
                                         parser_class=_Parser)
    show = terrain_sub.add_parser(
        "show", help="draw a terrain's plan view and wheel-track profiles",
        description="Draw the plan view of a terrain (height colour map, "
                    "wheel tracks dashed, contact strip lighter) and the "
                    "height profiles under the left and right wheel tracks.")
    show.add_argument("spec", metavar="SPEC",
                      help="flat, single_ramp, aggressive, "
                           "iso8608:<A-H>[:seed=N], or a terrain .yaml / "
                           "heightmap .csv file")
    show.add_argument("--out", required=True, metavar="FILE.png",
                      help="the picture to write")
    show.add_argument("--x-range", nargs=2, type=float, metavar=("MIN", "MAX"),
                      help="x range to draw in m (default: the terrain's, "
                           "at most -20..250)")
    show.set_defaults(func=_cmd_terrain_show)
    from sprayer_drake.cli_study import add_study_commands
    add_study_commands(sub, _Parser)
    return parser


def main(argv=None) -> int:
    try:
        args = make_parser().parse_args(argv)
        return args.func(args)
    except InputError as exc:
        print(f"sprayer-drake: error: {exc}", file=sys.stderr)
        return EXIT_INPUT


if __name__ == "__main__":
    sys.exit(main())
