"""A straight pass across a surveyed field: where the machine drives, as a
grid of the toolkit's terrain frame (x forward along the pass from its
start, y to the left, metres) placed in the survey's coordinates.

A pass is given either

- by ``start: [E, N]`` (in the survey's coordinate reference system and
  its units: what a GIS shows) and ``heading_deg`` (the direction of
  travel as a bearing: degrees clockwise from the grid's north, the CRS's
  +y axis; 90 = along +E), with ``length_m``; or
- by ``start_lonlat`` and ``end_lonlat`` ([longitude, latitude] in
  degrees, WGS 84), converted with pyproj through a transverse Mercator
  projection centred on the start (so lengths are ground metres there);
  ``length_m`` defaults to the distance between the two.

The terrain spans x from ``-behind_m`` (the wheels start behind the
origin) to ``length_m`` and y over ``width_m`` (default 38 m: the booms'
reach of ±18.3 m and a margin), on a
``spacing_m`` (dx, dy) grid. In a projected CRS, distances are grid
distances (the projection's scale factor, 0.9996 at a UTM central
meridian, is not removed).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from sprayer_drake.core.errors import InputError, as_number, brief
from sprayer_drake.terrain.grid import GRID_SPACING_M

PASS_KEYS = (
    "start",
    "heading_deg",
    "start_lonlat",
    "end_lonlat",
    "length_m",
    "behind_m",
    "width_m",
    "spacing_m",
)
UNITS_M = {
    "m": 1.0,
    "metre": 1.0,
    "meter": 1.0,
    "metres": 1.0,
    "meters": 1.0,
    "ft": 0.3048,
    "foot": 0.3048,
    "feet": 0.3048,
    "international foot": 0.3048,
    "us survey foot": 1200.0 / 3937.0,
    "us_survey_foot": 1200.0 / 3937.0,
    "ftus": 1200.0 / 3937.0,
    "us-ft": 1200.0 / 3937.0,
    "foot_us": 1200.0 / 3937.0,
}
"""Unit names (lower case) -> metres."""


def unit_metres(name: str) -> float | None:
    """Metres per ``name`` (a length unit's name), None if unknown."""
    return UNITS_M.get(str(name).strip().lower())


def horizontal_unit(crs, units, name: str, where: str) -> tuple[float, str]:
    """Metres per unit of a survey file's coordinates and the unit's name:
    its CRS's (a pyproj CRS; NaN and 'degree' for a geographic one), or,
    for a file without a CRS, metres if the terrain file says ``units: m``
    (InputError otherwise). ``name`` is the file's, ``where`` the terrain
    file's."""
    if crs is None:
        if units != "m":
            raise InputError(
                f"{name} has no coordinate reference system: give units: m "
                "if its coordinates are metres in a local frame",
                source=where,
                field="units",
            )
        return 1.0, "metre (units: m)"
    if crs.is_geographic:
        return math.nan, "degree"
    axis = crs.axis_info[0]
    return float(axis.unit_conversion_factor), axis.unit_name


def vertical_unit(
    crs,
    given: str | None,
    stated: str | None,
    horizontal: tuple[float, str],
    name: str,
    where: str,
) -> tuple[float, str]:
    """Metres per height unit and where that came from, in this order:
    ``given`` (the terrain file's ``vertical_unit``), ``stated`` (the
    file's own, e.g. a GeoTIFF band's unit), the CRS's vertical axis if it
    is compound, else the ``horizontal`` unit (metres, name), said so;
    InputError for an unknown ``given`` or nothing to go on."""
    if given is not None:
        factor = unit_metres(given)
        if factor is None:
            raise InputError(
                f"unknown unit {brief(given)} (known: "
                f"{', '.join(sorted(UNITS_M))})",
                source=where,
                field="vertical_unit",
            )
        return factor, "vertical_unit in the terrain file"
    stated_m = unit_metres(stated) if stated else None
    if stated_m:
        return stated_m, f"the file's unit ({stated})"
    if crs is not None and crs.is_compound and len(crs.axis_info) >= 3:
        axis = crs.axis_info[2]
        return float(axis.unit_conversion_factor), (
            f"the CRS's vertical axis ({axis.unit_name})"
        )
    metres, label = horizontal
    if math.isnan(metres):
        raise InputError(
            f"{name} states no vertical unit and its CRS is geographic: "
            "give vertical_unit (m or ft)",
            source=where,
            field="vertical_unit",
        )
    return metres, (
        f"not stated in the file: taken as the CRS's linear unit "
        f"({label}); give vertical_unit to say otherwise"
    )


BEHIND_M = 10.0
"""Terrain behind the pass's start [m] (the rear wheels and a run-in)."""
LONGEST_PASS_M = 5000.0
PASS_WIDTH_M = 38.0
"""Default width of a pass's terrain [m]: the booms reach ±18.3 m, so
±19 m holds them with 0.7 m to spare (a survey is seldom wider than the
field's 40 m the toolkit's own terrains span)."""


@dataclasses.dataclass(frozen=True)
class SurveyPass:
    """A straight pass (see the module docstring); lengths in metres."""

    start: tuple[float, float] | None = None
    heading_deg: float | None = None
    start_lonlat: tuple[float, float] | None = None
    end_lonlat: tuple[float, float] | None = None
    length_m: float | None = None
    behind_m: float = BEHIND_M
    width_m: float = PASS_WIDTH_M
    spacing_m: tuple[float, float] = GRID_SPACING_M

    @property
    def geographic(self) -> bool:
        return self.start_lonlat is not None


def _pair(value, source, field, low=-math.inf, high=math.inf):
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise InputError(
            f"expected two numbers [a, b], got {brief(value)}",
            source=source,
            field=field,
        )
    numbers = [as_number(v) for v in value]
    if any(
        n is None or not math.isfinite(n) or not low <= n <= high
        for n in numbers
    ):
        raise InputError(
            f"expected two finite numbers in [{low:g}, {high:g}], got "
            f"{brief(value)}",
            source=source,
            field=field,
        )
    return float(numbers[0]), float(numbers[1])  # type: ignore[arg-type]


def _positive(value, source, field, high):
    number = as_number(value)
    if number is None or not 0 < number <= high:
        raise InputError(
            f"must be a number of metres in (0, {high:g}], got {brief(value)}",
            source=source,
            field=field,
        )
    return float(number)


def survey_pass_from(data, source: str) -> SurveyPass:
    """The ``pass`` mapping of a terrain file, checked (InputError naming
    ``pass.<key>``)."""
    if not isinstance(data, dict):
        raise InputError(
            "expected a mapping (start and heading_deg, or start_lonlat "
            "and end_lonlat)",
            source=source,
            field="pass",
        )
    unknown = sorted(map(str, set(data) - set(PASS_KEYS)))
    if unknown:
        raise InputError(
            f"unknown key (known: {', '.join(PASS_KEYS)})",
            source=source,
            field=f"pass.{unknown[0]}",
        )
    projected = "start" in data or "heading_deg" in data
    lonlat = "start_lonlat" in data or "end_lonlat" in data
    if projected == lonlat:
        raise InputError(
            "give start and heading_deg (in the survey's coordinates), or "
            "start_lonlat and end_lonlat, one of the two",
            source=source,
            field="pass",
        )
    values: dict = {}
    if projected:
        for key in ("start", "heading_deg", "length_m"):
            if key not in data:
                raise InputError(
                    "missing (a pass given by start and heading_deg needs "
                    "start, heading_deg and length_m)",
                    source=source,
                    field=f"pass.{key}",
                )
        values["start"] = _pair(data["start"], source, "pass.start")
        heading = as_number(data["heading_deg"])
        if heading is None or not -360 <= heading <= 360:
            raise InputError(
                f"must be a bearing in degrees in [-360, 360], got "
                f"{brief(data['heading_deg'])}",
                source=source,
                field="pass.heading_deg",
            )
        values["heading_deg"] = float(heading)
    else:
        for key in ("start_lonlat", "end_lonlat"):
            if key not in data:
                raise InputError(
                    "missing (a pass given in longitude and latitude needs "
                    "both start_lonlat and end_lonlat)",
                    source=source,
                    field=f"pass.{key}",
                )
            lon, lat = _pair(data[key], source, f"pass.{key}", -180, 180)
            if abs(lat) > 90:
                raise InputError(
                    f"latitude {lat:g} is outside [-90, 90] (the order is "
                    "[longitude, latitude])",
                    source=source,
                    field=f"pass.{key}",
                )
            values[key] = (lon, lat)
        if values["start_lonlat"] == values["end_lonlat"]:
            raise InputError(
                "start_lonlat and end_lonlat are the same point",
                source=source,
                field="pass.end_lonlat",
            )
    if "length_m" in data:
        values["length_m"] = _positive(
            data["length_m"], source, "pass.length_m", LONGEST_PASS_M
        )
    if "behind_m" in data:
        values["behind_m"] = _positive(
            data["behind_m"], source, "pass.behind_m", 100.0
        )
    if "width_m" in data:
        values["width_m"] = _positive(
            data["width_m"], source, "pass.width_m", 200.0
        )
    if "spacing_m" in data:
        dx, dy = _pair(data["spacing_m"], source, "pass.spacing_m", 0.01, 5)
        values["spacing_m"] = (dx, dy)
    return SurveyPass(**values)


@dataclasses.dataclass
class PassGrid:
    """The pass's terrain grid: ``xs`` (nx,), ``ys`` (ny,) [m] in the
    terrain frame, and where each node lies in the survey's CRS:
    ``east``, ``north`` (nx, ny) in its units."""

    xs: np.ndarray
    ys: np.ndarray
    east: np.ndarray
    north: np.ndarray
    heading_deg: float
    length_m: float
    start: tuple[float, float]
    """The start in the survey's CRS (its units)."""
    metres_per_unit: float = 1.0
    to_local: object = None
    """For a pass in longitude and latitude: the pyproj Transformer from
    the survey's CRS to the transverse Mercator centred on the start."""

    def pass_coordinates(self, east, north) -> tuple[np.ndarray, np.ndarray]:
        """Survey coordinates -> the pass frame (x along, y left) [m]."""
        if self.to_local is not None:
            de, dn = self.to_local.transform(east, north)  # type: ignore[attr-defined]
        else:
            de = (np.asarray(east) - self.start[0]) * self.metres_per_unit
            dn = (np.asarray(north) - self.start[1]) * self.metres_per_unit
        h = math.radians(self.heading_deg)
        de, dn = np.asarray(de), np.asarray(dn)
        return (
            de * math.sin(h) + dn * math.cos(h),
            -de * math.cos(h) + dn * math.sin(h),
        )


def _axes(survey_pass: SurveyPass, length_m: float):
    dx, dy = survey_pass.spacing_m
    nx = int(math.floor((length_m + survey_pass.behind_m) / dx + 1e-9)) + 1
    ny = int(math.floor(survey_pass.width_m / dy + 1e-9)) + 1
    xs = -survey_pass.behind_m + dx * np.arange(nx)
    ys = -0.5 * (ny - 1) * dy + dy * np.arange(ny)
    return xs, ys


def _offsets(xs, ys, heading_deg):
    """East and north offsets [m] of the nodes from the start: x along the
    bearing, y to its left."""
    h = math.radians(heading_deg)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    east = X * math.sin(h) - Y * math.cos(h)
    north = X * math.cos(h) + Y * math.sin(h)
    return east, north


def pass_grid(
    survey_pass: SurveyPass,
    crs,
    metres_per_unit: float,
    source: str,
) -> PassGrid:
    """The pass's grid placed in ``crs`` (a ``rasterio``/pyproj CRS, or
    None for a file without one, read as metres). InputError for a pass
    given in projected coordinates on a geographic CRS."""
    if survey_pass.geographic:
        from pyproj import CRS, Transformer

        lon0, lat0 = survey_pass.start_lonlat  # type: ignore[misc]
        local = CRS.from_proj4(
            f"+proj=tmerc +lat_0={lat0} +lon_0={lon0} +k=1 +x_0=0 "
            "+y_0=0 +datum=WGS84 +units=m +no_defs"
        )
        to_local = Transformer.from_crs("EPSG:4326", local, always_xy=True)
        e1, n1 = to_local.transform(*survey_pass.end_lonlat)  # type: ignore[misc]
        heading = math.degrees(math.atan2(e1, n1)) % 360.0
        length = survey_pass.length_m or math.hypot(e1, n1)
        if length > LONGEST_PASS_M:
            raise InputError(
                f"the two points are {length:.0f} m apart, longer than "
                f"{LONGEST_PASS_M:g} m (give length_m)",
                source=source,
                field="pass.end_lonlat",
            )
        xs, ys = _axes(survey_pass, length)
        de, dn = _offsets(xs, ys, heading)
        if crs is None:
            raise InputError(
                "the file has no coordinate reference system, so a pass in "
                "longitude and latitude cannot be placed on it",
                source=source,
                field="pass.start_lonlat",
            )
        to_file = Transformer.from_crs(local, crs, always_xy=True)
        east, north = to_file.transform(de, dn)
        start = to_file.transform(0.0, 0.0)
        return PassGrid(
            xs,
            ys,
            np.asarray(east),
            np.asarray(north),
            heading,
            length,
            (float(start[0]), float(start[1])),
            to_local=Transformer.from_crs(crs, local, always_xy=True),
        )
    if crs is not None and crs.is_geographic:
        raise InputError(
            f"the file's coordinate reference system is geographic "
            f"({crs.to_string()}, degrees): give the pass as start_lonlat "
            "and end_lonlat",
            source=source,
            field="pass.start",
        )
    length = float(survey_pass.length_m)  # type: ignore[arg-type]
    xs, ys = _axes(survey_pass, length)
    de, dn = _offsets(xs, ys, survey_pass.heading_deg)
    e0, n0 = survey_pass.start  # type: ignore[misc]
    return PassGrid(
        xs,
        ys,
        e0 + de / metres_per_unit,
        n0 + dn / metres_per_unit,
        float(survey_pass.heading_deg) % 360.0,  # type: ignore[arg-type]
        length,
        (e0, n0),
        metres_per_unit=metres_per_unit,
    )


def pass_summary(grid: PassGrid) -> dict:
    """The pass as run.json records it."""
    return {
        "start": list(grid.start),
        "heading_deg": grid.heading_deg,
        "length_m": grid.length_m,
        "x_m": [float(grid.xs[0]), float(grid.xs[-1])],
        "y_m": [float(grid.ys[0]), float(grid.ys[-1])],
        "spacing_m": [
            float(grid.xs[1] - grid.xs[0]),
            float(grid.ys[1] - grid.ys[0]),
        ],
    }
