"""Pictures of a terrain: plan view and the profiles under the wheel tracks."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sprayer_drake.terrain import GridTerrain  # noqa: E402
from sprayer_drake.terrain_library import TRACK_HALF_M  # noqa: E402

PLAN_PIXELS = (1600, 400)
"""Plan view sampling (x, y): height() on a regular grid of this size."""


def plot_terrain(terrain: GridTerrain, out: Path,
                 x_range: tuple[float, float] | None = None) -> Path:
    """Plan view (height colour map, wheel tracks dashed) over the profiles
    under the left and right wheel tracks; written as a PNG to ``out``."""
    e = terrain.extent
    x0, x1 = x_range or (max(e.x_min, -20.0), min(e.x_max, 250.0))
    x = np.linspace(x0, x1, PLAN_PIXELS[0])
    y = np.linspace(e.y_min, e.y_max, PLAN_PIXELS[1])
    X, Y = np.meshgrid(x, y)
    Z = terrain.height(X, Y)

    fig, (plan, profile) = plt.subplots(
        2, 1, figsize=(11, 6.5), sharex=True,
        gridspec_kw={"height_ratios": [1.2, 1]}, constrained_layout=True)
    image = plan.pcolormesh(x, y, Z * 1e3, shading="auto", cmap="terrain")
    fig.colorbar(image, ax=plan, label="height [mm]")
    for side, yt in (("left", TRACK_HALF_M), ("right", -TRACK_HALF_M)):
        plan.axhline(yt, color="k", ls="--", lw=0.8)
        profile.plot(x, terrain.height(x, np.full_like(x, yt)) * 1e3,
                     label=f"{side} wheel track (y = {yt:+.3f} m)")
    plan.axhspan(-terrain.mesh_half_width_m, terrain.mesh_half_width_m,
                 color="w", alpha=0.12, lw=0)
    plan.set_ylabel("y (left) [m]")
    plan.set_title(f"{terrain.name}: {terrain.description}", fontsize=9)
    profile.set_xlabel("x (direction of travel) [m]")
    profile.set_ylabel("height [mm]")
    profile.grid(True, alpha=0.3)
    profile.legend(loc="best", fontsize=8)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
