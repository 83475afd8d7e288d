"""``sprayer-drake terrain show | analyse | export``: draw a terrain, say
what it is (ISO 8608 class per wheel track, roll input, slopes, where it
came from), write it for other tools (OpenCRG, GeoTIFF)."""

import argparse
import json
import os
import tempfile
from pathlib import Path

from sprayer_drake.cli.exit_codes import EXIT_OK
from sprayer_drake.core.errors import InputError
from sprayer_drake.core.files import atomic_write_bytes, writable_folder
from sprayer_drake.terrain.export import (
    EXPORT_FORMATS,
    export_terrain,
    resampling_error_m,
)
from sprayer_drake.terrain.specs import load_terrain

SPEC_HELP = (
    "flat, single_ramp, aggressive, iso8608:<A-H>[:seed=N], a shipped "
    "terrain's name, or a terrain .yaml (kinds heightmap, geotiff, "
    "pointcloud, tracks, crg) / heightmap .csv / OpenCRG .crg file"
)


def _output_file(path: str, suffixes: tuple[str, ...], flag: str) -> Path:
    """``path`` checked: one of ``suffixes``, not a folder, its folder
    writable (InputError naming ``flag``)."""
    out = Path(path)
    if out.suffix.lower() not in suffixes:
        raise InputError(
            f"must name a {' or '.join(suffixes)} file, got {out.name!r}",
            source="command line",
            field=flag,
        )
    if out.is_dir():
        raise InputError(
            f"{out} is a folder, not a file",
            source="command line",
            field=flag,
        )
    writable_folder(out.parent)
    return out


def _x_range(args):
    if args.x_range is None:
        return None
    x_range = tuple(args.x_range)
    if not x_range[0] < x_range[1]:
        raise InputError(
            "--x-range needs MIN < MAX",
            source="command line",
            field="--x-range",
        )
    return x_range


def _write_png(fig, out: Path) -> None:
    """``fig`` to ``out``, whole or not at all."""
    from sprayer_drake.core.figure import save_png  # matplotlib: 0.3 s

    with tempfile.TemporaryDirectory(
        dir=out.parent if out.parent.exists() else None
    ) as tmp:
        save_png(fig, Path(tmp) / out.name)
        out.parent.mkdir(parents=True, exist_ok=True)
        os.replace(Path(tmp) / out.name, out)


def _provenance_lines(terrain) -> list[str]:
    lines = []
    for key, value in terrain.provenance.items():
        if isinstance(value, dict):
            value = ", ".join(f"{k} {v}" for k, v in value.items())
        lines.append(f"  {key}: {value}")
    return lines


def run_terrain_show(args: argparse.Namespace) -> int:
    """Draw the terrain the options name; return the exit code."""
    out = _output_file(args.out, (".png",), "--out")
    x_range = _x_range(args)
    from sprayer_drake.terrain.plot import terrain_figure

    terrain = load_terrain(args.spec)
    _write_png(terrain_figure(terrain, x_range), out)
    e = terrain.extent
    print(
        f"{terrain.name}: x {e.x_min:g}..{e.x_max:g} m, y {e.y_min:g}.."
        f"{e.y_max:g} m, height {terrain.z.min() * 1e3:.0f}.."
        f"{terrain.z.max() * 1e3:.0f} mm -> {out}"
    )
    for line in _provenance_lines(terrain):
        print(line)
    return EXIT_OK


def run_terrain_analyse(args: argparse.Namespace) -> int:
    """Print (and optionally write) the terrain's roughness."""
    out = _output_file(args.out, (".png",), "--out") if args.out else None
    report = (
        _output_file(args.json, (".json",), "--json") if args.json else None
    )
    x_range = _x_range(args)
    from sprayer_drake.terrain.roughness import (
        analyse_terrain,
        roughness_figure,
    )

    terrain = load_terrain(args.spec)
    try:
        result = analyse_terrain(terrain, x_range)
    except ValueError as exc:
        raise InputError(
            str(exc), source="command line", field="--x-range"
        ) from None
    x0, x1 = result.x_range_m
    print(f"{terrain.name}: x {x0:g}..{x1:g} m ({terrain.description})")
    for t in result.tracks:
        print(
            f"  {t.side} track (y = {t.y_m:+.3f} m): ISO 8608 class "
            f"{t.iso_class}, Gd(n0) = {t.gd_n0_m3 * 1e6:.1f}e-6 m^3 "
            f"(waviness 2); fitted Gd(n0) = {t.fitted_gd_n0_m3 * 1e6:.1f}"
            f"e-6 m^3, waviness {t.fitted_waviness:.2f}; band "
            f"{t.band[0]:g}-{t.band[1]:g} cycles/m; RMS {t.rms_mm:.1f} mm "
            "(detrended)"
        )
    print(
        f"  roll input (left - right): RMS {result.roll_input_rms_mm:.1f} "
        f"mm, axle angle RMS {result.roll_angle_rms_deg:.2f} deg, max "
        f"{result.roll_angle_max_deg:.2f} deg"
    )
    print(
        f"  grade {result.grade_pct:+.2f} % (largest over 5 m "
        f"{result.grade_local_max_pct:.1f} %), cross-slope "
        f"{result.cross_slope_pct:+.2f} % (largest "
        f"{result.cross_slope_max_pct:.1f} %)"
    )
    for line in _provenance_lines(terrain):
        print(line)
    if out is not None:
        _write_png(roughness_figure(result, terrain.name), out)
        print(f"  PSD figure -> {out}")
    if report is not None:
        summary = {
            "terrain": terrain.name,
            "provenance": terrain.provenance,
            **result.summary(),
        }
        atomic_write_bytes(
            report, (json.dumps(summary, indent=2) + "\n").encode()
        )
        print(f"  numbers -> {report}")
    return EXIT_OK


def run_terrain_export(args: argparse.Namespace) -> int:
    """Write the terrain for another tool."""
    suffixes = {"crg": (".crg",), "geotiff": (".tif", ".tiff")}[args.format]
    out = _output_file(args.out, suffixes, "--out")
    spacing = None
    if args.spacing is not None:
        spacing = tuple(args.spacing)
        if not all(0.01 <= s <= 5 for s in spacing):
            raise InputError(
                f"must lie in [0.01, 5] m, got {spacing}",
                source="command line",
                field="--spacing",
            )
    terrain = load_terrain(args.spec)
    export_terrain(terrain, out, args.format, spacing)
    error = resampling_error_m(terrain, spacing)
    how = (
        "node for node"
        if error == 0.0
        else f"resampled (largest difference {error * 1e3:.2f} mm)"
    )
    print(f"{terrain.name} -> {out} ({args.format}, {how})")
    return EXIT_OK


def add_terrain_commands(sub, parser_class) -> None:
    """Add ``terrain show|analyse|export`` to the ``sub`` action."""
    terrain = sub.add_parser("terrain", help="terrain tools")
    terrain_sub = terrain.add_subparsers(
        dest="terrain_command", required=True, parser_class=parser_class
    )
    show = terrain_sub.add_parser(
        "show",
        help="draw a terrain's plan view and wheel-track profiles",
        description="Draw the plan view of a terrain (height colour map, "
        "wheel tracks dashed, contact strip lighter) and the "
        "height profiles under the left and right wheel tracks; print "
        "where a terrain read from a file came from.",
    )
    show.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    show.add_argument(
        "--out", required=True, metavar="FILE.png", help="the picture to write"
    )
    x_range_help = "x range in m (default: the terrain's, at most -20..250)"
    show.add_argument(
        "--x-range",
        nargs=2,
        type=float,
        metavar=("MIN", "MAX"),
        help=x_range_help,
    )
    show.set_defaults(func=run_terrain_show)
    analyse = terrain_sub.add_parser(
        "analyse",
        aliases=["analyze"],
        help="ISO 8608 class per wheel track, roll input, slopes",
        description="The ISO 8608 class of each wheel track (its "
        "detrended displacement PSD fitted over 0.05-1 cycles/m), the "
        "track-to-track roll input, the grade and cross-slope, and the "
        "terrain's provenance.",
    )
    analyse.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    analyse.add_argument(
        "--x-range",
        nargs=2,
        type=float,
        metavar=("MIN", "MAX"),
        help="x range in m (default: from 0, or the terrain's start, to "
        "its end)",
    )
    analyse.add_argument(
        "--out", metavar="FILE.png", help="the PSD against the class lines"
    )
    analyse.add_argument(
        "--json", metavar="FILE.json", help="the numbers as JSON"
    )
    analyse.set_defaults(func=run_terrain_analyse)
    export = terrain_sub.add_parser(
        "export",
        help="write a terrain as OpenCRG or GeoTIFF",
        description="Write any terrain the toolkit builds as an OpenCRG "
        "road (.crg, LDFI text, x = u, y = v) or a GeoTIFF DEM (float32, "
        "pixel centres at the nodes, x east, y north, no CRS); a terrain "
        "on an adaptive grid is sampled on an even one first.",
    )
    export.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    export.add_argument(
        "--format", required=True, choices=tuple(EXPORT_FORMATS)
    )
    export.add_argument("--out", required=True, metavar="FILE")
    export.add_argument(
        "--spacing",
        nargs=2,
        type=float,
        metavar=("DX", "DY"),
        help="grid spacing in m (default: the terrain's own if even, "
        "else 0.1 0.2)",
    )
    export.set_defaults(func=run_terrain_export)
