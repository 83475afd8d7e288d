"""Terrain files: heightmap CSV files and terrain YAML files (their formats
in :mod:`sprayer_drake.terrain.specs`), including the parametric
``kind: aggressive`` field."""

import dataclasses
from pathlib import Path
from typing import Literal, TypedDict

import numpy as np

from sprayer_drake.core.errors import InputError, as_number, brief
from sprayer_drake.core.schema import load_typed
from sprayer_drake.core.yaml_io import read_text_file, read_yaml_file
from sprayer_drake.terrain.aggressive import (
    MIN_SPACING_M,
    aggressive,
    check_aggressive_config,
)
from sprayer_drake.terrain.aggressive_config import AggressiveFieldConfig
from sprayer_drake.terrain.grid import GRID_SPACING_M, GridTerrain
from sprayer_drake.terrain.iso8608 import iso8608, parse_iso8608_spec
from sprayer_drake.terrain.library import NAMED_TERRAINS

HEIGHTMAP_KEYS = ("x0_m", "y0_m", "dx_m", "dy_m")
AGGRESSIVE_GRID_KEYS = ("dx_m", "dy_m")
"""Optional grid of a ``kind: aggressive`` file (both: a uniform grid of
that spacing [m]; neither: the adaptive grid)."""
YAML_KEYS = {
    "flat": {"kind"},
    "flat_box": {"kind"},
    "single_ramp": {"kind"},
    "aggressive": {
        "kind",
        *AGGRESSIVE_GRID_KEYS,
        *(f.name for f in dataclasses.fields(AggressiveFieldConfig)),
    },
    "iso8608": {"kind", "class", "seed", "length_m", "width_m"},
    "heightmap": {"kind", "file"},
    "geotiff": {"kind", "file", "pass", "units", "vertical_unit"},
    "pointcloud": {
        "kind",
        "file",
        "pass",
        "units",
        "vertical_unit",
        "ground",
    },
    "tracks": {"kind", "file", "track_m"},
    "crg": {"kind", "file"},
}
SURVEY_KINDS = ("geotiff", "pointcloud", "tracks", "crg")
"""Kinds read from a file the ``file`` key names (a survey, a profile, an
OpenCRG road)."""


class _FieldSize(TypedDict, total=False):
    """The size a ``kind: iso8608`` file may give its field [m]."""

    length_m: float
    width_m: float


_FIELD_SIZE_LIMITS: tuple[
    tuple[Literal["length_m", "width_m"], float], ...
] = (("length_m", 2000.0), ("width_m", 200.0))
"""The largest ``length_m`` and ``width_m`` of such a file [m]."""


def _error(message, source, field="terrain"):
    return InputError(message, source=source, field=field)


def read_heightmap_csv(path: Path) -> GridTerrain:
    """A heightmap CSV (see the module docstring) as a GridTerrain."""
    header: dict[str, float] = {}
    rows: list[list[float]] = []
    content = read_text_file(Path(path), str(path), "heightmap")
    for number, line in enumerate(content.splitlines(), start=1):
        text = line.strip()
        if not text:
            continue
        if text.startswith("#"):
            key, sep, value = text[1:].partition(":")
            if sep and key.strip() in HEIGHTMAP_KEYS:
                try:
                    header[key.strip()] = float(value)
                except ValueError:
                    raise _error(
                        f"line {number}: header {key.strip()} is not a number",
                        str(path),
                    ) from None
            continue
        try:
            values = [float(v) for v in text.split(",")]
        except ValueError:
            raise _error(
                f"line {number}: not a comma-separated row of numbers",
                str(path),
            ) from None
        if rows and len(values) != len(rows[0]):
            raise _error(
                f"line {number}: ragged row, {len(values)} "
                f"values where the first row has {len(rows[0])}",
                str(path),
            )
        if not all(np.isfinite(values)):
            raise _error(f"line {number}: NaN or infinite height", str(path))
        rows.append(values)
    missing = [k for k in HEIGHTMAP_KEYS if k not in header]
    if missing:
        raise _error(
            f"header lacks {', '.join(missing)} (need '# key: value'"
            f" lines for {', '.join(HEIGHTMAP_KEYS)})",
            str(path),
        )
    if header["dx_m"] <= 0 or header["dy_m"] <= 0:
        raise _error("dx_m and dy_m must be > 0", str(path))
    if len(rows) < 2 or len(rows[0]) < 2:
        raise _error(
            "a heightmap needs at least 2 rows and 2 columns", str(path)
        )
    z_yx = np.array(rows)
    ny, nx = z_yx.shape
    xs = header["x0_m"] + header["dx_m"] * np.arange(nx)
    ys = header["y0_m"] + header["dy_m"] * np.arange(ny)
    return GridTerrain(
        f"heightmap:{path.name}",
        xs,
        ys,
        z_yx.T,
        description=f"heightmap {path}",
    )


def read_terrain_data(path: Path) -> dict:
    """A terrain YAML file's mapping, its ``kind`` and fields checked."""
    data = read_yaml_file(path, str(path), what="terrain")
    if not isinstance(data, dict) or "kind" not in data:
        raise _error("a terrain file is a mapping with a 'kind'", str(path))
    kind = data["kind"]
    if not isinstance(kind, str) or kind not in YAML_KEYS:
        raise _error(
            f"unknown kind '{kind}' (known: {', '.join(YAML_KEYS)})",
            str(path),
            "kind",
        )
    unknown = sorted(map(str, set(data) - YAML_KEYS[kind]))
    if unknown:
        raise _error(
            f"unknown field for kind {kind} (known: "
            f"{', '.join(sorted(YAML_KEYS[kind]))})",
            str(path),
            unknown[0],
        )
    return data


def aggressive_config_of(data: dict, source: str) -> AggressiveFieldConfig:
    """The field parameters of a ``kind: aggressive`` terrain mapping,
    checked (InputError naming the field)."""
    fields = {
        k: v
        for k, v in data.items()
        if k not in AGGRESSIVE_GRID_KEYS and k != "kind"
    }
    config = load_typed(
        AggressiveFieldConfig, fields, source, AggressiveFieldConfig()
    )
    fault = check_aggressive_config(config)
    if fault is not None:
        raise _error(fault[1], source, fault[0])
    return config


def _grid_of(data: dict, source: str) -> tuple[float, float] | None:
    """``dx_m`` / ``dy_m`` of a ``kind: aggressive`` mapping: a uniform
    grid, or None (the adaptive one) if neither is given."""
    if not any(k in data for k in AGGRESSIVE_GRID_KEYS):
        return None
    spacing = []
    for key, default in zip(AGGRESSIVE_GRID_KEYS, GRID_SPACING_M):
        value = as_number(data.get(key, default))
        if value is None or not MIN_SPACING_M <= value <= 5.0:
            raise _error(
                f"must lie in [{MIN_SPACING_M:g}, 5] m, got "
                f"{brief(data.get(key))}",
                source,
                key,
            )
        spacing.append(value)
    dx, dy = spacing
    return dx, dy


def _survey_terrain(kind: str, data: dict, path: Path) -> GridTerrain:
    """A ``geotiff``, ``pointcloud``, ``tracks`` or ``crg`` terrain file's
    terrain, its ``file`` read (relative to the YAML file)."""
    from sprayer_drake.terrain.crg import read_crg
    from sprayer_drake.terrain.geotiff import read_geotiff
    from sprayer_drake.terrain.pointcloud import read_point_cloud
    from sprayer_drake.terrain.survey_pass import survey_pass_from
    from sprayer_drake.terrain.tracks import read_wheel_tracks

    source = str(path)
    if "file" not in data:
        raise _error(f"kind {kind} needs 'file'", source, "file")
    target = (path.parent / str(data["file"])).resolve()
    if not target.is_file():
        raise _error(f"{kind} file does not exist ({target})", source, "file")
    for key in ("units", "vertical_unit", "ground"):
        if key in data and not isinstance(data[key], str):
            raise _error(
                f"expected a word, got {brief(data[key])}", source, key
            )
    if "units" in data and data["units"] != "m":
        raise _error(
            f"the only unit for a file without a CRS is m, got "
            f"{brief(data['units'])}",
            source,
            "units",
        )
    if kind == "crg":
        return read_crg(target)
    if kind == "tracks":
        track = as_number(data.get("track_m", 3.048))
        if track is None or not 0.5 <= track <= 10:
            raise _error(
                f"must be a track width in [0.5, 10] m, got "
                f"{brief(data.get('track_m'))}",
                source,
                "track_m",
            )
        return read_wheel_tracks(target, track)
    if "pass" not in data:
        raise _error(
            f"kind {kind} needs a 'pass' (start and heading_deg, or "
            "start_lonlat and end_lonlat)",
            source,
            "pass",
        )
    survey_pass = survey_pass_from(data["pass"], source)
    options = {k: data[k] for k in ("units", "vertical_unit") if k in data}
    if kind == "geotiff":
        return read_geotiff(target, survey_pass, source=source, **options)
    return read_point_cloud(
        target,
        survey_pass,
        ground=data.get("ground", "classified"),
        source=source,
        **options,
    )


def read_terrain_yaml(
    path: Path, spacing_m: tuple[float, float] | None = None
) -> GridTerrain:
    """The terrain a terrain YAML file describes; ``spacing_m`` (dx, dy)
    [m] puts a ``kind: aggressive`` field on a uniform grid (as its own
    ``dx_m``/``dy_m`` would)."""
    data = read_terrain_data(path)
    kind = data["kind"]
    if spacing_m is not None and kind != "aggressive":
        raise _error(
            f"grid options apply to kind aggressive, not {kind}", str(path)
        )
    if kind == "aggressive":
        config = aggressive_config_of(data, str(path))
        spacing = spacing_m or _grid_of(data, str(path))
        name = path.stem + (
            f":dx={spacing[0]:g}:dy={spacing[1]:g}" if spacing else ""
        )
        return aggressive(spacing, config=config, name=name)
    if kind in NAMED_TERRAINS:
        return NAMED_TERRAINS[kind]()
    if kind in SURVEY_KINDS:
        return _survey_terrain(kind, data, path)
    if kind == "heightmap":
        if "file" not in data:
            raise _error("heightmap needs 'file'", str(path), "file")
        csv = (path.parent / str(data["file"])).resolve()
        if not csv.is_file():
            raise _error(
                f"heightmap file does not exist ({csv})", str(path), "file"
            )
        return read_heightmap_csv(csv)
    road_class = str(data.get("class", ""))
    spec = f"iso8608:{road_class}:seed={data.get('seed', 0)}"
    road_class, seed = parse_iso8608_spec(spec)
    kwargs: _FieldSize = {}
    for key, largest in _FIELD_SIZE_LIMITS:
        if key in data:
            value = data[key]
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not 0 < value <= largest
            ):
                raise _error(
                    f"must be a number of metres in (0, {largest:g}]"
                    f", got {brief(value)}",
                    str(path),
                    key,
                )
            kwargs[key] = float(value)
    return iso8608(road_class, seed, **kwargs)
