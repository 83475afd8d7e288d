"""Run-wide switches read from the environment.

``SPRAYER_DRAKE_FAST=1`` asks notebooks and examples for a short horizon
(the notebook tests set it so the whole suite stays within minutes).
"""

import os

FAST_ENV = "SPRAYER_DRAKE_FAST"


def fast() -> bool:
    """True when SPRAYER_DRAKE_FAST is set to anything but '', '0', 'false'."""
    return os.environ.get(FAST_ENV, "").strip().lower() not in (
        "",
        "0",
        "false",
    )


def horizon(full_s: float, fast_s: float) -> float:
    """``fast_s`` in fast mode, else ``full_s`` [s]."""
    return fast_s if fast() else full_s
