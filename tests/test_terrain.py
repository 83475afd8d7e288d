"""Terrain library: geometry of the paper's terrains, ISO 8608 statistics,
mesh/height agreement, tires rolling on every terrain, bad input."""

import numpy as np
import pytest

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.paths import data_dir
from sprayer_drake.core.protocol import distance_travelled_m
from sprayer_drake.machine.tire_rig import TIRE_RADIUS_M, run_tire_rig
from sprayer_drake.terrain import GridTerrain, load_terrain
from sprayer_drake.terrain.aggressive import (
    AGGRESSIVE_SPEED_M_S,
    TERRACE_CROSSING_S,
    TERRACE_SKEW_DEG,
    aggressive_height,
    terrace_crest_x_m,
)
from sprayer_drake.terrain.grid import (
    MESH_HALF_WIDTH_M,
    grid_triangles,
    read_obj,
)
from sprayer_drake.terrain.iso8608 import (
    ISO8608_GD_N0,
    iso8608,
    iso8608_expected_track_psd,
)
from sprayer_drake.terrain.library import RAMP_FOOT_X_M

RIGHT_TRACK_Y, LEFT_TRACK_Y = -1.524, 1.524
TIRE_HALF_WIDTH = 0.19
CORNER_Y = 0.55


# --- single ramp ------------------------------------------------------------
@pytest.fixture(scope="module")
def ramp():
    return load_terrain("single_ramp")


def test_ramp_height_length_angle(ramp):
    x = np.linspace(RAMP_FOOT_X_M - 5, RAMP_FOOT_X_M + 15, 200001)
    h = ramp.height(x, np.full_like(x, RIGHT_TRACK_Y))
    raised = x[h > 1e-9]
    assert h.max() == pytest.approx(0.3556, abs=1e-9)
    assert raised[-1] - raised[0] == pytest.approx(10.0892, abs=2e-4)
    slope = np.gradient(h, x)
    up = slope[(x > RAMP_FOOT_X_M + 0.1) & (x < RAMP_FOOT_X_M + 2.9)]
    assert np.degrees(np.arctan(up)) == pytest.approx(np.full(up.shape, 6.6))
    down = slope[(x > RAMP_FOOT_X_M + 7.2) & (x < RAMP_FOOT_X_M + 9.9)]
    assert np.degrees(np.arctan(-down)) == pytest.approx(
        np.full(down.shape, 6.6)
    )
    plateau = x[np.isclose(h, 0.3556)]
    assert plateau[-1] - plateau[0] == pytest.approx(
        10.0892 - 2 * 0.3556 / np.tan(np.radians(6.6)), abs=2e-4
    )


def test_ramp_lies_under_the_right_wheels_only(ramp):
    x = np.linspace(RAMP_FOOT_X_M, RAMP_FOOT_X_M + 10, 500)
    for dy in np.linspace(-TIRE_HALF_WIDTH, TIRE_HALF_WIDTH, 7):
        right = ramp.height(x, np.full_like(x, RIGHT_TRACK_Y + dy))
        assert right.max() == pytest.approx(0.3556)
        left = ramp.height(x, np.full_like(x, LEFT_TRACK_Y + dy))
        assert np.all(left == 0)
    # mainframe corners (where the optimization tires run) stay on flat ground
    for y in (-CORNER_Y - 0.2, -CORNER_Y, -CORNER_Y + 0.2, CORNER_Y):
        assert np.all(ramp.height(x, np.full_like(x, y)) == 0)


def test_ramp_is_met_about_11_s_into_the_run():
    # FR wheel centre at the foot of the ramp 11 s after the start
    travelled = distance_travelled_m(11.0, 4.47)
    assert 2.0 + travelled == pytest.approx(RAMP_FOOT_X_M)
    assert float(distance_travelled_m(5.0, 4.47)) == 0.0


# --- aggressive terrain -----------------------------------------------------
@pytest.fixture(scope="module")
def aggressive():
    return load_terrain("aggressive")


def test_terraces_are_crossed_at_the_paper_times(aggressive):
    crests = terrace_crest_x_m()
    for crest, t in zip(crests, TERRACE_CROSSING_S):
        assert float(
            distance_travelled_m(t, AGGRESSIVE_SPEED_M_S)
        ) == pytest.approx(crest)
        # the terrace (field minus the rolling undulations) peaks at the
        # crest on the centreline: a 1 m crest, 0.2 m channel below the field
        x = np.linspace(crest - 12, crest + 12, 4801)
        y = np.zeros_like(x)
        h = aggressive.height(x, y) - aggressive_height(x, y, terraces=False)
        crest_top = x[h > 0.495]  # the 1 m flat crest (to grid sampling)
        assert crest_top.min() - 1e-9 <= crest <= crest_top.max() + 1e-9
        assert h.max() == pytest.approx(0.5, abs=0.01)
        assert h.min() == pytest.approx(-0.2, abs=0.01)


def test_terraces_are_skewed_so_they_excite_roll(aggressive):
    for crest, skew in zip(terrace_crest_x_m(), TERRACE_SKEW_DEG):
        x = np.linspace(crest - 8, crest + 8, 3201)
        left = aggressive.height(x, np.full_like(x, LEFT_TRACK_Y))
        right = aggressive.height(x, np.full_like(x, RIGHT_TRACK_Y))
        offset = x[np.argmax(right)] - x[np.argmax(left)]
        expected = 2 * 1.524 * np.tan(np.radians(skew))
        assert offset == pytest.approx(expected, abs=0.25)
        # a real roll input: > 0.2 m across the track (3.8 deg)
        assert np.max(np.abs(left - right)) > 0.2


def test_aggressive_start_is_level(aggressive):
    x = np.linspace(-5, 7.9, 100)
    for y in (-20, -1.5, 0, 1.5, 20):
        assert np.all(np.abs(aggressive.height(x, np.full_like(x, y))) < 1e-12)


# --- ISO 8608 ---------------------------------------------------------------
def track_psd(terrain, step=3):
    """One-sided along-track PSD averaged over lines every step*dy."""
    dx = terrain.xs[1] - terrain.xs[0]
    lines = terrain.z[:, ::step].T
    nx = lines.shape[1]
    spectrum = np.fft.rfft(lines, axis=1)
    n = np.fft.rfftfreq(nx, dx)
    return n, (2 * np.abs(spectrum) ** 2 / nx**2 / n[1]).mean(axis=0)


@pytest.mark.parametrize("road_class", list("ABCDEFGH"))
def test_iso8608_psd_matches_the_class_level(road_class):
    """Octave-band averages of the along-track PSD, every 0.6 m across the
    field, against the class's reference level. Across seeds the band
    averages scatter by < 1 % (std): 5 % is the stated tolerance."""
    terrain = iso8608(road_class, seed=11)
    n, psd = track_psd(terrain)
    gd = ISO8608_GD_N0[road_class]
    for centre in (0.1, 0.2, 0.4, 0.8):
        band = (n >= centre / 2**0.5) & (n < centre * 2**0.5)
        expected = iso8608_expected_track_psd(
            n[band], gd, ky_max=terrain.cross_track_nyquist
        ).mean()
        assert psd[band].mean() == pytest.approx(expected, rel=0.05)
        if centre <= 0.4:  # where the radial cut-off costs < 1.3 %
            iso = (gd * (n[band] / 0.1) ** -2).mean()
            assert psd[band].mean() == pytest.approx(iso, rel=0.05)


def test_iso8608_class_levels_are_geometric_means():
    assert ISO8608_GD_N0["A"] == pytest.approx(16e-6)
    assert ISO8608_GD_N0["D"] == pytest.approx(1024e-6)
    assert ISO8608_GD_N0["H"] == pytest.approx(262144e-6)


def test_iso8608_variance_is_the_sum_of_harmonic_powers():
    terrain = iso8608("E", seed=4)
    assert terrain.z.var() == pytest.approx(
        (terrain.harmonic_amplitudes_m**2 / 2).sum(), rel=1e-9
    )


def test_iso8608_seed_reproducible_and_distinct():
    a, b = load_terrain("iso8608:C:seed=5"), load_terrain("iso8608:C:seed=5")
    np.testing.assert_array_equal(a.z, b.z)
    c = load_terrain("iso8608:C:seed=6")
    assert not np.allclose(a.z, c.z)
    assert a.mesh_key() == b.mesh_key() != c.mesh_key()


def test_iso8608_tracks_are_related_as_an_isotropic_field():
    """Coherency of two parallel tracks a distance d apart in an isotropic
    field with a k^-3 spectrum: gamma(n) = x K1(x), x = 2 pi n d (0.29 at
    0.1 cycles/m for the 3.0 m track, 0.06 at 0.2). Two independent lines
    would give 0 everywhere; one line copied, 1."""
    from scipy.special import k1

    terrain = iso8608("D", seed=2)
    d_cells = 15  # 3.0 m at 0.2 m spacing
    d = d_cells * (terrain.ys[1] - terrain.ys[0])
    spectra = np.fft.rfft(terrain.z, axis=0)
    n = np.fft.rfftfreq(terrain.z.shape[0], terrain.xs[1] - terrain.xs[0])
    a, b = spectra[:, :-d_cells], spectra[:, d_cells:]
    cross = (a * np.conj(b)).real.sum(axis=1)
    gamma = cross / np.sqrt((np.abs(a) ** 2).sum(1) * (np.abs(b) ** 2).sum(1))
    for centre in (0.1, 0.2, 0.4):
        band = (n >= centre / 2**0.5) & (n < centre * 2**0.5)
        x = 2 * np.pi * d * n[band]
        assert gamma[band].mean() == pytest.approx(
            (x * k1(x)).mean(), abs=0.03
        )


# --- mesh and height() ------------------------------------------------------
@pytest.mark.parametrize(
    "spec", ["flat", "single_ramp", "aggressive", "iso8608:D:seed=1"]
)
def test_mesh_surface_equals_height(spec, tmp_path, monkeypatch):
    monkeypatch.setenv("SPRAYER_DRAKE_CACHE", str(tmp_path))
    terrain = load_terrain(spec)
    path = terrain.mesh_path()
    assert path.parent.parent == tmp_path
    vertices, faces = read_obj(path)
    # normals point up (counter-clockwise seen from above)
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    normals = np.cross(b - a, c - a)
    assert np.all(normals[:, 2] > 0)
    # the mesh covers the wheel tracks with margin
    assert vertices[:, 1].min() <= -MESH_HALF_WIDTH_M
    assert vertices[:, 1].max() >= MESH_HALF_WIDTH_M
    # random points: the triangle under each point vs height()
    rng = np.random.default_rng(0)
    ext = terrain.extent
    n = 2000
    px = rng.uniform(max(ext.x_min, -20), min(ext.x_max, 200), n)
    py = rng.uniform(-MESH_HALF_WIDTH_M, MESH_HALF_WIDTH_M, n)
    mesh_z = mesh_height(vertices, faces, terrain, px, py)
    np.testing.assert_allclose(
        mesh_z, terrain.height(px, py), atol=terrain.interpolation_error_m * 4
    )


def mesh_height(vertices, faces, terrain, px, py):
    """Height of the OBJ surface at (px, py) by barycentric interpolation in
    the triangle containing each point (found through the grid's cells)."""
    xs, ys = terrain.xs, terrain.ys[terrain.mesh_rows()]
    i = np.searchsorted(xs, px, side="right") - 1
    j = np.searchsorted(ys, py, side="right") - 1
    ncell = (len(xs) - 1) * (len(ys) - 1)
    cell = i * (len(ys) - 1) + j
    out = np.empty_like(px)
    for k, (x, y, c) in enumerate(zip(px, py, cell)):
        for tri in (faces[c], faces[c + ncell]):
            p = vertices[tri]
            T = np.array(
                [
                    [p[1, 0] - p[0, 0], p[2, 0] - p[0, 0]],
                    [p[1, 1] - p[0, 1], p[2, 1] - p[0, 1]],
                ]
            )
            l1, l2 = np.linalg.solve(T, [x - p[0, 0], y - p[0, 1]])
            if l1 >= -1e-9 and l2 >= -1e-9 and l1 + l2 <= 1 + 1e-9:
                out[k] = (
                    p[0, 2]
                    + l1 * (p[1, 2] - p[0, 2])
                    + l2 * (p[2, 2] - p[0, 2])
                )
                break
        else:
            raise AssertionError(f"no triangle contains ({x}, {y})")
    return out


def test_grid_triangles_cover_each_cell_once():
    tris = grid_triangles(3, 4)
    assert len(tris) == 2 * 2 * 3
    assert len({tuple(sorted(t)) for t in tris}) == len(tris)


def test_mesh_is_cached_and_reused(tmp_path, monkeypatch):
    monkeypatch.setenv("SPRAYER_DRAKE_CACHE", str(tmp_path))
    first = load_terrain("iso8608:B:seed=3").mesh_path()
    stamp = first.stat().st_mtime_ns
    second = load_terrain("iso8608:B:seed=3").mesh_path()
    assert second == first and second.stat().st_mtime_ns == stamp


# --- a tire rolling on every terrain ----------------------------------------
ROLL_CASES = {
    # spec: (x start, track y, min correlation of wheel height with terrain)
    "flat": (0.0, RIGHT_TRACK_Y, None),
    "single_ramp": (RAMP_FOOT_X_M - 2.0, RIGHT_TRACK_Y, 0.95),
    "aggressive": (float(terrace_crest_x_m()[0]) - 10.0, LEFT_TRACK_Y, 0.95),
    # short wavelengths are enveloped by the 0.7 m contact patch: lower
    "iso8608:E:seed=3": (10.0, RIGHT_TRACK_Y, 0.7),
}


@pytest.mark.slow
@pytest.mark.parametrize("spec", ROLL_CASES)
def test_tire_rolls_over_terrain(spec):
    """A loaded tire at 4.47 m/s: never swallowed by the terrain, in contact,
    carrying the load on average, and following the surface (a tire riding
    on the mesh's convex hull would not go down into the ramp's foot, the
    terrace channel or the random field's hollows)."""
    terrain = load_terrain(spec)
    x0, y, min_corr = ROLL_CASES[spec]
    run = run_tire_rig(
        terrain, x_start_m=x0, y_m=y, speed_m_s=4.47, duration_s=3.5
    )
    log = run.log[run.log["time_s"] > 0.5]
    deflection = TIRE_RADIUS_M - (log["wheel_z_m"] - log["ground_z_m"])
    assert deflection.max() < 0.15
    assert deflection.min() > -0.05
    assert (log["tire_fz_N"] > 0).mean() > 0.98
    assert log["tire_fz_N"].mean() == pytest.approx(run.load_N, rel=0.05)
    if min_corr is not None:
        assert (
            np.corrcoef(log["wheel_z_m"], log["ground_z_m"])[0, 1] > min_corr
        )


# --- bad input --------------------------------------------------------------
@pytest.mark.parametrize(
    "spec, words",
    [
        ("moon", "unknown terrain"),
        ("iso8608:J", "class must be one of A-H"),
        ("iso8608", "needs a class"),
        ("iso8608:C:seed=x", "seed must be an integer"),
        ("iso8608:C:sead=1", "unknown ISO 8608 option"),
        ("no/such/terrain.yaml", "does not exist"),
        ("missing.csv", "does not exist"),
    ],
)
def test_bad_terrain_specs(spec, words):
    with pytest.raises(InputError, match=words):
        load_terrain(spec)


def write_csv(tmp_path, rows, header=None):
    header = (
        header
        if header is not None
        else ["# x0_m: 0", "# y0_m: -1", "# dx_m: 0.5", "# dy_m: 0.5"]
    )
    path = tmp_path / "field.csv"
    path.write_text("\n".join(header + rows) + "\n")
    return path


def test_heightmap_csv_loads(tmp_path):
    path = write_csv(
        tmp_path, ["0,0.1,0.2", "0,0.1,0.3", "0.0,0.2,0.4", "0,0,0", "0,0,0"]
    )
    terrain = load_terrain(str(path))
    assert terrain.height(np.array([1.0]), np.array([-1.0]))[
        0
    ] == pytest.approx(0.2)
    assert terrain.height(np.array([1.0]), np.array([0.0]))[
        0
    ] == pytest.approx(0.4)
    assert terrain.extent.x_max == 1.0 and terrain.extent.y_max == 1.0


@pytest.mark.parametrize(
    "rows, header, words",
    [
        (["0,nan,0", "0,0,0"], None, "NaN"),
        (["0,0,0", "0,0"], None, "ragged row"),
        (["0,a,0", "0,0,0"], None, "not a comma-separated row"),
        (["0,0,0", "0,0,0"], ["# x0_m: 0", "# dx_m: 0.5"], "header lacks"),
        (
            ["0,0,0", "0,0,0"],
            ["# x0_m: 0", "# y0_m: 0", "# dx_m: -1", "# dy_m: 1"],
            "must be > 0",
        ),
        (["0,0,0"], None, "at least 2 rows"),
    ],
)
def test_bad_heightmaps(tmp_path, rows, header, words):
    path = write_csv(tmp_path, rows, header)
    with pytest.raises(InputError) as info:
        load_terrain(str(path))
    assert str(info.value).startswith(f"{path}: terrain: ")
    assert words in str(info.value)


def test_terrain_yaml(tmp_path):
    (tmp_path / "t.yaml").write_text(
        "kind: iso8608\nclass: B\nseed: 2\nlength_m: 100\n"
    )
    terrain = load_terrain(str(tmp_path / "t.yaml"))
    assert terrain.name == "iso8608:B:seed=2"
    assert terrain.extent.x_max - terrain.extent.x_min == pytest.approx(99.9)
    assert terrain.extent.y_max - terrain.extent.y_min == pytest.approx(39.8)
    (tmp_path / "bad.yaml").write_text(
        "kind: iso8608\nclass: B\ncolour: red\n"
    )
    with pytest.raises(InputError, match="colour: unknown field"):
        load_terrain(str(tmp_path / "bad.yaml"))


def test_shipped_terrain_files_load():
    files = sorted(data_dir("terrain").glob("*.yaml"))
    assert files
    for f in files:
        assert isinstance(load_terrain(str(f)), GridTerrain)


# ---------------------------------------------------------------------------
# the aggressive family
# ---------------------------------------------------------------------------
def test_the_family_defaults_are_the_designed_field(aggressive):
    from sprayer_drake.terrain.aggressive import aggressive as build
    from sprayer_drake.terrain.aggressive_config import AggressiveFieldConfig

    again = build(config=AggressiveFieldConfig())
    np.testing.assert_array_equal(again.xs, aggressive.xs)
    np.testing.assert_array_equal(again.z, aggressive.z)


def test_a_terrace_parameter_changes_only_its_terrace():
    """Raising the first crest by 0.3 m raises the surface at that crest by
    exactly 0.3 m and leaves the second terrace and the field alone."""
    from sprayer_drake.terrain.aggressive import aggressive_height
    from sprayer_drake.terrain.aggressive_config import (
        AggressiveFieldConfig,
        Terrace,
    )

    higher = AggressiveFieldConfig(
        first_terrace=Terrace(
            crossing_s=17.5, skew_deg=25.0, crest_height_m=0.8
        )
    )
    first, second = terrace_crest_x_m()
    x = np.array([first, second, 5.0, 150.0])
    y = np.zeros_like(x)
    change = aggressive_height(x, y, config=higher) - aggressive_height(x, y)
    np.testing.assert_allclose(change, [0.3, 0.0, 0.0, 0.0], atol=1e-12)


def test_aggressive_terrain_by_dotted_path_and_as_a_file(tmp_path):
    from sprayer_drake import load_scenario
    from sprayer_drake.scenario.terrain import scenario_terrain
    from sprayer_drake.terrain.aggressive import aggressive_height

    scenario = load_scenario(
        None,
        {
            "terrain": "aggressive",
            "aggressive_terrain.second_terrace.crest_height_m": 0.9,
        },
    )
    by_path = scenario_terrain(scenario)
    (tmp_path / "field.yaml").write_text(
        "kind: aggressive\nsecond_terrace: {crest_height_m: 0.9}\n"
        "dx_m: 0.1\ndy_m: 0.2\n"
    )
    from_file = load_terrain(str(tmp_path / "field.yaml"))
    crest = terrace_crest_x_m()[1]
    for terrain in (by_path, from_file):
        assert terrain.height(np.array([crest]), np.array([0.0]))[
            0
        ] == pytest.approx(
            0.9 + aggressive_height(crest, 0.0, terraces=False), abs=1e-3
        )
    assert from_file.name == "field:dx=0.1:dy=0.2"
    assert np.allclose(np.diff(from_file.xs), 0.1)


@pytest.mark.parametrize(
    "text, words",
    [
        (
            "kind: aggressive\nfirst_terrace: {height: 1}\n",
            "first_terrace.height: unknown field",
        ),
        (
            "kind: aggressive\nlong_wave: {wavelength_x_m: 0}\n",
            "long_wave.wavelength_x_m: must be > 0 m",
        ),
        (
            "kind: aggressive\nsecond_terrace: {skew_deg: 80}\n",
            "second_terrace.skew_deg: must lie in [-60, 60] deg",
        ),
        ("kind: aggressive\ndx_m: 0\n", "dx_m: must lie in [0.05, 5] m"),
        (
            "kind: aggressive\nfade_in_m: soon\n",
            "fade_in_m: expected a number",
        ),
    ],
)
def test_bad_aggressive_file_names_the_field(tmp_path, text, words):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        load_terrain(str(path))
    assert words in str(info.value) and str(path) in str(info.value)


def test_a_file_field_and_scenario_parameters_do_not_mix(tmp_path):
    from sprayer_drake import load_scenario

    (tmp_path / "field.yaml").write_text("kind: aggressive\n")
    with pytest.raises(InputError, match="not both"):
        load_scenario(
            None,
            {
                "terrain": str(tmp_path / "field.yaml"),
                "aggressive_terrain.fade_in_m": 5.0,
            },
        )
