"""``suspension: optimized``: the paper's optimization subsystem
(:mod:`..optimization`): air springs and hard stops off, the strut a
free-floating cylinder, a prismatic joint from each chassis corner to an
optimization tire holding it 1614 mm above the terrain.

Its parameters: ``Scenario.optimization``
(:class:`~sprayer_drake.suspension.optimization.OptimizationConfig`).

What the measured convergence studies of the 0.4.0 configuration (the
half-diameter tire-like leg, the damped cylinder; any other leg or an
undamped cylinder gets a note that it was not checked) say of its
numbers
(docs/optimization.md, "Numerics (0.4.0)"), turned into notes by
:meth:`OptimizedSuspension.numerics_caveats`:

- single ramp: at 1 ms every headline metric is within 0.9 % of a 0.5 ms
  run; at 2 ms the comfort RMS is 2.7 % low and the boom height SD 2.1 %
  (the chassis rocking on its tire-like legs, ζ ≈ 0.05: a first-order
  step's numerical damping, about ω Δt / 2, takes the edge off it). A run
  above 1 ms gets a note.
- identified aggressive field: every headline metric within 2 % at the
  2 ms default (comfort RMS -1.9 %, max tire load -1.1 %), measured with
  boom ground contact off; with it on, unchecked.
- every other terrain, the designed aggressive field among them, was not
  checked with this leg, and gets a note.
"""

import numpy as np
from pydrake.systems.primitives import ConstantVectorSource

from sprayer_drake.core.naming import CORNERS
from sprayer_drake.machine.model import baseline_static_loads
from sprayer_drake.machine.tires import tire_template
from sprayer_drake.suspension.air_spring import AirSpringLaw, ChassisSuspension
from sprayer_drake.suspension.optimization import add_optimization_subsystem
from sprayer_drake.suspension.variants.base import SuspensionVariant, register
from sprayer_drake.terrain.aggressive import DESIGNED

DAMPED_LEG = (0.4655, 1.0, True)
UNDAMPED_LEG = (0.4655, 1.0, False)
"""The legs and cylinders the convergence studies measured: (radius [m],
stiffness factor [-], cylinder damper): issue 31's damped cylinder and
the default, undamped."""
CONVERGED_STEP_S = {
    DAMPED_LEG: {"single_ramp": 0.001, "aggressive_identified": 0.002},
    UNDAMPED_LEG: {"single_ramp": 0.0005},
}
"""Per leg and terrain, the largest step at which every headline metric
(max tire load, comfort RMS, boom height SD, stroke coverage) was
measured within 2 % of a 0.5 ms run [s]."""
BOOMS_CLEAR = ("single_ramp",)
"""Terrains on which the optimized booms never come near the ground, so
that boom ground contact cannot change the convergence measured without
it."""
UNCONVERGED = {
    DAMPED_LEG: {
        "single_ramp": "the comfort RMS is 2.7 % low and the boom height SD "
        "2.1 % at 2 ms against a 0.5 ms reference (the step's numerical "
        "damping of the chassis rocking on its tire-like legs)",
    },
    UNDAMPED_LEG: {
        "single_ramp": "the max tire load is 2.2 % low at 1 ms against a "
        "0.5 ms reference (the wheel and its ballast ringing on the tire "
        "with nothing but the tire to damp them, and the step's numerical "
        "damping); every other headline metric within 1.7 %",
    },
}
"""What moves beyond 2 % at a coarser step, per leg and terrain."""
WHERE = "docs/optimization.md, 'Numerics (0.4.0)'"


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:g} ms"


@register
class OptimizedSuspension(SuspensionVariant):
    """The paper's optimization configuration."""

    name = "optimized"
    parameters_field = "optimization"
    struts_are_cylinders = True
    holds_corner_height = True
    has_optimization_tires = True
    cost_factor = 2.0

    @classmethod
    def numerics_caveats(cls, scenario) -> list[str]:
        o = scenario.optimization
        leg = (o.leg_radius_m, o.leg_stiffness_factor, o.cylinder_damper)
        steps = CONVERGED_STEP_S.get(leg, {})
        step = scenario.plant.time_step
        terrain = scenario.terrain
        if scenario.aggressive_terrain != DESIGNED and (
            terrain.partition(":")[0] == "aggressive"
        ):
            terrain = "aggressive (with its own aggressive_terrain)"
        which = "the optimized configuration's"
        converged = steps.get(terrain)
        if (
            converged is not None
            and scenario.boom_ground_contact
            and terrain not in BOOMS_CLEAR
        ):
            terrain = f"{terrain} (with boom ground contact)"
            converged = None
        if converged is None or step > 0.002 * (1 + 1e-9):
            checked = "; ".join(
                f"the {r:g} m leg at {k:g}x, damper {'on' if d else 'off'}: "
                + ", ".join(f"{t} up to {_ms(dt)}" for t, dt in by.items())
                for (r, k, d), by in CONVERGED_STEP_S.items()
            )
            return [
                f"{which} metrics were not checked for convergence on "
                f"terrain '{terrain}' at a {_ms(step)} step with this leg "
                f"({o.leg_radius_m:g} m at {o.leg_stiffness_factor:g}x the "
                f"tire's stiffness, cylinder damper "
                f"{'on' if o.cylinder_damper else 'off'}; checked: "
                f"{checked}); compare them with a run at plant.time_step: "
                f"0.0005 ({WHERE})"
            ]
        if step > converged * (1 + 1e-9):
            return [
                f"{which} metrics on terrain '{terrain}' are not converged "
                f"at a {_ms(step)} step: {UNCONVERGED[leg][terrain]}; use "
                f"plant.time_step: {converged:g} ({WHERE})"
            ]
        return []

    @classmethod
    def column_names(cls) -> list[str]:
        return super().column_names() + [
            "opt_tire_fz_C_N",
            "opt_joint_position_C_mm",
        ]

    def add_to_plant(self, plant, model) -> None:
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

    def extra_tire_static_load_N(self):
        return [self.optimization[c].standing_load_N for c in CORNERS]

    def extra_tire_template(self):
        o = self.scenario.optimization
        # one template for the four legs: the front corner's stance
        front = self.optimization[CORNERS[0]]
        return tire_template(o.tire).for_leg(
            o.leg_radius_m,
            o.leg_stiffness_factor,
            front.standing_load_N,
            front.standing_deflection_m,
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

    def add_strut_forces(self, builder, plant, model, static_loads, terrain):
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
                damper_enabled=s.optimization.cylinder_damper,
            ),
        )

    def connect(self, builder, plant, force_system) -> None:
        for c, corner in self.optimization.items():
            equilibrium = builder.AddNamedSystem(
                f"optimization_equilibrium_{c}",
                ConstantVectorSource(
                    np.array([self.scenario.optimization.equilibrium_m, 0.0])
                ),
            )
            builder.Connect(
                equilibrium.get_output_port(),
                plant.get_desired_state_input_port(
                    corner.joint.model_instance()
                ),
            )

    def log_columns(self, plant, q, tire_fz, actuation, blocks):
        cols = super().log_columns(plant, q, tire_fz, actuation, blocks)
        for c, opt in self.optimization.items():
            # the force the optimization joint carries: what a real
            # cylinder would have to supply (positive holds the corner up)
            cols[f"cylinder_force_{c}_N"] = actuation[
                :, opt.actuator.input_start()
            ]
            cols[f"opt_tire_fz_{c}_N"] = tire_fz[:, 4 + CORNERS.index(c)]
            cols[f"opt_joint_position_{c}_mm"] = (
                1e3 * q[:, opt.joint.position_start()]
            )
        return cols
