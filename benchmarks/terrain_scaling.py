"""Cost of terrain length: a 100 m and a 300 m ISO 8608 field.

Builds each field (2-D synthesis, then the contact-strip OBJ, written fresh
into a temporary cache; then Drake loads it into the rig), then rolls the
single-tire rig over the same 20 m stretch of each at 4.47 m/s and reports
the wall time per simulated second.
The contact cost must not grow with the terrain's length.

    python benchmarks/terrain_scaling.py [--seconds 4] [--repeat 3]
"""

import argparse
import os
import tempfile
import time

from sprayer_drake.machine.tire_rig import run_tire_rig
from sprayer_drake.terrain.iso8608 import iso8608


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    os.environ["SPRAYER_DRAKE_CACHE"] = tempfile.mkdtemp(prefix="sd-bench-")
    rows = []
    for length in (100.0, 300.0):
        t0 = time.perf_counter()
        terrain = iso8608("D", seed=1, length_m=length)
        t1 = time.perf_counter()
        path = terrain.mesh_path()
        t2 = time.perf_counter()
        walls, builds = [], []
        for _ in range(args.repeat):
            t3 = time.perf_counter()
            run = run_tire_rig(
                terrain,
                x_start_m=0.0,
                y_m=-1.524,
                speed_m_s=4.47,
                duration_s=args.seconds,
            )
            builds.append(time.perf_counter() - t3 - run.wall_s)
            walls.append(run.wall_s)
        rows.append(
            (
                length,
                t1 - t0,
                t2 - t1,
                min(builds),
                path.stat().st_size / 1e6,
                min(walls) / args.seconds,
            )
        )
    print(
        "ISO 8608 class D, 40 m wide, 0.1 x 0.2 m grid; "
        "tire rig at 4.47 m/s, "
        f"{args.seconds:g} s, best of {args.repeat}"
    )
    for length, synth, mesh, load, mb, per_s in rows:
        print(
            f"  {length:5.0f} m field: synthesis {synth:4.2f} s, OBJ "
            f"{mesh:4.2f} s ({mb:4.1f} MB), Drake load + diagram "
            f"{load:4.2f} s; {per_s:5.3f} s wall per simulated s"
        )
    print(
        f"  300 m / 100 m wall per simulated s: {rows[1][5] / rows[0][5]:.3f}"
    )


if __name__ == "__main__":
    main()
