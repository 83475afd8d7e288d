"""What the active suspension's controllers cost per simulated second,
against the whole run's wall time.

Each controller runs the aggressive terrain with the default actuator in
this one process (and the passive baseline beside them, for the whole
run's ratio). The time inside the controller's output (its one Python call
per control period) and inside the active struts' limits (one per plant
step) is accumulated by a profile hook on those methods' code
(``callback_timer.py``; nothing is wrapped or replaced); the
shares are of the ``simulate`` call's wall time (build, run, RunLog).

    python benchmarks/active_controller_cost.py [--duration 12] [--repeat 1]
"""

import argparse
import time

from callback_timer import CallbackTimer

from sprayer_drake.scenario import Scenario
from sprayer_drake.scenario.config import ACTIVE_CONTROLLERS
from sprayer_drake.sim.simulate import simulate
from sprayer_drake.suspension import active_control, actuator

TIMED = {
    "controller": [
        (active_control.DampingHookController, "_calc"),
        (active_control.LqrController, "_calc"),
        (active_control.PreviewLqrController, "_calc"),
    ],
    "struts": [(actuator.ActiveStrut, "_calc")],
}
TIMER = CallbackTimer(TIMED)


def timed_run(suspension: str, controller: str, duration_s: float):
    scenario = Scenario(
        suspension=suspension,
        terrain="aggressive",
        speed_m_s=5.36,
        duration_s=duration_s,
    )
    scenario.active.control.controller = controller
    TIMER.reset()
    t0 = time.perf_counter()
    with TIMER:
        simulate(scenario)
    wall = time.perf_counter() - t0
    return wall, {name: TIMER.total.get(name, 0.0) for name in TIMED}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=12.0)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    rows = {}
    for _ in range(args.repeat):
        for suspension, controller in [("baseline", "-")] + [
            ("active", c) for c in ACTIVE_CONTROLLERS
        ]:
            wall, parts = timed_run(suspension, controller, args.duration)
            best = rows.get(controller)
            if best is None or wall < best[0]:
                rows[controller] = (wall, parts)
    base = rows["-"][0]
    print(
        f"aggressive, {args.duration:g} s simulated, best of "
        f"{args.repeat} (wall time of simulate: build, run, RunLog)"
    )
    print(
        f"  {'controller':12s} {'wall [s]':>9s} {'/ baseline':>10s} "
        f"{'controller':>11s} {'[ms/sim s]':>10s} {'struts':>8s}"
    )
    for controller, (wall, parts) in rows.items():
        c, s = parts["controller"], parts["struts"]
        print(
            f"  {controller:12s} {wall:9.1f} {wall / base:10.3f} "
            f"{100 * c / wall:10.1f}% {1e3 * c / args.duration:10.1f} "
            f"{100 * s / wall:7.1f}%"
        )


if __name__ == "__main__":
    main()
