"""The boom metrics the industry reports (docs/schema.md, "Boom metrics").

Per boom-height sensor S, from its true height ``boom_height_<S>_mm``: RMS
deviation from the target, f10 and f25 (share of time within 100 / 250 mm
of it) and minimum clearance; from the boom contact points that belong to
S (``boom_contact_force_<P>_N``, ``boom_point_height_<P>_mm``): ground
strikes, their time and the peak contact force; per side, the breakaway
hinges' events and peak angle. The sensor sits before the unit suffix
(``boom_f10_R_outer_pct``); a name without a sensor is the right outer
one's (``boom_f10_pct``), as for ``boom_height_std_mm``.

Every function takes the samples of the metrics window already chosen.
"""

import numpy as np
import pandas as pd

BOOM_TARGET_DEFAULT_M = 1.27
"""Target when a log's scenario does not say (the paper's 1270 mm) [m]."""
F10_BAND_MM = 100.0
"""f10: within +/- this of the target, bound included [mm]."""
F25_BAND_MM = 250.0
"""f25: within +/- this of the target, bound included [mm]."""
STRIKE_FORCE_N = 1.0
"""A contact point carrying more than this touches the ground [N]."""
BREAKAWAY_ANGLE_DEG = 1.0
"""An outer section swung back more than this has broken away [deg]."""
HEADLINE_SENSOR = "R_outer"
"""The sensor the names without a sensor report (the paper's figure 16)."""
_HEIGHT, _MEASURED = "boom_height_", "boom_height_measured_"
_FORCE, _POINT = "boom_contact_force_", "boom_point_height_"


def height_rmsd_mm(height_mm, target_mm: float) -> float:
    """RMS of (height - target) [mm]."""
    e = np.asarray(height_mm, dtype=float) - target_mm
    return float(np.sqrt(np.mean(e * e)))


def share_within_pct(height_mm, target_mm: float, band_mm: float) -> float:
    """Share of samples with |height - target| <= ``band_mm`` [%]."""
    e = np.asarray(height_mm, dtype=float) - target_mm
    return float(100.0 * np.mean(np.abs(e) <= band_mm))


def count_episodes(on) -> int:
    """Number of runs of consecutive true samples in ``on`` (one under way
    at the first or last sample counts)."""
    on = np.asarray(on, dtype=bool)
    if on.size == 0:
        return 0
    return int(on[0]) + int(np.sum(on[1:] & ~on[:-1]))


def sample_period_s(time_s) -> float:
    """Median sample period [s] (0 with fewer than two samples)."""
    t = np.asarray(time_s, dtype=float)
    return float(np.median(np.diff(t))) if t.size > 1 else 0.0


def boom_target_mm(log: pd.DataFrame) -> float:
    """The boom height target of a log's scenario (``log.attrs["scenario"]
    ["boom_target_height_m"]``), else :data:`BOOM_TARGET_DEFAULT_M` [mm]."""
    scenario = log.attrs.get("scenario") or {}
    return 1e3 * float(
        scenario.get("boom_target_height_m", BOOM_TARGET_DEFAULT_M)
    )


def _names(columns, prefix: str, suffix: str) -> list[str]:
    return [
        c[len(prefix) : -len(suffix)]
        for c in columns
        if c.startswith(prefix)
        and c.endswith(suffix)
        and len(c) > len(prefix) + len(suffix)
    ]


def true_height_sensors(columns) -> list[str]:
    """Sensors with a true-height column ``boom_height_<S>_mm`` (the
    ``boom_height_measured_<S>_mm`` readings left out), in column order."""
    return [
        s
        for s in _names(columns, _HEIGHT, "_mm")
        if not s.startswith("measured_")
    ]


def owner_sensor(point: str, sensors) -> str:
    """The sensor a contact point belongs to: the longest S with
    ``point == S`` or ``point`` starting with ``S + "_"``; a point no
    sensor claims is its own group (its name)."""
    owners = [s for s in sensors if point == s or point.startswith(s + "_")]
    return max(owners, key=len) if owners else point


def points_by_sensor(columns, sensors) -> dict[str, list[str]]:
    """Contact points (columns ``boom_contact_force_<P>_N``) grouped by
    :func:`owner_sensor`."""
    groups: dict[str, list[str]] = {}
    for p in _names(columns, _FORCE, "_N"):
        groups.setdefault(owner_sensor(p, sensors), []).append(p)
    return groups


def height_metrics(w: pd.DataFrame, sensor: str, target_mm: float) -> dict:
    """One sensor's true-height metrics (sensor before the unit)."""
    h = w[f"{_HEIGHT}{sensor}_mm"].to_numpy(dtype=float)
    return {
        f"boom_height_std_{sensor}_mm": float(pd.Series(h).std()),
        f"boom_height_rmsd_{sensor}_mm": height_rmsd_mm(h, target_mm),
        f"boom_f10_{sensor}_pct": share_within_pct(h, target_mm, F10_BAND_MM),
        f"boom_f25_{sensor}_pct": share_within_pct(h, target_mm, F25_BAND_MM),
        f"boom_min_clearance_{sensor}_mm": float(np.min(h)),
    }


def strike_metrics(w: pd.DataFrame, sensor: str, points: list[str]) -> dict:
    """Ground strikes of one sensor's contact points ``points``: episodes
    in which any of them carries more than :data:`STRIKE_FORCE_N`, the
    time in contact [s] (samples times the sample period), the peak force
    of any of them [N] and, where logged, their lowest height [mm]."""
    forces = np.column_stack(
        [w[f"{_FORCE}{p}_N"].to_numpy(dtype=float) for p in points]
    )
    touching = np.any(forces > STRIKE_FORCE_N, axis=1)
    out = {
        f"boom_strike_count_{sensor}": count_episodes(touching),
        f"boom_strike_time_{sensor}_s": float(
            touching.sum() * sample_period_s(w["time_s"])
        ),
        f"boom_contact_force_max_{sensor}_N": float(forces.max(initial=0.0)),
    }
    heights = [
        w[f"{_POINT}{p}_mm"].to_numpy(dtype=float)
        for p in points
        if f"{_POINT}{p}_mm" in w.columns
    ]
    if heights and len(w):
        out[f"boom_point_height_min_{sensor}_mm"] = float(
            np.min(np.concatenate(heights))
        )
    return out


def breakaway_metrics(w: pd.DataFrame) -> dict:
    """Per side with a ``breakaway_angle_<L|R>_deg`` column: episodes
    beyond :data:`BREAKAWAY_ANGLE_DEG` and the peak angle [deg]."""
    out: dict[str, float] = {}
    for side in ("L", "R"):
        column = f"breakaway_angle_{side}_deg"
        if column in w.columns and len(w):
            angle = w[column].to_numpy(dtype=float)
            out[f"boom_breakaway_events_{side}"] = count_episodes(
                angle > BREAKAWAY_ANGLE_DEG
            )
            out[f"boom_breakaway_angle_max_{side}_deg"] = float(angle.max())
    return out


def measured_height_metrics(w: pd.DataFrame) -> dict:
    """SD of each sensor's reading ``boom_height_measured_<S>_mm`` over
    the samples with ``boom_sensors_valid`` set [mm]; none without two
    valid samples (or without the validity column)."""
    if "boom_sensors_valid" not in w.columns:
        return {}
    valid = w[w["boom_sensors_valid"].to_numpy(dtype=float) > 0.5]
    if len(valid) < 2:
        return {}
    return {
        f"boom_height_std_measured_{s}_mm": float(
            valid[f"{_MEASURED}{s}_mm"].std()
        )
        for s in _names(w.columns, _MEASURED, "_mm")
    }


HEADLINES = (
    "boom_height_std_{}_mm",
    "boom_height_rmsd_{}_mm",
    "boom_f10_{}_pct",
    "boom_f25_{}_pct",
    "boom_min_clearance_{}_mm",
    "boom_strike_count_{}",
    "boom_strike_time_{}_s",
    "boom_contact_force_max_{}_N",
)
"""Per-sensor names whose :data:`HEADLINE_SENSOR` value is also reported
without the sensor (``boom_f10_pct``)."""


def boom_metrics(log: pd.DataFrame, w: pd.DataFrame) -> dict:
    """Every boom metric of a log (``log``: its attrs give the target)
    over its window's samples ``w``; strike and breakaway metrics only
    when the log has their columns."""
    target = boom_target_mm(log)
    sensors = true_height_sensors(log.columns)
    out = {}
    for s in sensors:
        out.update(height_metrics(w, s, target))
    for s, points in points_by_sensor(log.columns, sensors).items():
        out.update(strike_metrics(w, s, points))
    out.update(breakaway_metrics(w))
    out.update(measured_height_metrics(w))
    for name in HEADLINES:
        if name.format(HEADLINE_SENSOR) in out:
            out[name.replace("_{}", "")] = out[name.format(HEADLINE_SENSOR)]
    return out
