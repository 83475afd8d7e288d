"""Where the comfort signal's energy sits, and which numerical source puts
it there.

Runs one scenario (default: the paper's baseline aggressive run, 35 s at
5.36 m/s) once per variant given with ``--variant NAME:key=value,...``
(scenario overrides) and prints, per variant, the paper's equation 1 (the
unweighted comfort RMS) split into 0-20 / 20-80 / 80-250 Hz for each cab
axis and in total (the squares of the bands add up to the square of the
whole), the share of the mean square above 80 Hz, the largest spectral
line above 80 Hz, and ISO 2631-1's a_v. A 100 Hz line that goes away when
a 100 Hz zero-order hold is replaced names its source.

    python benchmarks/comfort_bands.py \\
        --variant zoh:boom_controller.setpoint_hold=zero_order \\
        --variant foh:boom_controller.setpoint_hold=first_order \\
        [--scenario suspension=baseline,terrain=aggressive,...]
"""

import argparse
import time

import numpy as np
import yaml
from fidelity import BANDS_HZ, band_rms

from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.scenario import load_scenario
from sprayer_drake.sim.simulate import simulate

PAPER_BASELINE_AGGRESSIVE = {
    "suspension": "baseline",
    "terrain": "aggressive",
    "speed_m_s": 5.36,
    "duration_s": 35.0,
    "boom_control": True,
    "boom_target_height_m": 1.27,
    "metrics_start_s": 5.0,
}


def overrides(text: str) -> dict:
    """``key=value,key=value`` (values read as YAML) as a mapping."""
    out = {}
    for item in filter(None, text.split(",")):
        key, _, value = item.partition("=")
        out[key.strip()] = yaml.safe_load(value)
    return out


def line_above(acc, fs: float, above_hz: float = 80.0) -> tuple[float, float]:
    """(frequency [Hz], RMS [m/s^2]) of the largest spectral line above
    ``above_hz``, summed over +/-1 Hz around it."""
    a = np.asarray(acc, float) - np.mean(acc)
    power = 2.0 * np.abs(np.fft.rfft(a)) ** 2 / len(a) ** 2
    f = np.fft.rfftfreq(len(a), 1.0 / fs)
    high = f > above_hz
    peak = f[high][np.argmax(power[high])]
    near = np.abs(f - peak) <= 1.0
    return float(peak), float(np.sqrt(power[near].sum()))


def measure(scenario_overrides: dict) -> dict:
    scenario = load_scenario(None, scenario_overrides)
    t0 = time.perf_counter()
    log = simulate(scenario)
    wall = time.perf_counter() - t0
    m = compute_metrics(log)
    w = log[log["time_s"] >= scenario.metrics_start_s]
    fs = 1.0 / scenario.log_period_s
    out = {
        "wall_s": wall,
        "eq1": m["rms_accel_comfort_m_s2"],
        "av": m["iso2631_av_m_s2"],
        "bands": {},
        "lines": {},
    }
    for axis in "xyz":
        acc = w[f"cab_acc_{axis}_m_s2"].to_numpy()
        out["bands"][axis] = band_rms(acc, fs)
        out["lines"][axis] = line_above(acc, fs)
    out["bands"]["total"] = [
        float(np.sqrt(sum(out["bands"][a][i] ** 2 for a in "xyz")))
        for i in range(len(BANDS_HZ))
    ]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--scenario",
        default="",
        help="overrides of the paper's baseline aggressive run",
    )
    ap.add_argument(
        "--variant",
        action="append",
        required=True,
        metavar="NAME:key=value,...",
    )
    args = ap.parse_args()
    base = dict(PAPER_BASELINE_AGGRESSIVE, **overrides(args.scenario))
    results = {}
    for spec in args.variant:
        name, _, text = spec.partition(":")
        results[name] = measure(dict(base, **overrides(text)))
        print(f"{name}: done in {results[name]['wall_s']:.0f} s", flush=True)
    bands = [f"{lo:g}-{hi:g} Hz" for lo, hi in BANDS_HZ]
    print(
        "\n| variant | axis | "
        + " | ".join(bands)
        + " | share above 80 Hz | largest line above 80 Hz |"
    )
    print("|---|---|" + "---|" * (len(bands) + 2))
    for name, r in results.items():
        for axis in ("x", "y", "z", "total"):
            b = r["bands"][axis]
            share = b[-1] ** 2 / sum(v * v for v in b)
            line = (
                ""
                if axis == "total"
                else f"{r['lines'][axis][0]:.1f} Hz, {r['lines'][axis][1]:.3f}"
                " m/s²"
            )
            print(
                f"| {name} | {axis} | "
                + " | ".join(f"{v:.4f}" for v in b)
                + f" | {100 * share:.1f} % | {line} |"
            )
    print("\n| variant | eq. 1 [m/s²] | ISO a_v [m/s²] | wall [s] |")
    print("|---|---|---|---|")
    for name, r in results.items():
        print(
            f"| {name} | {r['eq1']:.4f} | {r['av']:.4f} | {r['wall_s']:.0f} |"
        )


if __name__ == "__main__":
    main()
