"""Terrain specs, terrain YAML files and heightmap CSV files.

A spec is one of:

- a name: ``flat``, ``flat_box`` (flat, a rigid Box: for point contact),
  ``single_ramp``, ``aggressive``;
- ``aggressive:dx=<m>:dy=<m>``: the aggressive field on another grid
  (either option may be left out; the default is the library's grid);
- ``iso8608:<class A-H>[:seed=N]``, e.g. ``iso8608:D:seed=3``;
- a path to a terrain YAML file::

      kind: iso8608        # flat | single_ramp | aggressive | iso8608 | heightmap
      class: D             # iso8608 only
      seed: 3              # iso8608 only (default 0)
      length_m: 300        # iso8608 only (default 200)
      width_m: 40          # iso8608 only (default 40)
      file: field.csv      # heightmap only, relative to the YAML file

- a path to a heightmap CSV file: comma-separated heights [m], one row per
  y, one column per x, after a header of ``# key: value`` lines giving
  ``x0_m``, ``y0_m`` (the first node), ``dx_m``, ``dy_m`` (the spacing);
  other ``#`` lines are comments::

      # x0_m: 0.0
      # y0_m: -5.0
      # dx_m: 0.1
      # dy_m: 0.1
      0.00,0.01,0.03,...
      0.00,0.02,0.02,...

  Row i is y = y0 + i*dy, column j is x = x0 + j*dx.
"""

from pathlib import Path

import numpy as np
import yaml

from sprayer_drake.errors import InputError
from sprayer_drake.terrain import GridTerrain
from sprayer_drake.terrain_library import (
    ISO8608_GD_N0,
    NAMED_TERRAINS,
    iso8608,
)

HEIGHTMAP_KEYS = ("x0_m", "y0_m", "dx_m", "dy_m")
YAML_KEYS = {
    "flat": {"kind"}, "flat_box": {"kind"}, "single_ramp": {"kind"},
    "aggressive": {"kind"},
    "iso8608": {"kind", "class", "seed", "length_m", "width_m"},
    "heightmap": {"kind", "file"},
}


def _error(message, source, field="terrain"):
    return InputError(message, source=source, field=field)


def parse_aggressive_spec(spec: str) -> tuple[float, float]:
    """``aggressive:dx=0.2:dy=0.4`` -> (0.2, 0.4) [m]; the library's grid
    for an option left out; InputError on anything else."""
    from sprayer_drake.terrain_library import GRID_SPACING_M
    spacing = dict(zip(("dx", "dy"), GRID_SPACING_M))
    for option in spec.split(":")[1:]:
        key, _, value = option.partition("=")
        if key not in spacing:
            raise _error(f"unknown aggressive option '{option}' (dx=<m>, "
                         "dy=<m>)", spec)
        try:
            spacing[key] = float(value)
        except ValueError:
            raise _error(f"{key} must be a number of metres, got "
                         f"'{value}'", spec)
        if not 0.0 < spacing[key] <= 5.0:
            raise _error(f"{key} must lie in (0, 5] m, got {value}", spec)
    return spacing["dx"], spacing["dy"]


def parse_iso8608_spec(spec: str) -> tuple[str, int]:
    """``iso8608:D:seed=3`` -> ("D", 3); InputError on anything else."""
    parts = spec.split(":")
    if len(parts) < 2 or not parts[1]:
        raise _error("ISO 8608 spec needs a class: iso8608:<A-H>[:seed=N]",
                     spec)
    road_class = parts[1].upper()
    if road_class not in ISO8608_GD_N0:
        raise _error(f"ISO 8608 class must be one of A-H, got '{parts[1]}'",
                     spec)
    seed = 0
    for option in parts[2:]:
        key, _, value = option.partition("=")
        if key != "seed":
            raise _error(f"unknown ISO 8608 option '{option}' (only seed=N)",
                         spec)
        try:
            seed = int(value)
        except ValueError:
            raise _error(f"seed must be an integer, got '{value}'", spec)
        if seed < 0:
            raise _error(f"seed must be >= 0, got {seed}", spec)
    return road_class, seed


def read_heightmap_csv(path: Path) -> GridTerrain:
    """A heightmap CSV (see the module docstring) as a GridTerrain."""
    header, rows = {}, []
    with open(path) as f:
        for number, line in enumerate(f, start=1):
            text = line.strip()
            if not text:
                continue
            if text.startswith("#"):
                key, sep, value = text[1:].partition(":")
                if sep and key.strip() in HEIGHTMAP_KEYS:
                    try:
                        header[key.strip()] = float(value)
                    except ValueError:
                        raise _error(f"line {number}: header {key.strip()} "
                                     f"is not a number", str(path))
                continue
            try:
                values = [float(v) for v in text.split(",")]
            except ValueError:
                raise _error(f"line {number}: not a comma-separated row of "
                             "numbers", str(path))
            if rows and len(values) != len(rows[0]):
                raise _error(f"line {number}: ragged row, {len(values)} "
                             f"values where the first row has {len(rows[0])}",
                             str(path))
            if not all(np.isfinite(values)):
                raise _error(f"line {number}: NaN or infinite height",
                             str(path))
            rows.append(values)
    missing = [k for k in HEIGHTMAP_KEYS if k not in header]
    if missing:
        raise _error(f"header lacks {', '.join(missing)} (need '# key: value'"
                     f" lines for {', '.join(HEIGHTMAP_KEYS)})", str(path))
    if header["dx_m"] <= 0 or header["dy_m"] <= 0:
        raise _error("dx_m and dy_m must be > 0", str(path))
    if len(rows) < 2 or len(rows[0]) < 2:
        raise _error("a heightmap needs at least 2 rows and 2 columns",
                     str(path))
    z_yx = np.array(rows)
    ny, nx = z_yx.shape
    xs = header["x0_m"] + header["dx_m"] * np.arange(nx)
    ys = header["y0_m"] + header["dy_m"] * np.arange(ny)
    return GridTerrain(f"heightmap:{path.name}", xs, ys, z_yx.T,
                       description=f"heightmap {path}")


def read_terrain_yaml(path: Path) -> GridTerrain:
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise _error(f"not valid YAML ({str(exc).splitlines()[0]})",
                     str(path))
    if not isinstance(data, dict) or "kind" not in data:
        raise _error("a terrain file is a mapping with a 'kind'", str(path))
    kind = data["kind"]
    if kind not in YAML_KEYS:
        raise _error(f"unknown kind '{kind}' (known: "
                     f"{', '.join(YAML_KEYS)})", str(path), "kind")
    unknown = sorted(set(data) - YAML_KEYS[kind])
    if unknown:
        raise _error(f"unknown field for kind {kind} (known: "
                     f"{', '.join(sorted(YAML_KEYS[kind]))})", str(path),
                     unknown[0])
    if kind in NAMED_TERRAINS:
        return NAMED_TERRAINS[kind]()
    if kind == "heightmap":
        if "file" not in data:
            raise _error("heightmap needs 'file'", str(path), "file")
        csv = (path.parent / str(data["file"])).resolve()
        if not csv.is_file():
            raise _error(f"heightmap file does not exist ({csv})", str(path),
                         "file")
        return read_heightmap_csv(csv)
    road_class = str(data.get("class", ""))
    spec = f"iso8608:{road_class}:seed={data.get('seed', 0)}"
    road_class, seed = parse_iso8608_spec(spec)
    kwargs = {}
    for key in ("length_m", "width_m"):
        if key in data:
            value = data[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or value <= 0:
                raise _error(f"must be a positive number, got {value!r}",
                             str(path), key)
            kwargs[key] = float(value)
    return iso8608(road_class, seed, **kwargs)


def _builder(spec: str):
    """A zero-argument function that builds the terrain ``spec`` names."""
    if not isinstance(spec, str) or not spec.strip():
        raise _error("terrain spec must be a non-empty string", None)
    spec = spec.strip()
    if spec in NAMED_TERRAINS:
        return NAMED_TERRAINS[spec]
    if spec.startswith("aggressive:"):
        from sprayer_drake.terrain_library import aggressive
        spacing = parse_aggressive_spec(spec)
        return lambda: aggressive(spacing)
    if spec.startswith("iso8608"):
        road_class, seed = parse_iso8608_spec(spec)
        return lambda: iso8608(road_class, seed)
    if spec.endswith((".yaml", ".yml", ".csv")) or "/" in spec:
        path = Path(spec)
        if not path.is_file():
            raise _error("terrain file does not exist", spec)
        if path.suffix == ".csv":
            return lambda: read_heightmap_csv(path)
        return lambda: read_terrain_yaml(path)
    raise _error(f"unknown terrain '{spec}' (known: "
                 f"{', '.join(NAMED_TERRAINS)}, iso8608:<A-H>[:seed=N], "
                 "or a .yaml/.csv file)", None)


def validate_terrain_spec(spec: str) -> None:
    """Raise InputError unless ``spec`` can name a terrain (files are read
    when the terrain is loaded)."""
    _builder(spec)


def load_terrain(spec: str) -> GridTerrain:
    """Build the terrain ``spec`` names; InputError for a bad spec or file."""
    return _builder(spec)()
