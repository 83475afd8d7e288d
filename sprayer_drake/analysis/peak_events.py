"""What made a run's largest tire load: the tire, the instant and the event.

Table 3's "max tire load" is one number, but the events behind it differ
between the configurations (issue 31, docs/optimization.md, "Peak
events"): a baseline corner slamming into its hard stop, the chassis
rolling its weight onto one side, or, with the struts free-floating, a
wheel and its ballast bouncing on the tire with only the tire to damp
them. :func:`attribute_peak` names the event from the log alone, by rules
that can be checked by hand:

1. **stop impact**: the peak tire's strut is on a hard stop (|stop force|
   above :data:`STOP_FORCE_N`) within :data:`STOP_WINDOW_S` of the peak;
2. otherwise the load change on the axle is split into its heave part
   (both tires of the axle loaded together) and its roll part (one loaded,
   the other unloaded): ``heave = (dF + dF_partner) / 2``, ``roll =
   (dF - dF_partner) / 2``, each the change from the tire's static load.
   **roll transfer** if the roll part is the larger;
3. otherwise **ballast bounce** where the struts are free-floating
   cylinders (the wheel and its ballast ride on the tire alone) and
   **heave** where they are not, or for the optimization tires.
"""

from dataclasses import dataclass

import numpy as np
import pandas as pd

from sprayer_drake.core.naming import CORNERS

STOP_FORCE_N = 1000.0
"""A strut whose hard-stop force exceeds this is on its stop [N]."""
STOP_WINDOW_S = 0.25
"""How near the peak a stop contact must be to be its cause [s]: about a
quarter period of the 1-2 Hz body and wheel-and-ballast modes."""
AXLE_PARTNER = {"FL": "FR", "FR": "FL", "RL": "RR", "RR": "RL"}
EVENTS = ("stop impact", "roll transfer", "ballast bounce", "heave")


@dataclass(frozen=True)
class PeakEvent:
    """The largest load on one set of tires in a metrics window."""

    tire: str
    """``FL``, ``FR``, ``RL`` or ``RR``."""
    time_s: float
    """When the peak occurs [s]."""
    load_N: float
    """The peak load [N]."""
    dynamic_load_N: float
    """The peak load above the tire's static load [N]."""
    event: str
    """One of :data:`EVENTS`."""
    heave_N: float
    """Heave part of the axle's load change at the peak [N]."""
    roll_N: float
    """Roll part of the axle's load change at the peak [N]."""
    stop_force_N: float
    """Largest |hard-stop force| on the peak tire's strut within
    :data:`STOP_WINDOW_S` [N] (0 where the stops are off)."""


def attribute_peak(
    window: pd.DataFrame,
    static_N,
    *,
    struts_are_cylinders: bool,
    prefix: str = "tire_fz",
    dynamic: bool = False,
) -> PeakEvent:
    """The peak of the ``{prefix}_{corner}_N`` loads in ``window`` (a
    RunLog's metrics window) and its event. ``static_N`` (4,) are those
    tires' static loads [N] in :data:`~sprayer_drake.core.naming.CORNERS`
    order (a run's ``static_tire_load_N``; for the optimization tires,
    ``prefix="opt_tire_fz"``, its ``static_strut_load_N``: the leg's own
    245 N aside, they carry the struts' loads). ``dynamic``: the peak of
    the load above the static load, not of the load."""
    static = dict(zip(CORNERS, np.asarray(static_N, dtype=float)))
    loads = {c: window[f"{prefix}_{c}_N"].to_numpy() for c in CORNERS}
    ranked = {
        c: loads[c] - static[c] if dynamic else loads[c] for c in CORNERS
    }
    tire = max(CORNERS, key=lambda c: ranked[c].max())
    i = int(np.argmax(ranked[tire]))
    t = window["time_s"].to_numpy()
    partner = AXLE_PARTNER[tire]
    d_peak = loads[tire][i] - static[tire]
    d_partner = loads[partner][i] - static[partner]
    heave, roll = 0.5 * (d_peak + d_partner), 0.5 * (d_peak - d_partner)
    stop_column = f"hard_stop_force_{tire}_N"
    stop = 0.0
    if prefix == "tire_fz" and stop_column in window.columns:
        near = np.abs(t - t[i]) <= STOP_WINDOW_S
        stop = float(np.abs(window[stop_column].to_numpy()[near]).max())
    if stop > STOP_FORCE_N:
        event = "stop impact"
    elif abs(roll) > abs(heave):
        event = "roll transfer"
    elif struts_are_cylinders and prefix == "tire_fz":
        event = "ballast bounce"
    else:
        event = "heave"
    return PeakEvent(
        tire=tire,
        time_s=float(t[i]),
        load_N=float(loads[tire][i]),
        dynamic_load_N=float(d_peak),
        event=event,
        heave_N=float(heave),
        roll_N=float(roll),
        stop_force_N=stop,
    )
