"""Validating a run against a measured (reference) time series, channel by
channel: the statistics of :mod:`sprayer_drake.analysis.validation`, a
pass/fail table and overlay plots.

``sprayer-drake validate --run RUN_DIR --reference FILE.csv --channels
COL[=REFCOL] ... --out DIR`` (and a study's ``validation`` entries) write::

    DIR/validation.csv     one row per channel, in the order given
    DIR/validation.md, DIR/validation.html   the table and the overlays
    DIR/figures/overlay_<channel>.png

The reference is a CSV or Parquet file with a ``time_s`` column [s] and
one numeric column per channel. Both signals are resampled onto their
common time base (:func:`~sprayer_drake.analysis.validation.
common_time_base`); the best-aligning lag is reported, never applied.
Everything is checked before anything is written.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sprayer_drake.analysis.validation import (
    DEFAULT_MAX_LAG_S,
    ERROR_SD_RATIO_MAX,
    PEARSON_MIN,
    SIGNIFICANCE,
    VALIDATION_COLUMNS,
    ChannelValidation,
    common_time_base,
    resample,
    validate_channel,
)
from sprayer_drake.core.document import Document, FigureEntry, fmt
from sprayer_drake.core.errors import (
    InputError,
    as_number,
    brief,
    require_mapping,
    type_name,
)
from sprayer_drake.core.figure import new_figure, png_bytes
from sprayer_drake.core.files import atomic_write_bytes
from sprayer_drake.results.store import SavedRun


@dataclass
class ChannelData:
    """One channel on the common time base."""

    channel: str
    reference_column: str
    time_s: np.ndarray
    computed: np.ndarray
    measured: np.ndarray


def parse_channels(
    items: list[str], source: str = "command line", field: str = "--channels"
) -> list[tuple[str, str]]:
    """``COL`` or ``COL=REFCOL`` items as (RunLog column, reference
    column) pairs."""
    if not items:
        raise InputError(
            "name at least one channel (COL or COL=REFCOL)",
            source=source,
            field=field,
        )
    pairs = []
    for item in items:
        column, _, reference = str(item).partition("=")
        column, reference = (
            column.strip(),
            (reference.strip() or column.strip()),
        )
        if not column:
            raise InputError(
                f"empty channel in {item!r}", source=source, field=field
            )
        pairs.append((column, reference))
    return pairs


def read_reference(path: str | Path) -> pd.DataFrame:
    """The reference time series: a CSV or Parquet file with ``time_s``,
    strictly increasing; InputError naming the file otherwise."""
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise InputError("reference file does not exist", source=source)
    try:
        if path.suffix.lower() in (".parquet", ".pq"):
            frame = pd.read_parquet(path)
        else:
            frame = pd.read_csv(path, comment="#")
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise InputError(
            f"cannot read it as CSV or Parquet ({first})", source=source
        ) from None
    if "time_s" not in frame.columns:
        raise InputError(
            "has no time_s column (columns: "
            f"{', '.join(map(str, frame.columns))})",
            source=source,
            field="time_s",
        )
    time = pd.to_numeric(frame["time_s"], errors="coerce").to_numpy()
    if not np.all(np.isfinite(time)) or len(time) < 3:
        raise InputError(
            "must hold at least 3 finite numbers",
            source=source,
            field="time_s",
        )
    if np.any(np.diff(time) <= 0):
        raise InputError(
            "must be strictly increasing", source=source, field="time_s"
        )
    return frame


def _column(frame: pd.DataFrame, name: str, source: str) -> np.ndarray:
    if name not in frame.columns:
        raise InputError(
            f"no such column (columns: {', '.join(map(str, frame.columns))})",
            source=source,
            field=name,
        )
    values = pd.to_numeric(frame[name], errors="coerce").to_numpy(float)
    if not np.all(np.isfinite(values)):
        raise InputError(
            "holds values that are not finite numbers",
            source=source,
            field=name,
        )
    return values


def aligned_channels(
    log: pd.DataFrame,
    reference: pd.DataFrame,
    channels: list[tuple[str, str]],
    log_source: str,
    reference_source: str,
) -> list[ChannelData]:
    """Every channel of the run and the reference on their common time
    base (InputError for a missing or non-numeric column, or no
    overlap)."""
    t_run = _column(log, "time_s", log_source)
    t_ref = _column(reference, "time_s", reference_source)
    columns = [
        (
            _column(log, column, log_source),
            _column(reference, ref_column, reference_source),
        )
        for column, ref_column in channels
    ]
    try:
        base = common_time_base(t_run, t_ref)
    except ValueError as exc:
        raise InputError(
            str(exc), source=reference_source, field="time_s"
        ) from None
    if len(base) < 3:
        raise InputError(
            "the run and the reference overlap in fewer than 3 samples",
            source=reference_source,
            field="time_s",
        )
    return [
        ChannelData(
            column,
            ref_column,
            base,
            resample(t_run, computed, base),
            resample(t_ref, measured, base),
        )
        for (column, ref_column), (computed, measured) in zip(
            channels, columns
        )
    ]


def validate(
    data: list[ChannelData], max_lag_s: float = DEFAULT_MAX_LAG_S
) -> list[ChannelValidation]:
    """The statistics of every channel (InputError for a signal that is
    zero throughout)."""
    out = []
    for d in data:
        period = float(d.time_s[1] - d.time_s[0])
        try:
            out.append(
                validate_channel(
                    d.channel, d.computed, d.measured, period, max_lag_s
                )
            )
        except ValueError as exc:
            raise InputError(str(exc), field=d.channel) from None
    return out


def load_run_log(run_dir: str | Path) -> tuple[pd.DataFrame, str]:
    """The RunLog of a finished run folder, and how to name it."""
    folder = Path(run_dir)
    source = str(folder)
    if not folder.is_dir():
        raise InputError(
            "run folder does not exist", source=source, field="--run"
        )
    log = SavedRun.read(folder.name, folder).log()
    if log is None:
        raise InputError(
            "holds no finished run (log.parquet, metrics.json, run.json)",
            source=source,
            field="--run",
        )
    return log, str(folder / "log.parquet")


def validation_csv(results: list[ChannelValidation]) -> bytes:
    """``validation.csv``: :data:`VALIDATION_COLUMNS`, a row per channel."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(VALIDATION_COLUMNS)
    for result in results:
        row = result.row()
        writer.writerow(
            [
                "true"
                if v is True
                else "false"
                if v is False
                else repr(v)
                if isinstance(v, float)
                else v
                for v in (row[c] for c in VALIDATION_COLUMNS)
            ]
        )
    return buffer.getvalue().encode()


def overlay_figure(d: ChannelData, result: ChannelValidation):
    """The run and the reference over time, the verdict in the title."""
    fig = new_figure(9.0, 3.6, layout="constrained")
    ax = fig.subplots()
    ax.plot(
        d.time_s,
        d.measured,
        "k-",
        lw=1.0,
        label=f"reference ({d.reference_column})",
    )
    ax.plot(
        d.time_s,
        d.computed,
        lw=1.0,
        color="tab:blue",
        label=f"run ({d.channel})",
    )
    ax.set_xlabel("time [s]")
    ax.set_ylabel(d.channel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    verdict = "passes" if result.passes_adams_darr else "fails"
    ax.set_title(
        f"{d.channel}: r = {result.pearson_r:.3f}, SG C = "
        f"{result.sg_comprehensive:.3f}, lag {result.lag_s:+.3f} "
        f"s; {verdict} Adams & Darr",
        fontsize=10,
    )
    return fig


def validation_rows(results: list[ChannelValidation]) -> list[list[str]]:
    return [
        [
            r.channel,
            fmt(r.pearson_r),
            fmt(r.t_test_p),
            fmt(r.f_test_p),
            fmt(r.error_sd_ratio),
            fmt(r.sg_magnitude),
            fmt(r.sg_phase),
            fmt(r.sg_comprehensive),
            fmt(r.russell_comprehensive),
            f"{r.lag_s:+.3f}",
            "pass" if r.passes_adams_darr else "fail",
        ]
        for r in results
    ]


VALIDATION_HEADERS = [
    "channel",
    "Pearson r",
    "t-test p",
    "F-test p",
    "SD(|error|) / SD(ref)",
    "SG M",
    "SG P",
    "SG C",
    "Russell RC",
    "lag [s]",
    "Adams & Darr",
]
CRITERIA = (
    f"Adams & Darr (2022): r > {PEARSON_MIN:g}, t-test and F-test "
    f"p > {SIGNIFICANCE:g}, SD(|error|) < "
    f"{100 * ERROR_SD_RATIO_MAX:g} % of SD(reference). Sprague-Geers "
    "and Russell take the run as computed, the reference as "
    "measured; the lag (positive: the run lags) is reported, not "
    "applied."
)


def write_validation(
    out: str | Path,
    data: list[ChannelData],
    results: list[ChannelValidation],
    title: str,
) -> Path:
    """Write ``validation.csv``, the overlays and the report into ``out``;
    return the csv's path."""
    out = Path(out)
    doc = Document()
    doc.h(1, title)
    doc.p(CRITERIA)
    doc.table(VALIDATION_HEADERS, validation_rows(results))
    for d, result in zip(data, results):
        name = f"overlay_{d.channel}.png"
        png = png_bytes(overlay_figure(d, result))
        atomic_write_bytes(out / "figures" / name, png)
        doc.figure(
            FigureEntry(
                name,
                f"{d.channel} against the reference {d.reference_column}",
                png,
            )
        )
    atomic_write_bytes(out / "validation.md", doc.markdown().encode())
    atomic_write_bytes(out / "validation.html", doc.html(title).encode())
    path = out / "validation.csv"
    atomic_write_bytes(path, validation_csv(results))
    return path


VALIDATION_ENTRY_KEYS = (
    "run",
    "reference",
    "reference_run",
    "channels",
    "max_lag_s",
)


@dataclass(frozen=True)
class ValidationEntry:
    """A study's ``validation`` entry: one run against a reference file,
    or against another run of the study (the reference tier of a fast
    model, say)."""

    run: str
    reference: Path | None
    """The reference file (None: ``reference_run`` is the reference)."""
    channels: tuple[tuple[str, str], ...]
    max_lag_s: float = DEFAULT_MAX_LAG_S
    reference_run: str | None = None
    """The run whose RunLog is the reference (None: ``reference``)."""

    def to_dict(self) -> dict:
        return {
            "run": self.run,
            "reference": None
            if self.reference is None
            else str(self.reference),
            "reference_run": self.reference_run,
            "channels": [f"{c}={r}" for c, r in self.channels],
            "max_lag_s": self.max_lag_s,
        }


def parse_validation(
    data, run_ids: list[str], folder: Path, fail
) -> list[ValidationEntry]:
    """A study's ``validation`` list (references relative to the study
    file's folder), every reference read and its columns checked; an
    entry's reference is a file (``reference``) or another run of the
    study (``reference_run``), exactly one of them."""
    if data is None:
        return []
    if not isinstance(data, list):
        fail(
            f"expected a list of {{run, reference, channels}}, got "
            f"{type_name(data)}",
            "validation",
        )
    out = []
    for i, item in enumerate(data):
        where = f"validation[{i}]"
        require_mapping(
            item,
            VALIDATION_ENTRY_KEYS,
            fail,
            where,
            "{run, reference or reference_run, channels, max_lag_s}",
        )
        for key in ("run", "channels"):
            if key not in item:
                fail("missing", f"{where}.{key}")
        if ("reference" in item) == ("reference_run" in item):
            fail(
                ("give one of" if "reference" in item else "missing: give")
                + " reference (a file) or reference_run (a run id)",
                f"{where}.reference",
            )
        if item["run"] not in run_ids:
            fail(f"{brief(item['run'])} is not a run id", f"{where}.run")
        if not isinstance(item["channels"], list):
            fail("expected a list of COL or COL=REFCOL", f"{where}.channels")
        try:
            channels = parse_channels(item["channels"])
        except InputError as exc:
            fail(str(exc), f"{where}.channels")
        path: Path | None = None
        reference_run = item.get("reference_run")
        if reference_run is not None:
            if reference_run not in run_ids:
                fail(
                    f"{brief(reference_run)} is not a run id",
                    f"{where}.reference_run",
                )
            if reference_run == item["run"]:
                fail("is the run itself", f"{where}.reference_run")
        else:
            try:
                path = (folder / str(item["reference"])).resolve()
                reference = read_reference(path)
                for _, ref_column in channels:
                    _column(reference, ref_column, str(path))
            except InputError as exc:
                fail(str(exc), f"{where}.reference")
        lag = as_number(item.get("max_lag_s", DEFAULT_MAX_LAG_S))
        if lag is None or not lag > 0:
            fail(
                f"must be > 0 s, got {brief(item.get('max_lag_s'))}",
                f"{where}.max_lag_s",
            )
        out.append(
            ValidationEntry(
                item["run"], path, tuple(channels), lag, reference_run
            )
        )
    return out
