"""Wall time inside chosen Python methods (the Python LeafSystems'
callbacks), measured by a profile hook on their code objects: nothing in
the package is replaced or wrapped.

``sys.setprofile`` sees every Python call; the hook only acts on the
chosen methods' code, so a method's figure is its exclusive time (a
chosen method called from inside another one, e.g. the sensors pulling
the boom geometry, counts for the inner one) plus the hook's own cost
inside it, which is small against a callback's numpy work but not zero:
read the figures as upper bounds.
"""

import sys
import time
from collections import defaultdict


class CallbackTimer:
    """Exclusive wall time [s] and calls per name, for ``targets``: name
    -> [(class, method name), ...]."""

    def __init__(self, targets: dict[str, list[tuple[type, str]]]):
        self.name_of = {}
        for name, methods in targets.items():
            for cls, attribute in methods:
                function = getattr(cls, attribute, None)
                code = getattr(function, "__code__", None)
                if code is not None:
                    self.name_of[code] = name
        self.total: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)
        self._stack: list[list] = []  # [frame, name, t0, nested]

    def reset(self) -> None:
        self.total.clear()
        self.calls.clear()

    def _hook(self, frame, event, arg):
        if event == "call":
            name = self.name_of.get(frame.f_code)
            if name is not None:
                self._stack.append([frame, name, time.perf_counter(), 0.0])
        elif event == "return" and self._stack:
            top = self._stack[-1]
            if top[0] is frame:
                self._stack.pop()
                dt = time.perf_counter() - top[2]
                self.total[top[1]] += dt - top[3]
                self.calls[top[1]] += 1
                if self._stack:
                    self._stack[-1][3] += dt

    def enable(self) -> None:
        """Start timing (until :meth:`disable`)."""
        self._stack.clear()
        sys.setprofile(self._hook)

    def disable(self) -> None:
        sys.setprofile(None)

    def __enter__(self):
        self.enable()
        return self

    def __exit__(self, *exc):
        self.disable()
        return False
