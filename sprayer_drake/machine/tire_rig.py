"""A single-tire test rig: one corner of the machine (``corner.sdf``) rolled
over a terrain at constant speed under a fixed vertical load.

World -> ``rig_x`` (prismatic, x; PD-driven at the set speed) -> carriage ->
``rig_z`` (prismatic, z; free) -> spindle -> wheel (its own revolute joint).
The spindle carries a ballast so the tire load equals a machine corner's.
Used to check tire-terrain contact on every terrain, and by the benchmarks
as the cost floor of one hydroelastic tire.

:func:`load_deflection` is the static rig: any tire model file on a free
vertical joint, settled on flat ground under a series of loads (the
optimization tire against the regular tire, docs/optimization.md).
"""

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd
from pydrake.geometry import Cylinder
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PdControllerGains,
    PrismaticJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    TrajectorySource,
    VectorLogSink,
)
from pydrake.trajectories import PiecewisePolynomial

from sprayer_drake.core.paths import add_sprayer_package
from sprayer_drake.machine.contact import TireLoads, set_resolution_hint
from sprayer_drake.machine.model import default_plant_config
from sprayer_drake.terrain.grid import GridTerrain
from sprayer_drake.terrain.library import flat

TIRE_RADIUS_M = 0.931
"""Free radius of the 380/90R46 tire in corner.sdf [m]."""


@dataclass
class TireRigRun:
    """Result of one rig run."""

    log: pd.DataFrame
    """time_s, x_m (wheel centre), wheel_z_m, ground_z_m (terrain under the
    wheel centre), tire_fz_N, drag_N (the force the rig's x drive applies
    to keep the speed: the rolling resistance in steady rolling)."""
    load_N: float
    wall_s: float


def run_tire_rig(
    terrain: GridTerrain,
    *,
    x_start_m: float,
    y_m: float,
    speed_m_s: float,
    duration_s: float,
    load_N: float = 40000.0,
    plant_config: MultibodyPlantConfig | None = None,
    log_period_s: float = 0.01,
    tire_hint_m: float = 0.0,
    advance: Callable[[Simulator], float] | None = None,
) -> TireRigRun:
    """Roll one tire over ``terrain`` along y = ``y_m`` from ``x_start_m``
    (``tire_hint_m`` > 0 replaces the tire's mesh resolution hint [m]).

    ``advance``, if given, takes the initialised simulator to
    ``duration_s`` in its own way (e.g. a benchmark sampling the contact
    geometry on the way) and returns the wall time it counts [s]."""
    config = plant_config or default_plant_config()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(config, builder)
    terrain.register(plant)
    parser = Parser(plant)
    add_sprayer_package(parser.package_map())
    (corner,) = parser.AddModels(url="package://sprayer/corner.sdf")
    rig = plant.AddModelInstance("rig")
    carriage = plant.AddRigidBody(
        "carriage",
        rig,
        SpatialInertia(50.0, [0, 0, 0], UnitInertia.SolidSphere(0.2)),
    )
    spindle = plant.GetBodyByName("spindle", corner)
    wheel = plant.GetBodyByName("wheel", corner)
    g = 9.81
    unsprung = spindle.default_mass() + wheel.default_mass()
    ballast = plant.AddRigidBody(
        "ballast",
        rig,
        SpatialInertia(
            load_N / g - unsprung, [0, 0, 0], UnitInertia.SolidSphere(0.3)
        ),
    )
    plant.WeldFrames(spindle.body_frame(), ballast.body_frame())
    track = plant.AddFrame(
        FixedOffsetFrame(
            "rig_track", plant.world_frame(), RigidTransform([0.0, y_m, 0.0])
        )
    )
    rig_x = plant.AddJoint(
        PrismaticJoint("rig_x", track, carriage.body_frame(), [1, 0, 0])
    )
    rig_z = plant.AddJoint(
        PrismaticJoint(
            "rig_z", carriage.body_frame(), spindle.body_frame(), [0, 0, 1]
        )
    )
    actuator = plant.AddJointActuator("rig_x", rig_x)
    actuator.set_controller_gains(PdControllerGains(p=1.0e6, d=2.0e5))
    set_resolution_hint(
        plant,
        scene_graph,
        plant.GetCollisionGeometriesForBody(wheel),
        tire_hint_m,
    )
    plant.Finalize()

    x_end = x_start_m + speed_m_s * duration_s
    desired = PiecewisePolynomial.FirstOrderHold(
        [0.0, duration_s],
        np.array([[x_start_m, x_end], [speed_m_s, speed_m_s]]),
    )
    source = builder.AddNamedSystem("rig_speed", TrajectorySource(desired))
    builder.Connect(
        source.get_output_port(), plant.get_desired_state_input_port(rig)
    )
    zero = builder.AddNamedSystem(
        "no_actuation",
        ConstantVectorSource(np.zeros(plant.num_actuated_dofs())),
    )
    builder.Connect(zero.get_output_port(), plant.get_actuation_input_port())
    loads = builder.AddNamedSystem(
        "tire_loads",
        TireLoads(
            [tuple(plant.GetCollisionGeometriesForBody(wheel))], [wheel]
        ),
    )
    builder.Connect(
        plant.get_contact_results_output_port(),
        loads.GetInputPort("contact_results"),
    )
    state_log = builder.AddNamedSystem(
        "state_logger",
        VectorLogSink(plant.num_multibody_states(), log_period_s),
    )
    builder.Connect(plant.get_state_output_port(), state_log.get_input_port())
    load_log = builder.AddNamedSystem(
        "tire_load_logger", VectorLogSink(1, log_period_s)
    )
    builder.Connect(loads.GetOutputPort("tire_fz"), load_log.get_input_port())
    drive_log = builder.AddNamedSystem(
        "rig_drive_logger",
        VectorLogSink(plant.num_actuated_dofs(), log_period_s),
    )
    builder.Connect(
        plant.get_net_actuation_output_port(), drive_log.get_input_port()
    )
    diagram = builder.Build()

    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    pc = plant.GetMyContextFromRoot(context)
    ground = float(terrain.height(np.array([x_start_m]), np.array([y_m]))[0])
    rig_x.set_translation(pc, x_start_m)
    rig_x.set_translation_rate(pc, speed_m_s)
    rig_z.set_translation(pc, ground + TIRE_RADIUS_M - 0.05)
    wheel_joint = plant.GetJointByName("wheel_joint", corner)
    wheel_joint.set_angular_rate(pc, speed_m_s / TIRE_RADIUS_M)
    if advance is None:
        t0 = time.perf_counter()
        simulator.AdvanceTo(duration_s)
        wall = time.perf_counter() - t0
    else:
        wall = advance(simulator)

    data = state_log.FindLog(context)
    x = data.data().T
    xq = x[:, rig_x.position_start()]
    zq = x[:, rig_z.position_start()]
    log = pd.DataFrame(
        {
            "time_s": data.sample_times(),
            "x_m": xq,
            "wheel_z_m": zq,
            "ground_z_m": terrain.height(xq, np.full_like(xq, y_m)),
            "tire_fz_N": load_log.FindLog(context).data()[0],
            "drag_N": drive_log.FindLog(context).data()[
                actuator.input_start()
            ],
        }
    )
    return TireRigRun(log=log, load_N=load_N, wall_s=wall)


RIG_DAMPING_N_S_M = 1.5e5
"""Damping of the static rig's vertical joint [N/(m/s)]: about critical
for a regular tire (1.3 MN/m) under a 4 t corner."""


@dataclass
class LoadDeflection:
    """A tire's static vertical load-deflection points (flat rigid ground)."""

    load_N: np.ndarray
    """Vertical loads the rig put on the tire [N]."""
    deflection_m: np.ndarray
    """Free radius minus the settled wheel-centre height [m], per load."""
    measured_load_N: np.ndarray
    """The contact's vertical force at the end of the settle [N] (equals
    ``load_N`` once settled: the check that it is)."""


def load_deflection(
    url: str,
    loads_N,
    *,
    carrier: str,
    model_text: str | None = None,
    wheel: str = "wheel",
    configure: Callable | None = None,
    settle_s: float = 2.0,
) -> LoadDeflection:
    """Settle the tire of the model at ``url`` on flat ground under each of
    ``loads_N`` [N] and measure its static deflection.

    The model's ``carrier`` body (the corner's spindle, the optimization
    tire's fork) rides on a free vertical prismatic joint from the world
    with a ballast welded to it, so that the whole model weighs the load;
    ``wheel`` is the body whose cylinder collision geometry is the tire.
    ``model_text``, if given, is the model's SDF text, and ``url`` only
    names it.
    ``configure(plant, scene_graph, geometries)``, if given, changes the
    tire geometries before the plant is finalized (a tire template's
    :meth:`~sprayer_drake.machine.tires.TireTemplate.configure`)."""
    g = 9.81
    loads = np.asarray(loads_N, dtype=float)
    deflections, measured = [], []
    for load in loads:
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlant(default_plant_config(), builder)
        flat().register(plant)
        parser = Parser(plant)
        add_sprayer_package(parser.package_map())
        if model_text is None:
            (instance,) = parser.AddModels(url=url)
        else:
            (instance,) = parser.AddModelsFromString(model_text, "sdf")
        carrier_body = plant.GetBodyByName(carrier, instance)
        wheel_body = plant.GetBodyByName(wheel, instance)
        geometries = plant.GetCollisionGeometriesForBody(wheel_body)
        if configure is not None:
            configure(plant, scene_graph, geometries)
        inspector = scene_graph.model_inspector()
        (radius,) = {
            inspector.GetShape(gid).radius()
            for gid in geometries
            if isinstance(inspector.GetShape(gid), Cylinder)
        }
        model_mass = sum(
            plant.get_body(b).default_mass()
            for b in plant.GetBodyIndices(instance)
        )
        if load / g <= model_mass:
            raise ValueError(
                f"load {load:g} N is less than the model's own weight "
                f"({model_mass * g:.0f} N)"
            )
        ballast = plant.AddRigidBody(
            "ballast",
            plant.AddModelInstance("rig"),
            SpatialInertia(
                load / g - model_mass, [0, 0, 0], UnitInertia.SolidSphere(0.3)
            ),
        )
        plant.WeldFrames(carrier_body.body_frame(), ballast.body_frame())
        # a damper on the rig's joint settles the tire's lightly damped
        # bounce (about critical for a regular corner); it carries no
        # force at rest, so the static deflection is the tire's alone
        rig_z = plant.AddJoint(
            PrismaticJoint(
                "rig_z",
                plant.world_frame(),
                carrier_body.body_frame(),
                [0, 0, 1],
                damping=RIG_DAMPING_N_S_M,
            )
        )
        plant.Finalize()
        tire_loads = builder.AddNamedSystem(
            "tire_loads", TireLoads([tuple(geometries)], [wheel_body])
        )
        builder.Connect(
            plant.get_contact_results_output_port(),
            tire_loads.GetInputPort("contact_results"),
        )
        diagram = builder.Build()
        simulator = Simulator(diagram)
        context = simulator.get_mutable_context()
        pc = plant.GetMyContextFromRoot(context)
        # the carrier's frame height above its wheel's centre, from the model
        X_CW = plant.CalcRelativeTransform(
            pc, carrier_body.body_frame(), wheel_body.body_frame()
        )
        centre_above_carrier = X_CW.translation()[2]
        rig_z.set_translation(pc, radius - centre_above_carrier - 0.01)
        simulator.AdvanceTo(settle_s)
        X_WW = plant.EvalBodyPoseInWorld(pc, wheel_body)
        deflections.append(radius - X_WW.translation()[2])
        measured.append(
            float(
                tire_loads.GetOutputPort("tire_fz").Eval(
                    tire_loads.GetMyContextFromRoot(context)
                )[0]
            )
        )
    return LoadDeflection(
        load_N=loads,
        deflection_m=np.array(deflections),
        measured_load_N=np.array(measured),
    )
