"""Speed of the flat-ground run: hydroelastic tires vs point contact.

Prints the real-time factor (simulated seconds per wall second) of the
baseline machine standing on flat ground with compliant-hydroelastic tires on
the rigid-hydroelastic terrain (terrain ``flat``, a two-triangle mesh), and
of the same model with point contact (the tire cylinders on a rigid Box,
terrain ``flat_box``), both measured in this one process, and their ratio.
Each run is built, initialised and warmed up for ``--warmup`` simulated
seconds before ``--seconds`` are timed, so the figure is the steady
per-step cost, not parsing or mesh generation.

    python benchmarks/flat_speed.py [--seconds 4] [--warmup 0.5] [--repeat 2]
"""

import argparse
import time

from pydrake.systems.analysis import Simulator

from sprayer_drake.scenario import Scenario, default_plant_config
from sprayer_drake.sim.diagram import build_diagram


def real_time_factor(contact_model: str, seconds: float, warmup: float):
    plant = default_plant_config()
    plant.contact_model = contact_model
    terrain = "flat" if contact_model == "hydroelastic" else "flat_box"
    scenario = Scenario(
        terrain=terrain, duration_s=warmup + seconds, plant=plant
    )
    t0 = time.perf_counter()
    built = build_diagram(scenario)
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    build_s = time.perf_counter() - t0
    simulator.AdvanceTo(warmup)
    t1 = time.perf_counter()
    simulator.AdvanceTo(warmup + seconds)
    wall = time.perf_counter() - t1
    return seconds / wall, build_s


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--warmup", type=float, default=0.5)
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()

    best = {}
    for _ in range(args.repeat):
        for model in ("hydroelastic", "point"):
            rtf, build_s = real_time_factor(model, args.seconds, args.warmup)
            if rtf > best.get(model, (0, 0))[0]:
                best[model] = (rtf, build_s)
    p = default_plant_config()
    print(
        f"flat ground, baseline, time step {p.time_step * 1e3:g} ms, "
        f"{p.discrete_contact_approximation}, {args.seconds:g} s timed "
        f"after {args.warmup:g} s warm-up, best of {args.repeat}"
    )
    for model, (rtf, build_s) in best.items():
        print(
            f"  {model:12s} real-time factor {rtf:6.2f}  "
            f"({1 / rtf:5.2f} s wall per simulated s; build "
            f"{build_s:4.2f} s)"
        )
    ratio = best["hydroelastic"][0] / best["point"][0]
    print(
        f"  hydroelastic / point real-time factor: {ratio:.2f} "
        f"(hydroelastic costs {1 / ratio:.2f}x point contact)"
    )


if __name__ == "__main__":
    main()
