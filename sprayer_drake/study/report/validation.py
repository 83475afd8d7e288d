"""The Validation section: each of the study's ``validation`` entries (a
run against a reference time series: a file, or another run of the
study), its statistics and overlays."""

from __future__ import annotations

from pathlib import Path

from sprayer_drake.core.document import Document, FigureEntry
from sprayer_drake.core.errors import InputError
from sprayer_drake.core.figure import png_bytes
from sprayer_drake.study.validation import (
    CRITERIA,
    VALIDATION_HEADERS,
    aligned_channels,
    overlay_figure,
    read_reference,
    validate,
    validation_rows,
)


def write_section(
    doc: Document, study: dict, by_id: dict, discussion: list[str]
) -> list[FigureEntry]:
    """The section (nothing without entries); returns its figures."""
    entries = study.get("validation") or []
    if not entries:
        return []
    doc.h(2, "Validation against reference time series")
    doc.p(CRITERIA)
    figures = []
    for entry in entries:
        run = by_id.get(entry["run"])
        reference_run = entry.get("reference_run")
        name = reference_run or Path(entry["reference"]).name
        doc.h(3, f"{entry['run']} against {name}")
        log = run.log() if run is not None else None
        if log is None:
            doc.p(f"{entry['run']} has no saved log: nothing to compare.")
            continue
        if reference_run is not None:
            saved = by_id.get(reference_run)
            reference = saved.log() if saved is not None else None
            if reference is None:
                doc.p(f"{reference_run} has no saved log: nothing to compare.")
                continue
        channels = [tuple(c.split("=", 1)) for c in entry["channels"]]
        try:
            if reference_run is None:
                reference = read_reference(entry["reference"])
            data = aligned_channels(
                log, reference, channels, entry["run"], name
            )
            results = validate(data, float(entry["max_lag_s"]))
        except InputError as exc:
            doc.p(f"Not compared: {exc}.")
            continue
        doc.table(VALIDATION_HEADERS, validation_rows(results))
        passed = [r.channel for r in results if r.passes_adams_darr]
        discussion.append(
            f"Validation, {entry['run']} against {name}: "
            f"{len(passed)} of {len(results)} channels pass Adams & Darr"
            + (f" ({', '.join(passed)})" if passed else "")
            + "."
        )
        for d, result in zip(data, results):
            entry_figure = FigureEntry(
                f"validation__{entry['run']}__{d.channel}.png",
                f"{entry['run']}: {d.channel} against {d.reference_column} "
                f"of {name}",
                png_bytes(overlay_figure(d, result)),
            )
            figures.append(entry_figure)
            doc.figure(entry_figure)
    return figures
