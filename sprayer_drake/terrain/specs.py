"""Terrain specs, terrain YAML files and heightmap CSV files.

A spec is one of:

- a name: ``flat``, ``flat_box`` (flat, a rigid Box: for point contact),
  ``single_ramp``, ``aggressive``; or the name of a terrain file shipped
  with the package (``terrain/*.yaml`` in the repository, e.g.
  ``iso8608_D_300m``);
- ``aggressive:dx=<m>:dy=<m>``: the aggressive field on a uniform grid
  (either option may be left out: 0.1 x 0.2 m); ``aggressive`` is the
  scenario's ``aggressive_terrain`` (default: the designed field), on the
  adaptive grid; a shipped terrain file of kind aggressive takes the same
  options (``aggressive_identified:dx=0.1:dy=0.2``);
- ``iso8608:<class A-H>[:seed=N]``, e.g. ``iso8608:D:seed=3``;
- a path to a terrain YAML file::

      kind: iso8608     # flat | single_ramp | aggressive | iso8608 | heightmap
      class: D          # iso8608 only
      seed: 3           # iso8608 only (default 0)
      length_m: 300     # iso8608 only (default 200)
      width_m: 40       # iso8608 only (default 40)
      file: field.csv   # heightmap only, relative to the YAML file

  and the kinds read from survey data (:mod:`.geotiff`,
  :mod:`.pointcloud`, :mod:`.tracks`, :mod:`.crg`; the pass in
  :mod:`.survey_pass`)::

      kind: geotiff     # or pointcloud (LAS/LAZ)
      file: field.tif
      pass: {start: [E, N], heading_deg: 90, length_m: 200}
      # or pass: {start_lonlat: [lon, lat], end_lonlat: [lon, lat]}
      vertical_unit: ft # optional; units: m for a file without a CRS
      ground: all       # pointcloud only: every point, not class 2

      kind: tracks      # distance_m, left_m, right_m
      file: tracks.csv
      track_m: 3.048

      kind: crg
      file: road.crg    # (a .crg path is a terrain spec by itself)

  A ``kind: aggressive`` file holds the fields of
  :class:`~sprayer_drake.terrain.aggressive_config.AggressiveFieldConfig`
  (any subset; the rest keep the designed field's values) and optionally
  ``dx_m``/``dy_m`` (a uniform grid)::

      kind: aggressive
      first_terrace: {crest_height_m: 0.7, front_slope_length_m: 3.0}
      long_wave: {amplitude_m: 0.3}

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
from sprayer_drake.terrain.aggressive import (
    DESIGNED,
    aggressive,
    parse_aggressive_spec,
)
from sprayer_drake.terrain.aggressive_config import AggressiveFieldConfig
from sprayer_drake.terrain.grid import GridTerrain
from sprayer_drake.terrain.iso8608 import iso8608, parse_iso8608_spec
from sprayer_drake.terrain.library import NAMED_TERRAINS
from sprayer_drake.terrain.readers import (
    read_heightmap_csv,
    read_terrain_data,
    read_terrain_yaml,
)


def _error(message, source, field="terrain"):
    return InputError(message, source=source, field=field)


def _builder(spec: str, aggressive_config: AggressiveFieldConfig | None):
    """A zero-argument function that builds the terrain ``spec`` names;
    ``aggressive_config`` is the field of ``aggressive`` specs."""
    if not isinstance(spec, str) or not spec.strip():
        raise _error("terrain spec must be a non-empty string", None)
    spec = spec.strip()
    base, _, options = spec.partition(":")
    config = aggressive_config or DESIGNED
    if base == "aggressive":
        spacing = parse_aggressive_spec(spec) if options else None
        return lambda: aggressive(spacing, config=config)
    if spec in NAMED_TERRAINS:
        return NAMED_TERRAINS[spec]
    if base == "iso8608":
        road_class, seed = parse_iso8608_spec(spec)
        return lambda: iso8608(road_class, seed)
    shipped = shipped_file("terrain", base)
    if (
        shipped is not None
        or spec.endswith((".yaml", ".yml", ".csv", ".crg"))
        or "/" in spec
    ):
        path = shipped or Path(spec)
        if shipped is None and not path.is_file():
            raise _error("terrain file does not exist", spec)
        if path.suffix == ".csv":
            return lambda: read_heightmap_csv(path)
        if path.suffix == ".crg":
            from sprayer_drake.terrain.crg import read_crg

            return lambda: read_crg(path)
        spacing = parse_aggressive_spec(spec) if shipped and options else None
        if (
            config != DESIGNED
            and read_terrain_data(path).get("kind") == "aggressive"
        ):
            raise _error(
                "the field's parameters are the file's: set them "
                "there or in the scenario's aggressive_terrain, "
                "not both (aggressive_terrain goes with terrain: "
                "aggressive)",
                spec,
            )
        return lambda: read_terrain_yaml(path, spacing)
    raise _error(
        f"unknown terrain '{spec}' (known: "
        f"{', '.join([*NAMED_TERRAINS, *shipped_names('terrain')])}"
        ", iso8608:<A-H>[:seed=N], or a .yaml/.csv file)",
        None,
    )


def validate_terrain_spec(
    spec: str, aggressive_config: AggressiveFieldConfig | None = None
) -> None:
    """Raise InputError unless ``spec`` can name a terrain (files are read
    when the terrain is loaded)."""
    _builder(spec, aggressive_config)


def load_terrain(
    spec: str, aggressive_config: AggressiveFieldConfig | None = None
) -> GridTerrain:
    """Build the terrain ``spec`` names; ``aggressive_config`` is the field
    that ``aggressive`` (and ``aggressive:dx=..:dy=..``) means (default: the
    designed one). InputError for a bad spec or file."""
    return _builder(spec, aggressive_config)()
