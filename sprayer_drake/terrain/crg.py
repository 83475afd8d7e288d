"""ASAM OpenCRG road surfaces (``.crg``), read and written in the format's
clear-text representations.

No Python OpenCRG reader is kept on the package registries (the format's
own tools are C and Matlab), so this module implements the documented
text format, tested against files built from the specification
(``tests/test_survey_crg.py``). What a CRG file is:

- blocks of structured data, each a ``$NAME`` line up to a line ``$``
  (``$!...`` is that line with a comment); ``*`` in column 1 and ``!``
  in a line start comments. ``$CT`` holds free text, ``$ROAD_CRG`` the
  grid (``REFERENCE_LINE_START_U``/``END_U``/``INCREMENT`` along the
  reference line [m]; ``LONG_SECTION_V_RIGHT``/``LEFT``/``INCREMENT``
  across it [m], v positive to the left), ``$KD_Definition`` the data
  format (``#:LRFI`` or ``#:LDFI``) and the channels (``D:name,unit``);
- after the separator line ``$$$$...``, one row per u: the channels in
  order, in 80-byte records of 8 numbers of 10 characters (LRFI) or 4 of
  20 (LDFI), a row starting a new record; a field starting with ``*`` is
  a missing value (NaN).

Channels: ``reference line phi`` [rad] (heading, per interval),
``reference line slope`` [m/m] (per interval), ``reference line banking``
[m/m] (per node) and the long sections (heights [m] at each v: evenly
spaced from the ``$ROAD_CRG`` keys, or named ``long section at v =
<v>,m``). The height of the terrain at (x = u, y = v) is the long
section's, plus the reference line's height (the slope integrated from
the start) and banking times v.

What is refused, each in one line naming the file and the key: the
binary representations (KRBI, KDBI: convert with OpenCRG's tools), a
curved reference line (a heading that varies, or START_PHI differing
from END_PHI: this toolkit's terrain is straight along x), file
references and modifiers (``$ROAD_CRG_FILE``, ``$ROAD_CRG_MODS``),
channels in units other than m, m/m and rad, and any header or data that
does not match. Missing long-section values are filled along v in their
row (linearly, the nearest value beyond the last), else along u; the
count is in the terrain's provenance.

Written files are LDFI (20-character doubles: the quantisation is the
12-digit mantissa), on a straight reference line at heading 0 along the
terrain's x, long sections evenly spaced in y.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from sprayer_drake.core.errors import InputError, brief
from sprayer_drake.core.files import atomic_write_bytes
from sprayer_drake.terrain.grid import GridTerrain

FORMATS = {"LRFI": 10, "LDFI": 20}
"""Text representations: characters per number (8 or 4 per record)."""
BINARY_FORMATS = ("KRBI", "KDBI")
RECORD_CHARS = 80
REFUSED_BLOCKS = ("ROAD_CRG_FILE", "ROAD_CRG_MODS")
LONG_SECTION = re.compile(
    r"^long section at v\s*=\s*([-+0-9.eE]+)$", re.IGNORECASE
)
STRAIGHT_TOLERANCE_RAD = 1e-9
"""Largest heading change [rad] a straight reference line may show."""


def _fail(path, message, field="terrain"):
    return InputError(message, source=str(path), field=field)


def _strip_comment(line: str) -> str:
    return line.split("!", 1)[0].rstrip()


def parse_crg(path: Path, text: str):
    """The blocks and the data lines of CRG ``text``: (road keys
    {NAME: text}, format, channels [(name, unit)], data lines)."""
    lines = text.splitlines()
    for number, line in enumerate(lines):
        if line.startswith("$$$$"):
            header, data = lines[:number], lines[number + 1 :]
            break
    else:
        raise _fail(
            path,
            "no data separator line ($$$$...) after the header: not an "
            "OpenCRG file, or cut short",
        )
    blocks: dict[str, list[str]] = {}
    current: str | None = None
    for raw in header:
        if raw.startswith("*"):
            continue
        line = _strip_comment(raw)
        if line.startswith("$"):
            name = line[1:].strip().upper()
            current = name or None
            if current is not None:
                blocks.setdefault(current, [])
            continue
        if current is not None and current != "CT" and line.strip():
            blocks[current].append(line.strip())
    for name in REFUSED_BLOCKS:
        if name in blocks:
            raise _fail(
                path,
                f"has a ${name} block, which this reader does not apply: "
                "write the surface out in full with OpenCRG's tools",
                f"${name}",
            )
    if "ROAD_CRG" not in blocks:
        raise _fail(path, "no $ROAD_CRG block", "$ROAD_CRG")
    if "KD_DEFINITION" not in blocks:
        raise _fail(path, "no $KD_Definition block", "$KD_Definition")
    keys: dict[str, str] = {}
    for line in blocks["ROAD_CRG"]:
        key, sep, value = line.partition("=")
        if not sep:
            raise _fail(
                path, f"expected KEY = value, got {brief(line)}", "$ROAD_CRG"
            )
        keys[key.strip().upper()] = value.strip()
    fmt = None
    channels: list[tuple[str, str]] = []
    for line in blocks["KD_DEFINITION"]:
        if line.startswith("#:"):
            fmt = line[2:].strip().upper()
        elif line.startswith("D:"):
            name, _, unit = line[2:].partition(",")
            channels.append((name.strip(), unit.strip()))
    if fmt in BINARY_FORMATS:
        raise _fail(
            path,
            f"is binary ({fmt}): this reader takes the text formats "
            "LRFI and LDFI (convert it with OpenCRG's crg_write)",
            "#:",
        )
    if fmt not in FORMATS:
        raise _fail(
            path,
            f"unknown data format {brief(fmt)} (known: {', '.join(FORMATS)})",
            "#:",
        )
    if not channels:
        raise _fail(path, "defines no data channel (D:)", "$KD_Definition")
    return keys, fmt, channels, data


def _number(path, keys, key, default=None) -> float:
    if key not in keys:
        if default is None:
            raise _fail(path, "missing from $ROAD_CRG", key)
        return default
    try:
        value = float(keys[key])
    except ValueError:
        raise _fail(path, f"not a number ({brief(keys[key])})", key) from None
    if not math.isfinite(value):
        raise _fail(path, f"not finite ({keys[key]})", key)
    return value


def _rows(path, fmt, data, n_channels) -> np.ndarray:
    """The data records as an (n rows, n channels) array (NaN missing)."""
    width = FORMATS[fmt]
    per_record = RECORD_CHARS // width
    records_per_row = -(-n_channels // per_record)
    # (a data record may start with "*": a missing value in column 1)
    numbered = [(n, r) for n, r in enumerate(data, start=1) if r.strip()]
    records = [r for _, r in numbered]
    if len(records) % records_per_row:
        raise _fail(
            path,
            f"{len(records)} data records is not a whole number of rows "
            f"of {n_channels} channels ({records_per_row} records each)",
            "data",
        )
    values = np.empty((len(records) // records_per_row, n_channels))
    for r in range(values.shape[0]):
        row: list[float] = []
        for k in range(records_per_row):
            record = records[r * records_per_row + k]
            count = min(per_record, n_channels - len(row))
            for f in range(count):
                field = record[f * width : (f + 1) * width]
                text = field.strip()
                if text.startswith("*"):
                    row.append(math.nan)
                    continue
                try:
                    row.append(float(text))
                except ValueError:
                    line = numbered[r * records_per_row + k][0]
                    raise _fail(
                        path,
                        f"data record {line}: field {f + 1} is "
                        f"{brief(field)}, not a number of {width} "
                        "characters",
                        "data",
                    ) from None
        values[r] = row
    return values


def _fill_missing(z: np.ndarray, vs: np.ndarray) -> int:
    """Fill NaN in ``z`` (nu, nv) along v per row, then along u; the
    number filled."""
    missing = int(np.isnan(z).sum())
    if not missing:
        return 0
    for i in range(z.shape[0]):
        good = ~np.isnan(z[i])
        if good.any() and not good.all():
            z[i] = np.interp(vs, vs[good], z[i, good])
    for j in range(z.shape[1]):
        good = ~np.isnan(z[:, j])
        if good.any() and not good.all():
            u = np.arange(z.shape[0], dtype=float)
            z[:, j] = np.interp(u, u[good], z[good, j])
    return missing


def read_crg(path: Path) -> GridTerrain:
    """The OpenCRG file ``path`` as a terrain: x = u, y = v [m]."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("latin-1")
    except OSError as exc:
        raise _fail(path, f"cannot read: {exc.strerror}") from None
    keys, fmt, channels, data = parse_crg(path, text)
    u0 = _number(path, keys, "REFERENCE_LINE_START_U", 0.0)
    u1 = _number(path, keys, "REFERENCE_LINE_END_U")
    du = _number(path, keys, "REFERENCE_LINE_INCREMENT")
    if du <= 0 or u1 <= u0:
        raise _fail(
            path,
            f"needs START_U < END_U and INCREMENT > 0, got {u0:g}, "
            f"{u1:g}, {du:g}",
            "REFERENCE_LINE_INCREMENT",
        )
    n_u = int(round((u1 - u0) / du)) + 1
    if abs(u0 + (n_u - 1) * du - u1) > 1e-6 * max(1.0, abs(u1)):
        raise _fail(
            path,
            f"END_U - START_U ({u1 - u0:g} m) is not a whole number of "
            f"increments of {du:g} m",
            "REFERENCE_LINE_INCREMENT",
        )
    phi0 = _number(path, keys, "REFERENCE_LINE_START_PHI", 0.0)
    phi1 = _number(path, keys, "REFERENCE_LINE_END_PHI", phi0)
    if abs(phi1 - phi0) > STRAIGHT_TOLERANCE_RAD:
        raise _fail(
            path,
            f"the reference line is curved (heading {phi0:g} rad at the "
            f"start, {phi1:g} rad at the end): this toolkit's terrain is "
            "straight along x, so only a straight reference line is read",
            "REFERENCE_LINE_END_PHI",
        )
    sections: list[tuple[int, float | None]] = []
    extra: dict[str, int] = {}
    for index, (name, unit) in enumerate(channels):
        lowered = name.lower()
        match = LONG_SECTION.match(name)
        kind = (
            "section"
            if match or lowered.startswith("long section")
            else lowered
        )
        expected = {
            "section": "m",
            "reference line phi": "rad",
            "reference line slope": "m/m",
            "reference line banking": "m/m",
        }.get(kind)
        if expected is None:
            raise _fail(
                path,
                f"unknown channel {brief(name)} (known: long sections, "
                "reference line phi, slope, banking)",
                "D:",
            )
        if unit.lower() != expected:
            raise _fail(
                path,
                f"channel {brief(name)} is in {brief(unit)}, expected "
                f"{expected}",
                "D:",
            )
        if kind == "section":
            sections.append((index, float(match.group(1)) if match else None))
        else:
            extra[kind] = index
    if not sections:
        raise _fail(path, "defines no long section channel", "D:")
    explicit = [v for _, v in sections if v is not None]
    if explicit and len(explicit) != len(sections):
        raise _fail(
            path,
            "mixes long sections with and without 'at v = ...'",
            "D:",
        )
    if explicit:
        vs = np.array(explicit)
    else:
        v_right = _number(path, keys, "LONG_SECTION_V_RIGHT")
        v_left = _number(path, keys, "LONG_SECTION_V_LEFT")
        dv = _number(path, keys, "LONG_SECTION_V_INCREMENT")
        n_v = int(round((v_left - v_right) / dv)) + 1 if dv > 0 else 0
        if n_v != len(sections) or v_left <= v_right:
            raise _fail(
                path,
                f"V_RIGHT {v_right:g} .. V_LEFT {v_left:g} m by {dv:g} m "
                f"is {n_v} long sections, but {len(sections)} are defined",
                "LONG_SECTION_V_INCREMENT",
            )
        vs = v_right + dv * np.arange(n_v)
    if np.any(np.diff(vs) <= 0):
        raise _fail(
            path, "long sections must run from right to left (v rising)", "D:"
        )
    values = _rows(path, fmt, data, len(channels))
    if values.shape[0] != n_u:
        raise _fail(
            path,
            f"holds {values.shape[0]} rows, but START_U {u0:g} .. END_U "
            f"{u1:g} m by {du:g} m is {n_u}",
            "data",
        )
    if "reference line phi" in extra:
        phi = values[1:, extra["reference line phi"]]
        phi = phi[np.isfinite(phi)]
        if phi.size and np.ptp(np.append(phi, phi0)) > STRAIGHT_TOLERANCE_RAD:
            raise _fail(
                path,
                f"the reference line is curved (its heading varies by "
                f"{np.ptp(np.append(phi, phi0)):.3g} rad): this toolkit's "
                "terrain is straight along x, so only a straight reference "
                "line is read",
                "reference line phi",
            )
    z = values[:, [i for i, _ in sections]].copy()
    filled = _fill_missing(z, vs)
    if np.isnan(z).any():
        raise _fail(path, "a long section holds no value at all", "data")
    if "reference line slope" in extra:
        slope = np.nan_to_num(values[1:, extra["reference line slope"]])
        z += np.concatenate([[0.0], np.cumsum(slope * du)])[:, None]
    if "reference line banking" in extra:
        banking = np.nan_to_num(values[:, extra["reference line banking"]])
        z += banking[:, None] * vs[None, :]
    xs = u0 + du * np.arange(n_u)
    return GridTerrain(
        f"crg:{path.name}",
        xs,
        vs,
        z,
        description=f"OpenCRG {path}",
        provenance={
            "source": str(path),
            "format": f"OpenCRG {fmt}",
            "frame": "x = u along the reference line, y = v (left) [m]",
            "reference_line_start_xy_m": [
                _number(path, keys, "REFERENCE_LINE_START_X", 0.0),
                _number(path, keys, "REFERENCE_LINE_START_Y", 0.0),
            ],
            "reference_line_heading_rad": phi0,
            "missing_values_filled": filled,
        },
    )


def _wrapped(text: str, width: int = 72) -> list[str]:
    words, lines, line = text.split(), [], ""
    for word in words:
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}".strip()
    return [*lines, line] if line else lines


def crg_text(xs, ys, z, title: str) -> str:
    """An LDFI CRG file of heights ``z`` (nx, ny) [m] on the evenly spaced
    ``xs`` (u) and ``ys`` (v) [m]."""
    xs, ys, z = np.asarray(xs), np.asarray(ys), np.asarray(z)
    du, dv = xs[1] - xs[0], ys[1] - ys[0]
    ascii_title = title.encode("ascii", "replace").decode()
    lines = ["$CT", *_wrapped(ascii_title), "$"]
    lines += [
        "$ROAD_CRG",
        f"REFERENCE_LINE_START_U   = {xs[0]:.12g}",
        f"REFERENCE_LINE_END_U     = {xs[-1]:.12g}",
        f"REFERENCE_LINE_INCREMENT = {du:.12g}",
        f"REFERENCE_LINE_START_X   = {xs[0]:.12g}",
        "REFERENCE_LINE_START_Y   = 0",
        "REFERENCE_LINE_START_PHI = 0",
        "REFERENCE_LINE_END_PHI   = 0",
        f"LONG_SECTION_V_RIGHT     = {ys[0]:.12g}",
        f"LONG_SECTION_V_LEFT      = {ys[-1]:.12g}",
        f"LONG_SECTION_V_INCREMENT = {dv:.12g}",
        "$",
        "$KD_Definition",
        "#:LDFI",
        f"U:reference line u,m,{xs[0]:.12g},{du:.12g}",
        *(f"D:long section {j + 1},m" for j in range(len(ys))),
        "$",
        "$" * RECORD_CHARS,
    ]
    width = FORMATS["LDFI"]
    per = RECORD_CHARS // width
    out = "\n".join(lines) + "\n"
    chunks = []
    for row in z:
        cells = [f"{v:{width}.12e}" for v in row]
        chunks.append(
            "\n".join(
                "".join(cells[k : k + per]) for k in range(0, len(cells), per)
            )
        )
    return out + "\n".join(chunks) + "\n"


def write_crg(path: Path, xs, ys, z, title: str) -> Path:
    """Write :func:`crg_text` to ``path`` atomically."""
    atomic_write_bytes(Path(path), crg_text(xs, ys, z, title).encode())
    return Path(path)
