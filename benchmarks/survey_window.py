"""Cost of a pass across a large DEM: 1 km² at 0.1 m (10^8 cells).

Writes a tiled, deflate-compressed float32 GeoTIFF of 10,000 x 10,000
pixels (a smooth field, block by block, so the writer never holds it
whole), then in fresh processes reads a 200 m pass (38 m wide, 0.1 x
0.2 m) across its middle, and, as the reference in the same kind of
process, the whole raster into memory. Reports the wall time and the peak
resident memory of each (ru_maxrss, over the process's after its
imports), and how many cells the pass read.

    python benchmarks/survey_window.py [--size 10000] [--keep DIR]
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

READER = r"""
import json, resource, sys, time
import numpy as np
import rasterio
import yaml
from sprayer_drake.terrain.specs import load_terrain
path, what = sys.argv[1], sys.argv[2]
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t0 = time.perf_counter()
if what == "pass":
    terrain = load_terrain(path)
    cells = terrain.provenance["window_cells_read"]
else:
    with rasterio.open(path) as src:
        cells = int(src.read(1).size)
wall = time.perf_counter() - t0
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"wall_s": wall, "peak_rss_mb": (after - before) / 1024,
                  "cells": cells}))
"""


def write_dem(path: Path, size: int) -> None:
    import rasterio
    from rasterio.transform import from_origin
    from rasterio.windows import Window

    with rasterio.open(
        path,
        "w",
        driver="GTiff",
        width=size,
        height=size,
        count=1,
        dtype="float32",
        crs="EPSG:32615",
        transform=from_origin(450_000.0, 4_651_000.0, 0.1, 0.1),
        tiled=True,
        blockxsize=512,
        blockysize=512,
        compress="deflate",
        predictor=3,
        BIGTIFF="YES",
    ) as dst:
        cols = np.arange(size) * 0.1
        for row0 in range(0, size, 512):
            rows = (row0 + np.arange(min(512, size - row0))) * 0.1
            block = 300.0 + 0.5 * np.sin(cols[None, :] / 17.0) * np.cos(
                rows[:, None] / 23.0
            )
            dst.write(
                block.astype("float32"),
                1,
                window=Window(0, row0, size, len(rows)),
            )


def measure(spec: str, what: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", READER, spec, what],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=10_000)
    ap.add_argument("--keep", metavar="DIR")
    args = ap.parse_args()
    folder = Path(args.keep or tempfile.mkdtemp(prefix="sd-survey-"))
    folder.mkdir(parents=True, exist_ok=True)
    dem = folder / "dem.tif"
    t0 = time.perf_counter()
    if not dem.exists():
        write_dem(dem, args.size)
    print(
        f"DEM {args.size} x {args.size} at 0.1 m ({args.size**2:.2e} "
        f"cells, {dem.stat().st_size / 1e6:.0f} MB on disk) written in "
        f"{time.perf_counter() - t0:.1f} s"
    )
    half = args.size * 0.05
    spec = folder / "pass.yaml"
    spec.write_text(
        "kind: geotiff\nfile: dem.tif\npass:\n"
        f"  start: [{450_000.0 + half - 100:.1f}, {4_651_000.0 - half:.1f}]\n"
        "  heading_deg: 90\n  length_m: 200\n"
    )
    one_pass = measure(str(spec), "pass")
    whole = measure(str(dem), "whole")
    print(
        f"pass (200 m x 38 m at 0.1 x 0.2 m): {one_pass['wall_s']:.2f} s, "
        f"peak RSS +{one_pass['peak_rss_mb']:.0f} MB, "
        f"{one_pass['cells']:,} cells read"
    )
    print(
        f"whole raster, for reference: {whole['wall_s']:.2f} s, peak RSS "
        f"+{whole['peak_rss_mb']:.0f} MB, {whole['cells']:,} cells"
    )
    print(
        f"ratio: {one_pass['wall_s'] / whole['wall_s']:.3f} of the time, "
        f"{one_pass['peak_rss_mb'] / whole['peak_rss_mb']:.3f} of the memory"
    )


if __name__ == "__main__":
    main()
