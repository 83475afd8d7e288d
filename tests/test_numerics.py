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


DAMPED = {"optimization.cylinder_damper": True}
"""Issue 31's damped cylinder, whose convergence was measured on the ramp
and the identified field."""


def test_damped_ramp_is_covered_at_1_ms_and_names_what_moves_at_2():
    (note,) = caveats(suspension="optimized", terrain="single_ramp", **DAMPED)
    assert "comfort RMS is 2.7 % low" in note
    assert "plant.time_step: 0.001" in note
    for step in (0.001, 0.0005):
        assert (
            caveats(
                suspension="optimized",
                terrain="single_ramp",
                **{"plant.time_step": step},
                **DAMPED,
            )
            == []
        ), step


def test_undamped_ramp_is_covered_at_half_a_ms_only():
    """The default cylinder carries nothing: its wheel and ballast ring on
    the tire alone, and the peak load is 2.2 % low at 1 ms."""
    for step in (0.002, 0.001):
        (note,) = caveats(
            suspension="optimized",
            terrain="single_ramp",
            **{"plant.time_step": step},
        )
        assert "max tire load is 2.2 % low at 1 ms" in note
        assert "plant.time_step: 0.0005" in note
    assert (
        caveats(
            suspension="optimized",
            terrain="single_ramp",
            **{"plant.time_step": 0.0005},
        )
        == []
    )


def test_identified_field_is_covered_for_the_damped_leg_alone():
    """As the paper study runs it: the booms through the ground."""
    off = {"terrain": "aggressive_identified", "boom_ground_contact": False}
    assert caveats(suspension="optimized", **off, **DAMPED) == []
    # the default, undamped, was not measured there; nor a coarser step,
    # nor the booms striking the field
    for overrides in (
        off,
        {**off, **DAMPED, "plant.time_step": 0.004, "log_period_s": 0.004},
        {**off, **DAMPED, "boom_ground_contact": True},
    ):
        (note,) = caveats(suspension="optimized", **overrides)
        assert "were not checked for convergence" in note
    (note,) = caveats(suspension="optimized", **off)
    assert "cylinder damper off" in note
    # on the ramp the optimized booms never come near the ground
    assert (
        caveats(
            suspension="optimized",
            terrain="single_ramp",
            boom_ground_contact=True,
            **{"plant.time_step": 0.001},
            **DAMPED,
        )
        == []
    )


def test_other_legs_are_not_checked():
    for leg in (
        {"optimization.leg_radius_m": 0.2},
        {"optimization.leg_stiffness_factor": 3.0},
    ):
        (note,) = caveats(
            suspension="optimized",
            terrain="aggressive_identified",
            boom_ground_contact=False,
            **leg,
            **DAMPED,
        )
        assert "were not checked for convergence" in note


def test_optimized_designed_field_was_not_checked_with_the_new_leg():
    """The designed field's convergence study measured the 0.3.0 leg
    (docs/optimization.md): with today's it is unchecked, and says so, on
    every grid."""
    for terrain in ("aggressive", "aggressive:dx=0.1:dy=0.2"):
        (note,) = caveats(suspension="optimized", terrain=terrain)
        assert "were not checked for convergence" in note
        assert "0.4655 m leg at 1x" in note


def test_unmeasured_terrain_is_named():
    (note,) = caveats(suspension="optimized", terrain="iso8608:C")
    assert "'iso8608:C' at a 2 ms step" in note


def test_the_paper_study_says_where_its_numbers_are_not_checked():
    """The demo's baselines carry no numerics note; its optimized runs,
    on the default undamped cylinder, say what was not measured: the ramp
    at 1 ms (its peak load 2.2 % low), the identified field (unchecked)."""
    paper = load_study("paper_2023")
    for run in paper.runs:
        step = 0.001 if run.id == "optimized_single_ramp" else 0.002
        assert run.scenario.plant.time_step == step, run.id
        assert ":" not in run.scenario.terrain, run.id
    assert [r.id for r in paper.runs if numerics_caveats(r.scenario)] == [
        "optimized_single_ramp",
        "optimized_aggressive_identified",
    ]
    # the extended study's optimized runs, likewise, and the designed
    # field's
    extended = load_study("paper_2023_extended")
    assert [r.id for r in extended.runs if numerics_caveats(r.scenario)] == [
        r.id for r in extended.runs if r.scenario.suspension == "optimized"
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
