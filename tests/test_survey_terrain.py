"""Terrain from survey data (issue 34): GeoTIFF DEMs, LAS/LAZ clouds,
wheel-track profiles and OpenCRG, read along a pass and exported; each
file here is made by the test, in the conventions real ones use."""

import json

import laspy
import numpy as np
import pytest
import rasterio
from cli_helpers import run_cli, run_cli_here, write
from pyproj import CRS, Transformer
from rasterio.transform import from_origin

from sprayer_drake.core.errors import InputError
from sprayer_drake.terrain.crg import read_crg
from sprayer_drake.terrain.export import export_terrain, uniform_grid
from sprayer_drake.terrain.iso8608 import ISO8608_GD_N0, iso8608
from sprayer_drake.terrain.roughness import analyse_terrain
from sprayer_drake.terrain.specs import load_terrain

E0, N0 = 500_000.0, 4_650_000.0
"""Where the synthetic field lies in UTM zone 15N [m]."""
FT_US = 1200.0 / 3937.0


@pytest.fixture(scope="module")
def field():
    """The synthetic ISO 8608 class-C field (200 x 40 m, 0.1 x 0.2 m)."""
    return iso8608("C", seed=4)


def sample_points(n=10_000, x=(-9.0, 149.0), y=(-19.0, 19.0), seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(*x, n), rng.uniform(*y, n)


def write_dem(path, field, crs=None, origin=(0.0, 0.0), scale=1.0, **kw):
    """``field`` as a north-up DEM: x east, y north from ``origin`` (in
    the CRS's units), heights and coordinates divided by ``scale`` (the
    unit in metres); ``kw`` changes the profile (nodata...)."""
    xs, ys, z = uniform_grid(field)
    dx, dy = xs[1] - xs[0], ys[1] - ys[0]
    raster = (z.T[::-1] / scale).astype("float32")
    holes = kw.pop("holes", None)
    if holes is not None:
        raster[holes] = kw["nodata"]
    profile = dict(
        driver="GTiff",
        width=raster.shape[1],
        height=raster.shape[0],
        count=1,
        dtype="float32",
        crs=crs,
        transform=from_origin(
            origin[0] + (xs[0] - dx / 2) / scale,
            origin[1] + (ys[-1] + dy / 2) / scale,
            dx / scale,
            dy / scale,
        ),
    )
    profile.update(kw)
    with rasterio.open(path, "w", **profile) as dst:
        dst.write(raster, 1)
    return path


def terrain_file(folder, name, **data):
    import yaml

    return write(folder, yaml.safe_dump(data), name)


# --------------------------------------------------------------------------
# round trips
# --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "spec", ["iso8608:C", "aggressive_identified:dx=0.1:dy=0.2"]
)
def test_export_and_read_back_gives_the_same_heights(spec, tmp_path):
    """OpenCRG (12-digit doubles) and GeoTIFF (float32) round trips on
    10,000 points, within each format's quantisation."""
    terrain = load_terrain(spec)
    x, y = sample_points(x=(terrain.extent.x_min, terrain.extent.x_max))
    crg = export_terrain(terrain, tmp_path / "t.crg", "crg")
    back = read_crg(crg)
    scale = np.abs(terrain.z).max()
    assert np.abs(back.height(x, y) - terrain.height(x, y)).max() <= (
        1e-11 * max(scale, 1.0)
    )
    tif = export_terrain(terrain, tmp_path / "t.tif", "geotiff")
    e = terrain.extent
    dem = terrain_file(
        tmp_path,
        "dem.yaml",
        kind="geotiff",
        file=tif.name,
        units="m",
        **{
            "pass": {
                "start": [0.0, 0.0],
                "heading_deg": 90.0,
                "length_m": float(e.x_max - 1.0),
                "behind_m": float(-e.x_min - 0.5),
                "width_m": 38.0,
            }
        },
    )
    read = load_terrain(str(dem))
    datum = read.provenance["datum_offset_m"]
    assert datum == pytest.approx(float(terrain.height(0.0, 0.0)), abs=1e-6)
    # float32: half a unit in the last place of the largest height
    quantum = float(np.spacing(np.float32(scale)))
    xs, ys = sample_points(x=(-9.0, e.x_max - 1.5), y=(-18.9, 18.9))
    difference = read.height(xs, ys) + datum - terrain.height(xs, ys)
    assert np.abs(difference).max() <= 2 * quantum


@pytest.mark.slow
def test_a_run_on_the_exported_terrain_gives_the_same_metrics(tmp_path):
    """A run on the OpenCRG read back is a run on the same terrain: its
    mesh (6 decimals) and height() agree to 1e-12 m, so the metrics are
    the original's to 1e-9 relative (byte-identical here)."""
    from sprayer_drake.analysis.metrics import compute_metrics
    from sprayer_drake.scenario.load import scenario_from_dict
    from sprayer_drake.sim.simulate import simulate

    export_terrain(load_terrain("iso8608:C"), tmp_path / "c.crg", "crg")
    runs = {}
    for spec in ("iso8608:C", str(tmp_path / "c.crg")):
        scenario = scenario_from_dict(
            {"terrain": spec, "duration_s": 1.5, "speed_m_s": 3.0}
        )
        runs[spec] = compute_metrics(simulate(scenario))
    original, back = runs.values()
    assert original.keys() == back.keys()
    for name, value in original.items():
        if isinstance(value, float):
            assert back[name] == pytest.approx(value, rel=1e-9, abs=1e-12)
        else:
            assert back[name] == value, name


# --------------------------------------------------------------------------
# known answers: a class-C field read back is class C
# --------------------------------------------------------------------------


def _assert_class_c(terrain):
    result = analyse_terrain(terrain, (0.0, 145.0))
    generated = ISO8608_GD_N0["C"]
    for track in result.tracks:
        assert track.iso_class == "C", track
        assert abs(track.gd_n0_m3 / generated - 1) < 0.2, track.gd_n0_m3
    return result


def test_a_class_c_geotiff_in_utm_is_class_c(field, tmp_path):
    write_dem(tmp_path / "c.tif", field, crs="EPSG:32615", origin=(E0, N0))
    dem = terrain_file(
        tmp_path,
        "c.yaml",
        kind="geotiff",
        file="c.tif",
        **{
            "pass": {
                "start": [E0, N0],
                "heading_deg": 90,
                "length_m": 150,
                "width_m": 36,
            }
        },
    )
    terrain = load_terrain(str(dem))
    assert terrain.provenance["crs"] == "EPSG:32615"
    assert terrain.provenance["horizontal_unit"] == "metre"
    _assert_class_c(terrain)


def write_cloud(path, field, classes=True, noise_m=0.001, seed=0, ground=2):
    """``field`` as a LAS/LAZ cloud in UTM 15N: ground points every ~0.014
    m² with ``noise_m`` of noise, and (with ``classes``) vegetation
    points (class 5) 0.5 m above, which the reader must leave out. The
    pass heads north from (E0, N0): x north, y west."""
    rng = np.random.default_rng(seed)
    n = 500_000
    x = rng.uniform(-10.5, 150.5, n)
    y = rng.uniform(-18.5, 18.5, n)
    z = field.height(x, y) + rng.normal(0, noise_m, n)
    cls = np.full(n, ground if classes else 1, dtype=np.uint8)
    if classes:
        veg = rng.random(n) < 0.2
        z[veg] += 0.5
        cls[veg] = 5
    header = laspy.LasHeader(point_format=3, version="1.4")
    header.scales = [0.001, 0.001, 0.0001]
    header.offsets = [E0, N0, 0.0]
    header.add_crs(CRS.from_epsg(32615))
    las = laspy.LasData(header)
    las.x = E0 - y
    las.y = N0 + x
    las.z = z
    las.classification = cls
    las.write(str(path))
    return path


NORTH_PASS = {
    "start": [E0, N0],
    "heading_deg": 0,
    "length_m": 150,
    "width_m": 36,
}


@pytest.mark.parametrize("suffix", [".las", ".laz"])
def test_a_class_c_cloud_with_vegetation_is_gridded_on_its_ground(
    field, tmp_path, suffix
):
    """LAS and LAZ, ground (class 2) and vegetation (class 5, 0.5 m up):
    the vegetation is left out, the empty nodes are counted and filled,
    the field is class C within 20 % and its heights within 4 mm."""
    cloud = write_cloud(tmp_path / f"c{suffix}", field)
    spec = terrain_file(
        tmp_path,
        "c.yaml",
        kind="pointcloud",
        file=cloud.name,
        **{"pass": NORTH_PASS},
    )
    terrain = load_terrain(str(spec))
    p = terrain.provenance
    assert p["classes"] == [2, 5] and p["ground"] == "class 2"
    assert 0 < p["empty_share"] < 0.5 and p["empty_nodes"] > 0
    datum = p["datum_offset_m"]
    x, y = sample_points(x=(-9, 149), y=(-17, 17))
    error = terrain.height(x, y) + datum - field.height(x, y)
    assert np.sqrt(np.mean(error**2)) < 0.004, np.sqrt(np.mean(error**2))
    _assert_class_c(terrain)


def test_an_unclassified_cloud_needs_ground_all(field, tmp_path):
    write_cloud(tmp_path / "u.las", field, classes=False)
    spec = terrain_file(
        tmp_path,
        "u.yaml",
        kind="pointcloud",
        file="u.las",
        **{"pass": NORTH_PASS},
    )
    with pytest.raises(InputError, match="unclassified; give ground: all"):
        load_terrain(str(spec))
    spec = terrain_file(
        tmp_path,
        "a.yaml",
        kind="pointcloud",
        file="u.las",
        ground="all",
        **{"pass": NORTH_PASS},
    )
    assert load_terrain(str(spec)).provenance["classes"] == [1]


# --------------------------------------------------------------------------
# real-world conventions
# --------------------------------------------------------------------------


def test_a_geotiff_with_nodata_holes_is_filled_and_counted(field, tmp_path):
    holes = np.zeros((200, 2000), dtype=bool)
    holes[95:105, 500:520] = True  # 2 x 2 m under the pass's centre line
    write_dem(
        tmp_path / "h.tif",
        field,
        crs="EPSG:32615",
        origin=(E0, N0),
        nodata=-9999.0,
        holes=holes,
    )
    spec = terrain_file(
        tmp_path,
        "h.yaml",
        kind="geotiff",
        file="h.tif",
        **{
            "pass": {
                "start": [E0, N0],
                "heading_deg": 90,
                "length_m": 150,
                "width_m": 36,
            }
        },
    )
    terrain = load_terrain(str(spec))
    p = terrain.provenance
    assert p["nodata"] == -9999.0
    # the hole spans x 30..32 m, y -1..1 m: its nodes and a ring of one
    assert 200 <= p["nodata_nodes_filled"] <= 400
    datum = p["datum_offset_m"]
    assert terrain.z.min() + datum > -1.0  # no -9999 got through
    far = (np.array([10.0, 80.0]), np.array([5.0, -5.0]))
    assert terrain.height(*far) + datum == pytest.approx(
        field.height(*far), abs=1e-6
    )


def test_a_geotiff_in_us_survey_feet(field, tmp_path):
    """Coordinates and heights in US survey feet (no band unit: the CRS's
    unit is taken, and said); the pass's start in feet, its lengths in
    metres; the terrain comes out in metres."""
    origin = (E0 / FT_US / 10, N0 / FT_US / 10)
    write_dem(
        tmp_path / "f.tif",
        field,
        crs="EPSG:2236",
        origin=origin,
        scale=FT_US,
    )
    spec = terrain_file(
        tmp_path,
        "f.yaml",
        kind="geotiff",
        file="f.tif",
        **{
            "pass": {
                "start": list(origin),
                "heading_deg": 90,
                "length_m": 150,
                "width_m": 36,
            }
        },
    )
    terrain = load_terrain(str(spec))
    p = terrain.provenance
    assert p["horizontal_unit"] == "US survey foot"
    assert p["vertical_unit_m"] == pytest.approx(FT_US)
    assert "taken as the CRS's linear unit" in p["vertical_unit_from"]
    x, y = sample_points(x=(-9, 149), y=(-17, 17))
    error = terrain.height(x, y) + p["datum_offset_m"] - field.height(x, y)
    assert np.abs(error).max() < 1e-5


def write_tiff_by_hand(path, raster, origin, pixel_m, epsg, raster_type):
    """A float32 GeoTIFF written byte by byte, as a writer other than GDAL
    does (TIFF 6.0 and GeoTIFF 1.1, one strip, little-endian): the
    ModelTiepoint puts raster (0, 0) at ``origin``, and the GeoKey
    ``GTRasterTypeGeoKey`` says what that raster point is: 1 the corner
    of the first pixel (PixelIsArea), 2 its centre (PixelIsPoint)."""
    import struct

    rows, cols = raster.shape
    data = raster.astype("<f4").tobytes()
    extra = [  # (tag, type, count, payload) of the out-of-line values
        (33550, 12, 3, struct.pack("<3d", pixel_m, pixel_m, 0.0)),
        (33922, 12, 6, struct.pack("<6d", 0, 0, 0, *origin, 0.0)),
        (
            34735,
            3,
            16,
            struct.pack(
                "<16H",
                *(1, 1, 0, 3),  # version 1.1.0, three keys
                *(1024, 0, 1, 1),  # GTModelTypeGeoKey: projected
                *(1025, 0, 1, raster_type),  # GTRasterTypeGeoKey
                *(3072, 0, 1, epsg),  # ProjectedCSTypeGeoKey
            ),
        ),
    ]
    inline = [  # (tag, type, value): SHORT 3, LONG 4
        (256, 4, cols),
        (257, 4, rows),
        (258, 3, 32),  # BitsPerSample
        (259, 3, 1),  # no compression
        (262, 3, 1),  # BlackIsZero
        (273, 4, None),  # StripOffsets: after the extra values
        (277, 3, 1),  # SamplesPerPixel
        (278, 4, rows),  # RowsPerStrip
        (279, 4, len(data)),  # StripByteCounts
        (284, 3, 1),  # PlanarConfiguration: chunky
        (339, 3, 3),  # SampleFormat: IEEE float
    ]
    n_tags = len(inline) + len(extra)
    offset = 8 + 2 + 12 * n_tags + 4
    entries, blobs = [], b""
    for tag, kind, count, payload in extra:
        entries.append((tag, struct.pack("<HHII", tag, kind, count, offset)))
        offset += len(payload)
        blobs += payload
    for tag, kind, value in inline:
        value = offset if value is None else value
        fmt = "<HHIH2x" if kind == 3 else "<HHII"
        entries.append((tag, struct.pack(fmt, tag, kind, 1, value)))
    ifd = struct.pack("<H", n_tags) + b"".join(e for _, e in sorted(entries))
    path.write_bytes(
        b"II" + struct.pack("<HI", 42, 8) + ifd + b"\0" * 4 + blobs + data
    )
    return path


@pytest.mark.parametrize("raster_type", [1, 2], ids=["area", "point"])
def test_a_pixel_is_point_file_from_another_writer(raster_type, tmp_path):
    """A plane z = 0.1 E + 0.05 N (bilinear sampling is exact on it) on a
    1 m raster in UTM, the same pixel values and tiepoint written as
    PixelIsArea and as PixelIsPoint without GDAL. The two conventions put
    the samples half a pixel apart, which on this plane is 25 mm (measured
    with GDAL told to ignore PixelIsPoint, GTIFF_POINT_GEO_IGNORE); the
    heights read back are the plane's within float32 rounding in both."""
    rows, cols = 60, 240
    e = E0 + np.arange(cols) + (0.5 if raster_type == 1 else 0.0)
    n = N0 - np.arange(rows) - (0.5 if raster_type == 1 else 0.0)
    east, north = np.meshgrid(e - E0, n - N0)
    write_tiff_by_hand(
        tmp_path / "p.tif",
        0.1 * east + 0.05 * north,
        (E0, N0),
        1.0,
        32615,
        raster_type,
    )
    start = (E0 + 20.0, N0 - 30.0)
    spec = terrain_file(
        tmp_path,
        "p.yaml",
        kind="geotiff",
        file="p.tif",
        **{
            "pass": {
                "start": list(start),
                "heading_deg": 90,
                "length_m": 150,
                "width_m": 36,
            }
        },
    )
    terrain = load_terrain(str(spec))
    p = terrain.provenance
    assert p["pixel_convention"] == ("Area" if raster_type == 1 else "Point")
    x, y = sample_points(x=(-5, 145), y=(-17, 17))
    plane = 0.1 * (start[0] - E0 + x) + 0.05 * (start[1] - N0 + y)
    error = terrain.height(x, y) + p["datum_offset_m"] - plane
    assert np.abs(error).max() < 2e-5


def test_a_pass_in_longitude_and_latitude(field, tmp_path):
    """Two WGS 84 points 120 m apart heading east in UTM 15N: the pass
    is placed through pyproj and reads the field along x (to the
    projection's convergence, about 0.5 degree here, over the tracks)."""
    write_dem(tmp_path / "c.tif", field, crs="EPSG:32615", origin=(E0, N0))
    to_lonlat = Transformer.from_crs("EPSG:32615", "EPSG:4326", always_xy=True)
    start = to_lonlat.transform(E0 + 5.0, N0)
    end = to_lonlat.transform(E0 + 125.0, N0)
    spec = terrain_file(
        tmp_path,
        "ll.yaml",
        kind="geotiff",
        file="c.tif",
        **{
            "pass": {
                "start_lonlat": list(start),
                "end_lonlat": list(end),
                "width_m": 8,
            }
        },
    )
    terrain = load_terrain(str(spec))
    grid = terrain.provenance["pass"]
    assert grid["length_m"] == pytest.approx(120.0 / 0.9996, rel=2e-3)
    assert grid["start"] == pytest.approx([E0 + 5.0, N0], abs=1e-3)
    x = np.linspace(0, 100, 400)
    along = terrain.height(x, 0 * x) + terrain.provenance["datum_offset_m"]
    assert np.abs(along - field.height(5.0 + x * 0.9996, 0 * x)).max() < 3e-3


def test_wheel_track_profiles_make_a_field_that_carries_them(tmp_path):
    x = np.arange(0, 100.01, 0.25)
    left, right = 0.05 * np.sin(x / 3), 0.03 * np.cos(x / 5)
    rows = "\n".join(
        f"{a:g},{b:.6f},{c:.6f}" for a, b, c in zip(x, left, right)
    )
    write(tmp_path, "distance_m,left_m,right_m\n" + rows + "\n", "t.csv")
    spec = terrain_file(tmp_path, "t.yaml", kind="tracks", file="t.csv")
    terrain = load_terrain(str(spec))
    assert np.abs(terrain.height(x, 0 * x + 1.524) - left).max() < 1e-6
    assert np.abs(terrain.height(x, 0 * x - 1.524) - right).max() < 1e-6
    assert terrain.height(50.0, 10.0) == pytest.approx(left[200], abs=1e-6)
    assert terrain.height(50.0, 0.0) == pytest.approx(
        0.5 * (left[200] + right[200]), abs=1e-6
    )


CRG_HEADER = """\
* a file built from the OpenCRG specification
$CT
straight road, 4 x 2 m, 1 m x 0.5 m grid, LRFI
$
$ROAD_CRG                                ! road parameters
REFERENCE_LINE_START_U   = 0.0
REFERENCE_LINE_END_U     = 4.0
REFERENCE_LINE_INCREMENT = 1.0
LONG_SECTION_V_RIGHT     = -1.0
LONG_SECTION_V_LEFT      = 1.0
LONG_SECTION_V_INCREMENT = 0.5
$!**********************************************************************
$KD_Definition
#:LRFI
D:reference line slope,m/m
D:reference line banking,m/m
D:long section 1,m
D:long section 2,m
D:long section 3,m
D:long section 4,m
D:long section 5,m
$!**********************************************************************
$$$$$$$$10$$$$$$$$20$$$$$$$$30$$$$$$$$40$$$$$$$$50$$$$$$$$60$$$$$$$$70$$$$$$$$80
"""


def lrfi(row):
    return "".join("*missing* " if v is None else f"{v:10.7f}" for v in row)


def test_an_lrfi_crg_with_slope_banking_and_missing_values(tmp_path):
    rows = [
        [None, 0.0, 0.0, 0.01, 0.02, 0.01, 0.0],
        [0.02, 0.0, 0.0, 0.01, None, 0.01, 0.0],
        [0.02, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
        [-0.01, 0.1, 0.0, 0.0, 0.0, 0.0, -0.01],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ]
    text = CRG_HEADER + "\n".join(lrfi(r) for r in rows) + "\n"
    path = write(tmp_path, text, "road.crg")
    terrain = read_crg(path)
    assert list(terrain.xs) == [0, 1, 2, 3, 4]
    assert list(terrain.ys) == [-1, -0.5, 0, 0.5, 1]
    assert terrain.provenance["missing_values_filled"] == 1
    z = terrain.z
    assert z[0, 2] == pytest.approx(0.02)
    assert z[1, 2] == pytest.approx(0.02 + 0.01)  # the gap, along v
    # reference line: 0, 0.02, 0.04, 0.03, 0.03; banking 0.1 at u = 2, 3
    assert z[2, 4] == pytest.approx(0.04 + 0.1 * 1.0)
    assert z[3, 4] == pytest.approx(0.03 - 0.01 + 0.1 * 1.0)
    assert z[4, 0] == pytest.approx(0.03)


# --------------------------------------------------------------------------
# bad input: exit 2, one line, nothing written
# --------------------------------------------------------------------------


def _refused(tmp_path, spec, words):
    """`terrain show SPEC` exits 2 with one line containing ``words`` and
    writes nothing (in this process: a case of each kind goes through a
    new one in tests/test_cli.py)."""
    out = tmp_path / "show.png"
    result = run_cli_here("terrain", "show", str(spec), "--out", str(out))
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, lines
    assert words in lines[0], lines[0]
    assert not out.exists()


def test_bad_survey_input_exits_2_in_one_line(field, tmp_path):
    # a DEM in a geographic CRS, the pass in its (projected) coordinates
    xs, ys, z = uniform_grid(field)
    with rasterio.open(
        tmp_path / "geo.tif",
        "w",
        driver="GTiff",
        width=len(xs),
        height=len(ys),
        count=1,
        dtype="float32",
        crs="EPSG:4326",
        transform=from_origin(-93.0, 42.0, 1e-6, 1e-6),
    ) as dst:
        dst.write(z.T[::-1].astype("float32"), 1)
    geo = terrain_file(
        tmp_path,
        "geo.yaml",
        kind="geotiff",
        file="geo.tif",
        **{
            "pass": {"start": [-93.0, 42.0], "heading_deg": 90, "length_m": 50}
        },
    )
    _refused(
        tmp_path,
        geo,
        "geographic (EPSG:4326, degrees): give the pass "
        "as start_lonlat and end_lonlat",
    )
    # a pass outside the DEM
    write_dem(tmp_path / "c.tif", field, crs="EPSG:32615", origin=(E0, N0))
    outside = terrain_file(
        tmp_path,
        "out.yaml",
        kind="geotiff",
        file="c.tif",
        **{
            "pass": {
                "start": [E0 + 100, N0],
                "heading_deg": 90,
                "length_m": 150,
            }
        },
    )
    _refused(tmp_path, outside, "pass: the pass leaves the DEM")
    # a cloud with no ground points
    write_cloud(tmp_path / "veg.las", field, ground=5)
    veg = terrain_file(
        tmp_path,
        "veg.yaml",
        kind="pointcloud",
        file="veg.las",
        **{"pass": NORTH_PASS},
    )
    _refused(
        tmp_path,
        veg,
        "no ground points (class 2) among its classified points (classes 5)",
    )
    # a truncated LAZ
    whole = write_cloud(tmp_path / "w.laz", field).read_bytes()
    (tmp_path / "cut.laz").write_bytes(whole[: len(whole) // 2])
    cut = terrain_file(
        tmp_path,
        "cut.yaml",
        kind="pointcloud",
        file="cut.laz",
        **{"pass": NORTH_PASS},
    )
    _refused(tmp_path, cut, "cut.laz")
    # a CRG with a wrong header
    bad = CRG_HEADER.replace("= 1.0\nLONG", "= one\nLONG", 1)
    path = write(tmp_path, bad + lrfi([0.0] * 7) + "\n", "bad.crg")
    _refused(tmp_path, path, "REFERENCE_LINE_INCREMENT: not a number ('one')")


def test_a_curved_reference_line_is_refused_in_one_line(tmp_path):
    text = CRG_HEADER.replace(
        "D:reference line slope,m/m", "D:reference line phi,rad"
    )
    rows = [[None, 0, 0, 0, 0, 0, 0]] + [
        [0.01 * k, 0, 0, 0, 0, 0, 0] for k in range(1, 5)
    ]
    path = write(tmp_path, text + "\n".join(map(lrfi, rows)) + "\n", "c.crg")
    _refused(tmp_path, path, "the reference line is curved")


def test_terrain_analyse_and_export_on_the_command_line(tmp_path):
    png, report = tmp_path / "psd.png", tmp_path / "a.json"
    result = run_cli(
        "terrain",
        "analyse",
        "iso8608:C",
        "--out",
        str(png),
        "--json",
        str(report),
    )
    assert result.returncode == 0, result.stderr
    assert "left track (y = +1.524 m): ISO 8608 class C" in result.stdout
    assert png.stat().st_size > 10_000
    numbers = json.loads(report.read_text())
    assert numbers["tracks"]["right"]["iso8608_class"] == "C"
    crg = tmp_path / "a.crg"
    result = run_cli(
        "terrain",
        "export",
        "aggressive",
        "--format",
        "crg",
        "--out",
        str(crg),
    )
    assert result.returncode == 0, result.stderr
    assert "resampled (largest difference" in result.stdout
    assert read_crg(crg).extent.x_max > 100


@pytest.mark.parametrize(
    "data, words",
    [
        ({"start": [0, 0], "heading_deg": 90}, "pass.length_m: missing"),
        (
            {
                "start": [0, 0],
                "heading_deg": 90,
                "length_m": 50,
                "start_lonlat": [1, 2],
            },
            "pass: give start and heading_deg",
        ),
        ({"start_lonlat": [-93.6, 42.0]}, "pass.end_lonlat: missing"),
        (
            {"start_lonlat": [42.0, -93.6], "end_lonlat": [42.1, -93.6]},
            "pass.start_lonlat: latitude -93.6 is outside [-90, 90]",
        ),
        (
            {"start": [0, 0], "heading_deg": True, "length_m": 50},
            "pass.heading_deg: must be a bearing",
        ),
        (
            {"start": [0, "east"], "heading_deg": 0, "length_m": 50},
            "pass.start: expected two finite numbers",
        ),
        (
            {"start": [0, 0], "heading_deg": 0, "length_m": 50, "wide": 3},
            "pass.wide: unknown key",
        ),
    ],
)
def test_a_bad_pass_is_refused_in_one_line(data, words):
    from sprayer_drake.terrain.survey_pass import survey_pass_from

    with pytest.raises(InputError) as info:
        survey_pass_from(data, "f.yaml")
    message = str(info.value)
    assert message.startswith("f.yaml: " + words), message
    assert "\n" not in message
