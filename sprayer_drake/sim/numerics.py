"""What the measured convergence studies say about a scenario's numbers.

The optimized configuration stands on four stiff legs (1e8 N/m joints on
5e9 Pa optimization tires). At the 2 ms default step that subsystem rattles
above 20 Hz, and its comfort RMS (the paper's eq. 1) and its max tire load
are not converged. Measured against a 0.5 ms reference at the reference
mesh resolution (docs/performance.md, "Is the reference converged?";
docs/optimization.md, "Numerics"):

- single ramp: comfort RMS +85 % at 2 ms and +14 % at 1 ms, max tire load
  -6 % / -2 %; within 2 % at 0.5 ms;
- aggressive field: for the comfort RMS the default adaptive grid is not
  enough at any step (+11 % at 2 ms, +10.5 % at 0.5 ms; the max tire load
  is within 2 % at 2 ms, -1.65 %); the uniform 0.1 x 0.2 m grid at 2 ms
  is within 2 % (comfort +1.6 %).

:func:`numerics_caveats` turns those measurements into notes for a
scenario, so a run at settings that were measured to be unconverged, or
were never checked, says so beside its metrics. The baseline configuration
is within 2 % at the defaults on both terrains and gets no note.
"""

from sprayer_drake.scenario.config import Scenario
from sprayer_drake.terrain.aggressive import DESIGNED, parse_aggressive_spec

CONVERGED_STEP_RAMP_S = 0.0005
"""Largest step measured to converge the optimized single-ramp run [s]."""
CONVERGED_AGGRESSIVE_GRID_M = (0.1, 0.2)
"""Uniform aggressive grid (dx, dy) measured to converge the optimized
aggressive run at the 2 ms step [m]."""
CONVERGED_STEP_AGGRESSIVE_S = 0.002
"""Largest step measured on that grid [s]."""
WHERE = "docs/optimization.md, 'Numerics'"


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:g} ms"


def numerics_caveats(scenario: Scenario) -> list[str]:
    """One sentence per caveat on the metrics of ``scenario``; [] when the
    measured convergence studies cover its settings."""
    if scenario.suspension != "optimized":
        return []
    step = scenario.plant.time_step
    terrain = scenario.terrain
    if scenario.aggressive_terrain != DESIGNED and (
            terrain.partition(":")[0] == "aggressive"):
        terrain = "aggressive (with its own aggressive_terrain)"
    which = "the optimized configuration's"
    if terrain == "single_ramp":
        if step <= CONVERGED_STEP_RAMP_S * (1 + 1e-9):
            return []
        return [f"{which} comfort RMS and max tire load are not converged "
                f"at a {_ms(step)} step on the single ramp (comfort RMS "
                f"+85 %, max tire load -6 % at 2 ms against a 0.5 ms "
                f"reference); use plant.time_step: {CONVERGED_STEP_RAMP_S:g} "
                f"for them ({WHERE})"]
    if terrain == "aggressive":
        return [f"{which} comfort RMS is not converged on the adaptive "
                f"aggressive grid (+11 % at 2 ms, +10.5 % at 0.5 ms; its max "
                f"tire load is within 2 %); use terrain: "
                f"aggressive:dx={CONVERGED_AGGRESSIVE_GRID_M[0]:g}:"
                f"dy={CONVERGED_AGGRESSIVE_GRID_M[1]:g} for it ({WHERE})"]
    if terrain.startswith("aggressive:"):
        grid = parse_aggressive_spec(terrain)
        if (all(abs(a - b) < 1e-9 for a, b in
                zip(grid, CONVERGED_AGGRESSIVE_GRID_M))
                and step <= CONVERGED_STEP_AGGRESSIVE_S * (1 + 1e-9)):
            return []
    return [f"{which} comfort RMS and max tire load were not checked for "
            f"convergence on terrain '{terrain}' at a {_ms(step)} step (at "
            f"the 2 ms default they are not converged on the single ramp, "
            f"nor the comfort RMS on the adaptive aggressive grid); compare "
            f"them with a run at plant.time_step: {CONVERGED_STEP_RAMP_S:g} "
            f"({WHERE})"]
