"""Diagram checks: named subsystems, every input accounted for, no loop."""

import pytest
from pydrake.systems.analysis import Simulator

from sprayer_drake.scenario import Scenario
from sprayer_drake.sim.diagram import build_diagram, free_input_names

NAMED_SUBSYSTEMS = {
    "plant",
    "scene_graph",
    "chassis_suspension",
    "strut_state_selector",
    "strut_actuation_map",
    "boom_cylinder_preload",
    "chassis_motion",
    "drive_controller",
    "wheel_torque_map",
    "actuation_sum",
    "tire_loads",
    "boom_height_geometry",
    "ultrasonic_sensors",
    "boom_height_controller",
    "control_mux",
    "state_logger",
    "tire_load_logger",
    "control_logger",
    "actuation_logger",
    "boom_ground_contact",
}


@pytest.fixture(scope="module")
def built():
    return build_diagram(Scenario())


def test_named_subsystems(built):
    names = {s.get_name() for s in built.diagram.GetSystems()}
    assert names == NAMED_SUBSYSTEMS


def test_boom_control_off_locks_the_cylinders_instead():
    off = build_diagram(Scenario(boom_control=False))
    names = {s.get_name() for s in off.diagram.GetSystems()}
    assert names == (NAMED_SUBSYSTEMS - {"boom_height_controller"}) | {
        "boom_cylinder_hold"
    }
    plant = off.plant
    desired = plant.get_desired_state_input_port(off.model.instance)
    source, _ = off.diagram.connection_map()[(plant, desired.get_index())]
    assert source.get_name() == "boom_cylinder_hold"


def test_boom_ground_contact_drives_the_applied_forces_only_when_on(built):
    plant = built.plant
    port = plant.get_applied_spatial_force_input_port()
    source, _ = built.diagram.connection_map()[(plant, port.get_index())]
    assert source.get_name() == "boom_ground_contact"
    off = build_diagram(Scenario(boom_ground_contact=False))
    names = {s.get_name() for s in off.diagram.GetSystems()}
    assert names == NAMED_SUBSYSTEMS - {"boom_ground_contact"}
    assert "plant/applied_spatial_force" in off.deliberately_free_inputs
    assert free_input_names(off.diagram) == off.deliberately_free_inputs


def test_every_input_connected_or_deliberately_free(built):
    assert free_input_names(built.diagram) == built.deliberately_free_inputs
    # and the list holds no port that drives the machine
    for name in built.deliberately_free_inputs:
        assert name.startswith("plant/")
    assert "plant/actuation" not in built.deliberately_free_inputs
    assert "plant/sprayer_desired_state" not in built.deliberately_free_inputs


def test_air_springs_drive_the_strut_actuators(built):
    plant = built.plant
    suspension = built.diagram.GetSubsystemByName("chassis_suspension")
    assert suspension.GetOutputPort("strut_force").size() == 4
    assert suspension.GetInputPort("strut_state").size() == 8
    connections = built.diagram.connection_map()
    key = (plant, plant.get_actuation_input_port().get_index())
    source_system, _ = connections[key]
    assert source_system.get_name() == "actuation_sum"


def test_no_algebraic_loop_and_initialises(built):
    # Build() would have raised on an algebraic loop; a simulator must also
    # initialise and take a step.
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(built.scenario.plant.time_step * 5)


def test_contact_is_hydroelastic_for_every_tire(built):
    plant = built.plant
    # the plant's output ports are sampled: look after a few steps
    simulator = Simulator(built.diagram)
    simulator.AdvanceTo(0.01)
    results = plant.get_contact_results_output_port().Eval(
        plant.GetMyContextFromRoot(simulator.get_context())
    )
    assert results.num_hydroelastic_contacts() == 4
    assert results.num_point_pair_contacts() == 0
