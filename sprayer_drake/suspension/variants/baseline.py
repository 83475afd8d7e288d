"""``suspension: baseline``: the paper's baseline machine, air springs,
dampers and hard stops on every strut (:mod:`..air_spring`)."""

from sprayer_drake.suspension.variants.base import SuspensionVariant, register


@register
class BaselineSuspension(SuspensionVariant):
    """Air springs, dampers and hard stops: the paper's baseline (the
    interface's defaults)."""

    name = "baseline"
    is_passive_reference = True
