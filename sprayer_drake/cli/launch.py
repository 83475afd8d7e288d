"""The console script's first step: import the command line (Drake,
numpy, pandas: seconds), then run it. A Ctrl-C while the modules import
is one line and exit code 130, not Python's traceback; nothing has run."""

import sys

from sprayer_drake.cli.exit_codes import EXIT_INTERRUPTED


def entry() -> None:
    """``sprayer-drake`` and ``python -m sprayer_drake.cli``."""
    try:
        from sprayer_drake.cli.main import entry as run
    except KeyboardInterrupt:
        print(
            "sprayer-drake: interrupted while starting; nothing was run",
            file=sys.stderr,
        )
        sys.exit(EXIT_INTERRUPTED)
    run()
