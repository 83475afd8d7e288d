"""``suspension: optimized``: the paper's optimization subsystem
(:mod:`..optimization`): air springs and hard stops off, the strut a
free-floating cylinder, a prismatic joint from each chassis corner to an
optimization tire holding it 1614 mm above the terrain.

Its parameters: ``Scenario.optimization``
(:class:`~sprayer_drake.suspension.optimization.OptimizationConfig`).

What the measured convergence studies say of its numbers
(docs/optimization.md, "Numerics"), turned into notes by
:meth:`OptimizedSuspension.numerics_caveats`:

- single ramp: every headline metric within 0.5 % of a 0.5 ms run
  (comfort RMS 0.04 %) but the max tire load, 5.7 % low at 2 ms (77.3
  against 82.0 kN). That peak is the FR wheel and its 3.4 t ballast on
  the free-floating strut, ringing at 2.3 Hz with the regular tire's
  damping alone (zeta 0.040); it is the sixth crest of a ring that
  builds up over the ramp. A first-order implicit step damps that ring
  by about omega * dt / 2 more (0.0147 at 2 ms, 0.0037 at 0.5 ms;
  measured after the ramp: 0.0556 against 0.0437), on every cycle, so
  the peak converges only linearly in the step. It gets a note.
- aggressive field: max tire load -1.5 %, comfort RMS -2.0 %, strokes
  within 0.1 %; the boom SD (-2.0 %) and peak roll (-2.6 %) are just past
  2 %, the rigid chassis rocking on its legs, first order in the step
  too. No note.
"""

import numpy as np
from pydrake.systems.primitives import ConstantVectorSource

from sprayer_drake.core.naming import CORNERS
from sprayer_drake.machine.model import baseline_static_loads
from sprayer_drake.suspension.air_spring import AirSpringLaw, ChassisSuspension
from sprayer_drake.suspension.optimization import add_optimization_subsystem
from sprayer_drake.suspension.variants.base import SuspensionVariant, register
from sprayer_drake.terrain.aggressive import DESIGNED

CHECKED_STEP_S = 0.002
"""Largest step the convergence studies covered [s] (the default)."""
PEAK_LOAD_STEP_RAMP_S = 0.0005
"""Step at which the optimized single ramp's max tire load is the
reference's [s]."""
CHECKED_AGGRESSIVE = "aggressive"
"""The one aggressive grid checked: the adaptive default. No uniform grid
is (the 0.1 x 0.2 m grid at 2 ms is 4.9 % below the adaptive grid's
0.5 ms comfort RMS, and its own 0.5 ms run was not made)."""
WHERE = "docs/optimization.md, 'Numerics'"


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
        step = scenario.plant.time_step
        terrain = scenario.terrain
        if scenario.aggressive_terrain != DESIGNED and (
            terrain.partition(":")[0] == "aggressive"
        ):
            terrain = "aggressive (with its own aggressive_terrain)"
        which = "the optimized configuration's"
        checked = step <= CHECKED_STEP_S * (1 + 1e-9) and (
            terrain in ("single_ramp", CHECKED_AGGRESSIVE)
        )
        if not checked:
            return [
                f"{which} metrics were not checked for convergence on "
                f"terrain '{terrain}' at a {_ms(step)} step (at the 2 ms "
                f"default they are converged on the single ramp, but for "
                f"its max tire load, and on the aggressive field); compare "
                f"them with a run at plant.time_step: 0.0005 ({WHERE})"
            ]
        if terrain == "single_ramp" and step > PEAK_LOAD_STEP_RAMP_S * (
            1 + 1e-9
        ):
            return [
                f"{which} max tire load on the single ramp is low at a "
                f"{_ms(step)} step (-5.7 % at 2 ms against a 0.5 ms "
                f"reference: the step's numerical damping of the "
                f"free-floating wheel and ballast's 2.3 Hz ring); use "
                f"plant.time_step: {PEAK_LOAD_STEP_RAMP_S:g} for it "
                f"({WHERE})"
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
