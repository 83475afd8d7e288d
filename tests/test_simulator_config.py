"""The scenario's ``simulator`` block (Drake's SimulatorConfig): checked
on load, applied to the run, and CENIC on the continuous plant with the
builder's v_d workaround."""

import pytest

from sprayer_drake.core.errors import InputError
from sprayer_drake.scenario import load_scenario
from sprayer_drake.sim.diagram import build_diagram, desired_velocity_sign
from sprayer_drake.sim.simulate import run_diagram

CENIC = {
    "plant.time_step": 0.0,
    "simulator.integration_scheme": "cenic",
    "log_period_s": 1 / 512,
}


@pytest.mark.parametrize(
    "overrides, field",
    [
        ({"simulator.accuracy": 0.0}, "simulator.accuracy"),
        ({"simulator.max_step_size": -1.0}, "simulator.max_step_size"),
        (
            {"simulator.integration_scheme": "rk9"},
            "simulator.integration_scheme",
        ),
        ({"simulator.start_time": 1.0}, "simulator.start_time"),
        (
            {"simulator.target_realtime_rate": -1.0},
            "simulator.target_realtime_rate",
        ),
        ({"plant.time_step": 0.0}, "plant.time_step"),
        ({**CENIC, "log_period_s": 0.002}, "log_period_s"),
        ({**CENIC, "suspension": "active"}, "plant.time_step"),
    ],
)
def test_a_bad_simulator_setting_names_its_field(overrides, field):
    with pytest.raises(InputError) as err:
        load_scenario(None, overrides)
    assert err.value.field == field
    assert "\n" not in str(err.value)


def test_the_default_is_drakes_and_the_discrete_plant():
    s = load_scenario(None)
    assert s.simulator.integration_scheme == "runge_kutta3"
    assert s.plant.time_step > 0
    assert desired_velocity_sign(s) == 1.0


def test_cenic_runs_the_continuous_plant_with_v_d_negated():
    s = load_scenario(
        None,
        {
            **CENIC,
            "terrain": "flat",
            "duration_s": 0.25,
            "boom_ground_contact": False,
        },
    )
    assert desired_velocity_sign(s) == -1.0
    sd = build_diagram(s)
    assert sd.plant.time_step() == 0.0
    assert (
        sd.diagram.GetSubsystemByName(
            "boom_height_controller"
        ).desired_velocity_sign
        == -1.0
    )
    log = run_diagram(sd)
    assert log["time_s"].iloc[-1] == pytest.approx(0.25)
    for c in ("FL", "FR", "RL", "RR"):
        assert 1600.0 < log[f"corner_height_{c}_mm"].iloc[-1] < 1630.0
