"""``sprayer-drake calibrate``: identify parameters against targets."""

import argparse
import sys

from sprayer_drake.cli.exit_codes import EXIT_OK
from sprayer_drake.cli.interrupt import interrupt_guard, interrupted_exit_code
from sprayer_drake.cli.study import (
    add_cache_options,
    add_cluster_options,
    cache_option,
    cluster_option,
)
from sprayer_drake.core.files import writable_folder
from sprayer_drake.core.paths import shipped_calibrations


def run_calibrate(args: argparse.Namespace) -> int:
    """Run the calibration the options name; return the exit code."""
    # Optuna, SQLAlchemy, scipy.stats: imported by the command that uses
    # them, not by every command's parser (2 s of each process's start)
    from sprayer_drake.calibration.runner import run_calibration
    from sprayer_drake.calibration.spec import load_calibration

    calibration = load_calibration(args.calibration)  # InputError -> 2
    out = writable_folder(args.out)
    scheduler = cluster_option(args)
    cache = cache_option(args)
    interrupted = (
        f"sprayer-drake: interrupted; finished evaluations are "
        f"kept in {out} (continue with --resume)"
    )
    try:
        with interrupt_guard(interrupted):
            result = run_calibration(
                calibration,
                out,
                workers=args.workers,
                executor=args.executor,
                scheduler=scheduler,
                resume=args.resume,
                progress=False if args.no_progress else "lines",
                cache=cache,
            )
    except KeyboardInterrupt:
        print(interrupted, file=sys.stderr)
        return interrupted_exit_code()
    best = result.best
    print(
        f"calibration {calibration.name}: {len(result.evaluations)} "
        f"evaluations ({result.simulated} simulated, {result.reused} "
        f"reused from cache, {result.failed} failed) in "
        f"{result.elapsed_s:.0f} "
        f"s; best {best.label}, objective {best.objective:.4g} -> "
        f"{out / 'best_scenario.yaml'}, {out / 'report.html'}"
    )
    return EXIT_OK


def add_calibrate_command(subparsers, positive_int) -> None:
    """Add ``calibrate`` to an argparse ``subparsers`` action."""
    parser = subparsers.add_parser(
        "calibrate",
        help="identify scenario or terrain parameters",
        description="Identify the parameters a calibration file names "
        "(scenario or terrain fields, within bounds) against "
        "its target metrics and measured time series, with "
        "Optuna (trials stored in DIR/optuna.db); every "
        "evaluation is a study run. Writes DIR/history.csv, "
        "DIR/best_scenario.yaml (and best_terrain.yaml), "
        "DIR/calibration.json and DIR/report.{html,md}.",
    )
    parser.add_argument(
        "calibration",
        metavar="CALIBRATION.yaml",
        help="the calibration file, or a shipped "
        "calibration's name (" + ", ".join(shipped_calibrations()) + ")",
    )
    parser.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="output folder (created if missing)",
    )
    parser.add_argument(
        "--workers",
        type=positive_int,
        metavar="N",
        help="parallel worker processes (default: one per core)",
    )
    parser.add_argument(
        "--executor",
        choices=("local", "dask"),
        help="local worker processes (default) or a Dask LocalCluster",
    )
    add_cluster_options(parser)
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue a calibration in DIR: finished "
        "evaluations are kept, not redone",
    )
    parser.add_argument(
        "--no-progress", action="store_true", help="no progress lines"
    )
    add_cache_options(parser)
    parser.set_defaults(func=run_calibrate)
