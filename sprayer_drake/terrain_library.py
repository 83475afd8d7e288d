"""The named terrains: flat ground, the paper's single ramp, its aggressive
terraced field, and ISO 8608 random fields.

Placement assumes the paper's run: the machine (chassis frame at x = 0,
front axle at x = 2.0 m, rear at -2.0 m) sits still for 5 s, then
accelerates at :data:`ASSUMED_ACCELERATION_M_S2` to its set speed and holds
it. The drive's default acceleration is the same number (one source).
"""

import functools

import numpy as np
from scipy.interpolate import PchipInterpolator

from sprayer_drake.terrain import MESH_HALF_WIDTH_M, GridTerrain

ASSUMED_ACCELERATION_M_S2 = 1.5
"""A firm launch of a loaded self-propelled sprayer (0-16 km/h in ~3 s)."""
INITIALISATION_S = 5.0
"""Stationary initialisation before the launch (paper) [s]."""
FRONT_AXLE_X_M = 2.0
"""Front axle ahead of the chassis frame (sdf/sprayer.sdf) [m]."""
TRACK_HALF_M = 1.524
"""Wheel track half-width (sdf/sprayer.sdf) [m]."""
FIELD_WIDTH_M = 40.0
"""Terrains span |y| <= 20 m: the 36.6 m boom plus margin."""


def distance_travelled_m(t_s, speed_m_s, start_s=INITIALISATION_S,
                         acceleration_m_s2=ASSUMED_ACCELERATION_M_S2):
    """Distance covered by time ``t_s`` with the paper's speed profile [m]."""
    t = np.maximum(np.asarray(t_s, dtype=float) - start_s, 0.0)
    t_ramp = speed_m_s / acceleration_m_s2
    return np.where(t <= t_ramp, 0.5 * acceleration_m_s2 * t ** 2,
                    0.5 * speed_m_s * t_ramp + speed_m_s * (t - t_ramp))


# ---------------------------------------------------------------------------
# flat
# ---------------------------------------------------------------------------
def flat() -> GridTerrain:
    """Level ground at z = 0 over x in [-100, 1000] m."""
    xs = [-100.0, 1000.0]
    ys = [-0.5 * FIELD_WIDTH_M, -MESH_HALF_WIDTH_M, MESH_HALF_WIDTH_M,
          0.5 * FIELD_WIDTH_M]
    return GridTerrain("flat", xs, ys, np.zeros((2, 4)),
                       description="level ground at z = 0")


class FlatBoxTerrain(GridTerrain):
    """Flat ground whose contact geometry is a rigid Box (1 m thick) instead
    of a mesh: for point-contact comparisons (a point-contact query against
    a mesh would use its convex hull)."""

    THICKNESS_M = 1.0

    def register(self, plant) -> None:
        from pydrake.geometry import Box
        from pydrake.math import RigidTransform

        from sprayer_drake.terrain import terrain_proximity_properties

        e = self.extent
        box = Box(e.x_max - e.x_min, e.y_max - e.y_min, self.THICKNESS_M)
        X_WB = RigidTransform([0.5 * (e.x_min + e.x_max),
                               0.5 * (e.y_min + e.y_max),
                               -0.5 * self.THICKNESS_M])
        world = plant.world_body()
        plant.RegisterCollisionGeometry(world, X_WB, box, "terrain",
                                        terrain_proximity_properties())
        plant.RegisterVisualGeometry(world, X_WB, box, "terrain_visual",
                                     [0.55, 0.45, 0.3, 1.0])


def flat_box() -> FlatBoxTerrain:
    """Level ground at z = 0 as a rigid Box (see FlatBoxTerrain)."""
    f = flat()
    return FlatBoxTerrain("flat_box", f.xs, f.ys, f.z,
                          description="level ground at z = 0, a rigid box")


# ---------------------------------------------------------------------------
# single ramp (paper figure 1)
# ---------------------------------------------------------------------------
RAMP_HEIGHT_M = 0.3556
RAMP_LENGTH_M = 10.0892
RAMP_ANGLE_DEG = 6.6
RAMP_RUN_M = RAMP_HEIGHT_M / np.tan(np.radians(RAMP_ANGLE_DEG))
"""Horizontal length of each incline: 3.0734 m."""
RAMP_PLATEAU_M = RAMP_LENGTH_M - 2 * RAMP_RUN_M
"""Flat top: 3.9424 m."""
RAMP_SPEED_M_S = 4.47
RAMP_CONTACT_TIME_S = 11.0
RAMP_FOOT_X_M = float(FRONT_AXLE_X_M + distance_travelled_m(
    RAMP_CONTACT_TIME_S, RAMP_SPEED_M_S))
"""Where the up-incline starts: under the FR wheel centre 11 s into the run
(20.16 m travelled after 5 s still and a 1.5 m/s^2 launch to 4.47 m/s)."""
RAMP_Y_M = (-2.05, -1.00)
"""Lateral extent: under the right wheels (tire y -1.714 .. -1.334 m) with
0.33 m margin inboard and outboard; the right mainframe corners (y -0.55 m)
and the left side stay on flat ground."""
RAMP_SIDE_M = 0.02
"""The ramp's side walls: a 20 mm lateral taper (no tire comes near)."""


def single_ramp() -> GridTerrain:
    """The paper's single ramp (figure 1): 355.6 mm high, 10,089.2 mm long,
    6.6 deg inclines, under the right-side wheels only."""
    x0 = RAMP_FOOT_X_M
    xs = np.array([-100.0, x0, x0 + RAMP_RUN_M, x0 + RAMP_RUN_M +
                   RAMP_PLATEAU_M, x0 + RAMP_LENGTH_M, 1000.0])
    profile = np.array([0.0, 0.0, RAMP_HEIGHT_M, RAMP_HEIGHT_M, 0.0, 0.0])
    y_out, y_in = RAMP_Y_M
    ys = np.array([-0.5 * FIELD_WIDTH_M, -MESH_HALF_WIDTH_M,
                   y_out - RAMP_SIDE_M, y_out, y_in, y_in + RAMP_SIDE_M,
                   MESH_HALF_WIDTH_M, 0.5 * FIELD_WIDTH_M])
    on_ramp = (ys >= y_out) & (ys <= y_in)
    z = np.outer(profile, on_ramp.astype(float))
    return GridTerrain(
        "single_ramp", xs, ys, z,
        description=(f"trapezoid ramp {RAMP_HEIGHT_M * 1e3:.1f} mm high, "
                     f"{RAMP_LENGTH_M * 1e3:.1f} mm long, {RAMP_ANGLE_DEG} deg,"
                     f" foot at x = {x0:.2f} m, y {y_out}..{y_in} m"))


# ---------------------------------------------------------------------------
# aggressive terraced field (paper figure 7; geometry not published)
# ---------------------------------------------------------------------------
AGGRESSIVE_SPEED_M_S = 5.36
TERRACE_CROSSING_S = (17.5, 27.5)
"""The paper's terrace crossings; the chassis frame passes each crest."""
TERRACE_SKEW_DEG = (25.0, -20.0)
"""Angle of each terrace ridge to the y axis: left wheels meet the first
terrace first, right wheels the second, so both excite roll and pitch."""
TERRACE_PROFILE = ((-9.0, 0.0), (-8.0, 0.0), (-5.5, -0.20), (-4.5, -0.20),
                   (-0.5, 0.50), (0.5, 0.50), (5.5, 0.0), (6.5, 0.0))
"""Cross-section (distance u from the crest centre along the travel
direction's normal to the ridge [m], height [m]): a 0.2 m deep channel on the
approach side, a 4 m front slope rising 0.7 m (17.5 %), a 1 m crest 0.5 m
above the field, a 5 m back slope (10 %). Shape-preserving cubic between the
points (the level end points make it meet the field with zero slope). A
steep narrow-base terrace, the aggressive end of Iowa practice."""
UNDULATIONS = ((0.25, 45.0, 0.0, 0.3), (0.10, 17.0, 30.0, 1.1),
               (0.06, 9.0, 12.0, 2.0))
"""Rolling field: (amplitude [m], wavelength along x [m], wavelength along y
[m] (0 = none), phase [rad]) of each undulation."""
AGGRESSIVE_LEVEL_START_M = (8.0, 20.0)
"""The undulations fade in between these x [m]: the machine initialises on
level ground, as in the paper's 5 s stationary start."""
AGGRESSIVE_X_M = (-20.0, 200.0)
GRID_SPACING_M = (0.1, 0.2)
"""Grid spacing (along x, along y) of the sampled fields [m]: 0.1 m along
the travel resolves the terrace slopes and the ISO band; 0.2 m across is a
half tire width and halves the mesh Drake has to hold."""


def terrace_crest_x_m() -> np.ndarray:
    """x of each terrace crest on the centreline (y = 0) [m]."""
    return distance_travelled_m(np.array(TERRACE_CROSSING_S),
                                AGGRESSIVE_SPEED_M_S)


def aggressive_height(x, y, *, terraces: bool = True) -> np.ndarray:
    """The aggressive field's design surface [m] (sampled onto the grid);
    ``terraces=False`` gives the rolling field alone."""
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    z = np.zeros_like(x)
    for amplitude, lx, ly, phase in UNDULATIONS:
        wave = np.sin(2 * np.pi * x / lx + phase)
        if ly:
            wave = wave * np.cos(2 * np.pi * y / ly)
        z += amplitude * wave
    a, b = AGGRESSIVE_LEVEL_START_M
    s = np.clip((x - a) / (b - a), 0.0, 1.0)
    z *= s * s * (3 - 2 * s)
    if not terraces:
        return z
    u_pts, z_pts = np.array(TERRACE_PROFILE).T
    profile = PchipInterpolator(u_pts, z_pts, extrapolate=False)
    for crest, skew in zip(terrace_crest_x_m(), TERRACE_SKEW_DEG):
        alpha = np.radians(skew)
        # crest line x = crest - y tan(alpha); u: along x from it at fixed y
        u = (x - crest) + y * np.tan(alpha)
        z += np.nan_to_num(profile(u * np.cos(alpha)), nan=0.0)
    return z


def _triangulated(xa, xb, ys, za, zb, x, y) -> np.ndarray:
    """Heights (len(x), len(y)) of the grid [xa, xb] x ``ys`` (node heights
    ``za``, ``zb``) at the points x (k,) by y (m,), on its triangles."""
    cell = GridTerrain("cell", [xa, xb], ys, np.vstack([za, zb]))
    X, Y = np.meshgrid(x, y, indexing="ij")
    return cell.height(X, Y)


def adaptive_grid_lines(height, x_candidates, ys, tolerance_m: float,
                        x_sub: int = 2, y_sub: int = 4) -> np.ndarray:
    """The x grid lines, a subset of ``x_candidates``, on which the
    triangulated grid over ``ys`` reproduces ``height(x, y)`` within
    ``tolerance_m`` [m] (checked at the candidates, ``x_sub`` points per
    candidate interval and ``y_sub`` points per y interval): greedy, each
    cell as long as the tolerance allows. Where the surface is planar
    along x (the level start, a ramp) the cells are long; where it
    curves (terrace edges) they are short."""
    x_candidates = np.asarray(x_candidates, dtype=float)
    ys = np.asarray(ys, dtype=float)
    xf = np.concatenate([np.linspace(a, b, x_sub + 1)[:-1] for a, b in
                         zip(x_candidates[:-1], x_candidates[1:])]
                        + [x_candidates[-1:]])
    yf = np.concatenate([np.linspace(a, b, y_sub + 1)[:-1] for a, b in
                         zip(ys[:-1], ys[1:])] + [ys[-1:]])
    z_fine = height(xf[:, None], yf[None, :])
    z_nodes = height(x_candidates[:, None], ys[None, :])
    keep, i, n = [0], 0, len(x_candidates)
    while i < n - 1:
        j = i + 1
        while j + 1 < n:
            a, b = x_sub * i, x_sub * (j + 1)
            approx = _triangulated(x_candidates[i], x_candidates[j + 1], ys,
                                   z_nodes[i], z_nodes[j + 1], xf[a:b + 1],
                                   yf)
            if np.abs(approx - z_fine[a:b + 1]).max() > tolerance_m:
                break
            j += 1
        keep.append(j)
        i = j
    return x_candidates[keep]


AGGRESSIVE_TOLERANCE_M = 0.0005
"""Largest height error of the aggressive field's grid against its design
surface inside the contact strip [m] (checked on 400,000 random points: 0.76
mm max, 0.16 mm RMS; see docs/terrain.md). 2 mm with 0.4 m y lines is
enough for the regular tires, not for the small, stiff optimization tires
(docs/performance.md)."""
AGGRESSIVE_STRIP_DY_M = 0.2
"""Spacing of the aggressive grid's y lines inside the contact strip [m]
(as outside it, :data:`GRID_SPACING_M`'s 0.2 m)."""


@functools.lru_cache(maxsize=4)
def _aggressive_adaptive_xs(hx: float, strip: tuple, tolerance_m: float
                            ) -> np.ndarray:
    """The adaptive x lines (about 1 s to find: once per process). The
    level start's end (x = 8 m) is always a line, so the start stays exactly
    level across the whole width, not only in the strip the lines are
    chosen for."""
    candidates = np.round(np.arange(AGGRESSIVE_X_M[0],
                                    AGGRESSIVE_X_M[1] + hx / 2, hx), 9)
    level_end = AGGRESSIVE_LEVEL_START_M[0]
    pieces = [candidates[candidates <= level_end],
              candidates[candidates >= level_end]]
    first, second = (adaptive_grid_lines(aggressive_height, c,
                                         np.array(strip), tolerance_m)
                     for c in pieces)
    return np.concatenate([first, second[1:]])


def aggressive(spacing_m: tuple[float, float] | None = None,
               tolerance_m: float = AGGRESSIVE_TOLERANCE_M) -> GridTerrain:
    """The benchmark terraced field (see the constants above).

    By default on an adaptive grid: y lines every
    :data:`AGGRESSIVE_STRIP_DY_M` in the contact strip, x lines chosen from
    the 0.1 m candidates by :func:`adaptive_grid_lines` so the strip is
    within ``tolerance_m`` of the design surface (short cells only where
    the surface curves). With ``spacing_m`` (along x, along y) [m]: a
    uniform grid (the fine reference uses the former default, 0.1 x 0.2).
    """
    if spacing_m is not None:
        hx, hy = spacing_m
        xs = np.arange(AGGRESSIVE_X_M[0], AGGRESSIVE_X_M[1] + hx / 2, hx)
        ys = np.arange(-0.5 * FIELD_WIDTH_M, 0.5 * FIELD_WIDTH_M + hy / 2, hy)
        name = f"aggressive:dx={hx:g}:dy={hy:g}"
    else:
        hx, hy = GRID_SPACING_M
        hw = MESH_HALF_WIDTH_M
        strip = np.linspace(-hw, hw, int(round(2 * hw /
                                               AGGRESSIVE_STRIP_DY_M)) + 1)
        outside = np.round(np.arange(hw + hy, 0.5 * FIELD_WIDTH_M + hy / 2,
                                     hy), 9)
        ys = np.concatenate([-outside[::-1], strip, outside])
        xs = _aggressive_adaptive_xs(hx, tuple(strip), tolerance_m).copy()
        name = "aggressive"
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    crests = ", ".join(f"{c:.1f}" for c in terrace_crest_x_m())
    return GridTerrain(
        name, xs, ys, aggressive_height(X, Y),
        description=f"rolling field with two skewed terraces, crests at "
                    f"x = {crests} m on the centreline")


# ---------------------------------------------------------------------------
# ISO 8608 random fields
# ---------------------------------------------------------------------------
ISO8608_N0 = 0.1
"""Reference spatial frequency [cycles/m]."""
ISO8608_WAVINESS = 2.0
ISO8608_GD_N0 = {c: 16e-6 * 4 ** i for i, c in enumerate("ABCDEFGH")}
"""Gd(n0) [m^3]: the geometric mean of each class (A 16e-6 ... H 262144e-6)."""
ISO8608_BAND = (0.05, 2.83)
"""Radial spatial-frequency band [cycles/m] (off-road lower limit 0.05)."""
ISO8608_LENGTH_M = 200.0
ISO8608_X0_M = -20.0


def iso8608_expected_track_psd(n, gd_n0: float, band=ISO8608_BAND,
                               ky_max: float = np.inf):
    """One-sided along-track PSD [m^3] of the isotropic band-limited field.

    The 2-D spectrum S(k) = Gd(n0)*n0^2 / (4 k^3) for k in the band makes
    every straight track's PSD Gd(n0)*(n/n0)^-2 (waviness 2), except for the
    cut-off of the cross-track wavenumbers at
    ky_lim = min(sqrt(k_max^2 - n^2), ky_max) (``ky_max``: the grid's
    cross-track Nyquist), which keeps the fraction ky_lim / sqrt(n^2 +
    ky_lim^2): 98.9 % at 0.4 cycles/m, 93.0 % at 1 cycle/m for the 0.2 m
    cross-track grid."""
    n = np.asarray(n, dtype=float)
    iso = gd_n0 * (n / ISO8608_N0) ** (-ISO8608_WAVINESS)
    ky_lim = np.minimum(np.sqrt(np.clip(band[1] ** 2 - n ** 2, 0, None)),
                        ky_max)
    return np.where(n < band[1], iso * ky_lim / np.hypot(n, ky_lim), 0.0)


def iso8608(road_class: str, seed: int = 0, *,
            length_m: float = ISO8608_LENGTH_M,
            width_m: float = FIELD_WIDTH_M,
            spacing_m: tuple[float, float] = GRID_SPACING_M,
            x0_m: float = ISO8608_X0_M) -> GridTerrain:
    """A 2-D ISO 8608 field by harmonic superposition.

    h(x, y) = sum_k A_k cos(2 pi (kx x + ky y) + phi_k) over the half-plane
    of wavenumbers of the periodic grid (kx = i/L, ky = j/W), with
    A_k = 2 sqrt(S(k) dkx dky) and phases phi_k uniform on [0, 2 pi) from
    ``seed``; evaluated exactly at the grid nodes by an inverse FFT. The
    field is isotropic, so the left and right wheel tracks are correlated as
    on a real field (coherence falling with frequency), and its variance over
    the grid is exactly sum A_k^2 / 2.
    """
    if road_class not in ISO8608_GD_N0:
        raise ValueError(f"ISO 8608 class must be one of A-H, got "
                         f"'{road_class}'")
    gd_n0 = ISO8608_GD_N0[road_class]
    hx, hy = spacing_m
    nx = int(round(length_m / hx))
    ny = int(round(width_m / hy))
    kx = np.fft.fftfreq(nx, hx)
    ky = np.fft.fftfreq(ny, hy)
    KX, KY = np.meshgrid(kx, ky, indexing="ij")
    k = np.hypot(KX, KY)
    half_plane = (KX > 0) | ((KX == 0) & (KY > 0))
    # leave out the Nyquist bins, whose cosines cannot carry a phase
    inside = (np.abs(KX) < 0.5 / hx) & (np.abs(KY) < 0.5 / hy)
    in_band = ((k >= ISO8608_BAND[0]) & (k <= ISO8608_BAND[1]) & half_plane
               & inside)
    dk = (1.0 / (nx * hx)) * (1.0 / (ny * hy))
    amplitude = np.zeros_like(k)
    amplitude[in_band] = 2.0 * np.sqrt(
        gd_n0 * ISO8608_N0 ** 2 / (4.0 * k[in_band] ** 3) * dk)
    rng = np.random.default_rng(seed)
    phases = rng.uniform(0.0, 2.0 * np.pi, size=k.shape)
    spectrum = amplitude * np.exp(1j * phases)
    z = np.real(np.fft.ifft2(spectrum)) * (nx * ny)
    xs = x0_m + hx * np.arange(nx)
    ys = -0.5 * width_m + hy * np.arange(ny)
    terrain = GridTerrain(
        f"iso8608:{road_class}:seed={seed}", xs, ys, z,
        description=f"ISO 8608 class {road_class} (Gd(n0) = "
                    f"{gd_n0 * 1e6:g}e-6 m^3, geometric mean), waviness 2, "
                    f"band {ISO8608_BAND[0]}-{ISO8608_BAND[1]} cycles/m, "
                    f"seed {seed}")
    terrain.harmonic_amplitudes_m = amplitude[in_band]
    terrain.cross_track_nyquist = 0.5 / hy
    return terrain


NAMED_TERRAINS = {"flat": flat, "flat_box": flat_box,
                  "single_ramp": single_ramp, "aggressive": aggressive}
