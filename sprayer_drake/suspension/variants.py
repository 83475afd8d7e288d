"""The suspension configurations, each behind one interface, chosen by name
in one place (:data:`SUSPENSION_VARIANTS`).

A variant says what it adds to the plant before it is finalized, which
static loads its struts carry, and which system puts the force along the
four struts; :func:`sprayer_drake.sim.diagram.build_diagram` asks the
scenario's variant and wires the answer, whatever the variant is.

- ``baseline`` (:class:`BaselineSuspension`): air springs, dampers and
  hard stops (:mod:`.air_spring`);
- ``optimized`` (:class:`OptimizedSuspension`): the paper's optimization
  subsystem (:mod:`.optimization`): air springs and hard stops off, the
  strut a free-floating cylinder, the prismatic joints to the
  optimization tires;
- ``trajopt_replay`` (:class:`CylinderReplaySuspension`): active cylinders
  replaying a solved trajectory-optimisation plan (:mod:`.cylinder_replay`);
- ``active`` (:class:`ActiveSuspension`): hydraulic cylinders beside the
  air springs, with valve dynamics, delay and limits (:mod:`.actuator`),
  under a controller (:mod:`.active_control`).
"""

import dataclasses

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from sprayer_drake.core.naming import CORNERS
from sprayer_drake.machine.model import (
    SprayerModel,
    StaticLoads,
    baseline_static_loads,
    compute_static_loads,
)
from sprayer_drake.scenario.config import SUSPENSIONS, Scenario
from sprayer_drake.suspension.active_control import (
    DampingHookController,
    LookAheadSensor,
    LqrController,
    PreviewGains,
    PreviewLqrController,
    RideSensors,
    lqr_gain,
)
from sprayer_drake.suspension.actuator import (
    BREAKDOWN_NAMES as ACTIVE_BREAKDOWN_NAMES,
)
from sprayer_drake.suspension.actuator import (
    build_active_suspension,
    whole_periods,
)
from sprayer_drake.suspension.air_spring import AirSpringLaw, ChassisSuspension
from sprayer_drake.suspension.cylinder_replay import (
    BREAKDOWN_NAMES as REPLAY_BREAKDOWN_NAMES,
)
from sprayer_drake.suspension.cylinder_replay import build_cylinder_replay
from sprayer_drake.suspension.optimization import add_optimization_subsystem

STRUT_BREAKDOWN_NAMES = ("air_spring_force", "damper_force", "hard_stop_force")
"""RunLog column stems of the air-spring law's three force_breakdown
blocks."""


class SuspensionVariant:
    """The interface (with the baseline's answers as defaults).

    The force system has input port ``strut_state`` (8: strokes [m] FL, FR,
    RL, RR, then stroke rates [m/s]) and output ports ``strut_force`` (4)
    [N] and ``force_breakdown`` (12) [N], three blocks of four named by
    :attr:`breakdown_names`.
    """

    name = "baseline"
    needs_plan = False
    """True if the variant replays a solved trajectory-optimisation plan
    (``plan`` of :func:`~sprayer_drake.sim.diagram.build_diagram`)."""
    breakdown_names: tuple = STRUT_BREAKDOWN_NAMES
    logs_force_breakdown = False
    """True if the RunLog must log the force breakdown: its forces are not
    a function of the logged state alone."""
    cylinder_blocks: tuple = (0, 1, 2)
    """The force_breakdown blocks whose sum is ``cylinder_force_C_N``."""
    needs_ride_model = False
    """True if the variant needs the reduced ride model (``ride``), which
    the diagram builder then sets before :meth:`add_strut_forces`."""
    ride = None
    terrain = None
    """The run's terrain (set by the diagram builder before
    :meth:`add_strut_forces`)."""

    def __init__(self, scenario: Scenario, plan=None):
        self.scenario = scenario
        self.plan = plan
        self.optimization: dict = {}
        """Corner -> OptimizationCorner (the optimized configuration)."""

    def add_to_plant(self, plant, model: SprayerModel) -> None:
        """Bodies and joints the variant adds before ``Finalize``."""

    @property
    def extra_tires(self) -> list[tuple[tuple, object]]:
        """(collision geometries, body) of tires besides the four wheels."""
        return []

    def static_loads(self, plant, model: SprayerModel) -> StaticLoads:
        """The static loads of the finalized plant's machine."""
        return compute_static_loads(plant, plant.CreateDefaultContext(), model)

    def add_strut_forces(
        self,
        builder: DiagramBuilder,
        plant,
        model: SprayerModel,
        static_loads: StaticLoads,
    ):
        """Add and return the force system on the struts."""
        s = self.scenario
        return builder.AddNamedSystem(
            "chassis_suspension",
            ChassisSuspension(
                AirSpringLaw(s.air_spring, static_loads.strut_load_N),
                s.hard_stop,
            ),
        )

    def connect(self, builder: DiagramBuilder, plant, force_system) -> None:
        """Any other connection the variant needs (after the strut forces)."""


class BaselineSuspension(SuspensionVariant):
    """Air springs, dampers and hard stops: the paper's baseline."""


class OptimizedSuspension(SuspensionVariant):
    """The paper's optimization configuration."""

    name = "optimized"

    def add_to_plant(self, plant, model: SprayerModel) -> None:
        s = self.scenario
        # the struts' loads in the baseline machine, before the subsystem
        # (and its ballast) changes the plant
        self._static_loads = baseline_static_loads(s.model_url)
        self.optimization = add_optimization_subsystem(
            plant,
            model,
            s.optimization,
            self._static_loads.strut_load_N,
            -plant.gravity_field().gravity_vector()[2],
        )

    @property
    def extra_tires(self):
        return [
            (self.optimization[c].tire_geometries, self.optimization[c].tire)
            for c in CORNERS
            if c in self.optimization
        ]

    def static_loads(self, plant, model):
        return self._static_loads

    def add_strut_forces(self, builder, plant, model, static_loads):
        # The paper disables the air spring force and the hard stops: the
        # strut becomes a free-floating cylinder.
        s = self.scenario
        return builder.AddNamedSystem(
            "chassis_suspension",
            ChassisSuspension(
                AirSpringLaw(s.air_spring, static_loads.strut_load_N),
                s.hard_stop,
                air_spring_enabled=False,
                hard_stops_enabled=False,
            ),
        )

    def connect(self, builder, plant, force_system) -> None:
        for c, corner in self.optimization.items():
            equilibrium = builder.AddNamedSystem(
                f"optimization_equilibrium_{c}",
                ConstantVectorSource(
                    [self.scenario.optimization.equilibrium_m, 0.0]
                ),
            )
            builder.Connect(
                equilibrium.get_output_port(),
                plant.get_desired_state_input_port(
                    corner.joint.model_instance()
                ),
            )


def replay_force_range_N(limits) -> tuple[float, float] | None:
    """(lowest, highest) cylinder force [N] the plan was made within
    (``TrajoptLimits``; 0 = no limit), or None if it had no force limit."""
    hi = limits.force_max_N if limits.force_max_N > 0 else np.inf
    lo = (
        0.0
        if limits.pushes_only
        else (limits.force_min_N if limits.force_min_N < 0 else -np.inf)
    )
    if np.isinf(lo) and np.isinf(hi):
        return None
    return lo, hi


class CylinderReplaySuspension(SuspensionVariant):
    """Active cylinders replaying a solved cylinder-force plan."""

    name = "trajopt_replay"
    needs_plan = True
    breakdown_names = REPLAY_BREAKDOWN_NAMES
    logs_force_breakdown = True

    def __init__(self, scenario: Scenario, plan=None):
        if plan is None:
            raise ValueError(
                "suspension 'trajopt_replay' replays a solved plan: pass "
                "plan=sprayer_drake.trajopt.optimise_cylinder_forces("
                "scenario) (simulate() does this itself)"
            )
        super().__init__(scenario, plan)

    def add_strut_forces(self, builder, plant, model, static_loads):
        s = self.scenario
        end_stops = None
        travel = s.trajopt.limits.stroke_m
        if travel > 0:
            end_stops = ChassisSuspension(
                AirSpringLaw(s.air_spring, static_loads.strut_load_N),
                dataclasses.replace(s.hard_stop, travel_m=travel),
                air_spring_enabled=False,
                hard_stops_enabled=True,
            )
        x_chassis = plant.GetDefaultFloatingBaseBodyPose(
            model.chassis
        ).translation()[0]
        cylinders = builder.AddSystem(
            build_cylinder_replay(
                self.plan.plan,
                self.plan.knot_x_m + (x_chassis - s.initial_x_m),
                s.drive.start_s,
                model.chassis.floating_positions_start() + 4,
                plant.num_multibody_states(),
                s.trajopt.replay_stroke_kp_N_m,
                s.trajopt.replay_stroke_kd_N_s_m,
                end_stops,
                replay_force_range_N(s.trajopt.limits),
            )
        )
        builder.Connect(
            plant.get_state_output_port(),
            cylinders.GetInputPort("plant_state"),
        )
        return cylinders


class ActiveSuspension(SuspensionVariant):
    """Hydraulic cylinders beside the air springs (no passive damper: the
    controller damps), under the scenario's controller."""

    name = "active"
    breakdown_names = ACTIVE_BREAKDOWN_NAMES
    logs_force_breakdown = True
    cylinder_blocks = (2,)

    def __init__(self, scenario: Scenario, plan=None):
        super().__init__(scenario, plan)
        self.needs_ride_model = scenario.active.control.controller in (
            "lqr",
            "preview_lqr",
        )

    def add_strut_forces(self, builder, plant, model, static_loads):
        s = self.scenario
        law = AirSpringLaw(s.air_spring, static_loads.strut_load_N)
        active = builder.AddSystem(
            build_active_suspension(
                s.active.actuator,
                ChassisSuspension(law, s.hard_stop),
                self._controller(plant, model, law),
                s.plant.time_step,
                s.active.control.semi_active,
            )
        )
        builder.Connect(
            plant.get_state_output_port(), active.GetInputPort("plant_state")
        )
        return active

    def _controller(self, plant, model, law):
        c = self.scenario.active.control
        sensors = RideSensors(plant, model)
        n = plant.num_multibody_states()
        if c.controller == "lqr":
            return LqrController(
                sensors,
                n,
                lqr_gain(self.ride, law, c),
                self.ride,
                self.terrain,
            )
        if c.controller == "preview_lqr":
            period = self.scenario.active.actuator.control_period_s
            gains = PreviewGains(
                self.ride,
                law,
                c,
                period,
                whole_periods(c.preview_horizon_s, period),
            )
            return PreviewLqrController(
                sensors,
                n,
                gains,
                self.ride,
                LookAheadSensor(
                    self.terrain,
                    c.preview_range_m,
                    c.preview_latency_s,
                    c.preview_noise_m,
                    c.preview_noise_seed,
                ),
                period,
            )
        share = {
            "skyhook": 1.0,
            "groundhook": 0.0,
            "hybrid": c.hybrid_skyhook_share,
        }[c.controller]
        return DampingHookController(
            sensors, n, c.skyhook_N_s_m, c.groundhook_N_s_m, share
        )


SUSPENSION_VARIANTS: dict[str, type[SuspensionVariant]] = {
    variant.name: variant
    for variant in (
        BaselineSuspension,
        OptimizedSuspension,
        CylinderReplaySuspension,
        ActiveSuspension,
    )
}
"""Every suspension configuration by its ``Scenario.suspension`` name."""
assert tuple(SUSPENSION_VARIANTS) == SUSPENSIONS, (
    "the scenario's suspension names and the variants differ"
)


def suspension_variant(scenario: Scenario, plan=None) -> SuspensionVariant:
    """The variant ``scenario.suspension`` names, for one diagram."""
    return SUSPENSION_VARIANTS[scenario.suspension](scenario, plan)
