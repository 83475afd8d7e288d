"""Factorial studies, screened on a fast tier and confirmed on the
reference: what a published change's sign rests on.

A study file may hold a ``factorial`` mapping (beside ``runs``)::

    factorial:
      id: signs                          # run-id prefix
      baseline: {suspension: baseline, speed_m_s: 5.36, duration_s: 35}
      variant: {suspension: optimized}   # merged on the baseline mapping
      members: ../terrain/aggressive_identified_members.csv  # optional
      terrains:                          # name -> scenario fields
        identified: {terrain: aggressive_identified}
        low_load: {terrain: aggressive, member: trial_0283}
      factors:                           # name -> a dotted variant field
        k: {path: optimization.leg_stiffness_factor, levels: [1, 3, 10]}
        damper: {path: optimization.cylinder_damper, levels: [false, true]}
      screen: {tire: {model: radial_spring}}   # the screening tier
      confirm:
        quoted:                          # the cells the docs quote
          - {k: 1, damper: false}
        terrains: [identified]           # where they are quoted
        nearest_paper: true              # and the screened cell nearest
                                         # the paper's changes, there
        near_zero_points: 15             # confirm a quoted cell whose
        always: [{damper: false}]        # change is this near zero, or
                                         # that matches one of these
      paper:                             # the published values
        baseline: {max_tire_load_N: 81029}
        variant: {max_tire_load_N: 95476}

Every cell of the factors (their full product) runs on every terrain as
the variant, beside one baseline run per terrain, all on the screening
tier: ``screen`` is merged on every scenario (its ``tire`` is given to the
optimization legs too). A terrain entry's ``member`` takes the values of
that row of the ``members`` file (an ensemble's parameter sets) on top of
its other fields. Run ids: ``<id>_<terrain>_baseline__screen`` and
``<id>_<terrain>_<cell>__screen``, the cell named by its factors and
levels (``k3_damper0``).

Once the screen has run, :func:`confirmation_runs` chooses the quoted
cells to rerun on the reference (the scenarios without ``screen``: ids
ending ``__reference``, with their terrain's baseline): a quoted cell on a
quoted terrain whose change in a headline metric is within
``near_zero_points`` of zero, or which matches a partial cell of
``always`` (a fast tier known to overstate there), and the cell nearest
the paper's changes (``nearest_paper``: the least sum of squared
differences of the headline changes, in points).
"""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sprayer_drake.core.errors import brief, require_mapping, type_name
from sprayer_drake.study.ensemble import (
    parse_published,
    read_members,
    read_shipped,
)
from sprayer_drake.study.sweep import deep_merge, set_path

FACTORIAL_KEYS = (
    "id",
    "baseline",
    "variant",
    "members",
    "terrains",
    "factors",
    "screen",
    "confirm",
    "paper",
)
CONFIRM_KEYS = (
    "quoted",
    "terrains",
    "nearest_paper",
    "near_zero_points",
    "always",
)
SCREEN_SUFFIX = "__screen"
REFERENCE_SUFFIX = "__reference"
CHANGE_METRICS = (
    "max_tire_load_N",
    "rms_accel_comfort_m_s2",
    "boom_height_std_mm",
)
"""The headline changes a confirmation and the nearest cell judge by."""


def level_label(value: Any) -> str:
    """A level as part of a run id: ``1`` for true, ``0p2`` for 0.2."""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return f"{value:g}".replace(".", "p").replace("-", "m")


@dataclass(frozen=True)
class Factor:
    name: str
    path: str
    """The dotted scenario field it sets on the variant."""
    levels: tuple


@dataclass(frozen=True)
class Cell:
    """One combination of the factors' levels."""

    levels: tuple[tuple[str, Any], ...]
    """(factor name, level) in the factors' order."""

    @property
    def label(self) -> str:
        return "_".join(f"{n}{level_label(v)}" for n, v in self.levels)

    def matches(self, partial: dict) -> bool:
        values = dict(self.levels)
        return all(values.get(k) == v for k, v in partial.items())


@dataclass
class Factorial:
    """A validated factorial block."""

    prefix: str
    baseline: dict
    variant: dict
    terrains: dict[str, dict]
    """Terrain name -> its scenario fields (a member's values applied)."""
    factors: list[Factor]
    screen: dict
    quoted: list[dict] = field(default_factory=list)
    quoted_terrains: list[str] = field(default_factory=list)
    nearest_paper: bool = False
    near_zero_points: float = 0.0
    always: list[dict] = field(default_factory=list)
    paper: dict[str, dict[str, float]] = field(default_factory=dict)

    @property
    def cells(self) -> list[Cell]:
        return [
            Cell(tuple((f.name, v) for f, v in zip(self.factors, combo)))
            for combo in itertools.product(*(f.levels for f in self.factors))
        ]

    def run_id(self, terrain: str, cell: Cell | None, tier: str) -> str:
        """``tier``: :data:`SCREEN_SUFFIX` or :data:`REFERENCE_SUFFIX`."""
        what = "baseline" if cell is None else cell.label
        return f"{self.prefix}_{terrain}_{what}{tier}"

    def mapping(self, terrain: str, cell: Cell | None, screened: bool):
        """The scenario mapping (before the study's ``defaults``) of the
        baseline (``cell`` None) or of ``cell`` on ``terrain``."""
        scenario = deep_merge(self.baseline, self.terrains[terrain])
        if cell is not None:
            scenario = deep_merge(scenario, self.variant)
            for (_, value), factor in zip(cell.levels, self.factors):
                set_path(scenario, factor.path, value)
        if screened:
            scenario = deep_merge(scenario, self.screen)
            tire = self.screen.get("tire")
            if tire is not None and cell is not None:
                set_path(scenario, "optimization.tire", copy.deepcopy(tire))
        return scenario

    def screened_runs(self):
        """(run id, mapping, terrain, cell) of every screening run."""
        for terrain in self.terrains:
            yield (
                self.run_id(terrain, None, SCREEN_SUFFIX),
                self.mapping(terrain, None, True),
                terrain,
                None,
            )
            for cell in self.cells:
                yield (
                    self.run_id(terrain, cell, SCREEN_SUFFIX),
                    self.mapping(terrain, cell, True),
                    terrain,
                    cell,
                )

    def quoted_cells(self) -> list[Cell]:
        return [
            c for c in self.cells if any(c.matches(q) for q in self.quoted)
        ]

    def to_dict(self) -> dict:
        return {
            "id": self.prefix,
            "defaults": default_levels({f.name: f.path for f in self.factors}),
            "terrains": self.terrains,
            "factors": [
                {"name": f.name, "path": f.path, "levels": list(f.levels)}
                for f in self.factors
            ],
            "screen": self.screen,
            "quoted": self.quoted,
            "quoted_terrains": self.quoted_terrains,
            "nearest_paper": self.nearest_paper,
            "near_zero_points": self.near_zero_points,
            "always": self.always,
            "paper": self.paper,
        }


def _mapping(data: Any, where: str, fail) -> dict:
    if not isinstance(data, dict):
        fail(f"expected a mapping, got {type_name(data)}", where)
    return data


def _partial_cells(data: Any, factors: list[Factor], where: str, fail):
    """A list of partial cells {factor: level}, each level one of the
    factor's."""
    if not isinstance(data, list):
        fail(f"expected a list of {{factor: level}}, got {brief(data)}", where)
    by_name = {f.name: f for f in factors}
    cells = []
    for i, item in enumerate(data):
        item = _mapping(item, f"{where}[{i}]", fail)
        for name, level in item.items():
            if name not in by_name:
                fail(
                    f"unknown factor {name!r} (factors: {', '.join(by_name)})",
                    f"{where}[{i}]",
                )
            if level not in by_name[name].levels:
                fail(
                    f"{brief(level)} is not a level of {name} (levels: "
                    f"{', '.join(map(str, by_name[name].levels))})",
                    f"{where}[{i}].{name}",
                )
        cells.append(dict(item))
    return cells


def parse_factorial(data: Any, folder: Path, fail, id_pattern) -> Factorial:
    """Validate the ``factorial`` mapping (``folder``: where its members
    file name starts; ``id_pattern``: what a run id may be)."""
    require_mapping(
        data,
        FACTORIAL_KEYS,
        fail,
        "factorial",
        "a mapping {id, baseline, variant, terrains, factors, screen, "
        "confirm, members, paper}",
    )
    prefix = data.get("id", "factorial")
    if not isinstance(prefix, str) or not id_pattern.match(prefix):
        fail(
            f"expected a short folder-safe name, got {brief(prefix)}",
            "factorial.id",
        )
    terrains = _parse_terrains(data, folder, fail, id_pattern)
    factors = _parse_factors(data.get("factors"), fail)
    paper = parse_published(data.get("paper") or {}, fail, "factorial.paper")
    factorial = Factorial(
        prefix=prefix,
        baseline=dict(
            _mapping(data.get("baseline"), "factorial.baseline", fail)
        ),
        variant=dict(_mapping(data.get("variant"), "factorial.variant", fail)),
        terrains=terrains,
        factors=factors,
        screen=dict(
            _mapping(data.get("screen") or {}, "factorial.screen", fail)
        ),
        paper=paper,
    )
    _parse_confirm(factorial, data.get("confirm") or {}, fail)
    return factorial


def _parse_terrains(data: dict, folder: Path, fail, id_pattern):
    """The terrains, each one's ``member`` replaced by its values."""
    members = {}
    if data.get("members") is not None:
        name = data["members"]
        if not isinstance(name, str):
            fail(
                f"expected a CSV file name, got {brief(name)}",
                "factorial.members",
            )
        members = {
            m.name: m.values
            for m in read_members((folder / name).resolve(), fail)
        }
    terrains: dict[str, dict] = {}
    given = _mapping(data.get("terrains"), "factorial.terrains", fail)
    if not given:
        fail("expected at least one terrain", "factorial.terrains")
    for name, fields in given.items():
        where = f"factorial.terrains.{name}"
        if not isinstance(name, str) or not id_pattern.match(name):
            fail(f"expected a folder-safe name, got {brief(name)}", where)
        fields = copy.deepcopy(_mapping(fields, where, fail))
        member = fields.pop("member", None)
        if member is not None:
            if member not in members:
                fail(
                    f"member {brief(member)} is not in the members file"
                    + ("" if members else " (the factorial names none)"),
                    f"{where}.member",
                )
            for path, value in members[member].items():
                set_path(fields, path, value)
        terrains[name] = fields
    return terrains


def _parse_factors(data: Any, fail) -> list[Factor]:
    factors = []
    for name, spec in _mapping(data, "factorial.factors", fail).items():
        where = f"factorial.factors.{name}"
        spec = _mapping(spec, where, fail)
        require_mapping(
            spec, ("path", "levels"), fail, where, "{path, levels}"
        )
        path, levels = spec.get("path"), spec.get("levels")
        if not isinstance(path, str) or not path:
            fail(f"expected a dotted scenario field, got {brief(path)}", where)
        if not isinstance(levels, list) or not levels:
            fail(f"expected a list of levels, got {brief(levels)}", where)
        factors.append(Factor(str(name), path, tuple(levels)))
    if not factors:
        fail("expected at least one factor", "factorial.factors")
    return factors


def _parse_confirm(factorial: Factorial, confirm: Any, fail) -> None:
    """The ``confirm`` mapping, into ``factorial``'s fields."""
    where = "factorial.confirm"
    confirm = _mapping(confirm, where, fail)
    require_mapping(
        confirm, CONFIRM_KEYS, fail, where, ", ".join(CONFIRM_KEYS)
    )
    terrains = list(factorial.terrains)
    quoted_terrains = confirm.get("terrains", terrains)
    if not isinstance(quoted_terrains, list) or any(
        t not in terrains for t in quoted_terrains
    ):
        fail(
            "expected a list of the factorial's terrains ("
            + ", ".join(terrains)
            + f"), got {brief(quoted_terrains)}",
            f"{where}.terrains",
        )
    near = confirm.get("near_zero_points", 0.0)
    if (
        isinstance(near, bool)
        or not isinstance(near, (int, float))
        or not (math.isfinite(near) and near >= 0)
    ):
        fail(
            f"expected a number of points >= 0, got {brief(near)}",
            f"{where}.near_zero_points",
        )
    nearest = confirm.get("nearest_paper", False)
    if not isinstance(nearest, bool):
        fail(
            f"expected true or false, got {brief(nearest)}",
            f"{where}.nearest_paper",
        )
    paper = factorial.paper
    if nearest and not all(
        m in paper.get(side, {})
        for m in CHANGE_METRICS
        for side in ("baseline", "variant")
    ):
        fail(
            "needs the paper's baseline and variant values of "
            + ", ".join(CHANGE_METRICS),
            "factorial.paper",
        )
    factors = factorial.factors
    factorial.quoted = _partial_cells(
        confirm.get("quoted", []), factors, f"{where}.quoted", fail
    )
    factorial.quoted_terrains = list(quoted_terrains)
    factorial.nearest_paper = nearest
    factorial.near_zero_points = float(near)
    factorial.always = _partial_cells(
        confirm.get("always", []), factors, f"{where}.always", fail
    )


def relative_change_pct(base: float | None, variant: float | None):
    """(variant - base) / |base| [%], None where it cannot be formed."""
    if base is None or variant is None or base == 0:
        return None
    return 100.0 * (variant - base) / abs(base)


def paper_changes_pct(factorial: Factorial) -> dict[str, float]:
    """The paper's headline changes [%] by metric."""
    b, v = (
        factorial.paper.get("baseline", {}),
        factorial.paper.get("variant", {}),
    )
    changes = {
        m: relative_change_pct(b.get(m), v.get(m)) for m in CHANGE_METRICS
    }
    return {m: c for m, c in changes.items() if c is not None}


def cell_changes(
    factorial: Factorial, metric_of, terrain: str, cell: Cell, tier: str
) -> dict[str, float] | None:
    """The headline changes [%] of ``cell`` on ``terrain`` on ``tier``;
    ``metric_of(run_id, metric)`` reads a finished run's value (None if it
    has none). None if a run did not finish."""
    base = factorial.run_id(terrain, None, tier)
    run = factorial.run_id(terrain, cell, tier)
    out = {}
    for m in CHANGE_METRICS:
        change = relative_change_pct(metric_of(base, m), metric_of(run, m))
        if change is None:
            return None
        out[m] = change
    return out


def nearest_cell(factorial: Factorial, metric_of, terrain: str, tier: str):
    """The cell whose changes on ``terrain`` are nearest the paper's (least
    sum of squared differences, in points), or None."""
    paper = paper_changes_pct(factorial)
    best, best_distance = None, math.inf
    for cell in factorial.cells:
        changes = cell_changes(factorial, metric_of, terrain, cell, tier)
        if changes is None or not paper:
            continue
        distance = sum((changes[m] - paper[m]) ** 2 for m in paper)
        if distance < best_distance:
            best, best_distance = cell, distance
    return best


def confirmations(factorial: Factorial, metric_of) -> list[tuple[str, Cell]]:
    """The (terrain, cell) pairs to rerun on the reference, from the
    screened runs' metrics (module docstring)."""
    chosen: list[tuple[str, Cell]] = []
    for terrain in factorial.quoted_terrains:
        candidates = list(factorial.quoted_cells())
        if factorial.nearest_paper:
            near = nearest_cell(factorial, metric_of, terrain, SCREEN_SUFFIX)
            if near is not None and near not in candidates:
                candidates.append(near)
        for cell in candidates:
            changes = cell_changes(
                factorial, metric_of, terrain, cell, SCREEN_SUFFIX
            )
            if changes is None:
                continue  # failed on the screen: reported as such
            near_zero = any(
                abs(c) < factorial.near_zero_points for c in changes.values()
            )
            overstated = any(cell.matches(p) for p in factorial.always)
            nearest = factorial.nearest_paper and cell not in (
                factorial.quoted_cells()
            )
            if near_zero or overstated or nearest:
                chosen.append((terrain, cell))
    return chosen


def confirmation_runs(factorial: Factorial, metric_of):
    """(run id, mapping, terrain, cell) of the reference runs the screen
    asks for: each chosen cell and its terrain's baseline (once)."""
    out, seen = [], set()
    for terrain, cell in confirmations(factorial, metric_of):
        for c in (None, cell):
            run_id = factorial.run_id(terrain, c, REFERENCE_SUFFIX)
            if run_id not in seen:
                seen.add(run_id)
                out.append(
                    (run_id, factorial.mapping(terrain, c, False), terrain, c)
                )
    return out


SIGNS_COLUMNS = (
    "terrain",
    "cell",
    "tier",
    "metric",
    "baseline",
    "variant",
    "change_pct",
    "status",
)
"""``signs.csv``'s columns (the factorial section writes it)."""


def parse_signs_summary(data: Any, folder: Path, fail) -> dict:
    """A study's ``signs_summary``: a factorial's ``signs.csv`` measured by
    another study (``study``) and shipped (``file``), both relative to the
    study file, shown in this study's report without rerunning it. Plain
    data for ``study.json``: its rows and the published values."""
    path, factorial = read_shipped(
        data, "signs_summary", "factorial", folder, fail
    )
    import pandas as pd

    try:
        table = pd.read_csv(path, dtype=str, keep_default_na=False)
    except (OSError, ValueError) as exc:
        fail(
            f"{path.name} is not a readable CSV file ({exc})",
            "signs_summary.file",
        )
    if tuple(table.columns) != SIGNS_COLUMNS:
        fail(
            f"{path.name}: expected the columns {', '.join(SIGNS_COLUMNS)}, "
            f"got {', '.join(map(str, table.columns))}",
            "signs_summary.file",
        )
    rows = []
    for record in table.to_dict("records"):
        row: dict[str, Any] = dict(record)
        for column in ("baseline", "variant", "change_pct"):
            row[column] = float(record[column]) if record[column] else None
        rows.append(row)
    paths = {
        str(name): spec.get("path")
        for name, spec in (factorial.get("factors") or {}).items()
        if isinstance(spec, dict)
    }
    return {
        "file": data["file"],
        "study": data["study"],
        "rows": rows,
        "paper": parse_published(
            factorial.get("paper") or {}, fail, "factorial.paper"
        ),
        "defaults": default_levels(paths),
    }


def default_levels(paths: dict[str, str]) -> dict[str, Any]:
    """Each factor's level at the scenario's defaults ({factor: value} from
    {factor: dotted path}; a path with no default is left out)."""
    from sprayer_drake.scenario.config import Scenario

    out = {}
    for name, path in paths.items():
        node: Any = Scenario()
        try:
            for part in str(path).split("."):
                node = getattr(node, part)
        except AttributeError:
            continue
        out[name] = node
    return out
