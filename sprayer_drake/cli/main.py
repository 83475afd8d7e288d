"""Command line: ``sprayer-drake simulate | terrain show|analyse|export |
report``: the parser, and :func:`main`, the console script.

Exit codes (:mod:`.exit_codes`): 0 success, 1 the simulation failed
(diverged or the solver gave up; nothing is written), 2 bad input (one
line on stderr, nothing written).
"""

import argparse
import errno
import importlib
import os
import platform
import sys
import warnings

from sprayer_drake.cli.calibrate import add_calibrate_command
from sprayer_drake.cli.exit_codes import (
    EXIT_BROKEN_PIPE,
    EXIT_FAILED,
    EXIT_INPUT,
    EXIT_INTERRUPTED,
    EXIT_TERMINATED,
)
from sprayer_drake.cli.simulate import run_simulate
from sprayer_drake.cli.study import add_study_commands, positive_int
from sprayer_drake.cli.terrain import add_terrain_commands
from sprayer_drake.cli.validate import add_validate_command
from sprayer_drake.core.errors import InputError, did_you_mean
from sprayer_drake.machine.tires import TIRE_TEMPLATES
from sprayer_drake.results.provenance import package_version
from sprayer_drake.scenario.migrate import ScenarioMigration

COMMAND_IMPORTS: dict[str, tuple[str, ...]] = {
    "simulate": (
        "sprayer_drake.sim.simulate",
        "sprayer_drake.analysis.metrics",
        "sprayer_drake.results.outputs",
        "sprayer_drake.sim.replay",
    ),
    "study": (
        "sprayer_drake.study.runner",
        "sprayer_drake.study.spec",
        "sprayer_drake.results.cache",
    ),
    "report": ("sprayer_drake.study.report",),
    "calibrate": (
        "sprayer_drake.calibration.runner",
        "sprayer_drake.calibration.spec",
        "sprayer_drake.results.cache",
    ),
    "validate": ("sprayer_drake.study.validation",),
    "terrain": (
        "sprayer_drake.core.figure",
        "sprayer_drake.terrain.plot",
        "sprayer_drake.terrain.roughness",
    ),
}
"""The modules each command imports when it runs. They are imported in
the command's function, not at the top of its module, so that building
the parser (every command's) does not import every command's libraries:
``simulate`` would otherwise start with Optuna, SQLAlchemy, Dask and
matplotlib (3.5 s of imports, now 1.7). The console script imports the
named command's modules with the others (:func:`import_command`), while a
Ctrl-C is still one line and exit 130 (``cli/launch.py``)."""


def import_command(argv: list[str]) -> None:
    """Import the modules the command in ``argv`` (the console script's
    arguments) will import when it runs: :data:`COMMAND_IMPORTS`."""
    command = next((a for a in argv if not a.startswith("-")), None)
    for name in COMMAND_IMPORTS.get(command or "", ()):
        importlib.import_module(name)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2), no usage dump; a misspelt
    option or command gets the nearest known one suggested."""

    def error(self, message):
        hint = ""
        words = message.split()
        if message.startswith("unrecognized arguments:"):
            options = _options(self)
            for word in words[2:]:
                if word.startswith("-"):
                    hint = did_you_mean(word.split("=")[0], options)
                    break
        elif "invalid choice:" in message:
            choices = [
                c for a in self._actions if a.choices for c in a.choices
            ]
            given = message.split("invalid choice:")[1].split("(")[0]
            hint = did_you_mean(given.strip(" '"), choices)
        raise InputError(
            message + hint + f" (see {self.prog} --help)",
            source="command line",
        )


def _options(parser: argparse.ArgumentParser) -> list[str]:
    """Every option string of ``parser`` and of its sub-commands."""
    out = []
    for action in parser._actions:
        out += action.option_strings
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                out += _options(sub)
    return out


def _version() -> str:
    """``sprayer-drake X (Drake Y, Python Z)``."""
    return (
        f"sprayer-drake {package_version('sprayer_drake')} (Drake "
        f"{package_version('drake')}, Python {platform.python_version()})"
    )


def make_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="sprayer-drake",
        description="Self-propelled sprayer suspension and boom studies on "
        "Drake (after Adams, Darr & Shah, J. ASABE 2023).",
    )
    parser.add_argument(
        "--version",
        action="version",
        version=_version(),
        help="print the version of sprayer-drake and of Drake, then exit",
    )
    sub = parser.add_subparsers(
        dest="command", required=True, parser_class=_Parser
    )

    sim = sub.add_parser(
        "simulate",
        help="run one scenario, write log.parquet + metrics.json",
        description="Run one scenario and write OUT/log.parquet (the RunLog, "
        "one row per sample), OUT/metrics.json (named scalars, "
        "deterministic) and OUT/run.json (wall time, versions, "
        "the full scenario). Options override the scenario file.",
    )
    sim.add_argument(
        "--scenario",
        metavar="FILE",
        help="scenario YAML (fields of sprayer_drake.Scenario); "
        "default: the built-in defaults",
    )
    sim.add_argument(
        "--suspension",
        metavar="NAME",
        help="baseline (air springs, hard stops), optimized "
        "(the paper's optimization subsystem) or "
        "trajopt_replay (the cylinder forces of the "
        "trajectory optimisation, replayed) or active "
        "(hydraulic cylinders under a controller, "
        "active.control.controller) (default: baseline)",
    )
    sim.add_argument(
        "--terrain",
        metavar="SPEC",
        help="terrain: flat, single_ramp, aggressive, "
        "iso8608:<A-H>[:seed=N], or a terrain .yaml / "
        "heightmap .csv file (default: flat)",
    )
    sim.add_argument(
        "--duration",
        type=float,
        metavar="SECONDS",
        help="simulated time in s (default: 5)",
    )
    sim.add_argument(
        "--speed",
        type=float,
        metavar="M_S",
        help="set travel speed in m/s, reached after the 5 s "
        "stationary start (default: 4.47)",
    )
    sim.add_argument(
        "--boom-control",
        choices=("on", "off"),
        help="boom height control (default: on)",
    )
    sim.add_argument(
        "--boom-ground-contact",
        choices=("on", "off"),
        help="the booms touch the ground (a force law at "
        "points along them; off: they pass through it, "
        "as in the paper's model) (default: on)",
    )
    sim.add_argument(
        "--boom-target",
        type=float,
        metavar="M",
        help="boom height control target in m (default: 1.27)",
    )
    sim.add_argument(
        "--time-step",
        type=float,
        metavar="SECONDS",
        help="plant time step in s (default: 0.002)",
    )
    sim.add_argument(
        "--log-period",
        type=float,
        metavar="SECONDS",
        help="RunLog sample period in s, a multiple of the time "
        "step (default: 0.002)",
    )
    sim.add_argument(
        "--contact-model",
        choices=("hydroelastic", "point"),
        help="tire-terrain contact model (default: hydroelastic)",
    )
    sim.add_argument(
        "--tire",
        choices=tuple(TIRE_TEMPLATES),
        help="tire model of every tire, the machine's and the "
        "optimization legs': hydroelastic (Drake's contact, the "
        "reference) or radial_spring (the fast ride tire, about 7 "
        "times faster; docs/performance.md) (default: hydroelastic)",
    )
    sim.add_argument(
        "--replay",
        action="store_true",
        help="also write DIR/replay.html: a self-contained 3-D "
        "replay (Meshcat, works offline, no server)",
    )
    sim.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="output folder (created if missing)",
    )
    sim.set_defaults(func=run_simulate)

    add_terrain_commands(sub, _Parser)
    add_study_commands(sub, _Parser)
    add_validate_command(sub)
    add_calibrate_command(sub, positive_int)
    return parser


def main(argv=None) -> int:
    try:
        args = make_parser().parse_args(argv)
        code = args.func(args)
        sys.stdout.flush()  # a reader gone early shows here, not at exit
        return code
    except InputError as exc:
        print(f"sprayer-drake: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except BrokenPipeError:
        # the reader has gone (`| head`): nothing more to say, and the
        # interpreter's last flush of stdout must not raise again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except OSError as exc:
        if exc.errno not in (errno.ENOSPC, errno.EDQUOT):
            raise
        where = f" writing {exc.filename}" if exc.filename else ""
        print(
            f"sprayer-drake: error: no space left on the device{where}: "
            "free some, or choose another --out (files are written whole "
            "or not at all: the previous results are intact)",
            file=sys.stderr,
        )
        return EXIT_FAILED


def _show_migrations_as_notes() -> None:
    """A key of an earlier release's scenario, moved on load
    (:class:`~sprayer_drake.scenario.migrate.ScenarioMigration`), is one
    ``note:`` line on stderr, once per key and file."""
    shown = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, ScenarioMigration):
            print(f"note: {message}", file=sys.stderr)
        else:
            shown(message, category, filename, lineno, file, line)

    warnings.showwarning = show
    warnings.simplefilter("default", ScenarioMigration)


def entry() -> None:
    """The process entry point (the ``sprayer-drake`` script and ``python
    -m sprayer_drake.cli``): :func:`main`'s exit code. An interrupted
    study's process leaves at once (``os._exit``) once its message is out:
    its worker pool has been shut down and its workers terminated, and
    Python's exit hook would otherwise join the pool's management thread,
    which can wait forever for a worker that was terminated mid-message."""
    _show_migrations_as_notes()
    code = main()
    if code in (EXIT_INTERRUPTED, EXIT_TERMINATED):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)
