"""Errors a user can act on.

:class:`InputError` carries a one-line message naming where the bad input is
(file, field) and what is wrong; the CLI prints it and exits with code 2.
:class:`SimulationFailed` says that a run diverged or raised: such a run is
reported as failed, never as a result.
"""


def _one_line(text: str) -> str:
    """``text`` with its line breaks shown, not made (a user's key or value
    may hold them; the message stays one line)."""
    return str(text).replace("\r", "\\r").replace("\n", "\\n")


class InputError(ValueError):
    """Bad user input: a scenario field, a file, a command-line value. Its
    message is one line: ``source: field: what is wrong``."""

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        field: str | None = None,
    ):
        where = ": ".join(_one_line(p) for p in (source, field) if p)
        self.source = source
        self.field = field
        self.detail = message
        message = _one_line(message)
        super().__init__(f"{where}: {message}" if where else message)


BRIEF_CHARS = 60
"""Longest repr of a user's value an error message shows."""


def brief(value) -> str:
    """``repr(value)``, cut to :data:`BRIEF_CHARS` (a message stays one
    short line whatever the input holds)."""
    text = repr(value)
    return (
        text if len(text) <= BRIEF_CHARS else text[: BRIEF_CHARS - 3] + "..."
    )


def did_you_mean(name: str, known) -> str:
    """``" (did you mean 'x'?)"`` for the closest of ``known``, or ""."""
    import difflib

    close = difflib.get_close_matches(
        str(name), [str(k) for k in known], n=1, cutoff=0.6
    )
    return f" (did you mean '{close[0]}'?)" if close else ""


def type_name(value) -> str:
    """How an error message names the YAML type of ``value``."""
    return {
        dict: "a mapping",
        list: "a list",
        str: "a string",
        bool: "true/false",
        int: "a number",
        float: "a number",
        type(None): "nothing",
    }.get(type(value), type(value).__name__)


def as_number(value) -> float | None:
    """A YAML number, including 1e6-style strings (YAML 1.1 reads ``1e6``
    without a dot as a string); None if it is not one (booleans are not)."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return None
    return None


def require_mapping(data, known, fail, where: str, expected: str) -> None:
    """``fail(message, field)`` unless ``data`` is a mapping whose keys are
    all in ``known``; ``expected`` says what the mapping should hold (for
    the message when it is not one)."""
    if not isinstance(data, dict):
        fail(f"expected {expected}, got {type_name(data)}", where)
    for key in data:
        if key not in known:
            fail(
                f"unknown field{did_you_mean(key, known)} (known: "
                f"{', '.join(known)})",
                f"{where}.{key}" if where else str(key),
            )


def optional_string(data: dict, key: str, fail, field: str) -> str:
    """``data[key]`` as a string ("" when absent or empty), or
    ``fail(message, field)`` when it is not one."""
    value = data.get(key, "") or ""
    if not isinstance(value, str):
        fail(f"expected a string, got {type_name(value)}", field)
    return value


class SimulationFailed(RuntimeError):
    """A simulation diverged (non-finite state) or the solver gave up."""

    def __init__(self, message: str, *, time_s: float | None = None):
        self.time_s = time_s
        at = f" at t = {time_s:.3f} s" if time_s is not None else ""
        super().__init__(f"simulation failed{at}: {message}")
