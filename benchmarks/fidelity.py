"""Fidelity of the fast default against the fine reference configuration.

Runs the paper's four runs (baseline and optimized on the single ramp at
4.47 m/s for 25 s and on the aggressive terrain at 5.36 m/s for 35 s, boom
control on) once with the scenario defaults (the fast default) and once
with the reference configuration (:data:`REFERENCE`: finer tire mesh,
smaller time step, the fine terrain grid, 2 ms logging), and prints the
headline metrics of both and their difference in percent. The metrics of
each run are stored in ``--out`` (one JSON per run), so a second call reuses
them (``--fresh`` runs again).

    python benchmarks/fidelity.py [--out /tmp/sd-fidelity] [--only fast]
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.scenario import load_scenario
from sprayer_drake.sim.simulate import simulate

RUNS = {
    "baseline_single_ramp": dict(
        suspension="baseline",
        terrain="single_ramp",
        speed_m_s=4.47,
        duration_s=25.0,
    ),
    "baseline_aggressive": dict(
        suspension="baseline",
        terrain="aggressive",
        speed_m_s=5.36,
        duration_s=35.0,
    ),
    "optimized_single_ramp": dict(
        suspension="optimized",
        terrain="single_ramp",
        speed_m_s=4.47,
        duration_s=25.0,
    ),
    "optimized_aggressive": dict(
        suspension="optimized",
        terrain="aggressive",
        speed_m_s=5.36,
        duration_s=35.0,
    ),
}
REFERENCE = {
    "plant.time_step": 0.0005,
    "log_period_s": 0.002,
    "tire.resolution_hint_m": 0.05,
    "optimization.tire.resolution_hint_m": 0.01,
    "terrain_grid": "dx=0.1:dy=0.2",
}
"""The reference: tire mesh hint 0.05 m (a quarter of the default), 0.5 ms
time step (a quarter of the default; 1 ms is not converged in the comfort
RMS: benchmarks/convergence.py, docs/performance.md), the aggressive field
on its old 0.1 x 0.2 m grid, 2 ms logging (500 Hz)."""
FLOOR = {
    "max_tire_load_N": 1.0,
    "rms_accel_comfort_m_s2": 1e-3,
    "boom_height_std_mm": 1.0,
    "stroke_in_range_pct_101_6": 0.01,
    "stroke_in_range_pct_152_4": 0.01,
    "peak_roll_deg": 0.01,
}
"""Absolute differences below these are under the metrics' resolution and
not turned into percentages (the optimized machine on the single ramp holds
roll to 1e-4 deg and its right boom to 0.07 mm)."""
FAST_OVERRIDES: dict = {}
"""Overrides of the fast configuration (``--set``); none: the defaults."""
METRICS = (
    "max_tire_load_N",
    "rms_accel_comfort_m_s2",
    "boom_height_std_mm",
    "stroke_in_range_pct_101_6",
    "stroke_in_range_pct_152_4",
    "peak_roll_deg",
)


def overrides_for(config: str, run: dict) -> dict:
    o = dict(
        run, boom_control=True, boom_target_height_m=1.27, metrics_start_s=5.0
    )
    if config == "fast":
        o.update(FAST_OVERRIDES)
    if config == "reference":
        ref = dict(REFERENCE)
        grid = ref.pop("terrain_grid")
        if o["terrain"] == "aggressive":
            o["terrain"] = f"aggressive:{grid}"
        o.update(ref)
    return o


FAST_LOG_PERIOD_S = 0.004
"""The 4 ms option's log period: the reference is also evaluated as if
logged this often (the comfort RMS depends on the log rate)."""


def headline(log, start_s: float) -> dict:
    m = compute_metrics(log, start_s)
    w = log[log["time_s"] >= start_s]
    m["peak_roll_deg"] = float(w["chassis_roll_deg"].abs().max())
    return m


def resample(log, step: int):
    """Every ``step``-th row (``step`` even), with the cab accelerations the
    RunLog would compute from velocities sampled that often: np.gradient
    over 2*step fine intervals equals the mean of the fine central
    differences at k-step+1, k-step+3, ..., k+step-1."""
    coarse = log.iloc[::step].copy()
    offsets = np.arange(-step + 1, step, 2)
    for axis in "xyz":
        a = log[f"cab_acc_{axis}_m_s2"].to_numpy()
        idx = np.arange(0, len(a), step)
        k = np.clip(idx[:, None] + offsets[None, :], 0, len(a) - 1)
        coarse[f"cab_acc_{axis}_m_s2"] = a[k].mean(axis=1)
    return coarse


BANDS_HZ = ((0.0, 20.0), (20.0, 80.0), (80.0, 250.0))
"""Bands of the comfort RMS split: the ride band, the rest of ISO 2631-1's
0.5-80 Hz range, and the band up to the 500 Hz log's Nyquist frequency (the
controllers' 100 Hz updates sit in it)."""


def band_rms(acc, fs: float, bands=BANDS_HZ) -> list[float]:
    """RMS [m/s^2] of the zero-mean ``acc`` (sampled at ``fs`` [Hz]) in each
    band [Hz] (lower edge inclusive; the last band includes Nyquist), from
    its one-sided power spectrum: the squares sum to the square of the
    zero-mean RMS (Parseval)."""
    a = np.asarray(acc, float) - np.mean(acc)
    power = np.abs(np.fft.rfft(a)) ** 2 / len(a) ** 2
    power[1:] *= 2.0
    if len(a) % 2 == 0:
        power[-1] /= 2.0
    f = np.fft.rfftfreq(len(a), 1.0 / fs)
    return [
        float(np.sqrt(power[(f >= lo) & ((f < hi) | (hi >= f[-1]))].sum()))
        for lo, hi in bands
    ]


def comfort_bands(log, start_s: float) -> list[float]:
    """The comfort RMS (paper eq. 1, root of the sum of squares over the
    three cab axes) in each of :data:`BANDS_HZ` [m/s^2]."""
    w = log[log["time_s"] >= start_s]
    fs = 1.0 / float(np.median(np.diff(w["time_s"])))
    per_axis = np.array([band_rms(w[f"cab_acc_{a}_m_s2"], fs) for a in "xyz"])
    return np.sqrt((per_axis**2).sum(axis=0)).tolist()


def run_one(
    config: str, name: str, out: Path, fresh: bool, extra: dict | None = None
) -> dict:
    """Metrics of run ``name`` in ``config`` (with ``extra`` overrides),
    from ``out`` if it was run before. Files are named by configuration,
    run, time step and log period, so the same run asked for twice is run
    once (other ``extra`` overrides need their own ``out``)."""
    overrides = overrides_for(config, RUNS[name])
    overrides.update(extra or {})
    scenario = load_scenario(None, overrides)
    step_ms = (
        f"{scenario.plant.time_step * 1e3:g}ms_log"
        f"{scenario.log_period_s * 1e3:g}ms"
    )
    path = out / f"{config}_{name}_{step_ms}.json"
    if path.is_file() and not fresh:
        return json.loads(path.read_text())
    t0 = time.perf_counter()
    log = simulate(scenario)
    wall = time.perf_counter() - t0
    m = headline(log, scenario.metrics_start_s)
    m["comfort_bands_m_s2"] = comfort_bands(log, scenario.metrics_start_s)
    if scenario.log_period_s < FAST_LOG_PERIOD_S:
        # the same run as a 250 Hz record (the fast default's log rate)
        step = int(round(FAST_LOG_PERIOD_S / scenario.log_period_s))
        m["at_fast_log_rate"] = headline(
            resample(log, step), scenario.metrics_start_s
        )
    m["wall_s"] = wall
    m["sim_wall_s"] = log.attrs["wall_time_s"]
    out.mkdir(parents=True, exist_ok=True)
    log.to_parquet(path.with_suffix(".parquet"))
    path.write_text(json.dumps(m, indent=1))
    print(f"  {config} {name} ({step_ms}): {wall:.1f} s wall", flush=True)
    return m


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="/tmp/sd-fidelity")
    ap.add_argument("--only", choices=("fast", "reference"))
    ap.add_argument("--runs", default=",".join(RUNS))
    ap.add_argument("--fresh", action="store_true")
    ap.add_argument(
        "--set",
        nargs="*",
        default=[],
        help="overrides of the fast configuration, dotted=value"
        " (e.g. plant.time_step=0.004 log_period_s=0.004)",
    )
    args = ap.parse_args()
    out = Path(args.out)
    for item in args.set:
        key, value = item.split("=", 1)
        try:
            value = float(value)
        except ValueError:
            pass
        FAST_OVERRIDES[key] = value
    configs = [args.only] if args.only else ["reference", "fast"]
    runs = args.runs.split(",")
    results = {
        c: {n: run_one(c, n, out, args.fresh) for n in runs} for c in configs
    }
    if len(configs) < 2:
        return
    print(
        "\n| run | metric | reference (500 Hz log) | reference (at the "
        "fast log rate) | fast | fast vs reference (same log rate) | fast "
        "vs reference (500 Hz) |"
    )
    print("|---|---|---|---|---|---|---|")
    worst = 0.0
    for n in runs:
        ref = results["reference"][n]
        fast_log = load_scenario(None, overrides_for("fast", RUNS[n]))
        ref250 = (
            ref.get("at_fast_log_rate", ref)
            if fast_log.log_period_s >= FAST_LOG_PERIOD_S
            else ref
        )
        fast = results["fast"][n]
        for key in METRICS:
            cells = []
            for r in (ref250, ref):
                diff = fast[key] - r[key]
                if abs(diff) < FLOOR[key]:
                    cells.append(f"({diff:+.2g} abs, below {FLOOR[key]:g})")
                    continue
                pct = 100.0 * diff / abs(r[key])
                cells.append(f"{pct:+.2f} %")
                if r is ref250:
                    worst = max(worst, abs(pct))
            print(
                f"| {n} | {key} | {ref[key]:.4g} | {ref250[key]:.4g} | "
                f"{fast[key]:.4g} | {cells[0]} | {cells[1]} |"
            )
    walls = {c: sum(results[c][n]["wall_s"] for n in runs) for c in configs}
    print(
        f"\nlargest difference against the reference at the same log rate:"
        f" {worst:.2f} %; wall for the {len(runs)} runs: reference "
        f"{walls['reference']:.0f} s, fast {walls['fast']:.0f} s"
    )


if __name__ == "__main__":
    main()
