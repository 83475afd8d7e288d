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
- "an increase in the rate of both responses ... sharp high-frequency
  spikes": the largest |roll rate| and |pitch rate| higher;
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
  roll over 17–19 s positive, and larger than the optimized's.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from sprayer_drake.analysis.metrics import stop_episodes

TERRACE_S = (17.5, 27.5)
"""Where the paper's machine crosses the terraces [s]."""
EPISODE_TIMES_S = (17.0, 28.0)
EPISODE_TOLERANCE_S = 1.5
NO_BENEFIT_BAND = 0.25
BOOM_SENSOR = "R_outer"


@dataclasses.dataclass
class Statement:
    """One of the paper's statements and what the runs say of it."""

    words: str
    measure: str
    ours: str
    held: bool


def _between(log: pd.DataFrame, t0: float, t1: float) -> pd.DataFrame:
    return log[(log["time_s"] >= t0) & (log["time_s"] <= t1)]


def _rms_deviation(log, t0, t1, target_mm) -> float:
    h = _between(log, t0, t1)[f"boom_height_{BOOM_SENSOR}_mm"].to_numpy()
    return float(np.sqrt(np.mean((h - target_mm) ** 2)))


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

    def peak(frame, column):
        return float(np.abs(frame[column].to_numpy()).max())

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
        column = f"chassis_{angle}_rate_deg_s"
        pb, po = peak(b, column), peak(o, column)
        out.append(
            Statement(
                f"... but a higher {angle} rate, in sharp high-frequency "
                "spikes",
                f"largest |{angle} rate|, baseline / optimized [deg/s]",
                f"{pb:.1f} / {po:.1f}",
                po > pb,
            )
        )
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
    return out


def statements_table(statements: list[Statement]) -> str:
    """A Markdown table of ``statements``."""
    lines = [
        "| the paper (section 4) | measured as | ours | |",
        "|---|---|---|---|",
    ]
    for s in statements:
        lines.append(
            f"| {s.words} | {s.measure} | {s.ours} | "
            f"{'held' if s.held else '**missed**'} |"
        )
    return "\n".join(lines)
