"""``sprayer-drake validate``: a run against a measured time series."""

import argparse
from pathlib import Path

from sprayer_drake.analysis.validation import DEFAULT_MAX_LAG_S
from sprayer_drake.cli.exit_codes import EXIT_OK
from sprayer_drake.core.errors import InputError
from sprayer_drake.core.files import writable_folder


def run_validate(args: argparse.Namespace) -> int:
    """Validate the run the options name; return the exit code."""
    from sprayer_drake.study.validation import (
        aligned_channels,
        load_run_log,
        parse_channels,
        read_reference,
        validate,
        write_validation,
    )

    out = writable_folder(args.out)
    if not args.max_lag > 0:
        raise InputError(
            f"must be > 0 s, got {args.max_lag}",
            source="command line",
            field="--max-lag",
        )
    channels = parse_channels(args.channels)
    log, log_source = load_run_log(args.run)
    reference = read_reference(args.reference)
    data = aligned_channels(
        log, reference, channels, log_source, str(args.reference)
    )
    results = validate(data, args.max_lag)
    path = write_validation(
        out,
        data,
        results,
        f"Validation of {Path(args.run).name} against "
        f"{Path(args.reference).name}",
    )
    passed = sum(r.passes_adams_darr for r in results)
    print(
        f"validation: {passed} of {len(results)} channels pass Adams & "
        f"Darr -> {path}"
    )
    return EXIT_OK


def add_validate_command(subparsers) -> None:
    """Add ``validate`` to an argparse ``subparsers`` action."""
    parser = subparsers.add_parser(
        "validate",
        help="compare a run with a measured time series",
        description="Compare a run's RunLog channels with a reference "
        "(measured) time series: Pearson r, two-sample t- and "
        "F-tests, SD(|error|)/SD(reference) (Adams & Darr 2022), "
        "Sprague-Geers and Russell errors, the aligning lag. "
        "Writes DIR/validation.csv (one row per channel, in the "
        "order given), DIR/validation.{md,html} and "
        "DIR/figures/overlay_*.png.",
    )
    parser.add_argument(
        "--run",
        required=True,
        metavar="RUN_DIR",
        help="a finished run folder (simulate --out, or a study's runs/<id>)",
    )
    parser.add_argument(
        "--reference",
        required=True,
        metavar="FILE",
        help="CSV or Parquet with a time_s column [s]",
    )
    parser.add_argument(
        "--channels",
        required=True,
        nargs="+",
        metavar="COL[=REFCOL]",
        help="RunLog columns, each compared with the "
        "reference column of the same name or REFCOL",
    )
    parser.add_argument(
        "--max-lag",
        type=float,
        default=DEFAULT_MAX_LAG_S,
        metavar="S",
        help="largest lag searched for the "
        f"alignment report in s (default: "
        f"{DEFAULT_MAX_LAG_S:g})",
    )
    parser.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="output folder (created if missing)",
    )
    parser.set_defaults(func=run_validate)
