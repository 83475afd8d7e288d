"""Which runs of a study are compared: baseline -> variant pairs (given, or
inferred from the scenarios) and the trajectory-optimisation cross-checks."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from sprayer_drake.core.errors import brief, require_mapping, type_name
from sprayer_drake.scenario.config import Scenario
from sprayer_drake.scenario.load import resolved_scenario
from sprayer_drake.suspension.variants import variant_class, variants_where

DEFAULT_SUSPENSION = Scenario.suspension
"""The suspension a resolved scenario that names none has."""

COMPARISON_KEYS = ("baseline", "variant")
CROSSCHECK_KEYS = ("prismatic", "replay", "baseline", "limited")
"""A trajectory-optimisation cross-check: the paper's prismatic method
(an ``optimized`` run), the replay of the optimised forces (a
``trajopt_replay`` run), optionally the baseline on the same terrain and
replays of plans under limits (``trajopt.limits``)."""
RETAINED_KEYS = ("baseline", "ideal", "runs")
"""An active-suspension evaluation: the passive baseline, the ideal (e.g.
a ``trajopt_replay`` run) and the runs measured by the share of the
ideal's improvement they retain, all on one terrain."""
PASSIVE = "is_passive_reference"
PRISMATIC = "holds_corner_height"
REPLAY = "needs_plan"
"""The suspension variants' traits a study's roles ask for
(:mod:`sprayer_drake.suspension.variants.base`): the passive machine the
others are compared with, the paper's prismatic ideal, a plan's replay."""


def _names(trait: str) -> str:
    """The variants with ``trait``, for a message."""
    return " or ".join(variants_where(trait))


def _is(run, trait: str) -> bool:
    """Whether a study run's suspension variant has ``trait``."""
    return bool(getattr(variant_class(run.scenario.suspension), trait))


def is_passive(scenario: dict) -> bool:
    """Whether a resolved scenario (``run.json``'s) is of the passive
    machine (a baseline the other runs are compared with)."""
    return variant_class(
        scenario.get("suspension", DEFAULT_SUSPENSION)
    ).is_passive_reference


@dataclass(frozen=True)
class Comparison:
    """A baseline run and a variant of it (e.g. the optimized suspension)."""

    baseline: str
    variant: str


@dataclass(frozen=True)
class CrossCheck:
    """Runs compared by the trajectory-optimisation cross-check."""

    prismatic: str
    replay: str
    baseline: str | None = None
    limited: tuple[str, ...] = ()


@dataclass(frozen=True)
class Retained:
    """Runs measured against an ideal: per metric,
    (baseline - run) / (baseline - ideal)."""

    baseline: str
    ideal: str
    runs: tuple[str, ...]


def parse_retained(data: Any, runs: list, fail) -> list[Retained]:
    """Validate the ``retained`` list (see :data:`RETAINED_KEYS`)."""
    by_id = {r.id: r for r in runs}
    out = []
    for where, item in _mapping_items(
        data,
        "retained",
        RETAINED_KEYS,
        "{baseline: ID, ideal: ID, runs: [ID, ...]}",
        fail,
    ):
        members = item.get("runs")
        if not isinstance(members, list) or not members:
            fail("expected a non-empty list of run ids", f"{where}.runs")
        refs = [
            ("baseline", item.get("baseline")),
            ("ideal", item.get("ideal")),
        ]
        refs += [(f"runs[{j}]", v) for j, v in enumerate(members)]
        for key, value in refs:
            if value is None:
                fail("missing", f"{where}.{key}")
            if value not in by_id:
                fail(f"{brief(value)} is not a run id", f"{where}.{key}")
        if not _is(by_id[item["baseline"]], PASSIVE):
            fail(
                f"{item['baseline']!r} must be a suspension: "
                f"{_names(PASSIVE)} run (the passive machine)",
                f"{where}.baseline",
            )
        # one terrain (its mesh options, e.g. a finer grid, aside)
        _one_terrain(
            [by_id[v].scenario.terrain.partition(":")[0] for _, v in refs],
            where,
            fail,
        )
        out.append(Retained(item["baseline"], item["ideal"], tuple(members)))
    return out


def _mapping_items(data: Any, name: str, keys: tuple, shape: str, fail):
    """(where, item) of a study's list of mappings ``name`` (none if
    absent), each checked to be a mapping of ``keys``."""
    if data is None:
        return []
    if not isinstance(data, list):
        fail(f"expected a list of {shape}, got {type_name(data)}", name)
    for i, item in enumerate(data):
        require_mapping(item, keys, fail, f"{name}[{i}]", "a mapping")
    return [(f"{name}[{i}]", item) for i, item in enumerate(data)]


def _one_terrain(terrains: list[str], where: str, fail) -> None:
    if len(set(terrains)) > 1:
        fail(
            f"the runs are on different terrains "
            f"({', '.join(sorted(set(terrains)))})",
            where,
        )


def parse_comparisons(
    data: Any, runs: list, fail
) -> tuple[list[Comparison], bool]:
    """Validate a study's ``comparisons`` list (None: pair the runs
    automatically, :func:`infer_comparisons`); return (the comparisons,
    whether they were inferred)."""
    ids = [r.id for r in runs]
    comparisons: list[Comparison] = []
    inferred = data is None
    if data is not None:
        if not isinstance(data, list):
            fail(
                f"expected a list of {{baseline: ID, variant: ID}}, got "
                f"{type_name(data)}",
                "comparisons",
            )
        for i, item in enumerate(data):
            where = f"comparisons[{i}]"
            require_mapping(
                item,
                COMPARISON_KEYS,
                fail,
                where,
                "a mapping {baseline: ID, variant: ID}",
            )
            for key in COMPARISON_KEYS:
                value = item.get(key)
                if value is None:
                    fail("missing", f"{where}.{key}")
                if value not in ids:
                    fail(
                        f"{brief(value)} is not a run id (runs: "
                        f"{', '.join(ids)})",
                        f"{where}.{key}",
                    )
            if item["baseline"] == item["variant"]:
                fail("baseline and variant are the same run", where)
            comparisons.append(Comparison(item["baseline"], item["variant"]))
    else:
        # sweep points are not paired (name them in comparisons to pair
        # them): each would get a Table 3 and a set of figures
        comparisons = infer_comparisons(
            [
                (r.id, resolved_scenario(r.scenario))
                for r in runs
                if r.sweep_values is None and r.ensemble_member is None
            ]
        )
    return comparisons, inferred


def parse_crosscheck(data: Any, runs: list, fail) -> list[CrossCheck]:
    """Validate the ``crosscheck`` list (see :data:`CROSSCHECK_KEYS`)."""
    by_id = {r.id: r for r in runs}
    need = {
        "prismatic": PRISMATIC,
        "replay": REPLAY,
        "baseline": PASSIVE,
        "limited": REPLAY,
    }
    out = []
    for where, item in _mapping_items(
        data,
        "crosscheck",
        CROSSCHECK_KEYS,
        "{prismatic: ID, replay: ID, ...}",
        fail,
    ):
        for key in ("prismatic", "replay"):
            if item.get(key) is None:
                fail("missing", f"{where}.{key}")
        limited = item.get("limited") or []
        if not isinstance(limited, list):
            fail(
                f"expected a list of run ids, got {type_name(limited)}",
                f"{where}.limited",
            )
        refs = [
            (key, item.get(key)) for key in ("prismatic", "replay", "baseline")
        ]
        refs += [(f"limited[{j}]", v) for j, v in enumerate(limited)]
        for key, value in refs:
            if value is None:
                continue
            if value not in by_id:
                fail(f"{brief(value)} is not a run id", f"{where}.{key}")
            trait = need[key.split("[")[0]]
            if not _is(by_id[value], trait):
                fail(
                    f"{brief(value)} must be a suspension: {_names(trait)} "
                    f"run, it is {by_id[value].scenario.suspension}",
                    f"{where}.{key}",
                )
        _one_terrain(
            [by_id[v].scenario.terrain for _, v in refs if v], where, fail
        )
        out.append(
            CrossCheck(
                item["prismatic"],
                item["replay"],
                item.get("baseline"),
                tuple(limited),
            )
        )
    return out


def infer_comparisons(runs: Sequence[tuple[str, dict]]) -> list[Comparison]:
    """Pair each non-baseline run with a baseline run.

    ``runs`` is ``(id, resolved scenario dict)`` in study order. A variant's
    partner is the baseline run whose scenario equals the variant's apart
    from ``suspension``; failing that, the only baseline run with the same
    ``terrain`` (and ``speed_m_s`` where the scenario has one). Unpaired
    runs stay unpaired.
    """

    def strip(s: dict) -> dict:
        return {k: v for k, v in s.items() if k != "suspension"}

    baselines = [(i, s) for i, s in runs if is_passive(s)]
    out = []
    for run_id, s in runs:
        if is_passive(s):
            continue
        same = [b for b, bs in baselines if strip(bs) == strip(s)]
        if len(same) != 1:
            same = [
                b
                for b, bs in baselines
                if bs.get("terrain") == s.get("terrain")
                and bs.get("speed_m_s") == s.get("speed_m_s")
            ]
        if len(same) == 1:
            out.append(Comparison(same[0], run_id))
    return out
