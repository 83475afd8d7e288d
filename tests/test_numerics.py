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


def test_optimized_ramp_is_covered_at_1_ms_and_names_what_moves_at_2():
    (note,) = caveats(suspension="optimized", terrain="single_ramp")
    assert "comfort RMS is 2.7 % low" in note
    assert "plant.time_step: 0.001" in note
    for step in (0.001, 0.0005):
        assert (
            caveats(
                suspension="optimized",
                terrain="single_ramp",
                **{"plant.time_step": step},
            )
            == []
        ), step


def test_optimized_identified_field_is_covered_at_the_defaults():
    """As the paper study runs it: the booms through the ground."""
    off = {"terrain": "aggressive_identified", "boom_ground_contact": False}
    assert caveats(suspension="optimized", **off) == []
    # a coarser step was never measured, nor the booms striking the field
    for overrides in (
        {**off, "plant.time_step": 0.004, "log_period_s": 0.004},
        {**off, "boom_ground_contact": True},
    ):
        (note,) = caveats(suspension="optimized", **overrides)
        assert "were not checked for convergence" in note
    # on the ramp the optimized booms never come near the ground
    assert (
        caveats(
            suspension="optimized",
            terrain="single_ramp",
            boom_ground_contact=True,
            **{"plant.time_step": 0.001},
        )
        == []
    )


def test_optimized_designed_field_was_not_checked_with_the_new_leg():
    """The designed field's convergence study measured the 0.3.0 leg
    (docs/optimization.md): with today's it is unchecked, and says so, on
    every grid."""
    for terrain in ("aggressive", "aggressive:dx=0.1:dy=0.2"):
        (note,) = caveats(suspension="optimized", terrain=terrain)
        assert "were not checked for convergence" in note
        assert "0.4.0" in note


def test_unmeasured_terrain_is_named():
    (note,) = caveats(suspension="optimized", terrain="iso8608:C")
    assert "'iso8608:C' at a 2 ms step" in note


def test_the_paper_study_runs_where_its_numbers_are_converged():
    """The demo carries no numerics note: every run at the defaults but the
    optimized ramp, at the 1 ms its convergence study asks for."""
    paper = load_study("paper_2023")
    for run in paper.runs:
        step = 0.001 if run.id == "optimized_single_ramp" else 0.002
        assert run.scenario.plant.time_step == step, run.id
        assert ":" not in run.scenario.terrain, run.id
    assert [r.id for r in paper.runs if numerics_caveats(r.scenario)] == []
    # the extended study's designed-field optimized runs were not checked
    # with the 0.4.0 leg, nor the identified field's with boom contact on,
    # and say so
    extended = load_study("paper_2023_extended")
    assert [r.id for r in extended.runs if numerics_caveats(r.scenario)] == [
        "optimized_aggressive",
        "optimized_aggressive_contact",
        "optimized_aggressive_identified_contact",
    ]
    crosscheck = load_study("trajopt_crosscheck")
    flagged = {
        r.scenario.suspension
        for r in crosscheck.runs
        if numerics_caveats(r.scenario)
    }
    assert flagged == {"optimized"}  # the ramp at 2 ms


def test_a_run_carries_its_caveats(ramp_optimized):
    (note,) = ramp_optimized.attrs["numerics_caveats"]  # at 2 ms
    assert "terrain 'single_ramp' are not converged" in note
