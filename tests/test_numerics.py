"""The numerics caveats: which settings the convergence studies cover."""

import pytest

from sprayer_drake.scenario import load_scenario
from sprayer_drake.sim.numerics import numerics_caveats
from sprayer_drake.study.spec import load_study

pytestmark = pytest.mark.slow  # simulations, studies or subprocesses


def caveats(**overrides):
    return numerics_caveats(load_scenario(None, overrides))


@pytest.mark.parametrize(
    "terrain",
    [
        "flat",
        "single_ramp",
        "aggressive",
        "aggressive:dx=0.3:dy=0.4",
        "iso8608:C",
    ],
)
def test_baseline_gets_no_note(terrain):
    """Within 2 % at the defaults on both measured terrains (the baseline
    has no stiff subsystem to rattle)."""
    assert caveats(suspension="baseline", terrain=terrain) == []


def test_optimized_ramp_names_only_its_peak_load():
    (note,) = caveats(suspension="optimized", terrain="single_ramp")
    assert "max tire load on the single ramp is low at a 2 ms step" in note
    assert "comfort" not in note
    assert "plant.time_step: 0.0005" in note
    assert (
        len(
            caveats(
                suspension="optimized",
                terrain="single_ramp",
                **{"plant.time_step": 0.001},
            )
        )
        == 1
    )
    assert (
        caveats(
            suspension="optimized",
            terrain="single_ramp",
            **{"plant.time_step": 0.0005},
        )
        == []
    )


def test_optimized_aggressive_is_covered_at_the_defaults():
    assert caveats(suspension="optimized", terrain="aggressive") == []
    assert (
        caveats(
            suspension="optimized",
            terrain="aggressive",
            **{"plant.time_step": 0.0005},
        )
        == []
    )
    # a coarser step or a uniform grid was never measured to convergence
    for overrides in (
        {
            "terrain": "aggressive",
            "plant.time_step": 0.004,
            "log_period_s": 0.004,
        },
        {"terrain": "aggressive:dx=0.1:dy=0.2"},
        {"terrain": "aggressive:dx=0.2:dy=0.2"},
    ):
        (note,) = caveats(suspension="optimized", **overrides)
        assert "were not checked for convergence" in note


def test_unmeasured_terrain_is_named():
    (note,) = caveats(suspension="optimized", terrain="iso8608:C")
    assert "'iso8608:C' at a 2 ms step" in note


def test_the_paper_study_uses_the_defaults():
    paper = load_study("paper_2023")
    for run in paper.runs:
        assert run.scenario.plant.time_step == 0.002, run.id
        assert ":" not in run.scenario.terrain, run.id
    # the ramp's optimized peak load, and the identified field's optimized
    # runs (boom contact off and on): predictions on a field no
    # convergence study has measured, they say so
    assert [r.id for r in paper.runs if numerics_caveats(r.scenario)] == [
        "optimized_single_ramp",
        "optimized_aggressive_identified",
        "optimized_aggressive_identified_contact",
    ]
    crosscheck = load_study("trajopt_crosscheck")
    flagged = {
        r.scenario.suspension
        for r in crosscheck.runs
        if numerics_caveats(r.scenario)
    }
    assert flagged == {"optimized"}  # the ramp's peak load


def test_a_run_carries_its_caveats(ramp_optimized):
    (note,) = ramp_optimized.attrs["numerics_caveats"]
    assert "single ramp" in note
