"""The paper's words on the aggressive field (Adams, Darr & Shah 2023,
section 4, on figures 12 to 16) checked against a baseline and an
optimized run's RunLogs: each statement held or missed, with the numbers.

A statement is a :class:`Statement`: what the paper says, the quantity
that measures it here, our value and whether it holds. The thresholds
are the words' plainest reading, each written beside its statement:

- "reaches a plateau twice at approximately 17 and 28 seconds" (FR
  extension stop): exactly two episodes, each within 1.5 s of 17 and 28 s;
- "less roll and pitch for the chassis mainframe" (optimized): RMS roll
  and pitch lower than the baseline's;
- "an increase in the rate of both responses, as indicated by the sharp
  high-frequency spikes in the rate data" (P:L72): the roll and the pitch
  rate high-passed above SPIKE_HIGHPASS_HZ, and the optimized run's
  SPIKE_PERCENTILE-th percentile of |high-passed rate| higher than the
  baseline's (the full-band largest |rate|, which a slow large swing can
  dominate, is kept beside it as context only);
- "less boom height variation" (optimized): right outer sensor's SD
  lower;
- "the extreme upward movement of the booms as these components traverse
  over the peaks of the terraces" (baseline): the right outer boom's
  largest excursion from the target within 3 s after each terrace crossing
  (17.5 s, 27.5 s) is upward;
- "at 15 s the optimized ... does not provide any benefit for the boom
  height": the RMS deviation from the target over 14.5–15.5 s within
  ±25 % of the baseline's;
- "at 18 s ... the optimized does reduce variability in the boom
  height": over 17.5–18.5 s lower than the baseline's;
- "the chassis mainframe [baseline] ... roll ... to the right (i.e.,
  positive roll) as it crossed over the terrace": the baseline's largest
  roll over 17–19 s positive, and larger than the optimized's;
- the optimization tire "can lose contact with the terrain" in "certain
  low-frequency, high-dynamic situations" (P:L45), on the ramp "barely
  lose contact" (P:L68): in the optimized run, lift-off (some optimization
  tire below ``metrics.LIFTOFF_LOAD_N``, as
  :func:`~sprayer_drake.analysis.metrics.opt_tire_metrics` counts it)
  takes under LIFTOFF_SHARE_MAX of the window and no episode lasts over
  LIFTOFF_EPISODE_MAX_S;
- ... and it does happen: at least one lift-off episode (none is "not
  seen", not a pass).

A statement that could not be measured (a log without the columns, too
short to filter) or whose event did not occur is "not seen": not held,
and reported apart from a miss.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from sprayer_drake.analysis.metrics import (
    LIFTOFF_LOAD_N,
    opt_tire_metrics,
    stop_episodes,
)
from sprayer_drake.core.naming import CORNERS

TERRACE_S = (17.5, 27.5)
"""Where the paper's machine crosses the terraces [s]."""
EPISODE_TIMES_S = (17.0, 28.0)
EPISODE_TOLERANCE_S = 1.5
NO_BENEFIT_BAND = 0.25
BOOM_SENSOR = "R_outer"

SPIKE_HIGHPASS_HZ = 2.0
"""Cut-off of the high-pass that leaves the rates' "sharp high-frequency
spikes" [Hz]: above the sprung corner's ride frequency (0.84 to 1.45 Hz
over the air-spring volumes, docs/parameters.md) and the slow
terrain-following swings (the terraces, seconds long at 5.36 m/s), which
are the swings that dominate a full-band peak; well below the wheel hop
(7.1 Hz, docs/parameters.md) and the contact transients that make
spikes."""
SPIKE_FILTER_ORDER = 4
"""Order of that Butterworth high-pass, run forward and backward
(``sosfiltfilt``: zero phase, so a spike stays where it was, and the
effective order is twice this): 48 dB/octave, so a 0.5 Hz swing is
down 96 dB while 5 Hz passes whole (-0.003 dB)."""
SPIKE_PERCENTILE = 99.9
"""Which |high-passed rate| counts as the spikes' height [%]: a near-peak,
so that "spikes" (sparse, brief events) are what is compared, not the
r.m.s. (which a steady high-frequency buzz raises as much as spikes, and
which a few sharp spikes on a quiet run barely move); the top 0.1 % of
samples set aside (30 ms of a 30 s window at the 2 ms log period), so
that one odd sample does not decide it while a few spikes still do. The
largest value and the r.m.s. are reported beside it."""
LIFTOFF_SHARE_MAX = 0.10
"""Most of the metrics window the optimization tires may spend off the
terrain for "certain ... situations" (P:L45) to read as occasional [-]:
a tenth of the run (issue 31's aim, docs/optimization.md)."""
LIFTOFF_EPISODE_MAX_S = 1.0
"""Longest a lift-off episode may last to read as "barely lose contact"
(P:L68) [s]: about one period of the sprung corner's ride (0.7 to
1.2 s), so one bounce that picks a tire up; longer is a sustained loss of
contact, 5 m of travel at 5.36 m/s (issue 31's aim too)."""


@dataclasses.dataclass
class Statement:
    """One of the paper's statements and what the runs say of it."""

    words: str
    measure: str
    ours: str
    held: bool
    numbers: dict[str, float] = dataclasses.field(default_factory=dict)
    """The values behind ``ours`` (context included), by name, units in
    the names."""
    seen: bool = True
    """False when the statement could not be measured or its event did
    not occur: not held, but not a miss either."""

    @property
    def verdict(self) -> str:
        """``held``, ``missed`` or ``not seen``."""
        if self.held:
            return "held"
        return "missed" if self.seen else "not seen"


def _between(log: pd.DataFrame, t0: float, t1: float) -> pd.DataFrame:
    return log[(log["time_s"] >= t0) & (log["time_s"] <= t1)]


def _rms_deviation(log, t0, t1, target_mm) -> float:
    h = _between(log, t0, t1)[f"boom_height_{BOOM_SENSOR}_mm"].to_numpy()
    return float(np.sqrt(np.mean((h - target_mm) ** 2)))


def _high_passed(log: pd.DataFrame, column: str) -> np.ndarray | None:
    """``log[column]`` high-passed above SPIKE_HIGHPASS_HZ (zero-phase
    Butterworth of SPIKE_FILTER_ORDER), or None if the log is too short
    or too coarsely sampled to filter."""
    from scipy.signal import butter, sosfiltfilt

    t = log["time_s"].to_numpy()
    x = log[column].to_numpy(dtype=float)
    if len(t) < 2:
        return None
    fs = 1.0 / float(np.median(np.diff(t)))
    if not SPIKE_HIGHPASS_HZ < 0.5 * fs:
        return None
    sos = butter(
        SPIKE_FILTER_ORDER,
        SPIKE_HIGHPASS_HZ,
        btype="highpass",
        fs=fs,
        output="sos",
    )
    try:
        return np.asarray(sosfiltfilt(sos, x))
    except ValueError:  # shorter than the filter's padding
        return None


def _spike_statement(
    baseline: pd.DataFrame,
    optimized: pd.DataFrame,
    angle: str,
    start_s: float,
) -> Statement:
    """The optimized run's high-frequency |rate| against the baseline's;
    each log filtered whole, then measured from ``start_s`` on (so the
    window's start makes no filter edge)."""
    column = f"chassis_{angle}_rate_deg_s"
    words = f"... but a higher {angle} rate, in sharp high-frequency spikes"
    measure = (
        f"{SPIKE_PERCENTILE:g}th percentile of the absolute {angle} rate "
        f"above {SPIKE_HIGHPASS_HZ:g} Hz (full band: largest), baseline / "
        "optimized [deg/s]"
    )
    numbers: dict[str, float] = {}
    for run, log in (("baseline", baseline), ("optimized", optimized)):
        after = (log["time_s"] >= start_s).to_numpy()
        full = np.abs(log[column].to_numpy(dtype=float)[after])
        numbers[f"{run}_peak_deg_s"] = (
            float(full.max()) if len(full) else float("nan")
        )
        filtered = _high_passed(log, column)
        if filtered is None or not after.any():
            return Statement(
                words,
                measure,
                f"{run} log too short to filter",
                False,
                numbers,
                seen=False,
            )
        hp = np.abs(filtered[after])
        numbers[f"{run}_hp_spike_deg_s"] = float(
            np.percentile(hp, SPIKE_PERCENTILE)
        )
        numbers[f"{run}_hp_peak_deg_s"] = float(hp.max())
        numbers[f"{run}_hp_rms_deg_s"] = float(np.sqrt(np.mean(hp**2)))
    key = "hp_spike_deg_s"
    sb, so = numbers[f"baseline_{key}"], numbers[f"optimized_{key}"]
    pb, po = numbers["baseline_peak_deg_s"], numbers["optimized_peak_deg_s"]
    return Statement(
        words,
        measure,
        f"{sb:.1f} / {so:.1f} (full band: {pb:.1f} / {po:.1f})",
        so > sb,
        numbers,
    )


def _liftoff_statements(optimized: pd.DataFrame) -> list[Statement]:
    """Lift-off of the optimized run's optimization tires (``optimized``
    already cut to the window): occasional and brief, and seen at all."""
    brief_words = (
        "the optimization tires lose contact only occasionally and briefly"
    )
    brief_measure = (
        f"optimization-tire lift-off (any below {LIFTOFF_LOAD_N:g} N): "
        f"share of the window (< {100 * LIFTOFF_SHARE_MAX:g} %) / longest "
        f"episode (<= {LIFTOFF_EPISODE_MAX_S:g} s)"
    )
    occurs_words = "the optimization tires do lose contact at times"
    occurs_measure = (
        f"optimization-tire lift-off episodes (any below {LIFTOFF_LOAD_N:g} N)"
    )
    if not all(f"opt_tire_fz_{c}_N" in optimized.columns for c in CORNERS):
        none = "no optimization-tire loads in the optimized log"
        return [
            Statement(brief_words, brief_measure, none, False, seen=False),
            Statement(occurs_words, occurs_measure, none, False, seen=False),
        ]
    m = opt_tire_metrics(optimized)
    share = m["opt_tire_liftoff_fraction"]
    longest = m["opt_tire_liftoff_longest_s"]
    episodes = int(m["opt_tire_liftoff_episodes"])
    numbers = {
        "liftoff_fraction": share,
        "liftoff_longest_s": longest,
        "liftoff_episodes": float(episodes),
    }
    return [
        Statement(
            brief_words,
            brief_measure,
            f"{100 * share:.1f} % / {longest:.2f} s ({episodes} episodes)",
            share < LIFTOFF_SHARE_MAX and longest <= LIFTOFF_EPISODE_MAX_S,
            numbers,
        ),
        Statement(
            occurs_words,
            occurs_measure,
            f"{episodes}",
            episodes >= 1,
            dict(numbers),
            seen=episodes >= 1,
        ),
    ]


def aggressive_statements(
    baseline: pd.DataFrame,
    optimized: pd.DataFrame,
    start_s: float = 5.0,
    target_mm: float = 1270.0,
    travel_mm: float = 101.6,
) -> list[Statement]:
    """Every statement of the module docstring, in its order."""
    out = []
    b = baseline[baseline["time_s"] >= start_s]
    o = optimized[optimized["time_s"] >= start_s]

    episodes = stop_episodes(
        b["time_s"].to_numpy(), b["stroke_FR_mm"].to_numpy() >= travel_mm
    )
    mids = [0.5 * (s + e) for s, e in episodes]
    near = len(mids) == 2 and all(
        abs(m - t) <= EPISODE_TOLERANCE_S
        for m, t in zip(mids, EPISODE_TIMES_S)
    )
    out.append(
        Statement(
            "the baseline FR strut reaches a plateau (its extension stop) "
            "twice, at about 17 and 28 s",
            "FR extension-stop episodes (mid times)",
            f"{len(mids)} ({', '.join(f'{m:.1f} s' for m in mids)})",
            near,
        )
    )

    def rms(frame, column):
        return float(np.sqrt(np.mean(frame[column].to_numpy() ** 2)))

    for angle in ("roll", "pitch"):
        column = f"chassis_{angle}_deg"
        rb, ro = rms(b, column), rms(o, column)
        out.append(
            Statement(
                f"the optimized chassis has less {angle}",
                f"RMS {angle}, baseline / optimized [deg]",
                f"{rb:.2f} / {ro:.2f}",
                ro < rb,
            )
        )
    for angle in ("roll", "pitch"):
        out.append(_spike_statement(baseline, optimized, angle, start_s))
    column = f"boom_height_{BOOM_SENSOR}_mm"
    sb, so = float(b[column].std()), float(o[column].std())
    out.append(
        Statement(
            "the optimized configuration gives less boom height variation",
            "boom height SD, right outer, baseline / optimized [mm]",
            f"{sb:.0f} / {so:.0f}",
            so < sb,
        )
    )
    upward = []
    for t in TERRACE_S:
        h = _between(b, t, t + 3.0)[column].to_numpy() - target_mm
        upward.append(float(h.max()) > float(-h.min()))
    extremes = []
    for t in TERRACE_S:
        h = _between(b, t, t + 3.0)[column].to_numpy() - target_mm
        extremes.append(f"+{h.max():.0f} / {h.min():.0f}")
    out.append(
        Statement(
            "the baseline booms move to extremes upward over the terrace "
            "peaks",
            "right outer boom, largest excursion up / down within 3 s of "
            "each terrace [mm]",
            "; ".join(extremes),
            all(upward),
        )
    )
    d15b = _rms_deviation(b, 14.5, 15.5, target_mm)
    d15o = _rms_deviation(o, 14.5, 15.5, target_mm)
    out.append(
        Statement(
            "at 15 s the optimized configuration brings the boom no benefit",
            "RMS boom deviation 14.5-15.5 s, baseline / optimized [mm]",
            f"{d15b:.0f} / {d15o:.0f}",
            abs(d15o / d15b - 1.0) <= NO_BENEFIT_BAND if d15b > 0 else False,
        )
    )
    d18b = _rms_deviation(b, 17.5, 18.5, target_mm)
    d18o = _rms_deviation(o, 17.5, 18.5, target_mm)
    out.append(
        Statement(
            "at 18 s the optimized configuration reduces the boom's "
            "variability",
            "RMS boom deviation 17.5-18.5 s, baseline / optimized [mm]",
            f"{d18b:.0f} / {d18o:.0f}",
            d18o < d18b,
        )
    )
    rb = float(_between(b, 17.0, 19.0)["chassis_roll_deg"].max())
    ro = float(_between(o, 17.0, 19.0)["chassis_roll_deg"].max())
    out.append(
        Statement(
            "crossing the first terrace, the baseline rolls to the right "
            "(positive roll), the optimized less",
            "largest roll 17-19 s, baseline / optimized [deg]",
            f"{rb:+.2f} / {ro:+.2f}",
            rb > 0 and ro < rb,
        )
    )
    out.extend(_liftoff_statements(o))
    return out


def statement_rows(statements: list[Statement]) -> list[dict[str, str]]:
    """One row per statement for a report: ``words``, ``measure``,
    ``ours`` and ``verdict`` (``held``, ``missed`` or ``not seen``), all
    text; the numbers behind them are each Statement's ``numbers``."""
    return [
        {
            "words": s.words,
            "measure": s.measure,
            "ours": s.ours,
            "verdict": s.verdict,
        }
        for s in statements
    ]


def statements_table(statements: list[Statement]) -> str:
    """A Markdown table of ``statements`` (a verdict other than ``held``
    in bold, a ``|`` in the text escaped)."""
    lines = [
        "| the paper | measured as | ours | |",
        "|---|---|---|---|",
    ]
    for row in statement_rows(statements):
        cells = [
            row[k].replace("|", "\\|") for k in ("words", "measure", "ours")
        ]
        verdict = row["verdict"]
        cells.append(verdict if verdict == "held" else f"**{verdict}**")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
