"""The suspension configurations, each one module of this package behind
the interface of :mod:`.base`, chosen by the scenario's ``suspension``
name in one registry (:data:`SUSPENSION_VARIANTS`).

- ``baseline`` (:mod:`.baseline`): air springs, dampers and hard stops;
- ``optimized`` (:mod:`.optimized`): the paper's optimization subsystem;
- ``trajopt_replay`` (:mod:`.trajopt_replay`): active cylinders replaying
  a solved trajectory-optimisation plan;
- ``active`` (:mod:`.active`): hydraulic cylinders beside the air springs
  under a controller.

A new variant is a new module here and one import line below (its
``@register`` does the rest; docs/architecture.md, "A new variant").
"""

# isort: off
# registration order: the order users see the names in
from sprayer_drake.suspension.variants import baseline  # noqa: F401
from sprayer_drake.suspension.variants import optimized  # noqa: F401
from sprayer_drake.suspension.variants import trajopt_replay  # noqa: F401
from sprayer_drake.suspension.variants import active  # noqa: F401

# isort: on
from sprayer_drake.suspension.variants.base import (  # noqa: F401
    SUSPENSION_VARIANTS,
    SuspensionVariant,
    variant_class,
    variants_where,
)


def suspension_variant(scenario, plan=None) -> SuspensionVariant:
    """The variant ``scenario.suspension`` names, for one diagram."""
    return variant_class(scenario.suspension)(scenario, plan)
