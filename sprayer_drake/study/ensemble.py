"""Ensembles: one baseline -> variant pair per member of a parameter set
file, so a prediction is reported with the spread its unidentified
parameters leave.

A study file may hold an ``ensemble`` mapping (beside ``runs``)::

    ensemble:
      id: ens                           # run-id prefix
      members: ../terrain/aggressive_ensemble.csv   # relative to the study
      size: 20                          # optional: the first N members
      baseline: {suspension: baseline, terrain: aggressive, ...}
      variant: {suspension: optimized}  # merged on the baseline mapping
      paper:                            # optional: the published values
        baseline: {max_tire_load_N: 81029, rms_accel_comfort_m_s2: 1.50}
        variant: {max_tire_load_N: 95476, rms_accel_comfort_m_s2: 2.19}

The members file (CSV) has a ``member`` column (a name, part of the run
ids) and one column per dotted scenario path (the parameters that differ
between members: ``aggressive_terrain.first_terrace.crest_height_m``...),
best member first; a calibration's ``accepted.csv`` or
``ensemble_members.csv`` is one. Member k's
runs are ``<id>_<member>_baseline`` (``defaults``, then ``baseline``,
then the member's values) and ``<id>_<member>_variant`` (the same with
``variant`` merged on), validated like any run; the pair is a comparison
of the study. ``paper`` holds the published values (metric -> number) of
the baseline and of the variant the ensemble's changes are set beside.

The report writes ``ensemble.csv`` (one row per member and metric:
``member, metric, baseline, optimized, change_pct``) and the summary: the
best member's change, the median and 5-95 % range over the members, and
the share of members whose change has the paper's sign.
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from sprayer_drake.core.errors import (
    InputError,
    as_number,
    brief,
    require_mapping,
    type_name,
)
from sprayer_drake.core.yaml_io import read_yaml_file
from sprayer_drake.study.sweep import field_type, set_path

ENSEMBLE_KEYS = ("id", "members", "size", "baseline", "variant", "paper")
PAPER_KEYS = ("baseline", "variant")
MEMBER_COLUMN = "member"
ENSEMBLE_FILE = "ensemble.csv"
"""The ensemble summary in a study's output folder."""
ENSEMBLE_COLUMNS = ("member", "metric", "baseline", "optimized", "change_pct")
"""``ensemble.csv``'s columns (``optimized``: the variant's value)."""


@dataclass(frozen=True)
class Member:
    name: str
    values: dict[str, float]
    """Dotted scenario path -> value."""


@dataclass
class Ensemble:
    """A validated ensemble: its members and how each pair is built."""

    prefix: str
    members_file: str
    members: list[Member]
    baseline: dict
    variant: dict
    paper: dict[str, dict[str, float]] = field(default_factory=dict)
    """{'baseline': {metric: value}, 'variant': {metric: value}}: the
    published values the changes are set beside."""

    def run_ids(self, member: Member) -> tuple[str, str]:
        """(baseline run id, variant run id) of ``member``."""
        stem = f"{self.prefix}_{member.name}"
        return f"{stem}_baseline", f"{stem}_variant"

    def baseline_mapping(self, member: Member) -> dict:
        """The member's baseline scenario mapping (before ``defaults``;
        the variant's is ``variant`` merged on it)."""
        base = copy.deepcopy(self.baseline)
        for path, value in member.values.items():
            set_path(base, path, value)
        return base

    def to_dict(self) -> dict:
        return {
            "id": self.prefix,
            "members_file": self.members_file,
            "members": [
                {"member": m.name, "values": m.values} for m in self.members
            ],
            "baseline": self.baseline,
            "variant": self.variant,
            "paper": self.paper,
        }


def parse_ensemble(
    data: Any, folder: Path, fail, id_pattern: re.Pattern
) -> Ensemble:
    """Validate the ``ensemble`` mapping and read its members file
    (``id_pattern``: what a run id may be)."""
    require_mapping(
        data,
        ENSEMBLE_KEYS,
        fail,
        "ensemble",
        "a mapping {id, members, size, baseline, variant, paper}",
    )
    prefix = data.get("id", "ensemble")
    if not isinstance(prefix, str) or not id_pattern.match(prefix):
        fail(
            f"expected a short folder-safe name, got {brief(prefix)}",
            "ensemble.id",
        )
    for key in ("baseline", "variant"):
        if not isinstance(data.get(key), dict):
            fail(
                f"expected a mapping of scenario fields, got "
                f"{type_name(data.get(key))}",
                f"ensemble.{key}",
            )
    name = data.get("members")
    if not isinstance(name, str):
        fail(
            f"expected a CSV file name, got {brief(name)}", "ensemble.members"
        )
    path = (folder / name).resolve()
    members = read_members(path, fail)
    size = data.get("size")
    if size is not None:
        if isinstance(size, bool) or not isinstance(size, int) or size < 1:
            fail(
                f"expected a whole number >= 1, got {brief(size)}",
                "ensemble.size",
            )
        if size > len(members):
            fail(
                f"asks for {size} members; {path.name} holds {len(members)}",
                "ensemble.size",
            )
        members = members[:size]
    published = parse_published(data.get("paper") or {}, fail)
    return Ensemble(
        prefix,
        name,
        members,
        dict(data["baseline"]),
        dict(data["variant"]),
        published,
    )


def parse_published(
    paper: Any, fail, where: str = "ensemble.paper"
) -> dict[str, dict[str, float]]:
    """An ensemble's ``paper`` mapping: {baseline, variant} -> {metric:
    number}."""
    require_mapping(paper, PAPER_KEYS, fail, where, "{baseline, variant}")
    published: dict[str, dict[str, float]] = {}
    for side, values in paper.items():
        at = f"{where}.{side}"
        if not isinstance(values, dict):
            fail(
                f"expected a mapping of metric name -> number, got "
                f"{type_name(values)}",
                at,
            )
        published[side] = {}
        for metric, value in values.items():
            number = as_number(value)
            if number is None or not math.isfinite(number):
                fail(
                    f"expected a finite number, got {brief(value)}",
                    f"{at}.{metric}",
                )
            published[side][str(metric)] = number
    return published


SUMMARY_KEYS = ("file", "study")


def read_shipped(
    data: Any, where: str, kind: str, folder: Path, fail
) -> tuple[Path, dict]:
    """A ``{file, study}`` mapping at ``where`` (a summary another study
    measured, both names relative to ``folder``): the file's path and the
    measuring study's ``kind`` block (``ensemble``, ``factorial``), each
    checked (``fail`` naming the field)."""
    require_mapping(data, SUMMARY_KEYS, fail, where, "a mapping {file, study}")
    for key in SUMMARY_KEYS:
        if not isinstance(data.get(key), str):
            fail(
                f"expected a file name, got {brief(data.get(key))}",
                f"{where}.{key}",
            )
    csv_path = (folder / data["file"]).resolve()
    if not csv_path.is_file():
        fail(f"no such file: {csv_path}", f"{where}.file")
    study_path = (folder / data["study"]).resolve()
    if not study_path.is_file():
        fail(f"no such file: {study_path}", f"{where}.study")
    measured_by = read_yaml_file(study_path, str(study_path))
    block = measured_by.get(kind) if isinstance(measured_by, dict) else None
    if not isinstance(block, dict):
        fail(
            f"{study_path.name} is not {'an' if kind[0] in 'aeiou' else 'a'} "
            f"{kind} study (no {kind} key)",
            f"{where}.study",
        )
    return csv_path, block


def parse_ensemble_summary(data: Any, folder: Path, fail) -> dict:
    """A study's ``ensemble_summary``: an ensemble measured by another
    study and shipped as its ``ensemble.csv`` (``file``), shown in this
    study's report without rerunning it. ``study`` names the ensemble
    study that measured it, whose ``ensemble.paper`` are the published
    values. Both relative to the study file. Returns plain data for
    ``study.json``: the rows, the members in order (best first) and the
    published values."""
    csv_path, ensemble = read_shipped(
        data, "ensemble_summary", "ensemble", folder, fail
    )
    rows = read_summary_rows(csv_path, fail)
    members = list(dict.fromkeys(r["member"] for r in rows))
    return {
        "file": data["file"],
        "study": data["study"],
        "members": members,
        "rows": rows,
        "paper": parse_published(ensemble.get("paper") or {}, fail),
    }


def read_summary_rows(path: Path, fail) -> list[dict]:
    """The rows of a shipped ``ensemble.csv`` (``ENSEMBLE_COLUMNS``; an
    empty value is a metric a member did not give)."""
    where = "ensemble_summary.file"
    if not path.is_file():
        fail(f"no such file: {path}", where)
    try:
        table = pd.read_csv(path, dtype={"member": str, "metric": str})
    except (OSError, ValueError) as exc:
        fail(f"{path.name} is not a readable CSV file ({exc})", where)
    if tuple(table.columns) != ENSEMBLE_COLUMNS:
        fail(
            f"{path.name}: expected the columns {', '.join(ENSEMBLE_COLUMNS)}"
            f", got {', '.join(map(str, table.columns))}",
            where,
        )
    if table.empty:
        fail(f"{path.name} holds no member", where)
    rows = []
    for i, record in enumerate(table.to_dict("records")):
        row: dict[str, Any] = {
            "member": record["member"],
            "metric": record["metric"],
        }
        for column in ENSEMBLE_COLUMNS[2:]:
            value = record[column]
            number = as_number(value)
            if isinstance(value, float) and math.isnan(value):
                number = None
            elif number is None or not math.isfinite(number):
                fail(
                    f"{path.name} row {i + 1}: {column} is {brief(value)}, "
                    "not a number",
                    where,
                )
            row[column] = number
        rows.append(row)
    return rows


def read_members(path: Path, fail) -> list[Member]:
    """The members of a members file (see the module docstring)."""
    where = "ensemble.members"
    if not path.is_file():
        fail(f"no such file: {path}", where)
    try:
        table = pd.read_csv(path)
    except (OSError, ValueError) as exc:
        fail(f"{path.name} is not a readable CSV file ({exc})", where)
    if MEMBER_COLUMN not in table.columns:
        fail(f"{path.name} has no {MEMBER_COLUMN!r} column", where)
    if table.empty:
        fail(f"{path.name} holds no member", where)
    paths = [c for c in table.columns if c != MEMBER_COLUMN]
    if not paths:
        fail(f"{path.name} has no parameter column", where)
    for column in paths:
        try:
            field_type(str(column))
        except InputError as exc:
            fail(f"{path.name}: column {column!r}: {exc.detail}", where)
    members = []
    seen: set[str] = set()
    for row, record in enumerate(table.to_dict("records")):
        name = str(record[MEMBER_COLUMN])
        if not all(c.isalnum() or c in "._-" for c in name) or name in seen:
            fail(
                f"{path.name} row {row + 1}: member {brief(name)} is not a "
                "new folder-safe name",
                where,
            )
        seen.add(name)
        values = {}
        for column in paths:
            number = as_number(record[column])
            if number is None or not math.isfinite(number):
                fail(
                    f"{path.name} row {row + 1}: {column} is "
                    f"{brief(record[column])}, not a finite number",
                    where,
                )
            values[str(column)] = float(number)
        members.append(Member(name, values))
    return members
