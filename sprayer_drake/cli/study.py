"""Command line for studies: ``sprayer-drake study`` and ``report``.

``sprayer_drake.cli.main.make_parser`` calls :func:`add_study_commands`.

Exit codes (as for ``simulate``): 0 every run done; 1 at least one run
failed (the others are saved, the report lists the failures); 2 bad input
(one line on stderr naming the file and field; nothing written).
"""

import argparse
import sys

from sprayer_drake.cli.exit_codes import EXIT_OK
from sprayer_drake.cli.interrupt import interrupt_guard, interrupted_exit_code
from sprayer_drake.core.errors import InputError, brief
from sprayer_drake.core.files import writable_folder
from sprayer_drake.core.paths import shipped_studies
from sprayer_drake.study.cluster import (
    TLS_OPTIONS,
    SchedulerAddress,
    scheduler_address,
    unauthenticated_warning,
)


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a whole number, got {brief(text)}"
        ) from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def _cmd_study(args) -> int:
    # the study machinery (pandas, matplotlib, Dask on demand) is imported
    # by the command that runs one, not by every command's parser
    from sprayer_drake.study.runner import run_study
    from sprayer_drake.study.spec import load_study

    study = load_study(args.study)  # validates; InputError -> 2
    scheduler = cluster_option(args)
    if args.replay:
        study.replay = True
    out = writable_folder(args.out)
    if args.resume and args.overwrite:
        raise InputError(
            "--resume keeps finished runs, --overwrite runs "
            "them again: choose one",
            source="command line",
            field="--overwrite",
        )
    cache = cache_option(args)
    interrupted = (
        f"sprayer-drake: interrupted; finished runs are kept in "
        f"{out}/runs (continue with --resume)"
    )
    try:
        progress = (
            False
            if args.no_progress
            else (True if sys.stderr.isatty() else "lines")
        )
        with interrupt_guard(interrupted):
            result = run_study(
                study,
                out,
                workers=args.workers,
                resume=args.resume,
                progress=progress,
                executor=args.executor,
                scheduler=scheduler,
                overwrite=args.overwrite,
                max_run_wall_s=args.max_run_wall,
                cache=cache,
            )
    except KeyboardInterrupt:
        print(interrupted, file=sys.stderr)
        return interrupted_exit_code()
    for run_id in result.failed:
        print(
            f"sprayer-drake: run '{run_id}' failed: "
            f"{result.outcomes[run_id].error} (see {out}/runs/{run_id}/"
            "failed.json)",
            file=sys.stderr,
        )
    for outcome in result.outcomes.values():
        if outcome.note:
            print(
                f"sprayer-drake: run '{outcome.id}': {outcome.note}",
                file=sys.stderr,
            )
    print(
        f"study {study.name}: {len(result.outcomes)} runs "
        f"({result.count('done')} simulated, {result.count('cached')} "
        f"reused from cache, {result.count('resumed')} "
        f"kept from before, {len(result.failed)} failed) in "
        f"{result.elapsed_s:.1f} s"
        f" -> {out / 'metrics.csv'}, {out / 'report.html'}"
    )
    return result.exit_code


def cache_option(args):
    """The run cache ``--no-cache`` / ``--cache-dir`` ask for (InputError
    for both, or for a folder that cannot be written)."""
    from sprayer_drake.results.cache import open_cache

    if args.no_cache and args.cache_dir is not None:
        raise InputError(
            "--no-cache turns the run cache off, --cache-dir "
            "names one: choose one",
            source="command line",
            field="--cache-dir",
        )
    if args.no_cache:
        return None
    if args.cache_dir is not None:
        return open_cache(
            args.cache_dir, source="command line", field="--cache-dir"
        )
    return open_cache(True)


def add_cache_options(parser) -> None:
    """``--no-cache`` and ``--cache-dir`` (``study`` and ``calibrate``)."""
    parser.add_argument(
        "--no-cache",
        action="store_true",
        help="simulate every run, neither reusing nor "
        "storing runs in the run cache",
    )
    parser.add_argument(
        "--cache-dir",
        metavar="DIR",
        help="the run cache folder (default: "
        "$SPRAYER_DRAKE_RUN_CACHE, else "
        "$SPRAYER_DRAKE_CACHE/runs, "
        "~/.cache/sprayer_drake/runs): a run finished "
        "before for the same resolved scenario and "
        "code is copied from it, not simulated",
    )


def add_cluster_options(parser) -> None:
    """``--scheduler`` and its TLS certificates (``study`` and
    ``calibrate``)."""
    parser.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="run on an existing Dask cluster (implies "
        "--executor dask); its workers must see --out "
        "at the same path. tls://HOST:PORT encrypts and "
        "authenticates with the certificates below or "
        "those of Dask's configuration (distributed.comm.tls)",
    )
    for flag, what in (
        (
            "--tls-ca-file",
            "the certificate authority (PEM) that signed "
            "the cluster's certificates",
        ),
        ("--tls-cert", "this client's certificate (PEM)"),
        ("--tls-key", "this client's private key (PEM)"),
    ):
        parser.add_argument(
            flag, metavar="FILE", help=what + ", for a tls:// scheduler"
        )


def cluster_option(args: argparse.Namespace) -> SchedulerAddress | None:
    """The checked ``--scheduler`` (None without one), its certificates
    with it; sets ``args.executor`` (dask with a scheduler, else local by
    default) and warns in one line of a plain address off this machine."""
    tls = (args.tls_ca_file, args.tls_cert, args.tls_key)
    if args.scheduler is None:
        for flag, value in zip(TLS_OPTIONS.values(), tls):
            if value is not None:
                raise InputError(
                    "only with --scheduler tls://HOST:PORT",
                    source="command line",
                    field=flag,
                )
        args.executor = args.executor or "local"
        return None
    if args.executor not in (None, "dask"):
        raise InputError(
            "needs --executor dask (or no --executor)",
            source="command line",
            field="--scheduler",
        )
    scheduler = scheduler_address(args.scheduler, *tls)
    warning = unauthenticated_warning(scheduler.address)
    if warning is not None:
        print(warning, file=sys.stderr)
    args.executor = "dask"
    return scheduler


def _cmd_report(args) -> int:
    from sprayer_drake.study.report import write_report

    paths = write_report(args.dir)
    n = len(list(paths["figures"].glob("*.png")))
    print(
        f"report: {paths['html']}, {paths['markdown']} ({n} figures in "
        f"{paths['figures']})"
    )
    return EXIT_OK


def add_study_commands(subparsers, parser_class=None) -> None:
    """Add ``study`` and ``report`` to an argparse ``subparsers`` action.

    ``parser_class`` is the parser class of the caller's sub-commands (its
    ``error`` raises InputError); the sub-parsers are made with it."""
    if (
        parser_class is not None
        and subparsers._parser_class is not parser_class
    ):
        # add_parser() builds the subparsers' own class: make it the
        # caller's (one-line errors, exit 2).
        subparsers._parser_class = parser_class
    study = subparsers.add_parser(
        "study",
        help="run a study (many scenarios) and write its report",
        description="Run every run of a study YAML in parallel worker "
        "processes and write DIR/runs/<id>/{log.parquet,"
        "metrics.json,run.json} (or failed.json), "
        "DIR/metrics.csv (one row per run), DIR/study.json and "
        "the report DIR/report.{html,md} with DIR/figures. "
        "Exit code 1 if any run failed, 2 for bad input.",
    )
    study.add_argument(
        "study",
        metavar="STUDY",
        help="study definition: a YAML file, or the name of "
        "a study shipped with the package ("
        + ", ".join(shipped_studies())
        + ")",
    )
    study.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="output folder (created if missing)",
    )
    study.add_argument(
        "--workers",
        type=positive_int,
        metavar="N",
        help="parallel worker processes (default: one per core)",
    )
    study.add_argument(
        "--executor",
        choices=("local", "dask"),
        help="where the runs go: local worker processes "
        "(default) or a Dask distributed LocalCluster "
        "of --workers one-thread worker processes",
    )
    add_cluster_options(study)
    study.add_argument(
        "--resume",
        action="store_true",
        help="keep runs already finished in DIR (same "
        "scenario) and run only the others",
    )
    study.add_argument(
        "--overwrite",
        action="store_true",
        help="run again the runs already finished in DIR, "
        "from the run cache where it holds them "
        "(without it, or --resume, a DIR holding "
        "finished runs is refused)",
    )
    study.add_argument(
        "--max-run-wall",
        type=float,
        metavar="S",
        help="stop a run after S s of wall time and record "
        "it as failed (default: the study's "
        "max_run_wall_s, else none)",
    )
    study.add_argument(
        "--replay",
        action="store_true",
        help="write runs/<id>/replay.html, a self-contained "
        "3-D replay of each run, linked from the report "
        "(also `replay: true` in the study file)",
    )
    study.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bars (without a terminal, one "
        "line per finished run is printed instead)",
    )
    add_cache_options(study)
    study.set_defaults(func=_cmd_study)

    report = subparsers.add_parser(
        "report",
        help="rebuild a study's report from its saved runs",
        description="Rebuild DIR/report.html (self-contained), "
        "DIR/report.md and DIR/figures/*.png from the runs "
        "saved in DIR/runs (no simulation).",
    )
    report.add_argument(
        "dir", metavar="DIR", help="a study output folder (from 'study --out')"
    )
    report.set_defaults(func=_cmd_report)
