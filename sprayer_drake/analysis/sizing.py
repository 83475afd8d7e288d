"""Cylinder sizing: the hydraulic cylinders, pressure and pump a run's strut
forces and stroke rates ask for (docs/schema.md, "Cylinder sizing").

Any RunLog can be sized; the numbers describe a cylinder where the strut
force is one (``suspension`` optimized, trajopt_replay, active): the
baseline's is an air spring's.

The model, per corner: a double-acting single-rod cylinder whose other
chamber is at tank pressure (0 gauge). A push (force > 0, apart) loads the
cap side over the bore area, a pull the rod side over the annulus. An
extension (stroke rate > 0) fills the cap side, a retraction the rod side;
the filled side's flow is what the supply delivers. The supply holds a
constant pressure behind a throttling valve, so its power is the supply
pressure times that flow, whatever part of it the load takes.
"""

from dataclasses import dataclass

import numpy as np
import pandas as pd

from sprayer_drake.analysis.metrics import metrics_start_s, window_mask
from sprayer_drake.core.naming import CORNERS

STANDARD_BORES_MM = (40, 50, 63, 80, 100, 125, 140, 160, 180, 200)
"""The bores a suggestion picks from [mm]: ISO 3320's series from 40 to
200 mm (140 and 180 are its second choices)."""
MAX_WORKING_PRESSURE_BAR = 210.0
"""The load pressure a suggested cylinder may need at p99, and the default
supply pressure [bar] (docs/parameters.md)."""
AREA_RATIO = 1.6
"""Bore area over annulus area of a suggested cylinder (an ISO 3320 area
ratio): rod diameter = bore * sqrt(1 - 1/1.6) = 0.61 bore."""
STATISTICS = {"p50": 50.0, "p95": 95.0, "p99": 99.0, "max": 100.0}
"""The statistics of every quantity: name -> percentile."""

PA_PER_BAR = 1e5
L_MIN_PER_M3_S = 6e4


@dataclass(frozen=True)
class Cylinder:
    """A single-rod cylinder: bore (piston) and rod diameters [m]."""

    bore_m: float
    rod_m: float

    def __post_init__(self):
        if not 0.0 <= self.rod_m < self.bore_m:
            raise ValueError(
                f"need 0 <= rod < bore, got rod {self.rod_m} m"
                f", bore {self.bore_m} m"
            )

    @classmethod
    def with_area_ratio(
        cls, bore_m: float, area_ratio: float = AREA_RATIO
    ) -> "Cylinder":
        """The cylinder of ``bore_m`` whose bore area is ``area_ratio``
        times its annulus area."""
        return cls(bore_m, bore_m * float(np.sqrt(1.0 - 1.0 / area_ratio)))

    @property
    def bore_area_m2(self) -> float:
        return float(np.pi / 4 * self.bore_m**2)

    @property
    def annulus_area_m2(self) -> float:
        return float(np.pi / 4 * (self.bore_m**2 - self.rod_m**2))

    def pressure_bar(self, force_N) -> np.ndarray:
        """Load pressure [bar]: a push over the bore area, a pull over the
        annulus."""
        f = np.asarray(force_N, dtype=float)
        area = np.where(f >= 0, self.bore_area_m2, self.annulus_area_m2)
        return np.abs(f) / area / PA_PER_BAR

    def flow_L_min(self, stroke_rate_mm_s) -> np.ndarray:
        """Flow into the filled chamber [L/min]: Q = A |v|, the bore area
        when extending, the annulus when retracting."""
        v = 1e-3 * np.asarray(stroke_rate_mm_s, dtype=float)
        area = np.where(v >= 0, self.bore_area_m2, self.annulus_area_m2)
        return area * np.abs(v) * L_MIN_PER_M3_S


def mechanical_power_kW(force_N, stroke_rate_mm_s) -> np.ndarray:
    """F v [kW], positive when the cylinder delivers work (pushes while
    extending, pulls while retracting)."""
    return (
        1e-6 * np.asarray(force_N, float) * np.asarray(stroke_rate_mm_s, float)
    )


def hydraulic_power_kW(supply_pressure_bar: float, flow_L_min) -> np.ndarray:
    """p_supply Q [kW]: what a constant-pressure supply delivers."""
    return (
        1e-3
        * supply_pressure_bar
        * PA_PER_BAR
        * np.asarray(flow_L_min, float)
        / L_MIN_PER_M3_S
    )


def corner_array(frame: pd.DataFrame, template: str) -> np.ndarray:
    """The four corners' columns ``template.format(c)`` as (samples, 4)."""
    return np.column_stack(
        [frame[template.format(c)].to_numpy(float) for c in CORNERS]
    )


def travelled_m(frame: pd.DataFrame, speed_m_s: float | None = None) -> float:
    """Distance travelled over ``frame`` [m]: ``speed_m_s`` [m/s] times its
    duration if given, else the chassis path in the plane (``x_m``, and
    ``y_m`` if logged)."""
    t = frame["time_s"].to_numpy(float)
    if speed_m_s is not None:
        return float(speed_m_s * (t[-1] - t[0]))
    if "x_m" not in frame.columns:
        raise ValueError("no x_m column: pass speed_m_s")
    steps = sum(
        np.diff(frame[col].to_numpy(float)) ** 2
        for col in ("x_m", "y_m")
        if col in frame.columns
    )
    return float(np.sqrt(steps).sum())


def statistics(values: np.ndarray, axis=None) -> np.ndarray:
    """:data:`STATISTICS` of ``values`` (along ``axis``: one row each)."""
    return np.percentile(values, list(STATISTICS.values()), axis=axis)


def per_100_m_kJ(
    power_kW: np.ndarray, time_s: np.ndarray, distance_m: float
) -> float:
    """The energy of ``power_kW`` over ``time_s`` per 100 m of
    ``distance_m`` [kJ/100 m] (NaN when standing still)."""
    if distance_m <= 0:
        return float("nan")
    return float(np.trapezoid(power_kW, time_s) * 100.0 / distance_m)


@dataclass(frozen=True, eq=False)
class Sizing:
    """What one cylinder per corner meets over a run's metrics window.

    ``table`` holds the :data:`STATISTICS` (columns) of each quantity
    (index level ``quantity``, its unit in its name), per ``corner``:
    ``all`` (the four cylinders' samples pooled), each of
    :data:`~sprayer_drake.core.naming.CORNERS`, and ``total`` (the
    four summed at each instant: what the pump sees). Force and stroke
    rate are magnitudes; ``mechanical_power_kW`` is signed (see
    :func:`mechanical_power_kW`)."""

    cylinder: Cylinder
    supply_pressure_bar: float
    window_start_s: float
    window_end_s: float
    travelled_m: float
    table: pd.DataFrame
    delivered_energy_kJ_100m: float
    """Work the cylinders deliver (their power's positive parts)."""
    net_mechanical_energy_kJ_100m: float
    """Work delivered less work absorbed (negative: they dissipate)."""
    hydraulic_energy_kJ_100m: float
    """What the supply delivers."""

    def p99(self, quantity: str, corner: str = "all") -> float:
        return float(self.table.loc[(quantity, corner), "p99"])


def window_frame(log: pd.DataFrame, start_s: float | None) -> pd.DataFrame:
    """The log's metrics window from ``start_s`` [s] (default the
    scenario's ``metrics_start_s``), as ``compute_metrics`` uses it."""
    return log[
        window_mask(log, metrics_start_s(log) if start_s is None else start_s)
    ]


def cylinder_sizing(
    log: pd.DataFrame,
    cylinder: Cylinder,
    supply_pressure_bar: float = MAX_WORKING_PRESSURE_BAR,
    start_s: float | None = None,
    speed_m_s: float | None = None,
) -> Sizing:
    """Size ``cylinder`` at every corner against a RunLog's
    ``cylinder_force_C_N`` and ``stroke_rate_C_mm_s`` over its metrics
    window (:func:`window_frame`), the supply at ``supply_pressure_bar``;
    energies per 100 m of :func:`travelled_m` (``speed_m_s``)."""
    w = window_frame(log, start_s)
    t = w["time_s"].to_numpy(float)
    force = corner_array(w, "cylinder_force_{}_N")
    rate = corner_array(w, "stroke_rate_{}_mm_s")
    power = mechanical_power_kW(force, rate)
    flow = cylinder.flow_L_min(rate)
    hydraulic = hydraulic_power_kW(supply_pressure_bar, flow)
    rows = {}
    for name, x in (
        ("force_N", np.abs(force)),
        ("stroke_rate_mm_s", np.abs(rate)),
        ("pressure_bar", cylinder.pressure_bar(force)),
        ("flow_L_min", flow),
        ("mechanical_power_kW", power),
        ("hydraulic_power_kW", hydraulic),
    ):
        rows[name, "all"] = statistics(x)
        rows.update(zip([(name, c) for c in CORNERS], statistics(x, 0).T))
        if name in ("flow_L_min", "mechanical_power_kW", "hydraulic_power_kW"):
            rows[name, "total"] = statistics(x.sum(axis=1))
    table = pd.DataFrame(
        list(rows.values()),
        columns=list(STATISTICS),
        index=pd.MultiIndex.from_tuples(rows, names=["quantity", "corner"]),
    )
    distance = travelled_m(w, speed_m_s)
    return Sizing(
        cylinder,
        supply_pressure_bar,
        float(t[0]),
        float(t[-1]),
        distance,
        table,
        delivered_energy_kJ_100m=per_100_m_kJ(
            np.clip(power, 0, None).sum(axis=1), t, distance
        ),
        net_mechanical_energy_kJ_100m=per_100_m_kJ(
            power.sum(axis=1), t, distance
        ),
        hydraulic_energy_kJ_100m=per_100_m_kJ(
            hydraulic.sum(axis=1), t, distance
        ),
    )


@dataclass(frozen=True, eq=False)
class Suggestion:
    """The smallest standard cylinder that carries the p99 force.

    ``covers_p99_force`` is false when even the largest bore offered needs
    more than ``max_pressure_bar`` at p99; ``sizing`` is then the largest
    bore's."""

    max_pressure_bar: float
    covers_p99_force: bool
    sizing: Sizing

    @property
    def bore_mm(self) -> float:
        return 1e3 * self.sizing.cylinder.bore_m

    @property
    def rod_mm(self) -> float:
        return 1e3 * self.sizing.cylinder.rod_m

    @property
    def pressure_p99_bar(self) -> float:
        return self.sizing.p99("pressure_bar")

    @property
    def pump_flow_p99_L_min(self) -> float:
        """The four cylinders' summed flow, p99."""
        return self.sizing.p99("flow_L_min", "total")

    @property
    def hydraulic_power_p99_kW(self) -> float:
        """The supply's power at that flow, p99."""
        return self.sizing.p99("hydraulic_power_kW", "total")


def suggest_cylinder(
    log: pd.DataFrame,
    max_pressure_bar: float = MAX_WORKING_PRESSURE_BAR,
    bores_mm=STANDARD_BORES_MM,
    area_ratio: float = AREA_RATIO,
    start_s: float | None = None,
    speed_m_s: float | None = None,
) -> Suggestion:
    """The smallest of ``bores_mm`` (rod from ``area_ratio``) whose p99
    load pressure over the window, all corners pooled, is at most
    ``max_pressure_bar``; sized (:func:`cylinder_sizing`) with the supply
    at that pressure, so that it covers the p99 demand."""
    force = corner_array(window_frame(log, start_s), "cylinder_force_{}_N")
    candidates = [
        Cylinder.with_area_ratio(1e-3 * b, area_ratio)
        for b in sorted(bores_mm)
    ]
    fits = [
        np.percentile(c.pressure_bar(force), 99) <= max_pressure_bar
        for c in candidates
    ]
    chosen = candidates[fits.index(True)] if any(fits) else candidates[-1]
    return Suggestion(
        max_pressure_bar,
        any(fits),
        cylinder_sizing(log, chosen, max_pressure_bar, start_s, speed_m_s),
    )


def sizing_table(sizing: Sizing) -> pd.DataFrame:
    """A tidy table of a sizing for a report or notebook: columns
    ``quantity`` (unit in the name), ``corner``, ``statistic`` and
    ``value``; the cylinder, supply, distance and energies as rows with
    corner ``total`` and statistic ``value``."""
    stats = (
        sizing.table.rename_axis(columns="statistic")
        .stack()
        .rename("value")
        .reset_index()
    )
    scalars = {
        "bore_mm": 1e3 * sizing.cylinder.bore_m,
        "rod_mm": 1e3 * sizing.cylinder.rod_m,
        "supply_pressure_bar": sizing.supply_pressure_bar,
        "travelled_m": sizing.travelled_m,
        "delivered_energy_kJ_100m": sizing.delivered_energy_kJ_100m,
        "net_mechanical_energy_kJ_100m": sizing.net_mechanical_energy_kJ_100m,
        "hydraulic_energy_kJ_100m": sizing.hydraulic_energy_kJ_100m,
    }
    return pd.concat(
        [
            stats,
            pd.DataFrame(
                {
                    "quantity": list(scalars),
                    "corner": "total",
                    "statistic": "value",
                    "value": list(scalars.values()),
                }
            ),
        ],
        ignore_index=True,
    )
