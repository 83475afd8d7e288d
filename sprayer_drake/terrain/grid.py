"""Terrain: one object serves contact (a mesh for Drake) and sensing (an
exact, vectorised height query).

World frame: x forward (travel), y left, z up; heights in metres.

Every terrain is a :class:`GridTerrain`: heights on a rectilinear grid
(non-uniform spacing allowed, so a ramp's breaklines are grid lines), with
each cell split into two triangles along the same diagonal in both uses:

- ``height(x, y)`` interpolates linearly on those triangles;
- ``mesh_path()`` writes those triangles as a rigid-hydroelastic OBJ surface
  (counter-clockwise seen from above: normals point up), restricted to the
  contact strip ``|y| <= mesh_half_width_m`` that the wheels can reach.

So the mesh and ``height()`` agree to the OBJ's printed precision
(:data:`MESH_ROUNDING_M`); that is the stated interpolation error. Sensors
(the booms reach ±18 m) use ``height()`` over the whole grid. Outside the
grid the height is that of the nearest edge.

Meshes are cached under :func:`sprayer_drake.core.paths.cache_root` in
``terrain/<sha256 of the mesh content>.obj``, so a second run reuses them.

:func:`adaptive_grid_lines` chooses grid lines so that the triangulated grid
stays within a tolerance of a smooth design surface.
"""

import hashlib
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Mesh,
    ProximityProperties,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.files import atomic_write_bytes
from sprayer_drake.core.paths import CACHE_ENV, cache_root

TERRAIN_FRICTION = 0.8
"""Tire-soil Coulomb friction of the terrain surface [-] (see parameters.md);
Drake combines it with the tire's as 2*mu1*mu2/(mu1+mu2)."""
TERRAIN_POINT_STIFFNESS_N_M = 1.0e9
"""Point-contact stiffness of the terrain [N/m]: effectively rigid, so with
point contact the tire's own stiffness governs (series combination)."""
MESH_HALF_WIDTH_M = 2.4
"""Half-width of the contact strip about y = 0 [m]: the outer tire edge is at
1.524 + 0.19 = 1.714 m, which leaves 0.69 m for lateral drift."""
MESH_ROUNDING_M = 5e-7
"""The OBJ prints coordinates with 6 decimals: mesh vs height() error [m]."""
MESH_FORMAT_VERSION = 1
FIELD_WIDTH_M = 40.0
"""Terrains span |y| <= 20 m: the 36.6 m boom plus margin."""
GRID_SPACING_M = (0.1, 0.2)
"""Grid spacing (along x, along y) of the sampled fields [m]: 0.1 m along
the travel resolves the terrace slopes and the ISO band; 0.2 m across is a
half tire width and halves the mesh Drake has to hold."""


def terrain_proximity_properties() -> ProximityProperties:
    """Rigid hydroelastic terrain with no dissipation of its own.

    SAP adds the two geometries' relaxation times, and a geometry without one
    counts 0.1 s; the terrain's is set to 0 so that the tire's decides.
    """
    props = ProximityProperties()
    AddRigidHydroelasticProperties(props)
    AddContactMaterial(
        dissipation=0.0,
        point_stiffness=TERRAIN_POINT_STIFFNESS_N_M,
        friction=CoulombFriction(TERRAIN_FRICTION, TERRAIN_FRICTION),
        properties=props,
    )
    props.AddProperty("material", "relaxation_time", 0.0)
    return props


def cache_dir() -> Path:
    """Where generated meshes go (never into git or the package)."""
    return cache_root() / "terrain"


@dataclass(frozen=True)
class Extent:
    """Rectangle the terrain covers [m]."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float


class GridTerrain:
    """Heights on a rectilinear grid, triangulated (see module docstring).

    ``xs`` (nx,) and ``ys`` (ny,) are strictly increasing grid lines [m];
    ``z`` (nx, ny) the heights at the nodes [m].
    """

    interpolation_error_m = MESH_ROUNDING_M

    # Set on the fields :func:`~sprayer_drake.terrain.iso8608.iso8608`
    # synthesises (absent on other terrains): the amplitudes [m] of the
    # harmonics in the band, and the grid's cross-track Nyquist
    # wavenumber [cycles/m].
    harmonic_amplitudes_m: np.ndarray
    cross_track_nyquist: float

    def __init__(
        self,
        name: str,
        xs,
        ys,
        z,
        *,
        description: str = "",
        mesh_half_width_m: float = MESH_HALF_WIDTH_M,
        provenance: dict | None = None,
    ):
        self.name = name
        self.description = description
        # where a terrain read from a file came from: its source, format,
        # frame, units and what was filled (recorded in run.json)
        self.provenance = dict(provenance or {})
        self.xs = np.asarray(xs, dtype=float)
        self.ys = np.asarray(ys, dtype=float)
        self.z = np.asarray(z, dtype=float)
        if self.z.shape != (len(self.xs), len(self.ys)):
            raise ValueError(
                f"z has shape {self.z.shape}, expected "
                f"({len(self.xs)}, {len(self.ys)})"
            )
        if len(self.xs) < 2 or len(self.ys) < 2:
            raise ValueError("a terrain grid needs at least 2 x 2 nodes")
        if np.any(np.diff(self.xs) <= 0) or np.any(np.diff(self.ys) <= 0):
            raise ValueError("grid lines must be strictly increasing")
        if not np.all(np.isfinite(self.z)):
            raise ValueError("terrain heights must be finite")
        self.mesh_half_width_m = mesh_half_width_m
        self.extent = Extent(self.xs[0], self.xs[-1], self.ys[0], self.ys[-1])
        self.lookup_arrays = (
            self.xs,
            self.ys,
            1.0 / np.diff(self.xs),
            1.0 / np.diff(self.ys),
            np.ascontiguousarray(self.z).ravel(),
        )
        """What the compiled lookup reads (:mod:`.grid_lookup`): the grid
        lines, their inverse spacings and the node heights raveled."""

    # ----- sensing --------------------------------------------------------
    def height(self, x, y) -> np.ndarray:
        """Surface height z [m] at world (x, y) [m]; numpy arrays in/out."""
        return self.height_and_slope(x, y)[0]

    def height_and_slope(
        self, x, y
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Height z [m] at world (x, y) [m] and the slopes dz/dx, dz/dy [-]
        of the triangle beneath (0 along an axis outside the grid, where
        the height is the nearest edge's)."""
        from sprayer_drake.terrain.grid_lookup import heights_and_slopes

        x, y = np.broadcast_arrays(
            np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        )
        out = np.empty((3, x.size))
        heights_and_slopes(
            *self.lookup_arrays,
            np.ascontiguousarray(x).reshape(-1),
            np.ascontiguousarray(y).reshape(-1),
            *out,
        )
        height, slope_x, slope_y = out.reshape(3, *x.shape)
        if not x.shape:  # scalars in, scalars out
            return height[()], slope_x[()], slope_y[()]
        return height, slope_x, slope_y

    def ceiling(self, tile_m: float = 1.0) -> "HeightCeiling":
        """An upper bound of the height on square tiles of ``tile_m`` [m]:
        a cheap test that a point is certainly above the ground."""
        return HeightCeiling(self, tile_m)

    # ----- contact --------------------------------------------------------
    def mesh_rows(self) -> slice:
        """Grid columns j of the contact strip (enclosing
        |y| <= half width)."""
        hw = self.mesh_half_width_m
        lo = max(0, int(np.searchsorted(self.ys, -hw, side="right")) - 1)
        hi = min(
            len(self.ys) - 1, int(np.searchsorted(self.ys, hw, side="left"))
        )
        return slice(lo, hi + 1)

    def mesh_key(self) -> str:
        rows = self.mesh_rows()
        h = hashlib.sha256()
        h.update(f"sprayer_drake terrain mesh v{MESH_FORMAT_VERSION}".encode())
        for array in (self.xs, self.ys[rows], self.z[:, rows]):
            h.update(np.ascontiguousarray(array, dtype="<f8").tobytes())
        return h.hexdigest()[:32]

    def mesh_path(self) -> Path:
        """The contact-strip OBJ in the cache, written if it is not there
        or does not match its recorded content hash (a damaged or truncated
        entry is rebuilt). InputError if the cache cannot be written."""
        path = cache_dir() / f"{self.mesh_key()}.obj"
        if cached_file_is_whole(path):
            return path
        try:
            write_grid_obj(
                path,
                self.xs,
                self.ys[self.mesh_rows()],
                self.z[:, self.mesh_rows()],
            )
        except OSError as exc:
            raise InputError(
                f"cannot write the terrain mesh cache {path.parent} "
                f"({exc.strerror or exc}); point {CACHE_ENV} at a writable "
                "folder",
                source="terrain",
                field=CACHE_ENV,
            ) from None
        return path

    def register(self, plant: MultibodyPlant) -> None:
        """Add the contact mesh (rigid hydroelastic) and its visual."""
        mesh = Mesh(self.mesh_path())
        world = plant.world_body()
        plant.RegisterCollisionGeometry(
            world,
            RigidTransform(),
            mesh,
            "terrain",
            terrain_proximity_properties(),
        )
        # pydrake's stubs type the colour (an Eigen vector) as
        # ndarray[float64[4, 1]], which no list or array matches.
        plant.RegisterVisualGeometry(  # type: ignore[call-overload]
            world,
            RigidTransform(),
            mesh,
            "terrain_visual",
            [0.55, 0.45, 0.3, 1.0],
        )


def grid_triangles(nx: int, ny: int) -> np.ndarray:
    """(2*(nx-1)*(ny-1), 3) vertex indices (0-based, node (i, j) -> i*ny+j),
    counter-clockwise seen from +z, split along the (i+1, j)-(i, j+1) diagonal
    exactly as :meth:`GridTerrain.height` interpolates."""
    i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij")
    a = (i * ny + j).ravel()
    b = a + ny
    c = b + 1
    d = a + 1
    return np.concatenate(
        [np.stack([a, b, d], axis=1), np.stack([b, c, d], axis=1)]
    )


def write_grid_obj(path: Path, xs, ys, z) -> None:
    """Write the triangulated grid surface as an OBJ, atomically."""
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    vertices = np.column_stack([X.ravel(), Y.ravel(), np.asarray(z).ravel()])
    faces = grid_triangles(len(xs), len(ys)) + 1
    text = io.StringIO()
    text.write(
        f"# sprayer_drake terrain surface, {len(vertices)} "
        f"vertices, {len(faces)} triangles\n"
    )
    np.savetxt(text, vertices, fmt="v %.6f %.6f %.6f")
    np.savetxt(text, faces, fmt="f %d %d %d")
    data = text.getvalue().encode()
    atomic_write_bytes(path, data)
    atomic_write_bytes(
        _digest_path(path), hashlib.sha256(data).hexdigest().encode()
    )


def _digest_path(path: Path) -> Path:
    return path.with_name(path.name + ".sha256")


def cached_file_is_whole(path: Path) -> bool:
    """``path`` exists and its content has the SHA-256 recorded beside it
    (``<name>.sha256``) when it was written."""
    digest = _digest_path(path)
    if not (path.is_file() and digest.is_file()):
        return False
    try:
        return (
            hashlib.sha256(path.read_bytes()).hexdigest()
            == digest.read_text().strip()
        )
    except OSError:
        return False


def read_obj(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3), 0-based faces (m, 3)) of a triangle OBJ."""
    vertices, faces = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                vertices.append([float(t) for t in line.split()[1:4]])
            elif line.startswith("f "):
                faces.append(
                    [int(t.split("/")[0]) - 1 for t in line.split()[1:4]]
                )
    return np.array(vertices), np.array(faces)


def _on_triangles(u, v, za, zb, zc, zd):
    """(height, dz/du, dz/dv) at cell coordinates ``u``, ``v`` in [0, 1] of
    cells with corner heights ``za`` (i, j), ``zb`` (i+1, j), ``zc`` (i+1,
    j+1), ``zd`` (i, j+1): on the lower triangle (a, b, d) or the upper
    (c, d, b), split along the (i+1, j)-(i, j+1) diagonal as the mesh is."""
    lower = u + v <= 1.0
    dz_du = np.where(lower, zb - za, zc - zd)
    dz_dv = np.where(lower, zd - za, zc - zb)
    origin = np.where(lower, za, zc - dz_du - dz_dv)
    return origin + u * dz_du + v * dz_dv, dz_du, dz_dv


class _StripCells:
    """The triangulated heights of one grid cell along x, [xa, xb] x
    ``ys``, at fixed points ``y`` across it: :meth:`GridTerrain.
    height_and_slope` on a two-line grid (:func:`_on_triangles`), with the
    y lookup done once (the adaptive grid tries tens of thousands of
    cells)."""

    def __init__(self, ys: np.ndarray, y: np.ndarray):
        ny = len(ys)
        yc = np.minimum(np.maximum(y, ys[0]), ys[-1])
        self.j = np.minimum(ys.searchsorted(yc, side="right") - 1, ny - 2)
        self.v = (yc - ys[self.j]) * (1.0 / np.diff(ys))[self.j]

    def heights(self, xa, xb, za, zb, x) -> np.ndarray:
        """Heights (len(x), len(y)) with node heights ``za`` (at xa) and
        ``zb`` (at xb) along ``ys``, at x within [xa, xb]."""
        xc = np.minimum(np.maximum(x, xa), xb)
        u = ((xc - xa) * (1.0 / (xb - xa)))[:, None]
        v = self.v[None, :]
        return _on_triangles(
            u, v, za[self.j], zb[self.j], zb[self.j + 1], za[self.j + 1]
        )[0]


def adaptive_grid_lines(
    height,
    x_candidates,
    ys,
    tolerance_m: float,
    x_sub: int = 2,
    y_sub: int = 4,
) -> np.ndarray:
    """The x grid lines, a subset of ``x_candidates``, on which the
    triangulated grid over ``ys`` reproduces ``height(x, y)`` within
    ``tolerance_m`` [m] (checked at the candidates, ``x_sub`` points per
    candidate interval and ``y_sub`` points per y interval): greedy, each
    cell as long as the tolerance allows. Where the surface is planar
    along x (the level start, a ramp) the cells are long; where it
    curves (terrace edges) they are short."""
    x_candidates = np.asarray(x_candidates, dtype=float)
    ys = np.asarray(ys, dtype=float)
    xf = np.concatenate(
        [
            np.linspace(a, b, x_sub + 1)[:-1]
            for a, b in zip(x_candidates[:-1], x_candidates[1:])
        ]
        + [x_candidates[-1:]]
    )
    yf = np.concatenate(
        [np.linspace(a, b, y_sub + 1)[:-1] for a, b in zip(ys[:-1], ys[1:])]
        + [ys[-1:]]
    )
    z_fine = height(xf[:, None], yf[None, :])
    z_nodes = height(x_candidates[:, None], ys[None, :])
    cells = _StripCells(ys, yf)
    keep, i, n = [0], 0, len(x_candidates)
    while i < n - 1:
        j = i + 1
        while j + 1 < n:
            a, b = x_sub * i, x_sub * (j + 1)
            approx = cells.heights(
                x_candidates[i],
                x_candidates[j + 1],
                z_nodes[i],
                z_nodes[j + 1],
                xf[a : b + 1],
            )
            if np.abs(approx - z_fine[a : b + 1]).max() > tolerance_m:
                break
            j += 1
        keep.append(j)
        i = j
    return x_candidates[keep]


class HeightCeiling:
    """The highest node of every grid cell that touches each tile of a
    square tiling (``tile_m`` [m]): no point of the triangulated surface
    in a tile is higher, so a point above its tile's ceiling is above the
    ground (points outside the grid take the nearest edge tile, as
    ``height`` takes the nearest edge)."""

    def __init__(self, terrain: GridTerrain, tile_m: float):
        xs, ys, z = terrain.xs, terrain.ys, terrain.z
        self.tile_m = float(tile_m)
        self.x0, self.y0 = xs[0], ys[0]
        cell = np.maximum.reduce(
            [z[:-1, :-1], z[1:, :-1], z[:-1, 1:], z[1:, 1:]]
        )
        self.nx = max(1, int(np.ceil((xs[-1] - xs[0]) / self.tile_m)))
        self.ny = max(1, int(np.ceil((ys[-1] - ys[0]) / self.tile_m)))

        def cell_ranges(lines, origin, n):
            edges = origin + self.tile_m * np.arange(n + 1)
            lo = np.searchsorted(lines, edges[:-1], side="right") - 1
            hi = np.searchsorted(lines, edges[1:], side="left")
            return (
                np.clip(lo, 0, len(lines) - 2),
                np.clip(hi, 1, len(lines) - 1),
            )

        xlo, xhi = cell_ranges(xs, self.x0, self.nx)
        ylo, yhi = cell_ranges(ys, self.y0, self.ny)
        along_x = np.array([cell[a:b].max(axis=0) for a, b in zip(xlo, xhi)])
        self.bound = np.array(
            [along_x[:, a:b].max(axis=1) for a, b in zip(ylo, yhi)]
        ).T

    def __call__(self, x, y) -> np.ndarray:
        """The ceiling [m] over world (x, y) [m]."""
        # (ufuncs, not np.clip: this runs every step for the booms)
        a = ((np.asarray(x) - self.x0) * (1.0 / self.tile_m)).astype(np.intp)
        b = ((np.asarray(y) - self.y0) * (1.0 / self.tile_m)).astype(np.intp)
        a = np.minimum(np.maximum(a, 0), self.nx - 1)
        b = np.minimum(np.maximum(b, 0), self.ny - 1)
        return self.bound[a, b]
