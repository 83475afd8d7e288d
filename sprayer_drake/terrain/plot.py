"""Pictures of a terrain: plan view and the profiles under the wheel tracks
(an :class:`~sprayer_drake.core.figure.InlineFigure`: shown inline in
Jupyter, written with :func:`~sprayer_drake.core.figure.save_png`)."""

import numpy as np
from matplotlib.figure import Figure

from sprayer_drake.core.figure import new_figure
from sprayer_drake.core.protocol import TRACK_HALF_M
from sprayer_drake.terrain.grid import GridTerrain

PLAN_PIXELS = (1600, 400)
"""Plan view sampling (x, y): height() on a regular grid of this size."""


def terrain_figure(
    terrain: GridTerrain, x_range: tuple[float, float] | None = None
) -> Figure:
    """Plan view (height colour map [mm], wheel tracks dashed, contact strip
    lighter) over the profiles under the left and right wheel tracks;
    ``x_range`` [m] defaults to the terrain's, at most -20..250 m."""
    e = terrain.extent
    x0, x1 = x_range or (max(e.x_min, -20.0), min(e.x_max, 250.0))
    x = np.linspace(x0, x1, PLAN_PIXELS[0])
    y = np.linspace(e.y_min, e.y_max, PLAN_PIXELS[1])
    X, Y = np.meshgrid(x, y)
    Z = terrain.height(X, Y)

    fig = new_figure(11, 6.5, layout="constrained")
    plan, profile = fig.subplots(
        2, 1, sharex=True, gridspec_kw={"height_ratios": [1.2, 1]}
    )
    image = plan.pcolormesh(x, y, Z * 1e3, shading="auto", cmap="terrain")
    fig.colorbar(image, ax=plan, label="height [mm]")
    for side, yt in (("left", TRACK_HALF_M), ("right", -TRACK_HALF_M)):
        plan.axhline(yt, color="k", ls="--", lw=0.8)
        profile.plot(
            x,
            terrain.height(x, np.full_like(x, yt)) * 1e3,
            label=f"{side} wheel track (y = {yt:+.3f} m)",
        )
    plan.axhspan(
        -terrain.mesh_half_width_m,
        terrain.mesh_half_width_m,
        color="w",
        alpha=0.12,
        lw=0,
    )
    plan.set_ylabel("y (left) [m]")
    plan.set_title(f"{terrain.name}: {terrain.description}", fontsize=9)
    profile.set_xlabel("x (direction of travel) [m]")
    profile.set_ylabel("height [mm]")
    profile.grid(True, alpha=0.3)
    profile.legend(loc="best", fontsize=8)
    return fig
