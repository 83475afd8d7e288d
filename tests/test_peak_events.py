"""The attribution of a run's peak tire load to its event, on synthetic
logs whose event is known by construction."""

import numpy as np
import pandas as pd
import pytest

from sprayer_drake.analysis.peak_events import EVENTS, attribute_peak
from sprayer_drake.core.naming import CORNERS

STATIC = np.array([39e3, 39e3, 37e3, 37e3])


def window(changes: dict, stop: dict | None = None, t_peak=12.0):
    """A 20 s window at 100 Hz, each tire at its static load but for a
    Gaussian load change of amplitude ``changes[c]`` [N] centred on
    ``t_peak``, and a hard-stop force pulse ``stop[c]`` [N] there."""
    t = np.arange(5.0, 25.0, 0.01)
    pulse = np.exp(-0.5 * ((t - t_peak) / 0.1) ** 2)
    cols = {"time_s": t}
    for i, c in enumerate(CORNERS):
        cols[f"tire_fz_{c}_N"] = STATIC[i] + changes.get(c, 0.0) * pulse
        cols[f"hard_stop_force_{c}_N"] = (stop or {}).get(c, 0.0) * pulse
    return pd.DataFrame(cols)


def test_a_roll_transfer_loads_one_side_and_unloads_the_other():
    peak = attribute_peak(
        window({"FR": 30e3, "FL": -28e3}), STATIC, struts_are_cylinders=False
    )
    assert (peak.tire, peak.event) == ("FR", "roll transfer")
    assert peak.time_s == pytest.approx(12.0)
    assert peak.load_N == pytest.approx(69e3)
    assert peak.dynamic_load_N == pytest.approx(30e3)
    assert peak.roll_N == pytest.approx(29e3)


def test_a_heave_on_free_floating_struts_is_a_ballast_bounce():
    w = window({"RL": 25e3, "RR": 20e3})
    assert attribute_peak(w, STATIC, struts_are_cylinders=True).event == (
        "ballast bounce"
    )
    assert attribute_peak(w, STATIC, struts_are_cylinders=False).event == (
        "heave"
    )


def test_a_stop_contact_at_the_peak_is_a_stop_impact_whatever_else():
    w = window({"FR": 30e3, "FL": -28e3}, stop={"FR": -5e3})
    peak = attribute_peak(w, STATIC, struts_are_cylinders=False)
    assert peak.event == "stop impact"
    assert peak.stop_force_N == pytest.approx(5e3)
    # a stop on the other corner does not count
    w = window({"FR": 30e3, "FL": -28e3}, stop={"RL": -5e3})
    assert attribute_peak(w, STATIC, struts_are_cylinders=False).event == (
        "roll transfer"
    )


def test_the_optimization_tires_have_no_stops_nor_ballast():
    t = np.arange(5.0, 25.0, 0.01)
    w = pd.DataFrame(
        {"time_s": t}
        | {
            f"opt_tire_fz_{c}_N": 32e3
            + {"RR": 20e3, "RL": 8e3}.get(c, 0.0)
            * np.exp(-0.5 * ((t - 9.0) / 0.1) ** 2)
            for c in CORNERS
        }
    )
    peak = attribute_peak(
        w, np.full(4, 32e3), struts_are_cylinders=True, prefix="opt_tire_fz"
    )
    assert (peak.tire, peak.event) == ("RR", "heave")
    assert peak.event in EVENTS
