"""``suspension: active``: a double-acting hydraulic cylinder beside the
air spring at each strut, with valve dynamics, delay and real limits
(:mod:`..actuator`), under a controller (:mod:`..active_control`): skyhook,
groundhook, hybrid, LQR or preview LQR. The LQR controllers design on the
machine's reduced ride model (:mod:`sprayer_drake.machine.ride_model`),
which the variant builds itself.

Its parameters: ``Scenario.active``
(:class:`~sprayer_drake.suspension.active_control.ActiveSuspensionConfig`).
"""

from sprayer_drake.core.errors import InputError
from sprayer_drake.core.protocol import is_whole_multiple
from sprayer_drake.machine.ride_model import build_ride_model
from sprayer_drake.machine.tires import tire_template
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
    BREAKDOWN_NAMES,
    build_active_suspension,
    whole_periods,
)
from sprayer_drake.suspension.air_spring import AirSpringLaw, ChassisSuspension
from sprayer_drake.suspension.variants.base import SuspensionVariant, register

RIDE_MODEL_CONTROLLERS = ("lqr", "preview_lqr")
"""The controllers designed on the reduced ride model."""
HOOK_SHARE = {"skyhook": 1.0, "groundhook": 0.0}
"""The skyhook's share of the damping-hook controllers (hybrid: its
``hybrid_skyhook_share``)."""


@register
class ActiveSuspension(SuspensionVariant):
    """Hydraulic cylinders beside the air springs (no passive damper: the
    controller damps), under the scenario's controller."""

    name = "active"
    parameters_field = "active"
    struts_are_cylinders = True
    breakdown_names = BREAKDOWN_NAMES
    logs_force_breakdown = True
    cylinder_blocks = (2,)

    @classmethod
    def validate(cls, scenario, source: str) -> None:
        step = scenario.plant.time_step
        period = scenario.active.actuator.control_period_s
        if step == 0.0:
            raise InputError(
                "must be > 0 s with suspension active (its cylinders' "
                "valves are sampled on whole plant steps)",
                source=source,
                field="plant.time_step",
            )
        if not (
            period >= step * (1 - 1e-9) and is_whole_multiple(period, step)
        ):
            raise InputError(
                f"must be a whole multiple of plant.time_step ({step} s), "
                f"got {period}",
                source=source,
                field="active.actuator.control_period_s",
            )

    @classmethod
    def label(cls, scenario: dict) -> str:
        active = scenario.get("active") or {}
        return (active.get("control") or {}).get("controller", "?")

    def add_strut_forces(self, builder, plant, model, static_loads, terrain):
        s = self.scenario
        law = AirSpringLaw(s.air_spring, static_loads.strut_load_N)
        active = builder.AddSystem(
            build_active_suspension(
                s.active.actuator,
                ChassisSuspension(law, s.hard_stop),
                self._controller(plant, model, law, terrain),
                s.plant.time_step,
                s.active.control.semi_active,
            )
        )
        builder.Connect(
            plant.get_state_output_port(), active.GetInputPort("plant_state")
        )
        return active

    def _ride_model(self):
        s = self.scenario
        return build_ride_model(
            s.plant,
            s.model_url,
            s.speed_m_s,
            tire_template(s.tire).rig_resolution_hint_m(),
        )

    def _controller(self, plant, model, law, terrain):
        c = self.scenario.active.control
        sensors = RideSensors(plant, model)
        n = plant.num_multibody_states()
        if c.controller not in RIDE_MODEL_CONTROLLERS:
            share = HOOK_SHARE.get(c.controller, c.hybrid_skyhook_share)
            return DampingHookController(
                sensors, n, c.skyhook_N_s_m, c.groundhook_N_s_m, share
            )
        ride = self._ride_model()
        if c.controller == "lqr":
            return LqrController(
                sensors, n, lqr_gain(ride, law, c), ride, terrain
            )
        period = self.scenario.active.actuator.control_period_s
        gains = PreviewGains(
            ride, law, c, period, whole_periods(c.preview_horizon_s, period)
        )
        return PreviewLqrController(
            sensors,
            n,
            gains,
            ride,
            LookAheadSensor(
                terrain,
                c.preview_range_m,
                c.preview_latency_s,
                c.preview_noise_m,
                c.preview_noise_seed,
            ),
            period,
        )
