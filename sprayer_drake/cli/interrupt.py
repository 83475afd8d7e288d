"""Ctrl-C in a long command: Python's KeyboardInterrupt, with a watchdog.

:func:`interrupt_guard` makes SIGINT raise KeyboardInterrupt as Python's
own handler does, so the command unwinds, ends its workers and prints its
message. It also arms a timer first. If the unwinding has not ended the
process :data:`GRACE_S` later, the timer ends the study's local workers,
prints the same message and leaves with exit code 130. An interrupt can
land inside library code holding a lock (``concurrent.futures``,
``multiprocessing``) whose unwinding then waits forever; the fault test
saw that intermittently, as a study that never exited.

SIGTERM (``kill PID``, a batch scheduler ending the job) is taken the same
way: a study's workers are ended, its finished runs kept, the lock
released, and the exit code is 143 (128 + 15) instead of 130. Before, the
process died at once and left its workers running, orphaned.
:func:`deferred_interrupts` holds both signals back while a run's files
are put in place, so an interrupt never leaves half of a new run beside
half of an old one.
"""

import contextlib
import os
import signal
import sys
import threading

from sprayer_drake.cli.exit_codes import EXIT_INTERRUPTED, EXIT_TERMINATED
from sprayer_drake.core import interrupts

GRACE_S = 15.0
"""How long the unwinding of an interrupt may take before the watchdog
ends the process [s]."""


SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""The signals an interrupt guard turns into KeyboardInterrupt."""


def interrupted_exit_code() -> int:
    """130 after a Ctrl-C (or none seen), 143 after a SIGTERM."""
    if interrupts.last() == signal.SIGTERM:
        return EXIT_TERMINATED
    return EXIT_INTERRUPTED


@contextlib.contextmanager
def interrupt_guard(message: str):
    """Within the block, SIGINT and SIGTERM raise KeyboardInterrupt and arm
    the watchdog, which prints ``message`` (one line, to stderr) if it has
    to end the process. Any other exception that leaves the block after a
    signal was taken is raised as KeyboardInterrupt (from it): a library
    that caught the interrupt mid-call and raised its own error
    (:mod:`sprayer_drake.core.interrupts`)."""

    def force_exit():
        # local workers exist only once the backends are imported (an
        # import here, in a timer thread while the main one may hold the
        # import lock, could hang)
        backends = sys.modules.get("sprayer_drake.study.backends")
        if backends is not None:
            backends.end_local_workers()
        print(message, file=sys.stderr, flush=True)
        os._exit(interrupted_exit_code())

    def handler(signum, frame):
        interrupts.take(signum)
        timer = threading.Timer(GRACE_S, force_exit)
        timer.daemon = True
        timer.start()
        raise KeyboardInterrupt

    previous = {}
    for signum in SIGNALS:
        # a signal ignored at start (SIGINT in a background job of a
        # non-interactive shell, under nohup) stays ignored, as Python
        # leaves it
        if signal.getsignal(signum) is not signal.SIG_IGN:
            previous[signum] = signal.signal(signum, handler)
    start = interrupts.mark()
    try:
        yield
    except KeyboardInterrupt:
        raise
    except Exception as exc:
        if interrupts.taken_since(start):
            raise KeyboardInterrupt from exc
        raise
    finally:
        for signum, before in previous.items():
            signal.signal(signum, before)


@contextlib.contextmanager
def deferred_interrupts():
    """Hold SIGINT and SIGTERM back for the block (a few file renames): one
    that arrives meanwhile is delivered when the block ends."""
    blocked = signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
