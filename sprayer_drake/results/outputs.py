"""Writing results: one run's files, and a study's ``metrics.csv``.

Every file is written atomically (:func:`~sprayer_drake.core.files.
atomic_write_bytes`): nothing half-written is ever left behind.
"""

import csv
import io
import json
import os
import shutil
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from sprayer_drake.core.files import atomic_write_bytes
from sprayer_drake.results.store import run_dir, run_status


def write_json(path: Path, data: Any) -> None:
    """``data`` as indented, key-sorted JSON (atomically)."""
    atomic_write_bytes(
        path,
        (
            json.dumps(data, indent=2, sort_keys=True, default=str) + "\n"
        ).encode(),
    )


def write_run_outputs(
    out: Path, log, metrics: dict, run_info: dict, frames: dict | None = None
) -> None:
    """``log.parquet``, ``metrics.json`` and ``run.json`` into ``out``, and
    each of ``frames`` (stem -> DataFrame) as ``<stem>.parquet`` first.

    ``metrics.json`` holds only deterministic numbers (same scenario, same
    file); wall times and versions go to ``run.json``, written last (its
    presence marks the run complete).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    # every file is written into a staging folder first and moved into
    # place only once all are written: a disk that fills up (ENOSPC) on
    # the last file leaves the previous results whole, not a mix
    staging = Path(tempfile.mkdtemp(dir=out, prefix=".staging-"))
    try:
        names = []
        for stem, frame in [*(frames or {}).items(), ("log", log)]:
            buffer = io.BytesIO()
            frame.to_parquet(buffer, index=False)
            atomic_write_bytes(staging / f"{stem}.parquet", buffer.getvalue())
            names.append(f"{stem}.parquet")
        write_json(staging / "metrics.json", metrics)
        write_json(staging / "run.json", run_info)
        for name in [*names, "metrics.json", "run.json"]:  # run.json last
            os.replace(staging / name, out / name)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _csv_value(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def metrics_table(
    run_ids: Iterable[str], out_dir: Path
) -> tuple[list[str], list[dict]]:
    """Columns and rows of metrics.csv: ``run_id``, ``status``, then every
    metric name sorted; rows sorted by run id."""
    rows = []
    names: set[str] = set()
    for run_id in sorted(run_ids):
        folder = run_dir(out_dir, run_id)
        status = run_status(folder)
        row = {"run_id": run_id, "status": status}
        if status == "ok":
            metrics = json.loads((folder / "metrics.json").read_text())
            names.update(metrics)
            row.update(metrics)
        rows.append(row)
    return ["run_id", "status", *sorted(names)], rows


def write_metrics_csv(run_ids: Iterable[str], out_dir: str | Path) -> Path:
    """``OUT/metrics.csv`` from the saved runs (byte-deterministic)."""
    out = Path(out_dir)
    columns, rows = metrics_table(run_ids, out)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_csv_value(row.get(c)) for c in columns])
    path = out / "metrics.csv"
    atomic_write_bytes(path, buffer.getvalue().encode())
    return path
