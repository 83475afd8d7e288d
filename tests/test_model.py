"""Units: the SDF model, its mass properties and the static loads."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.systems.framework import DiagramBuilder

from sprayer_drake.core.naming import CORNERS
from sprayer_drake.core.paths import data_dir, resolve_url
from sprayer_drake.machine.model import (
    add_sprayer,
    compute_static_loads,
    static_tire_loads_N,
)

SDF_DIR = data_dir("sdf")


@pytest.fixture(scope="module")
def plant_and_model():
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=0.002), DiagramBuilder()
    )
    model = add_sprayer(plant, "package://sprayer/sprayer.sdf")
    plant.Finalize()
    return plant, model, plant.CreateDefaultContext()


def sdf_link_masses(path):
    root = ET.parse(path).getroot()
    return {
        link.get("name"): float(link.find("inertial/mass").text)
        for link in root.iter("link")
    }


def test_package_url_resolves_into_project():
    assert (
        resolve_url("package://sprayer/sprayer.sdf") == SDF_DIR / "sprayer.sdf"
    )


def test_total_mass_is_sum_of_sdf_masses(plant_and_model):
    plant, _, context = plant_and_model
    top = sdf_link_masses(SDF_DIR / "sprayer.sdf")
    corner = sdf_link_masses(SDF_DIR / "corner.sdf")
    expected = sum(top.values()) + 4 * sum(corner.values())
    assert plant.CalcTotalMass(context) == pytest.approx(expected)


def test_subsystems_present(plant_and_model):
    plant, model, _ = plant_and_model
    for body in (
        "chassis",
        "engine",
        "cab",
        "solution_tank",
        "fixed_centerframe",
        "lift_carriage",
        "suspended_centerframe",
        "boom_left",
        "boom_right",
    ):
        plant.GetBodyByName(body, model.instance)
    kinds = {
        j.name(): j.type_name()
        for j in (plant.get_joint(i) for i in plant.GetJointIndices())
    }
    assert kinds["boom_lift"] == "prismatic"
    assert kinds["boom_roll"] == "revolute"
    assert kinds["boom_tilt_left"] == kinds["boom_tilt_right"] == "revolute"
    for name in ("engine_weld", "cab_weld", "tank_weld", "centerframe_weld"):
        assert kinds[name] == "weld"
    for c in CORNERS:
        corner = model.corners[c]
        assert corner.strut.type_name() == "prismatic"
        assert corner.strut.parent_body().name() == "chassis"
        # positive stroke = extension = spindle moves down, away from chassis
        np.testing.assert_allclose(corner.strut.translation_axis(), [0, 0, -1])
        assert len(corner.tire_geometries) == 1


def test_tire_is_a_compliant_hydroelastic_380_90R46(plant_and_model):
    plant, model, _ = plant_and_model
    tire = (
        ET.parse(SDF_DIR / "corner.sdf")
        .getroot()
        .find(".//collision[@name='tire']")
    )
    assert float(tire.find("geometry/cylinder/radius").text) == 0.931
    assert float(tire.find("geometry/cylinder/length").text) == 0.38
    ns = "{http://drake.mit.edu}"
    props = tire.find(f"{ns}proximity_properties")
    assert props.find(f"{ns}compliant_hydroelastic") is not None


def test_corner_frames_at_paper_height_in_design_pose(plant_and_model):
    plant, model, context = plant_and_model
    for c in CORNERS:
        p = (
            model.corners[c]
            .corner_frame.CalcPoseInWorld(context)
            .translation()
        )
        assert p[2] == pytest.approx(1.614)
        # inboard of the wheel, on the same side
        wheel = plant.EvalBodyPoseInWorld(
            context, model.corners[c].wheel
        ).translation()
        assert abs(p[1]) < abs(wheel[1]) - 0.19 - 0.2
        assert np.sign(p[1]) == np.sign(wheel[1])


def test_static_loads_balance_weight_and_moments(plant_and_model):
    plant, model, context = plant_and_model
    loads = compute_static_loads(plant, context, model)
    g = 9.81
    weight = loads.total_mass_kg * g
    assert loads.tire_load_N.sum() == pytest.approx(weight)
    xy = model.strut_positions_xy(plant, context)
    cg = plant.CalcCenterOfMassPositionInWorld(context)
    np.testing.assert_allclose(
        loads.tire_load_N @ xy, weight * cg[:2], atol=1e-6 * weight
    )
    np.testing.assert_allclose(
        loads.tire_load_N - loads.strut_load_N,
        model.unsprung_mass_kg(plant) * g,
    )


def test_static_tire_loads_on_a_known_rectangle():
    xy = np.array([[2.0, 1.0], [2.0, -1.0], [-2.0, 1.0], [-2.0, -1.0]])
    # centre of gravity 1 m ahead of the middle: front carries 3/4
    loads = static_tire_loads_N(xy, np.array([1.0, 0.0]), 1000.0)
    np.testing.assert_allclose(loads, [375.0, 375.0, 125.0, 125.0])


def test_missing_model_file_is_an_input_error():
    from sprayer_drake.core.errors import InputError

    with pytest.raises(InputError, match="does not exist"):
        add_sprayer(MultibodyPlant(0.002), "/no/such/model.sdf")
