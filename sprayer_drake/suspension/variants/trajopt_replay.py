"""``suspension: trajopt_replay``: active cylinders replaying the
cylinder-force plan the trajectory optimisation solved for the run
(:mod:`..cylinder_replay`; the plan is solved before the diagram is built,
:func:`sprayer_drake.sim.simulate.simulate`).

Its parameters: ``Scenario.trajopt``
(:class:`~sprayer_drake.suspension.cylinder_replay.TrajoptConfig`).
"""

import dataclasses

import numpy as np

from sprayer_drake.suspension.air_spring import AirSpringLaw, ChassisSuspension
from sprayer_drake.suspension.cylinder_replay import (
    BREAKDOWN_NAMES,
    build_cylinder_replay,
)
from sprayer_drake.suspension.variants.base import SuspensionVariant, register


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


@register
class CylinderReplaySuspension(SuspensionVariant):
    """Active cylinders replaying a solved cylinder-force plan."""

    name = "trajopt_replay"
    parameters_field = "trajopt"
    struts_are_cylinders = True
    needs_plan = True
    breakdown_names = BREAKDOWN_NAMES
    logs_force_breakdown = True

    def __init__(self, scenario, plan=None):
        if plan is None:
            raise ValueError(
                f"suspension {self.name!r} replays a solved plan: pass "
                "plan=sprayer_drake.trajopt.optimise_cylinder_forces("
                "scenario) (simulate() does this itself)"
            )
        super().__init__(scenario, plan)

    def add_strut_forces(self, builder, plant, model, static_loads, terrain):
        s = self.scenario
        end_stops = None
        travel = s.trajopt.limits.stroke_m
        if travel > 0:
            end_stops = ChassisSuspension(
                AirSpringLaw(s.air_spring, static_loads.strut_load_N),
                dataclasses.replace(s.hard_stop, travel_m=travel),
                air_spring_enabled=False,
                hard_stops_enabled=True,
                damper_enabled=False,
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
