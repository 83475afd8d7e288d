"""Ctrl-C in a long command: Python's KeyboardInterrupt, with a watchdog.

:func:`interrupt_guard` makes SIGINT raise KeyboardInterrupt as Python's
own handler does, so the command unwinds, ends its workers and prints its
message. It also arms a timer first. If the unwinding has not ended the
process :data:`GRACE_S` later, the timer ends the study's local workers,
prints the same message and leaves with exit code 130. An interrupt can
land inside library code holding a lock (``concurrent.futures``,
``multiprocessing``) whose unwinding then waits forever; the fault test
saw that intermittently, as a study that never exited.
"""

import contextlib
import os
import signal
import sys
import threading

from sprayer_drake.cli.exit_codes import EXIT_INTERRUPTED
from sprayer_drake.study.backends import end_local_workers

GRACE_S = 15.0
"""How long the unwinding of an interrupt may take before the watchdog
ends the process [s]."""


@contextlib.contextmanager
def interrupt_guard(message: str):
    """Within the block, SIGINT raises KeyboardInterrupt and arms the
    watchdog, which prints ``message`` (one line, to stderr) if it has to
    end the process."""

    def force_exit():
        end_local_workers()
        print(message, file=sys.stderr, flush=True)
        os._exit(EXIT_INTERRUPTED)

    def handler(signum, frame):
        timer = threading.Timer(GRACE_S, force_exit)
        timer.daemon = True
        timer.start()
        raise KeyboardInterrupt

    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        # started with Ctrl-C ignored (a background job of a
        # non-interactive shell, nohup): Python leaves it ignored, so do we
        yield
        return
    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
