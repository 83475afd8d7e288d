"""``sprayer-drake simulate``: run one scenario and write its outputs."""

import argparse
import sys
from pathlib import Path

from sprayer_drake.cli.exit_codes import EXIT_FAILED, EXIT_OK
from sprayer_drake.cli.interrupt import (
    deferred_interrupts,
    interrupt_guard,
    interrupted_exit_code,
)
from sprayer_drake.core.errors import SimulationFailed
from sprayer_drake.core.files import atomic_write_bytes, writable_folder
from sprayer_drake.core.lock import locked_output_folder
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.results.store import REPLAY_FILE, RUN_FILES, clear_run
from sprayer_drake.scenario.load import load_scenario

INTERRUPTED = (
    "sprayer-drake: interrupted; nothing written (an earlier run in the "
    "folder is kept as it was)"
)


def _summary(log, metrics: dict, out: Path) -> str:
    heights = "/".join(
        f"{metrics[f'corner_height_mean_{c}_mm']:.1f}" for c in CORNERS
    )
    strokes = "/".join(
        f"{metrics[f'stroke_mean_{c}_mm']:+.1f}" for c in CORNERS
    )
    load_kN = (
        sum(
            metrics.get(f"{kind}tire_fz_mean_{c}_N", 0.0)
            for kind in ("", "opt_")
            for c in CORNERS
        )
        / 1e3
    )
    weight_kN = log.attrs["total_weight_N"] / 1e3
    s = log.attrs["scenario"]
    return (
        f"{s['suspension']} on {s['terrain']}: {s['duration_s']:g} s "
        f"simulated in {log.attrs['wall_time_s']:.1f} s "
        f"(real-time factor {log.attrs['real_time_factor']:.2f}); "
        f"corners FL/FR/RL/RR {heights} mm, strokes {strokes} mm, "
        f"tire loads {load_kN:.1f} kN for {weight_kN:.1f} kN weight "
        f"(t {metrics['window_start_s']:g}-{metrics['window_end_s']:g} s)"
        f" -> {out}"
    )


def run_simulate(args: argparse.Namespace) -> int:
    """Run the scenario the options name; return the exit code."""
    overrides = {}
    for flag in ("boom_control", "boom_ground_contact"):
        if getattr(args, flag) is not None:
            setattr(args, flag, getattr(args, flag) == "on")
    for name, key in (
        ("suspension", "suspension"),
        ("terrain", "terrain"),
        ("duration", "duration_s"),
        ("speed", "speed_m_s"),
        ("boom_control", "boom_control"),
        ("boom_ground_contact", "boom_ground_contact"),
        ("boom_target", "boom_target_height_m"),
        ("time_step", "plant.time_step"),
        ("log_period", "log_period_s"),
        ("contact_model", "plant.contact_model"),
        ("tire", "tire.model"),
        ("tire", "optimization.tire.model"),
    ):
        value = getattr(args, name)
        if value is not None:
            overrides[key] = value
    out = writable_folder(args.out)
    scenario = load_scenario(args.scenario, overrides)
    # one command per output folder: a second simulate (or a study) into
    # it while this one runs is refused at start, never interleaved
    try:
        with interrupt_guard(INTERRUPTED):
            with locked_output_folder(out, "simulate"):
                return _simulate_into(out, scenario, args.replay)
    except KeyboardInterrupt:
        print(INTERRUPTED, file=sys.stderr)
        return interrupted_exit_code()


def _simulate_into(out: Path, scenario, replay: bool) -> int:
    """Run ``scenario`` and replace the run in ``out`` (locked) whole."""
    # the simulation's modules are imported by the command that runs one
    # (cli/main.py builds every command's parser first)
    from sprayer_drake.analysis.metrics import compute_metrics
    from sprayer_drake.results.outputs import write_run_outputs
    from sprayer_drake.sim.replay import replay_meshcat
    from sprayer_drake.sim.simulate import simulate

    meshcat = None
    if replay:
        meshcat = replay_meshcat(scenario)
    frames = {}
    try:
        log = simulate(scenario, meshcat=meshcat, frames=frames)
    except SimulationFailed as exc:
        print(f"sprayer-drake: {exc}; nothing written", file=sys.stderr)
        return EXIT_FAILED
    metrics = compute_metrics(log, scenario.metrics_start_s)
    # the new run's files replace the earlier run's whole (a disk that
    # fills up midway leaves the earlier run as it was); then whatever
    # else the earlier run left goes
    written = {*RUN_FILES, *(f"{stem}.parquet" for stem in frames)}
    page = None if meshcat is None else meshcat.StaticHtml().encode()
    with deferred_interrupts():  # the new run in place whole, or not at all
        write_run_outputs(out, log, metrics, dict(log.attrs), frames)
        if page is not None:
            atomic_write_bytes(out / REPLAY_FILE, page)
            written.add(REPLAY_FILE)
        clear_run(out, keep=frozenset(written))
    print(_summary(log, metrics, out))
    for caveat in log.attrs["numerics_caveats"]:
        print(f"sprayer-drake: note: {caveat}", file=sys.stderr)
    return EXIT_OK
