"""Table 3's "maximum vertical tire dynamic load" in each of its four
readings, each with its peak's tire, instant and event.

The paper's words allow four: "the maximum recorded vertical tire force
output between all four chassis suspension corner tires" (P:L90) counts
the four regular tires and their total force; Table 3's header,
"Maximum Vertical Tire Dynamic Load", may mean the force above the static
load. With the optimization subsystem a corner has a second tire, the
leg's, which carries the sprung mass's static load. So:

================  =========================  ============================
reading           tires                      force
================  =========================  ============================
regular_total     the four regular tires     total (the headline, P:L90)
regular_dynamic   the four regular tires     F - F_static
all_total         regular and optimization   total
all_dynamic       regular and optimization   F - F_static
================  =========================  ============================

On a run without optimization tires ``all_*`` equal ``regular_*``.
Metric names: ``max_tire_load_N``, ``max_tire_dynamic_load_N``,
``max_tire_load_all_N``, ``max_tire_dynamic_load_all_N``; each with
``_tire`` (``FL`` ... ``RR``, ``opt_FL`` ... for an optimization tire),
``_time_s`` and ``_event`` (:mod:`.peak_events`) after its stem.
"""

from dataclasses import dataclass

import pandas as pd

from sprayer_drake.analysis.peak_events import PeakEvent, attribute_peak
from sprayer_drake.core.naming import CORNERS

OPT_PREFIX = "opt_tire_fz"


@dataclass(frozen=True)
class LoadReading:
    """One reading of the maximum tire load."""

    name: str
    metric: str
    """Its metric [N]; ``metric`` less ``_N`` is the stem of the peak's
    ``_tire``, ``_time_s`` and ``_event``."""
    all_tires: bool
    dynamic: bool
    words: str
    """What it counts, for a report."""

    @property
    def stem(self) -> str:
        return self.metric.removesuffix("_N")


LOAD_READINGS = (
    LoadReading(
        "regular_total",
        "max_tire_load_N",
        False,
        False,
        "the four regular tires, total force (P:L90: 'all four chassis "
        "suspension corner tires')",
    ),
    LoadReading(
        "regular_dynamic",
        "max_tire_dynamic_load_N",
        False,
        True,
        "the four regular tires, force above the static load (Table 3's "
        "'dynamic load')",
    ),
    LoadReading(
        "all_total",
        "max_tire_load_all_N",
        True,
        False,
        "every tire, the optimization legs' too, total force",
    ),
    LoadReading(
        "all_dynamic",
        "max_tire_dynamic_load_all_N",
        True,
        True,
        "every tire, the optimization legs' too, force above the static load",
    ),
)


def _tire_sets(log: pd.DataFrame, window: pd.DataFrame):
    """(prefix, static loads, tire label prefix) of the regular tires and,
    where the run has them, the optimization tires."""
    static = log.attrs.get("static_tire_load_N")
    sets = [("tire_fz", static, "")]
    if all(f"{OPT_PREFIX}_{c}_N" in window.columns for c in CORNERS):
        opt_static = log.attrs.get("static_opt_tire_load_N") or log.attrs.get(
            "static_strut_load_N"
        )
        sets.append((OPT_PREFIX, opt_static, "opt_"))
    return sets


def load_reading_metrics(log: pd.DataFrame, window: pd.DataFrame) -> dict:
    """Every reading's peak (:data:`LOAD_READINGS`) in ``window`` (the
    metrics window of ``log``), as metrics; the dynamic readings need the
    log's static loads (``log.attrs``, as
    :func:`~sprayer_drake.sim.simulate.simulate` records them) and are
    left out of a log that does not say."""
    if window.empty:
        return {}
    cylinders = bool(log.attrs.get("struts_are_cylinders", False))
    sets = _tire_sets(log, window)
    out: dict = {}
    for reading in LOAD_READINGS:
        chosen = sets if reading.all_tires else sets[:1]
        if reading.dynamic and any(
            static is None or len(static) != len(CORNERS)
            for _, static, _ in chosen
        ):
            continue
        peaks: list[tuple[float, PeakEvent, str]] = []
        for prefix, static, label in chosen:
            static = static if static is not None else [0.0] * len(CORNERS)
            peak = attribute_peak(
                window,
                static,
                struts_are_cylinders=cylinders,
                prefix=prefix,
                dynamic=reading.dynamic,
            )
            size = peak.dynamic_load_N if reading.dynamic else peak.load_N
            peaks.append((size, peak, label))
        size, peak, label = max(peaks, key=lambda p: p[0])
        out[reading.metric] = size
        out[f"{reading.stem}_tire"] = label + peak.tire
        out[f"{reading.stem}_time_s"] = peak.time_s
        out[f"{reading.stem}_event"] = peak.event
    return out
