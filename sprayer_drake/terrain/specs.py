"""Terrain specs, terrain YAML files and heightmap CSV files.

A spec is one of:

- a name: ``flat``, ``flat_box`` (flat, a rigid Box: for point contact),
  ``single_ramp``, ``aggressive``; or the name of a terrain file shipped
  with the package (``terrain/*.yaml`` in the repository, e.g.
  ``iso8608_D_300m``);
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

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.paths import shipped_file, shipped_names
from sprayer_drake.terrain.aggressive import aggressive, parse_aggressive_spec
from sprayer_drake.terrain.grid import GridTerrain
from sprayer_drake.terrain.iso8608 import iso8608, parse_iso8608_spec
from sprayer_drake.terrain.library import NAMED_TERRAINS
from sprayer_drake.terrain.readers import read_heightmap_csv, read_terrain_yaml


def _error(message, source, field="terrain"):
    return InputError(message, source=source, field=field)


def _builder(spec: str):
    """A zero-argument function that builds the terrain ``spec`` names."""
    if not isinstance(spec, str) or not spec.strip():
        raise _error("terrain spec must be a non-empty string", None)
    spec = spec.strip()
    if spec in NAMED_TERRAINS:
        return NAMED_TERRAINS[spec]
    if spec.startswith("aggressive:"):
        spacing = parse_aggressive_spec(spec)
        return lambda: aggressive(spacing)
    if spec.startswith("iso8608"):
        road_class, seed = parse_iso8608_spec(spec)
        return lambda: iso8608(road_class, seed)
    shipped = shipped_file("terrain", spec)
    if shipped is not None:
        return lambda: read_terrain_yaml(shipped)
    if spec.endswith((".yaml", ".yml", ".csv")) or "/" in spec:
        path = Path(spec)
        if not path.is_file():
            raise _error("terrain file does not exist", spec)
        if path.suffix == ".csv":
            return lambda: read_heightmap_csv(path)
        return lambda: read_terrain_yaml(path)
    raise _error(f"unknown terrain '{spec}' (known: "
                 f"{', '.join([*NAMED_TERRAINS, *shipped_names('terrain')])}"
                 ", iso8608:<A-H>[:seed=N], or a .yaml/.csv file)", None)


def validate_terrain_spec(spec: str) -> None:
    """Raise InputError unless ``spec`` can name a terrain (files are read
    when the terrain is loaded)."""
    _builder(spec)


def load_terrain(spec: str) -> GridTerrain:
    """Build the terrain ``spec`` names; InputError for a bad spec or file."""
    return _builder(spec)()
