"""The command's exit codes."""

EXIT_OK = 0
"""Everything asked for was done."""
EXIT_FAILED = 1
"""A simulation failed (diverged, or the solver gave up), or a study run
did; what failed wrote nothing but its ``failed.json``."""
EXIT_INPUT = 2
"""Bad input: one line on stderr names the file and field; nothing is
written."""
EXIT_INTERRUPTED = 130
"""Ctrl-C: finished runs are kept (continue with ``--resume``)."""
EXIT_TERMINATED = 143
"""SIGTERM (``kill``, a batch scheduler): handled as Ctrl-C is."""
EXIT_BROKEN_PIPE = 141
"""The reader of standard output closed it early (``... | head``): the
command stops quietly, as a Unix tool ended by SIGPIPE does (128 + 13)."""
