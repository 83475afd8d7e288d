"""Units: scenario loading and the one-line errors for bad input."""

from pathlib import Path

import pytest

from sprayer_drake.core.errors import InputError
from sprayer_drake.scenario import Scenario, load_scenario


def write(tmp_path, text, name="s.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_defaults_and_partial_file(tmp_path):
    s = load_scenario(
        write(
            tmp_path,
            "duration_s: 7\nplant: {time_step: 0.001}\nlog_period_s: 0.001\n",
        )
    )
    assert s.duration_s == 7.0
    assert s.plant.time_step == 0.001
    # fields not in the file keep the project's defaults, not Drake's
    assert s.plant.contact_model == "hydroelastic"
    assert s.plant.discrete_contact_approximation == "sap"
    assert s.air_spring == Scenario().air_spring


def test_shipped_scenarios_load():
    files = sorted(
        (Path(__file__).resolve().parents[1] / "scenarios").glob("*.yaml")
    )
    assert files
    for f in files:
        load_scenario(f)


@pytest.mark.parametrize(
    "text, field, words",
    [
        ("duratoin_s: 3\n", "duratoin_s", "unknown field"),
        ("air_spring: {volume: 1}\n", "air_spring.volume", "unknown field"),
        ("plant: {timestep: 0.001}\n", "plant.timestep", "unknown field"),
        (
            "hard_stop: {stiffness_N_m: -1.0e6}\n",
            "hard_stop.stiffness_N_m",
            "must be > 0",
        ),
        (
            "air_spring: {damping_rebound_N_s_m: -5}\n",
            "air_spring.damping_rebound_N_s_m",
            "must be >= 0",
        ),
        ("duration_s: 0\n", "duration_s", "positive"),
        ("duration_s: -2\n", "duration_s", "positive"),
        ("duration_s: abc\n", "duration_s", "expected a number"),
        ("air_spring: 3\n", "air_spring", "expected a mapping"),
        ("model_url: /no/such/model.sdf\n", "model_url", "does not exist"),
        ("terrain: /no/such/terrain.yaml\n", "terrain", "does not exist"),
        ("terrain: moon\n", "terrain", "unknown terrain"),
        ("suspension: hydropneumatic\n", "suspension", "must be one of"),
        (
            "plant: {contact_model: hydroelastic_with_fallback}\n",
            "plant.contact_model",
            "must be one of",
        ),
        ("log_period_s: 0.003\n", "log_period_s", "whole multiple"),
        (
            "air_spring: {polytropic_exponent: 3}\n",
            "air_spring.polytropic_exponent",
            "must lie in",
        ),
    ],
)
def test_bad_input_names_file_and_field(tmp_path, text, field, words):
    path = write(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_scenario(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: {field}: ")
    assert words in message


def test_missing_scenario_file(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        load_scenario(tmp_path / "absent.yaml")


def test_invalid_yaml(tmp_path):
    with pytest.raises(InputError, match="not valid YAML"):
        load_scenario(write(tmp_path, "a: [1, 2\n"))


def test_command_line_override_is_named_as_such():
    with pytest.raises(InputError) as info:
        load_scenario(None, {"duration_s": -1.0})
    assert str(info.value).startswith("command line: duration_s:")


def test_the_control_period_must_fit_the_plant_step_only_when_active():
    from sprayer_drake.scenario.load import scenario_from_dict

    fields = {"plant": {"time_step": 0.004}, "log_period_s": 0.004}
    scenario_from_dict(dict(fields, suspension="baseline"))  # accepted
    with pytest.raises(InputError, match="control_period_s"):
        scenario_from_dict(dict(fields, suspension="active"))
