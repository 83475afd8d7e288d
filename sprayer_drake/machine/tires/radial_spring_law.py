"""The radial-spring tire law (:mod:`.radial_spring`), compiled.

One call evaluates every tire of a group at one instant: the wheels'
kinematics, each spring's tip against the terrain's triangulated height
field, the vertical law scaled to the measured load-deflection, and the
regularised friction at the contact centre (the terrain's own compiled
lookup, :mod:`sprayer_drake.terrain.grid_lookup`). It runs at every step of the
plant, so it is compiled by numba (``cache=True``: the machine code is
kept beside this file, or in numba's user cache where that is read-only,
and a later process loads it in milliseconds instead of compiling).

The numpy version it replaced (2026-12-22) took 228 us per evaluation of
four tires in a warm loop and about twice that inside a run, as some 60
whole-array calls on arrays of 4 to 180 elements; this takes 11.5 us,
the call included, and gives the same rows to 6e-14 (docs/performance.md,
"A fast tire tier").

Units: SI throughout (m, m/s, N, N m, s); world frame, z up. Importing
this module imports numba (0.3 s), so :mod:`.radial_spring` imports it
only when a radial-spring tire is built.
"""

import math

import numpy as np
from numba import njit

from sprayer_drake.terrain.grid_lookup import height_and_slope_at


@njit(cache=True, fastmath=False)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, fastmath=False)
def radial_spring_rows(
    X,
    V,
    p_BC,
    axle_B,
    radius,
    track,
    cos_theta,
    sin_theta,
    k,
    n,
    law,
    slip_damping,
    scale_flat,
    scale_grid,
    xs,
    ys,
    inverse_dx,
    inverse_dy,
    z_flat,
    out,
):
    """Fill ``out`` (n_tires, 10) with each tire's row: contact centre
    (3, world) [m], force on the wheel there (3, world) [N], the upward
    load [N] and the force's moment about the wheel body's origin (3,
    world) [N m].

    - ``X`` (n, 3, 4): the wheel bodies' poses [R | p] in world;
      ``V`` (n, 6): their spatial velocities (angular [rad/s],
      translational [m/s], world).
    - ``p_BC``, ``axle_B`` (n, 3): the tire centre [m] and unit axle in
      the wheel body's frame; ``radius`` (n,) [m]; ``track`` (n, tracks):
      the tracks' offsets along the axle [m].
    - ``cos_theta``, ``sin_theta`` (spokes,): the springs' directions
      from straight down; ``k`` (n,) [N/m^n] per spring and ``n`` (n,)
      [-]: the law ``k d^n``.
    - ``law`` (3,): the relaxation time [s], the friction coefficient
      [-] and the rolling-resistance coefficient [-].
    - ``slip_damping`` (n, 2) [N s/m]: along and across the rolling
      direction.
    - ``scale_flat`` (n * grid,): each tire's factor from fan load to the
      measured load on one log grid of fan loads; ``scale_grid`` (4,):
      that grid's first load [N], its log, its log step and its length.
    - ``xs`` ... ``z_flat``: the terrain's
      :attr:`~sprayer_drake.terrain.grid.GridTerrain.lookup_arrays`
      (:func:`~sprayer_drake.terrain.grid_lookup.height_and_slope_at`).

    A tire out of contact gets a row of zeros.
    """
    tau, mu, rolling = law[0], law[1], law[2]
    first_load, log0, log_step = scale_grid[0], scale_grid[1], scale_grid[2]
    n_grid = int(scale_grid[3])
    spokes = cos_theta.shape[0]
    tracks = track.shape[1]
    spring = np.empty((tracks, spokes))
    ground = np.empty((tracks, spokes))
    u = np.empty((spokes, 3))
    a = np.empty(3)
    axle = np.empty(3)
    for t in range(X.shape[0]):
        for c in range(out.shape[1]):
            out[t, c] = 0.0
        px, py, pz = X[t, 0, 3], X[t, 1, 3], X[t, 2, 3]
        # the tire centre's arm from the body origin, and the axle, world
        for r in range(3):
            a[r] = 0.0
            axle[r] = 0.0
            for c in range(3):
                a[r] += X[t, r, c] * p_BC[t, c]
                axle[r] += X[t, r, c] * axle_B[t, c]
        cx, cy, cz = px + a[0], py + a[1], pz + a[2]
        # the rolling direction, axle x z (horizontal), and down in the
        # wheel's plane, -(forward x axle)
        horizontal = math.hypot(axle[0], axle[1])
        fx, fy, fz = axle[1] / horizontal, -axle[0] / horizontal, 0.0
        d0, d1, d2 = _cross(fx, fy, fz, axle[0], axle[1], axle[2])
        d0, d1, d2 = -d0, -d1, -d2
        wx, wy, wz = V[t, 0], V[t, 1], V[t, 2]
        e0, e1, e2 = _cross(wx, wy, wz, a[0], a[1], a[2])
        vcx, vcy, vcz = V[t, 3] + e0, V[t, 4] + e1, V[t, 5] + e2
        # every spring's tip against the ground: k d^n along itself
        fan = 0.0
        for s in range(spokes):
            u[s, 0] = cos_theta[s] * d0 + sin_theta[s] * fx
            u[s, 1] = cos_theta[s] * d1 + sin_theta[s] * fy
            u[s, 2] = cos_theta[s] * d2 + sin_theta[s] * fz
        for q in range(tracks):
            for s in range(spokes):
                r = radius[t]
                tip_x = cx + r * u[s, 0] + track[t, q] * axle[0]
                tip_y = cy + r * u[s, 1] + track[t, q] * axle[1]
                tip_z = cz + r * u[s, 2] + track[t, q] * axle[2]
                h, sx, sy = height_and_slope_at(
                    xs, ys, inverse_dx, inverse_dy, z_flat, tip_x, tip_y
                )
                ground[q, s] = h
                depth = h - tip_z
                if depth > 0.0:
                    d = depth / cos_theta[s]
                    elastic = k[t] * d ** n[t]
                    # the tips move with the wheel centre; the ground
                    # under them changes as they move over the slope
                    d_rate = (sx * vcx + sy * vcy - vcz) / cos_theta[s]
                    # damping: the relaxation time times the local
                    # stiffness k n d^(n-1) = n elastic / d
                    spring[q, s] = elastic * (1.0 + tau * n[t] * d_rate / d)
                    fan += elastic
                else:
                    spring[q, s] = 0.0
        if fan <= 0.0:
            continue
        # the fan's load scaled to the measured load at the flat-ground
        # deflection of the same fan load (linear in log fan load)
        g = (math.log(max(fan, first_load)) - log0) / log_step
        i = min(int(g), n_grid - 2)
        f = min(g - i, 1.0)
        low = scale_flat[t * n_grid + i]
        scale = low + f * (scale_flat[t * n_grid + i + 1] - low)
        # each spring pushes the centre back along itself: -u
        frx = fry = frz = 0.0
        total = across = ground_sum = 0.0
        for q in range(tracks):
            row = 0.0
            for s in range(spokes):
                value = max(spring[q, s] * scale, 0.0)
                row += value
                frx -= value * u[s, 0]
                fry -= value * u[s, 1]
                frz -= value * u[s, 2]
                ground_sum += value * ground[q, s]
            total += row
            across += row * track[t, q]
        if total <= 0.0:
            continue
        across /= total
        # the contact centre: the springs' centroid, on the ground beneath
        # (the tread's point there rolls without slip at the loaded radius)
        lever = radius[t] / total
        kx = cx + across * axle[0] - lever * frx
        ky = cy + across * axle[1] - lever * fry
        kz = ground_sum / total
        load = max(0.0, frz)
        # tangential: the wheel's material point at the contact centre,
        # along e_x (forward) and e_y = z x e_x
        e0, e1, e2 = _cross(wx, wy, wz, kx - cx, ky - cy, kz - cz)
        vsx, vsy = vcx + e0, vcy + e1
        slip_x = vsx * fx + vsy * fy
        slip_y = vsy * fx - vsx * fy
        # viscous slip and the rolling resistance, within the friction
        # circle (a locked, sliding wheel has friction only)
        tx = -slip_damping[t, 0] * slip_x
        ty = -slip_damping[t, 1] * slip_y
        v_x = vcx * fx + vcy * fy
        tx -= rolling * load * math.tanh(v_x / 0.1)
        magnitude = math.hypot(tx, ty)
        limit = min(1.0, mu * load / max(magnitude, 1e-9))
        tx *= limit
        ty *= limit
        Fx = frx + (tx * fx - ty * fy)
        Fy = fry + (tx * fy + ty * fx)
        Fz = frz
        out[t, 0], out[t, 1], out[t, 2] = kx, ky, kz
        out[t, 3], out[t, 4], out[t, 5] = Fx, Fy, Fz
        out[t, 6] = load
        m0, m1, m2 = _cross(kx - px, ky - py, kz - pz, Fx, Fy, Fz)
        out[t, 7], out[t, 8], out[t, 9] = m0, m1, m2
    return out
