"""What the measured convergence studies say about a scenario's numbers.

The baseline configuration is within 2 % of a 0.5 ms reference at the
defaults on both terrains and gets no note. Since its optimization tire
deflects as a tire does (2e8 Pa, about 2 mm under its load; the former
5e9 Pa wheel rattled on its 1e8 N/m joint at the 2 ms step), the
optimized configuration is close to that too at the default 2 ms step
and adaptive grid (docs/optimization.md, "Numerics"):

- single ramp: every headline metric within 0.5 % of a 0.5 ms run
  (comfort RMS 0.04 %) but the max tire load, 5.7 % low at 2 ms (77.3
  against 82.0 kN). That peak is the FR wheel and its 3.4 t ballast on
  the free-floating strut, ringing at 2.3 Hz with the regular tire's
  damping alone (zeta 0.040); it is the sixth crest of a ring that
  builds up over the ramp. A first-order implicit step damps that ring
  by about omega * dt / 2 more (0.0147 at 2 ms, 0.0037 at 0.5 ms;
  measured after the ramp: 0.0556 against 0.0437), on every cycle, so
  the peak converges only linearly in the step. It gets a note.
- aggressive field: max tire load -1.5 %, comfort RMS -2.0 %, strokes
  within 0.1 %; the boom SD (-2.0 %) and peak roll (-2.6 %) are just past
  2 %, the rigid chassis rocking on its legs, first order in the step
  too. No note.

:func:`numerics_caveats` turns those measurements into notes for a
scenario, so a run at settings that were measured to be unconverged, or
were never checked, says so beside its metrics.
"""

from sprayer_drake.scenario.config import Scenario
from sprayer_drake.terrain.aggressive import DESIGNED

CHECKED_STEP_S = 0.002
"""Largest step the convergence studies covered [s] (the default)."""
PEAK_LOAD_STEP_RAMP_S = 0.0005
"""Step at which the optimized single ramp's max tire load is the
reference's [s]."""
CHECKED_AGGRESSIVE = "aggressive"
"""The one aggressive grid checked: the adaptive default. No uniform grid
is (the 0.1 x 0.2 m grid at 2 ms is 4.9 % below the adaptive grid's
0.5 ms comfort RMS, and its own 0.5 ms run was not made)."""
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
        terrain.partition(":")[0] == "aggressive"
    ):
        terrain = "aggressive (with its own aggressive_terrain)"
    which = "the optimized configuration's"
    checked = step <= CHECKED_STEP_S * (1 + 1e-9) and (
        terrain in ("single_ramp", CHECKED_AGGRESSIVE)
    )
    if not checked:
        return [
            f"{which} metrics were not checked for convergence on "
            f"terrain '{terrain}' at a {_ms(step)} step (at the 2 ms "
            f"default they are converged on the single ramp, but for "
            f"its max tire load, and on the aggressive field); compare "
            f"them with a run at plant.time_step: 0.0005 ({WHERE})"
        ]
    if terrain == "single_ramp" and step > PEAK_LOAD_STEP_RAMP_S * (1 + 1e-9):
        return [
            f"{which} max tire load on the single ramp is low at a "
            f"{_ms(step)} step (-5.7 % at 2 ms against a 0.5 ms "
            f"reference: the step's numerical damping of the "
            f"free-floating wheel and ballast's 2.3 Hz ring); use "
            f"plant.time_step: {PEAK_LOAD_STEP_RAMP_S:g} for it "
            f"({WHERE})"
        ]
    return []
