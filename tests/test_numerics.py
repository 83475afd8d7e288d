"""The numerics caveats: which settings the convergence studies cover."""

import pytest

from sprayer_drake.scenario import load_scenario
from sprayer_drake.sim.numerics import numerics_caveats
from sprayer_drake.study.spec import load_study


def caveats(**overrides):
    return numerics_caveats(load_scenario(None, overrides))


@pytest.mark.parametrize("terrain", [
    "flat", "single_ramp", "aggressive", "aggressive:dx=0.3:dy=0.4",
    "iso8608:C"])
def test_baseline_gets_no_note(terrain):
    """Within 2 % at the defaults on both measured terrains (the baseline
    has no stiff subsystem to rattle)."""
    assert caveats(suspension="baseline", terrain=terrain) == []


def test_optimized_ramp_needs_the_half_millisecond_step():
    (note,) = caveats(suspension="optimized", terrain="single_ramp")
    assert "not converged at a 2 ms step on the single ramp" in note
    assert "plant.time_step: 0.0005" in note
    assert len(caveats(suspension="optimized", terrain="single_ramp",
                       **{"plant.time_step": 0.001})) == 1
    assert caveats(suspension="optimized", terrain="single_ramp",
                   **{"plant.time_step": 0.0005}) == []


def test_optimized_aggressive_needs_the_uniform_grid():
    (note,) = caveats(suspension="optimized", terrain="aggressive",
                      **{"plant.time_step": 0.0005})
    assert "adaptive aggressive grid" in note
    assert "aggressive:dx=0.1:dy=0.2" in note
    assert caveats(suspension="optimized",
                   terrain="aggressive:dx=0.1:dy=0.2") == []
    # a coarser step or another grid was never measured
    for overrides in ({"terrain": "aggressive:dx=0.1:dy=0.2",
                       "plant.time_step": 0.004, "log_period_s": 0.004},
                      {"terrain": "aggressive:dx=0.2:dy=0.2"}):
        (note,) = caveats(suspension="optimized", **overrides)
        assert "were not checked for convergence" in note


def test_unmeasured_terrain_is_named():
    (note,) = caveats(suspension="optimized", terrain="iso8608:C")
    assert "'iso8608:C' at a 2 ms step" in note


def test_the_paper_study_is_covered_and_the_default_studies_are_not():
    paper = load_study("paper_2023")
    # the identified field's optimized runs (boom contact off and on) are
    # predictions on a field no convergence study has measured: they say so
    assert [r.id for r in paper.runs if numerics_caveats(r.scenario)] == [
        "optimized_aggressive_identified",
        "optimized_aggressive_identified_contact"]
    crosscheck = load_study("trajopt_crosscheck")
    flagged = {r.scenario.suspension for r in crosscheck.runs
               if numerics_caveats(r.scenario)}
    assert flagged == {"optimized"}


def test_a_run_carries_its_caveats(ramp_optimized):
    (note,) = ramp_optimized.attrs["numerics_caveats"]
    assert "single ramp" in note
