"""Property-based tests of every parser (Hypothesis, a fixed seed and a
bounded number of examples): any input either loads into a valid object or
fails with the project's one-line InputError, never anything else."""

import dataclasses

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from sprayer_drake.calibration.spec import calibration_from_dict
from sprayer_drake.core.errors import InputError
from sprayer_drake.scenario.config import Scenario
from sprayer_drake.scenario.load import scenario_from_dict
from sprayer_drake.study.spec import STUDY_KEYS, study_from_dict
from sprayer_drake.terrain.readers import read_heightmap_csv
from sprayer_drake.terrain.specs import load_terrain

BOUNDED = settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    phases=[Phase.explicit, Phase.generate],
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.function_scoped_fixture,
    ],
)
"""A fixed seed (derandomize), a bounded number of examples and no
shrinking: the same inputs every run, in bounded time (a failure reports
its example as generated)."""
SCENARIO_FIELDS = [f.name for f in dataclasses.fields(Scenario)]
NESTED = {
    "plant": ["time_step", "contact_model", "penetration_allowance"],
    "air_spring": ["effective_area_m2", "damping_rebound_N_s_m"],
    "sensors": ["noise_seed", "positions_y_m", "latency_s"],
    "aggressive_terrain": ["first_terrace", "long_wave", "fade_in_m"],
    "trajopt": ["solver", "limits", "knot_period_s"],
}

leaves = (
    st.none()
    | st.booleans()
    | st.integers(-(10**6), 10**6)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=8)
    | st.sampled_from(
        [
            "flat",
            "single_ramp",
            "aggressive",
            "1e6",
            "baseline",
            "optimized",
            "iso8608:C",
        ]
    )
)
values = st.recursive(
    leaves,
    lambda children: (
        st.lists(children, max_size=3)
        | st.dictionaries(
            st.text(max_size=6) | st.sampled_from(sum(NESTED.values(), [])),
            children,
            max_size=3,
        )
    ),
    max_leaves=8,
)


def scenario_like():
    keys = st.sampled_from(SCENARIO_FIELDS) | st.text(max_size=8)
    return st.dictionaries(keys, values, max_size=5)


def one_line(exc: InputError) -> bool:
    return "\n" not in str(exc) and len(str(exc)) < 600


def parse_or_input_error(parse, data):
    try:
        return parse(data)
    except InputError as exc:
        assert one_line(exc), str(exc)
        return None


@BOUNDED
@given(scenario_like())
def test_scenario_parser(data):
    scenario = parse_or_input_error(scenario_from_dict, data)
    assert scenario is None or isinstance(scenario, Scenario)


@BOUNDED
@given(
    st.dictionaries(
        st.sampled_from(list(STUDY_KEYS)) | st.text(max_size=6),
        values
        | st.lists(
            st.dictionaries(
                st.sampled_from(["id", "scenario", "description"]),
                values | scenario_like(),
                max_size=3,
            ),
            max_size=3,
        ),
        max_size=5,
    )
)
def test_study_parser(data):
    parse_or_input_error(study_from_dict, data)


SWEEP_KEYS = ["design", "parameters", "samples", "seed", "id", "scenario"]


@BOUNDED
@given(
    st.dictionaries(
        st.sampled_from(SWEEP_KEYS),
        values
        | st.sampled_from(["grid", "list", "sobol", "lhs"])
        | st.dictionaries(
            st.sampled_from(["speed_m_s", "duration_s", "terrain", "nope"]),
            values,
            max_size=2,
        ),
        max_size=4,
    )
)
def test_sweep_parser(sweep):
    parse_or_input_error(
        study_from_dict,
        {"name": "s", "sweep": sweep, "defaults": {"duration_s": 0.4}},
    )


CALIBRATION_KEYS = [
    "name",
    "scenario",
    "parameters",
    "targets",
    "regularisation",
    "optimizer",
    "sensitivity",
]


@BOUNDED
@given(
    st.dictionaries(
        st.sampled_from(CALIBRATION_KEYS),
        values
        | st.dictionaries(
            st.sampled_from(
                [
                    "speed_m_s",
                    "metrics",
                    "min",
                    "max",
                    "max_tire_load_N",
                    "value",
                    "tolerance",
                ]
            ),
            values,
            max_size=3,
        ),
        max_size=6,
    )
)
def test_calibration_parser(data):
    parse_or_input_error(calibration_from_dict, data)


TERRAIN_KEYS = [
    "kind",
    "class",
    "seed",
    "length_m",
    "width_m",
    "file",
    "dx_m",
    "dy_m",
    "first_terrace",
    "long_wave",
    "fade_in_m",
]


@BOUNDED
@given(
    st.dictionaries(
        st.sampled_from(TERRAIN_KEYS),
        values
        | st.sampled_from(
            ["flat", "iso8608", "aggressive", "heightmap", "C", "x.csv"]
        ),
        max_size=4,
    )
)
def test_terrain_file_parser(tmp_path_factory, data):
    import yaml

    path = tmp_path_factory.mktemp("t") / "t.yaml"
    path.write_text(yaml.safe_dump(data))
    parse_or_input_error(lambda p: load_terrain(str(p)), path)


@BOUNDED
@given(
    st.binary(max_size=300)
    | st.text(max_size=300).map(str.encode)
    | st.lists(
        st.lists(
            st.floats(-5, 5) | st.just(float("nan")), min_size=1, max_size=4
        ),
        max_size=4,
    ).map(
        lambda rows: (
            "# x0_m: 0\n# y0_m: 0\n# dx_m: 1\n# dy_m: 1\n"
            + "\n".join(",".join(map(str, r)) for r in rows)
        ).encode()
    )
)
def test_heightmap_parser(tmp_path_factory, content):
    path = tmp_path_factory.mktemp("h") / "h.csv"
    path.write_bytes(content)
    parse_or_input_error(read_heightmap_csv, path)


@pytest.mark.parametrize("spec", ["iso8608:C", "aggressive", "single_ramp"])
def test_terrain_specs_still_load(spec):
    """(The property tests above must not pass by refusing everything.)"""
    assert load_terrain(spec).extent.x_max > 100


def numeric_fields(schema=Scenario, default=None, prefix=""):
    """Every number the scenario schema declares, as (dotted path, type):
    walked from the dataclasses, a model-chosen block (``tire``) through
    its default model, so a field added tomorrow is covered."""
    import typing

    from sprayer_drake.core.schema import is_model_choice

    default = schema() if default is None else default
    hints = typing.get_type_hints(schema)
    for f in dataclasses.fields(schema):
        tp, value = hints.get(f.name, f.type), getattr(default, f.name)
        if is_model_choice(tp):
            tp = type(value)
        if dataclasses.is_dataclass(value):
            yield from numeric_fields(type(value), value, f"{prefix}{f.name}.")
        elif tp in (float, int):
            yield f"{prefix}{f.name}", tp


NUMERIC_FIELDS = sorted(numeric_fields())


def nested(path: str, value) -> dict:
    data: dict = {}
    node = data
    *parents, leaf = path.split(".")
    for name in parents:
        node = node.setdefault(name, {})
    node[leaf] = value
    return data


def _reads_as_number(text: str) -> bool:
    """A string Python reads as a number: accepted on purpose, since
    PyYAML reads ``1e6`` (no dot) as the string '1e6'."""
    try:
        float(text)
    except ValueError:
        return False
    return True


def test_the_schema_walk_finds_the_numbers():
    paths = dict(NUMERIC_FIELDS)
    assert len(paths) > 100
    assert paths["duration_s"] is float and paths["sensors.noise_seed"] is int
    assert "tire.resolution_hint_m" in paths  # through the default model


@BOUNDED
@given(
    st.sampled_from([p for p, _ in NUMERIC_FIELDS]),
    st.booleans()
    | st.text(max_size=8).filter(lambda s: not _reads_as_number(s))
    | st.lists(st.integers(), max_size=2)
    | st.dictionaries(st.text(max_size=3), st.integers(), max_size=1),
)
def test_every_numeric_field_refuses_a_non_number(path, bad):
    """A YAML boolean, a word, a list or a mapping where the schema
    declares a number: one line naming that field, for every number of
    the schema (issue 33: the duration once took True as 1). A string
    that reads as a number is not among them (``1e6``, see
    :func:`_reads_as_number`)."""
    with pytest.raises(InputError) as info:
        scenario_from_dict(nested(path, bad), "s.yaml")
    message = str(info.value)
    assert one_line(info.value) and message.startswith("s.yaml: ")
    assert path.split(".")[-1] in message, message


@pytest.mark.parametrize("bad", [True, False, "abc"])
def test_every_numeric_field_refuses_booleans_and_words(bad):
    """The same, exhaustively: every numeric field, each of three values."""
    accepted = []
    for path, _ in NUMERIC_FIELDS:
        try:
            scenario_from_dict(nested(path, bad), "s.yaml")
            accepted.append(path)
        except InputError as exc:
            assert path.split(".")[-1] in str(exc), str(exc)
    assert accepted == []
