"""What logging rate the metrics need: every metric of finished runs
recomputed from their 500 Hz RunLog resampled to a coarser log.

For each run folder of a study's output (``OUT/runs/*`` with a
``log.parquet`` logged every 2 ms), the RunLog is resampled as a log at
``--factor`` times the period would have recorded it (``fidelity.resample``:
every k-th row, with the cab accelerations the RunLog would differentiate
from velocities sampled that often), at each of the k phases, and every
metric is computed again. Printed: per metric, the largest relative change
over the runs and phases, and where it is. No simulation is run.

    python benchmarks/log_rate.py results/paper_2023 [--factor 2] [--top 30]
"""

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from fidelity import resample

from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.results.store import read_json

HEADLINE = (
    "max_tire_load_N",
    "rms_accel_comfort_m_s2",
    "iso2631_av_m_s2",
    "boom_height_std_mm",
    "stroke_in_range_pct_101_6",
    "corner_height_rms_mm",
    "roll_peak_deg",
)


def changes(folder: Path, factor: int) -> dict[str, tuple[float, float]]:
    """Per metric of the run in ``folder``: (the 500 Hz value, the largest
    relative change [%] over the ``factor`` phases of the coarser log)."""
    log = pd.read_parquet(folder / "log.parquet")
    start = float(
        (read_json(folder / "run.json") or {}).get("metrics_start_s", 5.0)
    )
    fine = compute_metrics(log, start)
    out = {}
    for phase in range(factor):
        coarse = compute_metrics(
            resample(log.iloc[phase:].reset_index(drop=True), factor), start
        )
        for key, value in fine.items():
            if (
                not isinstance(value, (int, float))
                or abs(value) < 1e-12
                or key not in coarse
            ):
                continue
            change = 100.0 * (coarse[key] - value) / abs(value)
            if abs(change) >= abs(out.get(key, (value, 0.0))[1]):
                out[key] = (value, change)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="a study's output folder")
    ap.add_argument(
        "--factor",
        type=int,
        default=2,
        help="coarser log period / 2 ms (even)",
    )
    ap.add_argument("--top", type=int, default=30)
    args = ap.parse_args()
    if args.factor % 2:
        ap.error("--factor must be even (the cab acceleration resampling)")
    worst: dict[str, tuple[float, str, float]] = {}
    for folder in sorted(Path(args.out, "runs").iterdir()):
        if not (folder / "log.parquet").is_file():
            continue
        dt = float(
            np.median(
                np.diff(
                    pd.read_parquet(
                        folder / "log.parquet", columns=["time_s"]
                    )["time_s"]
                )
            )
        )
        if abs(dt - 0.002) > 1e-9:
            print(f"  {folder.name}: logged every {dt * 1e3:g} ms, skipped")
            continue
        for key, (value, change) in changes(folder, args.factor).items():
            if abs(change) >= abs(worst.get(key, (0.0, "", 0.0))[0]):
                worst[key] = (change, folder.name, value)
    hz = 500.0 / args.factor
    print(
        f"\nevery metric at {hz:g} Hz against 500 Hz: the largest change "
        "over the runs and phases\n"
    )
    print("| metric | largest change | run | value at 500 Hz |")
    print("|---|---|---|---|")
    rows = sorted(worst.items(), key=lambda kv: -abs(kv[1][0]))
    shown = [r for r in rows if r[0] in HEADLINE] + [
        r for r in rows[: args.top] if r[0] not in HEADLINE
    ]
    for key, (change, run, value) in shown:
        name = f"**{key}**" if key in HEADLINE else key
        print(f"| {name} | {change:+.2f} % | {run} | {value:.5g} |")


if __name__ == "__main__":
    main()
