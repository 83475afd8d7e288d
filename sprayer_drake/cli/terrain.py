"""``sprayer-drake terrain show``: draw a terrain."""

import argparse
import os
import tempfile
from pathlib import Path

from sprayer_drake.cli.exit_codes import EXIT_OK
from sprayer_drake.core.errors import InputError
from sprayer_drake.core.figure import save_png
from sprayer_drake.core.files import writable_folder
from sprayer_drake.terrain.plot import terrain_figure
from sprayer_drake.terrain.specs import load_terrain


def run_terrain_show(args: argparse.Namespace) -> int:
    """Draw the terrain the options name; return the exit code."""
    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise InputError(
            "--out must name a .png file", source="command line", field="--out"
        )
    if out.is_dir():
        raise InputError(
            f"{out} is a folder, not a .png file",
            source="command line",
            field="--out",
        )
    writable_folder(out.parent)
    terrain = load_terrain(args.spec)
    x_range = None
    if args.x_range is not None:
        x_range = tuple(args.x_range)
        if not x_range[0] < x_range[1]:
            raise InputError(
                "--x-range needs MIN < MAX",
                source="command line",
                field="--x-range",
            )
    with tempfile.TemporaryDirectory(
        dir=out.parent if out.parent.exists() else None
    ) as tmp:
        save_png(terrain_figure(terrain, x_range), Path(tmp) / out.name)
        out.parent.mkdir(parents=True, exist_ok=True)
        os.replace(Path(tmp) / out.name, out)
    e = terrain.extent
    print(
        f"{terrain.name}: x {e.x_min:g}..{e.x_max:g} m, y {e.y_min:g}.."
        f"{e.y_max:g} m, height {terrain.z.min() * 1e3:.0f}.."
        f"{terrain.z.max() * 1e3:.0f} mm -> {out}"
    )
    return EXIT_OK
