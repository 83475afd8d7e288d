"""Scalar metrics of a RunLog (names and meanings: docs/schema.md).

Each metric uses the samples from ``start_s`` on (the scenario's
``metrics_start_s``: the end of the paper's 5 s initialisation). A run too
short to reach ``start_s`` is measured over its final second instead, and
the window used is reported with the metrics.
"""

import re

import numpy as np
import pandas as pd

from sprayer_drake.analysis import comfort
from sprayer_drake.analysis.boom_metrics import boom_metrics
from sprayer_drake.analysis.comfort_bands import band_shares_pct
from sprayer_drake.analysis.load_readings import load_reading_metrics
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.core.protocol import (
    CORNER_HEIGHT_TARGET_MM,
    EXTENDED_RANGE_MM,
    HARD_STOP_MM,
    INITIALISATION_S,
)

STROKE_LIMITS_MM = {"101_6": HARD_STOP_MM, "152_4": EXTENDED_RANGE_MM}
SETTLED_WINDOW_S = 1.0
SEAT_SIGNALS = {
    "specific_force": "cab_specific_force_{axis}_m_s2",
    "kinematic": "cab_acc_{axis}_m_s2",
}
"""The two seat signals of a RunLog: what a seat accelerometer reads (the
specific force, gravity's share included) and the seat point's kinematic
acceleration (gravity left out)."""
COMFORT_SIGNAL = "specific_force"
"""The signal the comfort metrics (the paper's equation 1 and ISO 2631-1)
are computed on: a seat accelerometer's reading, as field measurements and
the paper's zero-centred series are (docs/schema.md, "Comfort"). The
other signal's values carry its name (``..._kinematic_m_s2``)."""


def metrics_window(log: pd.DataFrame, start_s: float) -> tuple[float, float]:
    """[first, last] time the metrics use [s]."""
    t = log["time_s"].to_numpy()
    if t[-1] > start_s:
        return start_s, float(t[-1])
    return max(float(t[0]), float(t[-1]) - SETTLED_WINDOW_S), float(t[-1])


def window_mask(log: pd.DataFrame, start_s: float) -> np.ndarray:
    """Which samples the metrics use: those of :func:`metrics_window`."""
    t0, t1 = metrics_window(log, start_s)
    t = log["time_s"]
    return ((t >= t0) & (t <= t1)).to_numpy()


def rms(signal) -> float:
    """Root mean square of a signal."""
    x = np.asarray(signal, dtype=float)
    return float(np.sqrt(np.mean(x * x)))


def rms_accel_comfort(ax, ay, az) -> float:
    """The paper's equation 1 [m/s^2]: root of the sum of squares of the RMS
    of each zero-mean (unweighted) cab acceleration axis."""
    return float(
        np.sqrt(
            sum(rms(np.asarray(a) - np.mean(a)) ** 2 for a in (ax, ay, az))
        )
    )


def corner_height_rms_mm(
    frame: pd.DataFrame,
    start_s: float = -np.inf,
    target_mm: float = CORNER_HEIGHT_TARGET_MM,
) -> float:
    """RMS of (corner height - ``target_mm``) over all four corners pooled,
    from ``start_s`` on [mm]; ``frame`` has ``time_s`` and
    ``corner_height_<C>_mm`` columns (a RunLog or a trajopt plan)."""
    w = frame[frame["time_s"] >= start_s]
    return rms(
        np.concatenate(
            [w[f"corner_height_{c}_mm"] - target_mm for c in CORNERS]
        )
    )


def stroke_in_range_pct(strokes_mm: np.ndarray, limit_mm: float) -> float:
    """Share of samples (all corners pooled) with |stroke| <= limit [%]."""
    return float(100.0 * np.mean(np.abs(strokes_mm) <= limit_mm))


def seat_signal(
    log: pd.DataFrame, signal: str = COMFORT_SIGNAL
) -> list[np.ndarray]:
    """The x, y, z seat series of ``signal`` (:data:`SEAT_SIGNALS`)."""
    return [
        log[SEAT_SIGNALS[signal].format(axis=axis)].to_numpy()
        for axis in "xyz"
    ]


def comfort_band_metrics(log: pd.DataFrame, window: np.ndarray) -> dict:
    """The band shares (:mod:`.comfort_bands`) of the paper's equation 1
    on both seat signals: ``rms_accel_comfort[_kinematic]_band_<band>_hz_
    pct`` (ISO a_v's are :func:`iso2631_metrics`')."""
    t = log["time_s"].to_numpy()[window]
    if len(t) < 2:
        return {}
    fs = 1.0 / float(np.median(np.diff(t)))
    out = {}
    for signal, stem in (
        (COMFORT_SIGNAL, "rms_accel_comfort"),
        ("kinematic", "rms_accel_comfort_kinematic"),
    ):
        axes = [a[window] for a in seat_signal(log, signal)]
        for band, share in band_shares_pct(axes, fs).items():
            out[f"{stem}_band_{band}_hz_pct"] = share
    return out


def iso2631_metrics(
    log: pd.DataFrame, window: np.ndarray, signal: str = COMFORT_SIGNAL
) -> dict:
    """ISO 2631-1 comfort at the seat, on ``signal``: the whole run is
    weighted (it starts at rest), then the window's samples are evaluated:
    a_w per axis and a_v (comfort factors 1), and per axis the crest factor,
    the VDV and the MTVV (running r.m.s., 1 s), which the standard asks for
    beside a_w when the crest factor exceeds 9."""
    t = log["time_s"].to_numpy()
    if len(t) < 2 or window.sum() < 2:
        return {}
    fs = 1.0 / float(np.median(np.diff(t)))
    weighted = {
        axis: comfort.weighted_acceleration(
            acc, fs, "Wk" if axis == "z" else "Wd"
        )[window]
        for axis, acc in zip("xyz", seat_signal(log, signal))
    }
    aw = {axis: rms(a) for axis, a in weighted.items()}
    out = {"iso2631_av_m_s2": float(np.sqrt(sum(v * v for v in aw.values())))}
    for band, share in band_shares_pct(list(weighted.values()), fs).items():
        out[f"iso2631_av_band_{band}_hz_pct"] = share
    for axis, a in weighted.items():
        out[f"iso2631_aw{axis}_m_s2"] = aw[axis]
        out[f"iso2631_vdv_{axis}_m_s1_75"] = comfort.vdv_of_weighted(a, fs)
        out[f"iso2631_mtvv_{axis}_m_s2"] = comfort.mtvv_of_weighted(a, fs)
        if aw[axis] > 0:
            out[f"iso2631_crest_factor_{axis}"] = (
                comfort.crest_factor_of_weighted(a)
            )
    return out


STOP_EPISODE_GAP_S = 0.3
"""Two spells at a hard stop less than this apart are one episode (the
strut bounces on the stop) [s]."""
STOP_EPISODES_REPORTED = 3
"""The first this many episodes per stop get their own time metric."""


def stop_episodes(
    time_s: np.ndarray, at_stop: np.ndarray, gap_s: float = STOP_EPISODE_GAP_S
) -> list[tuple[float, float]]:
    """(start, end) times [s] of the episodes in which ``at_stop`` holds,
    spells closer than ``gap_s`` merged."""
    episodes: list[list[float]] = []
    for t, on in zip(time_s, at_stop):
        if not on:
            continue
        if episodes and t - episodes[-1][1] <= gap_s:
            episodes[-1][1] = t
        else:
            episodes.append([t, t])
    return [(a, b) for a, b in episodes]


def stop_metrics(w: pd.DataFrame, travel_mm: float) -> dict:
    """Per corner and stop (``extension``, ``compression``): the number of
    episodes at the stop (|stroke| at or beyond ``travel_mm``), the time
    spent there [s], and the mid time of each of the first
    :data:`STOP_EPISODES_REPORTED` episodes [s] (the paper's FR extension
    stop: two episodes, near 17 and 28 s)."""
    t = w["time_s"].to_numpy()
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    out: dict[str, float] = {}
    for c in CORNERS:
        stroke = w[f"stroke_{c}_mm"].to_numpy()
        for side, at_stop in (
            ("extension", stroke >= travel_mm),
            ("compression", stroke <= -travel_mm),
        ):
            episodes = stop_episodes(t, at_stop)
            out[f"{side}_stop_episodes_{c}"] = len(episodes)
            out[f"{side}_stop_s_{c}"] = float(at_stop.sum() * dt)
            for k, (a, b) in enumerate(episodes[:STOP_EPISODES_REPORTED]):
                out[f"{side}_stop_episode_{k + 1}_{c}_s"] = float(
                    0.5 * (a + b)
                )
    return out


def first_compression(w: pd.DataFrame, travel_mm: float) -> dict:
    """Per corner, the deepest compression before the strut first reaches
    its extension stop (or in the whole window, if it never does) [mm],
    and when [s]: on the single ramp the FR corner's "compresses by about
    50 mm" before the chassis rolls it into the extension stop (paper
    P:L64)."""
    t = w["time_s"].to_numpy()
    out: dict[str, float] = {}
    if len(t) == 0:
        return out
    for c in CORNERS:
        stroke = w[f"stroke_{c}_mm"].to_numpy()
        at_stop = np.flatnonzero(stroke >= travel_mm)
        end = int(at_stop[0]) if len(at_stop) else len(stroke)
        if end == 0:
            continue
        i = int(np.argmin(stroke[:end]))
        out[f"stroke_first_compression_{c}_mm"] = float(stroke[i])
        out[f"stroke_first_compression_{c}_s"] = float(t[i])
    return out


def hard_stop_travel_mm(log: pd.DataFrame) -> float:
    """The stops' travel of a log's scenario [mm] (the paper's 101.6 mm
    when the log does not say)."""
    scenario = log.attrs.get("scenario") or {}
    travel = (scenario.get("hard_stop") or {}).get("travel_m")
    return HARD_STOP_MM if travel is None else 1e3 * float(travel)


_CORNER = "(FL|FR|RL|RR)"
METRIC_PATTERNS = (
    r"window_(start|end)_s",
    r"max_tire(_dynamic)?_load(_all)?_N",
    r"max_tire(_dynamic)?_load(_all)?_(tire|time_s|event)",
    r"(rms_accel_comfort(_kinematic)?|iso2631_av)_band_\w+_hz_pct",
    r"rms_accel_comfort(_kinematic)?_m_s2",
    r"iso2631_av(_kinematic)?_m_s2",
    r"iso2631_aw[xyz]_m_s2",
    r"iso2631_vdv_[xyz]_m_s1_75",
    r"iso2631_mtvv_[xyz]_m_s2",
    r"iso2631_crest_factor_[xyz]",
    r"boom_height_(std|rmsd)(_\w+)?_mm",
    r"boom_f(10|25)(_\w+)?_pct",
    r"boom_min_clearance(_\w+)?_mm",
    r"boom_strike_count(_\w+)?",
    r"boom_strike_time(_\w+)?_s",
    r"boom_contact_force_max(_\w+)?_N",
    r"boom_point_height_min_\w+_mm",
    r"boom_breakaway_events_[LR]",
    r"boom_breakaway_angle_max_[LR]_deg",
    r"stroke_in_range_pct_(101_6|152_4)",
    r"stroke_rate_p95_mm_s",
    r"(roll|pitch)_rms_deg",
    r"roll_peak_deg",
    r"(roll|pitch)_rate_rms_deg_s",
    r"cylinder_force_max_N",
    r"corner_height_rms_mm",
    r"cylinder_force_p99_N",
    r"stroke_rate_p99_mm_s",
    rf"(extension|compression)_stop_episodes_{_CORNER}",
    rf"(extension|compression)_stop_s_{_CORNER}",
    rf"(extension|compression)_stop_episode_[1-9]_{_CORNER}_s",
    rf"stroke_first_compression_{_CORNER}_(mm|s)",
    rf"corner_height_mean_{_CORNER}_mm",
    rf"stroke_mean_{_CORNER}_mm",
    rf"(opt_)?tire_fz_mean_{_CORNER}_N",
    r"opt_tire_liftoff_s",
    r"opt_tire_load_max_N",
    r"opt_tire_liftoff_(fraction|longest_s|episodes)",
)
"""Every name :func:`compute_metrics` can produce (docs/schema.md)."""


def metric_names():
    """A predicate: is ``name`` a metric :func:`compute_metrics` can
    produce?"""
    pattern = re.compile("|".join(f"(?:{p})" for p in METRIC_PATTERNS))
    return lambda name: pattern.fullmatch(name) is not None


LIFTOFF_LOAD_N = 1.0
"""An optimization tire carrying less than this is off the terrain [N]."""


def opt_tire_liftoff_s(w: pd.DataFrame) -> float:
    """Time any optimization tire carried no load [s] (the paper's
    figure 5 weakness): samples with some opt tire below LIFTOFF_LOAD_N,
    times the sample period."""
    if len(w) < 2:
        return 0.0
    loads = np.column_stack([w[f"opt_tire_fz_{c}_N"] for c in CORNERS])
    off = np.any(loads < LIFTOFF_LOAD_N, axis=1)
    dt = float(np.median(np.diff(w["time_s"].to_numpy())))
    return float(off.sum() * dt)


def opt_tire_metrics(w: pd.DataFrame) -> dict[str, float]:
    """The optimization tires' peak load [N] and lift-off (any of them
    below LIFTOFF_LOAD_N): its share of the window [-], its longest
    episode [s] and the number of episodes (runs of consecutive
    samples)."""
    loads = np.column_stack([w[f"opt_tire_fz_{c}_N"] for c in CORNERS])
    off = np.any(loads < LIFTOFF_LOAD_N, axis=1)
    out = {
        "opt_tire_load_max_N": float(loads.max()) if len(loads) else 0.0,
        "opt_tire_liftoff_fraction": float(off.mean()) if len(off) else 0.0,
        "opt_tire_liftoff_longest_s": 0.0,
        "opt_tire_liftoff_episodes": 0.0,
    }
    if len(w) < 2 or not off.any():
        return out
    dt = float(np.median(np.diff(w["time_s"].to_numpy())))
    edges = np.diff(np.concatenate([[0], off.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    out["opt_tire_liftoff_longest_s"] = float((ends - starts).max() * dt)
    out["opt_tire_liftoff_episodes"] = float(len(starts))
    return out


def metrics_start_s(log: pd.DataFrame) -> float:
    """Where a log's metrics window starts [s]: its scenario's
    ``metrics_start_s`` (``log.attrs["scenario"]``, as :func:`simulate`
    records it), else the paper's 5 s."""
    scenario = log.attrs.get("scenario") or {}
    return float(scenario.get("metrics_start_s", INITIALISATION_S))


def has_cylinders(log: pd.DataFrame) -> bool:
    """Whether a log's struts are cylinders, so that its
    ``cylinder_force_C_N`` is a cylinder's: what its suspension variant
    declared (``log.attrs["struts_are_cylinders"]``, as
    :func:`~sprayer_drake.sim.simulate.simulate` records it); a log that
    does not say has passive struts."""
    return bool(log.attrs.get("struts_are_cylinders", False))


def cylinder_demand_p99(w: pd.DataFrame) -> dict[str, float]:
    """The cylinder sizing's headline (:mod:`.sizing`): the 99th
    percentiles of |cylinder force| [N] and |stroke rate| [mm/s], all
    corners pooled."""

    def pooled_p99(template: str) -> float:
        values = np.concatenate([w[template.format(c)] for c in CORNERS])
        return float(np.percentile(np.abs(values), 99))

    return {
        "cylinder_force_p99_N": pooled_p99("cylinder_force_{}_N"),
        "stroke_rate_p99_mm_s": pooled_p99("stroke_rate_{}_mm_s"),
    }


def compute_metrics(
    log: pd.DataFrame, start_s: float | None = None
) -> dict[str, float]:
    """The metrics of one run (docs/schema.md, "Metrics"), plus per-corner
    settled values: a mapping of metric name to value, units in the names
    (``_N``, ``_m_s2``, ``_mm``, ``_deg``, ``_pct_``...).

    ``log`` is a RunLog (:func:`~sprayer_drake.sim.simulate.simulate`).
    The window starts at ``start_s`` [s], by default the log's scenario's
    ``metrics_start_s`` (so this gives what ``sprayer-drake simulate``
    writes to ``metrics.json``); a run too short to reach it is measured
    over its last second, and ``window_start_s`` / ``window_end_s`` say so.
    Raises ``KeyError`` if a RunLog column is missing."""
    if start_s is None:
        start_s = metrics_start_s(log)
    t0, t1 = metrics_window(log, start_s)
    in_window = window_mask(log, start_s)
    w = log[in_window]
    strokes = np.concatenate([w[f"stroke_{c}_mm"] for c in CORNERS])
    rates = np.concatenate([w[f"stroke_rate_{c}_mm_s"] for c in CORNERS])
    out = {
        "window_start_s": t0,
        "window_end_s": t1,
        "rms_accel_comfort_m_s2": rms_accel_comfort(*seat_signal(w)),
        "rms_accel_comfort_kinematic_m_s2": rms_accel_comfort(
            *seat_signal(w, "kinematic")
        ),
        "stroke_rate_p95_mm_s": float(np.percentile(np.abs(rates), 95)),
        "roll_rms_deg": rms(w["chassis_roll_deg"]),
        "pitch_rms_deg": rms(w["chassis_pitch_deg"]),
        "roll_peak_deg": float(w["chassis_roll_deg"].abs().max()),
        "roll_rate_rms_deg_s": rms(w["chassis_roll_rate_deg_s"]),
        "pitch_rate_rms_deg_s": rms(w["chassis_pitch_rate_deg_s"]),
        "cylinder_force_max_N": float(
            max(w[f"cylinder_force_{c}_N"].abs().max() for c in CORNERS)
        ),
        "corner_height_rms_mm": corner_height_rms_mm(w),
    }
    if has_cylinders(log):
        out.update(cylinder_demand_p99(w))
    out.update(iso2631_metrics(log, in_window))
    kinematic = iso2631_metrics(log, in_window, "kinematic")
    if kinematic:
        out["iso2631_av_kinematic_m_s2"] = kinematic["iso2631_av_m_s2"]
    for key, limit in STROKE_LIMITS_MM.items():
        out[f"stroke_in_range_pct_{key}"] = stroke_in_range_pct(strokes, limit)
    out.update(stop_metrics(w, hard_stop_travel_mm(log)))
    out.update(first_compression(w, hard_stop_travel_mm(log)))
    out.update(boom_metrics(log, w))
    if all(f"opt_tire_fz_{c}_N" in log.columns for c in CORNERS):
        out["opt_tire_liftoff_s"] = opt_tire_liftoff_s(w)
        out.update(opt_tire_metrics(w))
    out.update(load_reading_metrics(log, w))
    out.update(comfort_band_metrics(log, in_window))
    for c in CORNERS:
        out[f"corner_height_mean_{c}_mm"] = float(
            w[f"corner_height_{c}_mm"].mean()
        )
        out[f"stroke_mean_{c}_mm"] = float(w[f"stroke_{c}_mm"].mean())
        out[f"tire_fz_mean_{c}_N"] = float(w[f"tire_fz_{c}_N"].mean())
        if f"opt_tire_fz_{c}_N" in w.columns:
            out[f"opt_tire_fz_mean_{c}_N"] = float(
                w[f"opt_tire_fz_{c}_N"].mean()
            )
    return out
