"""What the measured convergence studies say about a scenario's numbers.

Each suspension variant knows the convergence studies of its own
configuration (:meth:`~sprayer_drake.suspension.variants.base.
SuspensionVariant.numerics_caveats`): the baseline is within 2 % of a
0.5 ms reference at the defaults on both terrains and gets no note; the
optimized configuration's notes are in
:mod:`sprayer_drake.suspension.variants.optimized` (docs/optimization.md,
"Numerics"). :func:`numerics_caveats` asks the scenario's variant, so a
run at settings that were measured to be unconverged, or were never
checked, says so beside its metrics.
"""

from sprayer_drake.scenario.config import Scenario
from sprayer_drake.suspension.variants import variant_class


def numerics_caveats(scenario: Scenario) -> list[str]:
    """One sentence per caveat on the metrics of ``scenario``; [] when the
    measured convergence studies cover its settings."""
    return variant_class(scenario.suspension).numerics_caveats(scenario)
