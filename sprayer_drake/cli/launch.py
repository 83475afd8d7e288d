"""The console script's first step: import the command line and what
its command imports when it runs (Drake, numpy, pandas: seconds;
:data:`~sprayer_drake.cli.main.COMMAND_IMPORTS`), then run it. A Ctrl-C
while the modules import is one line and exit code 130, not Python's
traceback; nothing has run.

While the modules import, SIGINT does not raise KeyboardInterrupt: it
prints the line and leaves at once (``os._exit``). Raising would not be
enough, measured here (24 Ctrl-Cs between 0.4 and 1.55 s, 3 missed):

- a compiled module's initialisation (matplotlib's ``ft2font``, Drake's
  bindings) turns the KeyboardInterrupt into ``ImportError:
  initialization failed``, so no ``except KeyboardInterrupt`` sees it;
- once, a caught interrupt followed by ``sys.exit(130)`` still ended
  the process by SIGINT (return code -2). Our reading, not traced: the
  interrupt landed in code a compiled module runs through
  ``PyRun_String``, which sets CPython's "unhandled KeyboardInterrupt"
  flag, and that flag makes the interpreter re-raise SIGINT at exit.

Nothing is open or half-written while the modules import, so leaving
without Python's shutdown loses nothing.
"""

import os
import signal
import sys

from sprayer_drake.cli.exit_codes import EXIT_INTERRUPTED


def _leave_while_starting(signum, frame) -> None:
    """SIGINT handler for the import phase: one line, exit 130."""
    sys.stderr.write(
        "sprayer-drake: interrupted while starting; nothing was run\n"
    )
    sys.stderr.flush()
    os._exit(EXIT_INTERRUPTED)


def entry() -> None:
    """``sprayer-drake`` and ``python -m sprayer_drake.cli``."""
    previous = signal.getsignal(signal.SIGINT)
    if previous is not signal.SIG_IGN:
        # started with Ctrl-C ignored (nohup, a background job of a
        # non-interactive shell): it stays ignored, as Python leaves it
        signal.signal(signal.SIGINT, _leave_while_starting)
    from sprayer_drake.cli.main import entry as run
    from sprayer_drake.cli.main import import_command

    # and what the command imports when it runs (COMMAND_IMPORTS)
    import_command(sys.argv[1:])
    signal.signal(signal.SIGINT, previous)
    run()
