"""The fast tire tier against the hydroelastic reference: speed and the
headline metrics of one run, paired in one process.

Runs one scenario (default: the paper's 35 s baseline aggressive run,
5.36 m/s, boom control on, the booms through the ground) with each tire
tier in turn, ``--repeat`` times, alternating, so both see the same
spells of a shared machine. Prints, per tier, the best whole-call wall
time of ``simulate`` (build, initialisation, the run and the RunLog) and
its real-time factor, the ratio reference / fast, and the headline metrics
side by side. ``--optimized`` puts the optimization tires on the same tier.

    python benchmarks/tire_tiers.py [--repeat 2]
        [--scenario suspension=baseline,terrain=aggressive,...] [--optimized]
"""

import argparse
import time

import comfort_bands

from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.scenario import load_scenario
from sprayer_drake.sim.simulate import simulate
from sprayer_drake.study.report.tiers import HEADLINE_METRICS

PAPER_BASELINE_AGGRESSIVE = dict(
    comfort_bands.PAPER_BASELINE_AGGRESSIVE, boom_ground_contact=False
)
"""The paper's baseline aggressive run, the booms through the ground as
the paper study has them."""
HEADLINE = HEADLINE_METRICS
"""The study report's Tire tiers metrics (a metric a run lacks is left out)."""
TIERS = ("hydroelastic", "radial_spring")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--scenario", default="")
    parser.add_argument("--optimized", action="store_true")
    args = parser.parse_args()
    base = {
        **PAPER_BASELINE_AGGRESSIVE,
        **comfort_bands.overrides(args.scenario),
    }
    best = {t: float("inf") for t in TIERS}
    metrics = {}
    for _ in range(args.repeat):
        for tier in TIERS:
            overrides = dict(base, tire={"model": tier})
            if args.optimized:
                overrides["optimization"] = {"tire": {"model": tier}}
            scenario = load_scenario(None, overrides)
            t0 = time.perf_counter()
            log = simulate(scenario)
            wall = time.perf_counter() - t0
            best[tier] = min(best[tier], wall)
            metrics[tier] = compute_metrics(log)
    duration = base["duration_s"]
    for tier in TIERS:
        print(
            f"{tier:14s} best wall {best[tier]:7.1f} s, the simulate call's "
            f"real-time factor {duration / best[tier]:.2f}"
        )
    print(
        f"speed-up (reference / fast): {best[TIERS[0]] / best[TIERS[1]]:.2f}"
    )
    ref, fast = (metrics[t] for t in TIERS)
    for name in HEADLINE:
        if name in ref and name in fast and ref[name]:
            change = 100.0 * (fast[name] / ref[name] - 1.0)
            print(
                f"{name:28s} {ref[name]:12.4g} {fast[name]:12.4g} "
                f"({change:+.1f} %)"
            )


if __name__ == "__main__":
    main()
