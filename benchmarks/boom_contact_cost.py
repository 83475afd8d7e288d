"""What boom ground contact costs: the baseline aggressive run with
``boom_ground_contact`` on against the same run with it off.

Both configurations are simulated in this one process, alternating, each
``--repeat`` times; the figure is the ratio of the best wall times of the
whole ``simulate`` call (build, run, RunLog), so the RunLog's evaluation of
the contact law on the logged states is part of the cost. Also printed:
the strikes the contact-on run had, so the cost is that of a run in which
the booms do meet the ground.

    python benchmarks/boom_contact_cost.py [--duration 35] [--repeat 2]
"""

import argparse
import time

from sprayer_drake.analysis.metrics import compute_metrics
from sprayer_drake.scenario import Scenario
from sprayer_drake.sim.simulate import simulate


def timed_run(contact: bool, duration_s: float):
    scenario = Scenario(
        suspension="baseline",
        terrain="aggressive",
        speed_m_s=5.36,
        duration_s=duration_s,
        boom_ground_contact=contact,
    )
    t0 = time.perf_counter()
    log = simulate(scenario)
    return time.perf_counter() - t0, compute_metrics(log)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=35.0)
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()

    best, metrics = {}, {}
    for _ in range(args.repeat):
        for contact in (False, True):
            wall, m = timed_run(contact, args.duration)
            best[contact] = min(wall, best.get(contact, float("inf")))
            metrics[contact] = m
    on = metrics[True]
    strikes = sum(
        v for k, v in on.items() if k.startswith("boom_strike_count_")
    )
    print(
        f"baseline, aggressive, {args.duration:g} s, best of "
        f"{args.repeat} (wall time of simulate: build, run, RunLog)"
    )
    print(f"  contact off  {best[False]:7.1f} s")
    print(
        f"  contact on   {best[True]:7.1f} s   ({strikes:g} strikes over "
        f"all sensors, peak force {on.get('boom_contact_force_max_N', 0):.0f}"
        f" N at the right outer sensor)"
    )
    print(f"  on / off     {best[True] / best[False]:7.3f}")


if __name__ == "__main__":
    main()
