"""Time-step convergence of the headline metrics: is the reference itself
converged?

Runs one of the fidelity benchmark's runs (``fidelity.RUNS``) at a list of
time steps, with the reference resolution (``--resolution reference``:
tire hint 0.05 m, the aggressive field on the 0.1 x 0.2 m grid) or the
default one, always logging every 2 ms (500 Hz) so the comfort RMS is
computed at the same log rate, and prints the headline metrics per step,
the ISO 2631-1 weighted vibration total value, and the unweighted comfort
RMS (paper eq. 1) split into frequency bands (the zero-mean RMS squared is
the sum over the bands, Parseval). Runs are stored as
``benchmarks/fidelity.py`` stores them, in the same ``--out``: a run either
script made is reused (``--fresh`` runs again).

    python benchmarks/convergence.py baseline_single_ramp \
        --steps 2,1,0.5 [--resolution reference|default] [--out DIR]
"""

import argparse
from pathlib import Path

from fidelity import BANDS_HZ, METRICS, RUNS, run_one


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", choices=list(RUNS))
    ap.add_argument(
        "--steps", default="2,1,0.5", help="time steps [ms], comma-separated"
    )
    ap.add_argument(
        "--resolution", choices=("reference", "default"), default="reference"
    )
    ap.add_argument(
        "--out",
        default="/tmp/sd-fidelity",
        help="shared with benchmarks/fidelity.py: the "
        "reference run is run once for both",
    )
    ap.add_argument("--fresh", action="store_true")
    args = ap.parse_args()
    steps = [float(s) * 1e-3 for s in args.steps.split(",")]
    config = "reference" if args.resolution == "reference" else "fast"
    results = {
        s: run_one(
            config,
            args.run,
            Path(args.out),
            args.fresh,
            {"plant.time_step": s, "log_period_s": 0.002},
        )
        for s in steps
    }
    keys = list(METRICS) + ["iso2631_av_m_s2"]
    labels = [f"{s * 1e3:g} ms" for s in steps]
    print(f"\n{args.run}, {args.resolution} resolution, 500 Hz log\n")
    print("| metric | " + " | ".join(labels) + " |")
    print("|---|" + "---|" * len(steps))
    for key in keys:
        print(
            f"| {key} | "
            + " | ".join(f"{results[s][key]:.5g}" for s in steps)
            + " |"
        )
    for i, (lo, hi) in enumerate(BANDS_HZ):
        print(
            f"| comfort RMS {lo:g}-{hi:g} Hz | "
            + " | ".join(
                f"{results[s]['comfort_bands_m_s2'][i]:.4g}" for s in steps
            )
            + " |"
        )
    print(
        "| wall [s] | "
        + " | ".join(f"{results[s]['wall_s']:.0f}" for s in steps)
        + " |"
    )


if __name__ == "__main__":
    main()
