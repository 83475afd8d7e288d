"""The interrupts a command has taken (SIGINT, SIGTERM), counted where
every layer can see them.

A signal's handler raises KeyboardInterrupt wherever the main thread is.
Inside a compiled library's argument conversion that exception can come
out as another: nanobind, converting a list to an array when SIGTERM
landed, raised ``TypeError: SetFromVector(): incompatible function
arguments`` (seen once in the fault tests). Code that turns errors into
results (the simulator loop's "failed run") asks :func:`taken_since`
first: an error raised after an interrupt was taken is the interrupt.
"""

_taken: list[int] = []
"""The signal numbers taken as interrupts, in order."""


def take(signum: int) -> None:
    """Record that the interrupt ``signum`` was taken."""
    _taken.append(signum)


def mark() -> int:
    """A mark to compare :func:`taken_since` with."""
    return len(_taken)


def taken_since(start: int) -> bool:
    """True if an interrupt was taken after ``mark()`` returned ``start``."""
    return len(_taken) > start


def last() -> int | None:
    """The signal number of the last interrupt taken (None: none)."""
    return _taken[-1] if _taken else None
