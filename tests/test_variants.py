"""Every registered suspension variant honours the interface
(:mod:`sprayer_drake.suspension.variants.base`), every registered tire
template its own (:mod:`sprayer_drake.machine.tires.base`), and nothing
outside the variants package asks a suspension what it is by its
name."""

import ast
from pathlib import Path

import pytest

import sprayer_drake
from sprayer_drake.core.naming import CORNERS
from sprayer_drake.machine.tires import (
    TIRE_TEMPLATES,
    TireConfig,
    TireTemplate,
)
from sprayer_drake.scenario import load_scenario
from sprayer_drake.sim.diagram import build_diagram, free_input_names
from sprayer_drake.sim.runlog import declared_columns
from sprayer_drake.sim.simulate import run_diagram
from sprayer_drake.suspension.variants import (
    SUSPENSION_VARIANTS,
    SuspensionVariant,
    variant_class,
)
from sprayer_drake.trajopt import optimise_cylinder_forces

PACKAGE_DIR = Path(sprayer_drake.__file__).resolve().parent
VARIANTS_DIR = PACKAGE_DIR / "suspension" / "variants"


def _is_name(node: ast.AST, names: set[str], constants: set[str]) -> bool:
    """A string literal naming a variant, a module constant bound to one,
    or a tuple/list/set of either."""
    if isinstance(node, ast.Constant):
        return isinstance(node.value, str) and node.value in names
    if isinstance(node, ast.Name):
        return node.id in constants
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return any(_is_name(e, names, constants) for e in node.elts)
    return False


def name_comparisons(source: str, names: set[str]) -> list[int]:
    """Lines of ``source`` that compare something with a variant's name
    (``==``, ``!=``, ``in``, ``not in``, ``is``; ``match`` cases too)."""
    tree = ast.parse(source)
    constants = {
        t.id
        for node in tree.body
        if isinstance(node, ast.Assign)
        and isinstance(node.value, ast.Constant)
        and node.value.value in names
        for t in node.targets
        if isinstance(t, ast.Name)
    }
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Compare):
            if any(
                _is_name(o, names, constants)
                for o in [node.left, *node.comparators]
            ):
                lines.append(node.lineno)
        elif isinstance(node, ast.MatchValue) and _is_name(
            node.value, names, constants
        ):
            lines.append(node.lineno)
    return lines


def test_no_module_outside_the_variants_compares_a_suspension_name():
    names = set(SUSPENSION_VARIANTS)
    found = []
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        if VARIANTS_DIR in path.parents:
            continue
        for line in name_comparisons(path.read_text(), names):
            found.append(f"{path.relative_to(PACKAGE_DIR)}:{line}")
    assert found == [], (
        "ask the suspension variant (sprayer_drake.suspension.variants), "
        "not its name:\n" + "\n".join(found)
    )


@pytest.mark.parametrize(
    "source",
    [
        'if scenario.suspension == "active":\n    pass\n',
        'x = s.get("suspension") != "baseline"\n',
        'y = name in ("optimized", "trajopt_replay")\n',
        'KIND = "optimized"\nz = run.suspension == KIND\n',
        'match s.suspension:\n    case "active":\n        pass\n',
    ],
)
def test_the_name_check_finds_a_planted_comparison(source):
    assert name_comparisons(source, set(SUSPENSION_VARIANTS)) != []


def test_the_name_check_leaves_other_strings_alone():
    source = (
        'a = c["baseline"] == c["variant"]\n'
        'b = controller in ("lqr", "preview_lqr")\n'
    )
    assert name_comparisons(source, set(SUSPENSION_VARIANTS)) == []


def test_an_unknown_name_is_one_clear_error():
    with pytest.raises(sprayer_drake.InputError) as err:
        load_scenario(None, {"suspension": "hovercraft"})
    message = str(err.value)
    assert "suspension" in message and "hovercraft" in message
    for name in SUSPENSION_VARIANTS:
        assert name in message


def _built(name: str):
    scenario = load_scenario(
        None,
        {
            "suspension": name,
            "terrain": "flat",
            "duration_s": 0.5,
            "boom_ground_contact": False,
        },
    )
    plan = None
    if variant_class(name).needs_plan:
        plan = optimise_cylinder_forces(scenario)
    return build_diagram(scenario, plan=plan)


@pytest.fixture(scope="module", params=list(SUSPENSION_VARIANTS))
def variant_run(request):
    """Each variant built on flat ground and run for 0.5 s."""
    sd = _built(request.param)
    return request.param, sd, run_diagram(sd)


def test_every_variant_subclasses_the_interface():
    for name, cls in SUSPENSION_VARIANTS.items():
        assert issubclass(cls, SuspensionVariant)
        assert cls.name == name
        assert cls.cost_factor > 0


def test_each_variant_builds_with_only_declared_free_inputs(variant_run):
    _, sd, _ = variant_run
    assert free_input_names(sd.diagram) == sd.deliberately_free_inputs


def test_each_variant_has_no_algebraic_loop(variant_run):
    # Build() raises on an algebraic loop; evaluating every output of the
    # diagram once from a fresh context would too.
    _, sd, _ = variant_run
    context = sd.diagram.CreateDefaultContext()
    for i in range(sd.diagram.num_output_ports()):
        sd.diagram.get_output_port(i).Eval(context)
    sd.plant.get_state_output_port().Eval(
        sd.plant.GetMyContextFromRoot(context)
    )


def test_each_variant_writes_its_declared_columns(variant_run):
    name, sd, log = variant_run
    missing = [
        n
        for t in variant_class(name).column_names()
        for n in _expand(t, sd)
        if n not in log
    ]
    assert missing == []
    assert log.attrs["struts_are_cylinders"] == sd.variant.struts_are_cylinders


def test_each_variant_runs_half_a_second_standing(variant_run):
    _, _, log = variant_run
    assert log["time_s"].iloc[-1] == pytest.approx(0.5)
    # standing on flat ground: every corner near its 1614 mm
    for c in ("FL", "FR", "RL", "RR"):
        height = log[f"corner_height_{c}_mm"].iloc[-1]
        assert 1500.0 < height < 1700.0


@pytest.fixture(scope="module", params=list(TIRE_TEMPLATES))
def tire_run(request):
    """Each tire template on the four regular tires and the optimization
    tires, built on flat ground and run for 0.5 s."""
    scenario = load_scenario(
        None,
        {
            "suspension": "optimized",
            "tire": {"model": request.param},
            "optimization.tire": {"model": request.param},
            "terrain": "flat",
            "duration_s": 0.5,
            "boom_ground_contact": True,
        },
    )
    sd = build_diagram(scenario)
    return request.param, sd, run_diagram(sd)


def test_every_tire_template_registers_its_config():
    for name, cls in TIRE_TEMPLATES.items():
        assert issubclass(cls, TireTemplate)
        assert cls.config_type().model == name
        assert TireConfig.models[name] is cls.config_type


def test_each_tire_builds_with_only_declared_free_inputs(tire_run):
    _, sd, _ = tire_run
    assert free_input_names(sd.diagram) == sd.deliberately_free_inputs


def test_each_tire_carries_the_machine_standing(tire_run):
    _, sd, log = tire_run
    last = log.iloc[-1]
    regular = sum(last[f"tire_fz_{c}_N"] for c in ("FL", "FR", "RL", "RR"))
    legs = sum(last[f"opt_tire_fz_{c}_N"] for c in ("FL", "FR", "RL", "RR"))
    weight = log.attrs["total_weight_N"]
    # everything the plant holds stands on the eight tires
    assert regular + legs == pytest.approx(weight, rel=0.05)
    assert sd.tire_load.size() == 8


def test_an_unknown_tire_model_is_one_clear_error():
    with pytest.raises(sprayer_drake.InputError) as err:
        load_scenario(None, {"tire": {"model": "pacejka96"}})
    message = str(err.value)
    assert "tire.model" in message and "pacejka96" in message
    for name in TIRE_TEMPLATES:
        assert name in message


def _expand(template: str, sd) -> list[str]:
    """A declared column template's names for this diagram."""
    names = [template]
    for key, values in (
        ("_C_", CORNERS),
        ("_S_", sd.sensor_names),
        ("_P_", sd.boom_contact.names if sd.boom_contact else ()),
    ):
        names = [
            n.replace(key, f"_{v}_") if key in n else n
            for n in names
            for v in (values if key in n else [None])
        ]
    return names


def _logs(variant_run, tire_run):
    return [variant_run[1:], tire_run[1:]]


def test_every_logged_column_is_declared_by_its_subsystem(
    variant_run, tire_run
):
    for sd, log in _logs(variant_run, tire_run):
        declared = {n for t in declared_columns(sd) for n in _expand(t, sd)}
        assert sorted(set(log.columns) - declared) == []


def test_every_declared_column_is_in_the_schema_doc(variant_run, tire_run):
    doc = (PACKAGE_DIR.parent / "docs" / "schema.md").read_text()
    for sd, _ in _logs(variant_run, tire_run):
        missing = [t for t in declared_columns(sd) if f"`{t}`" not in doc]
        assert missing == [], "docs/schema.md does not document these"
