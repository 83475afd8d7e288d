"""The active suspension's hydraulic cylinders: delay, valve, limits.

::

    force_command (4) [N] ──► transport delay ──► valve and pressure loop ──┐
    (sampled every control period)  (N periods)   (first order, f_-3dB)    │
                                                                           ▼
    strut_state (8) ──────────────────────────────► ActiveStrut: the limits on
                                                    the cylinder force, plus
                                                    the air spring and stops

Sign convention as :mod:`.air_spring`: stroke ``s`` [m] positive extends,
a force ``F`` [N] positive pushes the strut apart. The limits, applied in
this order on the whole cylinder force (the controller's feedback
included), at every plant step from the state at the step's start:

1. **force**: ``-p A_rod <= F <= p A_cap`` (supply pressure times the
   annulus when pulling, the cap side when pushing);
2. **flow**: the valve's orifice (``Q = Q_max sqrt(dp_valve / p)`` at full
   opening) leaves the filling side ``p (1 - (v / v_max)^2)`` while the
   cylinder delivers work (``F v > 0``), ``v_max = Q_max / A``: the
   driving force fades to 0 at ``v_max`` and the cylinder never drives
   faster. It still resists any motion (oil throttled out, the other side
   filled through the anti-cavitation check);
3. **stroke ends**: over the last ``cushion_m`` before an end the force
   pushing into that end fades to 0 (the cylinder's end cushion), and at
   ``|s| >= stroke`` it is 0 (``F s <= 0``; the hard stops carry the rest);
4. **pump power**: the work rate delivered to the four cylinders,
   ``sum(max(F v, 0))``, is at most the pump's; the driving forces are
   scaled down together when it would be exceeded;
5. **semi-active** (optional): ``F v <= 0`` always (a variable damper).
"""

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    DiscreteTimeDelay,
    LinearSystem,
    MatrixGain,
    ZeroOrderHold,
)

from sprayer_drake.suspension.air_spring import ChassisSuspension


@dataclass
class ActuatorConfig:
    """The double-acting hydraulic cylinder of each strut of the active
    suspension, in parallel with the air spring (docs/active.md): the air
    spring carries the static load, the cylinder the dynamic force.

    Force path: command -> transport delay (whole control periods) ->
    valve and pressure loop (first order, ``bandwidth_Hz``) -> the limits
    (force, stroke end, flow, pump power) on the total cylinder force.
    Defaults and their sources: docs/parameters.md."""

    bandwidth_Hz: float = 5.0
    """-3 dB bandwidth of the valve and pressure loop [Hz]."""
    delay_s: float = 0.02
    """Transport delay (sensing, bus, valve) [s]; a whole number of
    ``control_period_s``."""
    control_period_s: float = 0.01
    """Controller period [s] (100 Hz); a whole multiple of the plant's
    time step."""
    bore_m: float = 0.063
    """Piston diameter [m] (ISO 3320 series)."""
    rod_m: float = 0.036
    """Rod diameter [m]: the pull side works on the annulus."""
    supply_pressure_Pa: float = 2.1e7
    """Largest working pressure [Pa] (210 bar): force limit = this x the
    side's area."""
    flow_max_m3_s: float = 1.0e-3
    """Valve flow limit per cylinder [m^3/s] (60 L/min): the cylinder
    delivers no work faster than flow / area."""
    pump_power_max_W: float = 3.0e4
    """Hydraulic power the pump can deliver to the four cylinders
    together [W]."""
    stroke_m: float = 0.1016
    """Cylinder stroke either side of nominal [m]: it never pushes further
    into an end (the hard stops carry the rest)."""
    cushion_m: float = 0.01
    """End cushion [m]: over this last part of the stroke the force that
    pushes into the end fades to 0."""


BREAKDOWN_NAMES = (
    "air_spring_force",
    "hard_stop_force",
    "cylinder_active_force",
)
"""RunLog column stems of the active strut's three force_breakdown blocks;
the last is the cylinder's (``cylinder_force_C_N``)."""


def cylinder_areas_m2(config: ActuatorConfig) -> tuple[float, float]:
    """(cap side, rod side annulus) piston areas [m^2]."""
    cap = np.pi / 4.0 * config.bore_m**2
    return cap, cap - np.pi / 4.0 * config.rod_m**2


def whole_periods(duration_s: float, period_s: float) -> int:
    """``duration_s`` as a whole number of ``period_s``; ValueError if it
    is not one (within 1e-6 of a period)."""
    n = duration_s / period_s
    if n < -1e-9 or abs(n - round(n)) > 1e-6:
        raise ValueError(
            f"{duration_s} s is not a whole number of {period_s} s periods"
        )
    return int(round(n))


class CylinderLimits:
    """The limits of the four cylinders (the module docstring's 1-5)."""

    def __init__(self, config: ActuatorConfig, semi_active: bool = False):
        cap, annulus = cylinder_areas_m2(config)
        self.push_max_N = config.supply_pressure_Pa * cap
        self.pull_max_N = config.supply_pressure_Pa * annulus
        self.cap_m2, self.annulus_m2 = cap, annulus
        self.stroke_m = config.stroke_m
        self.cushion_m = config.cushion_m
        self.power_max_W = config.pump_power_max_W
        self.flow_max_m3_s = config.flow_max_m3_s
        self.semi_active = semi_active

    def speed_max_m_s(self, force_N: np.ndarray) -> np.ndarray:
        """Fastest stroke rate the valve's flow can feed while the cylinder
        pushes (cap side fills) or pulls (annulus fills) [m/s]."""
        area = np.where(force_N >= 0.0, self.cap_m2, self.annulus_m2)
        return self.flow_max_m3_s / area

    def apply(self, force_N, stroke_m, stroke_rate_m_s) -> np.ndarray:
        """The force the cylinders deliver [N] for the valve's ``force_N``
        at stroke [m] and stroke rate [m/s] (each (4,) or (n, 4))."""
        s = np.asarray(stroke_m, dtype=float)
        v = np.asarray(stroke_rate_m_s, dtype=float)
        f = np.clip(
            np.asarray(force_N, dtype=float), -self.pull_max_N, self.push_max_N
        )
        driving = f * v > 0.0
        speed_ratio = np.abs(v) / self.speed_max_m_s(f)
        orifice = np.where(
            driving, np.clip(1.0 - speed_ratio**2, 0.0, 1.0), 1.0
        )
        cap = np.where(f >= 0.0, self.push_max_N, self.pull_max_N)
        f = np.sign(f) * np.minimum(np.abs(f), cap * orifice)
        room = np.clip((self.stroke_m - np.abs(s)) / self.cushion_m, 0.0, 1.0)
        f = np.where(f * s > 0.0, f * room, f)
        if self.semi_active:
            f = np.where(f * v > 0.0, 0.0, f)
        power = np.maximum(f * v, 0.0).sum(axis=-1, keepdims=True)
        scale = self.power_max_W / np.maximum(power, self.power_max_W)
        return np.where(f * v > 0.0, f * scale, f)


class ActiveStrut(LeafSystem):
    """The four active struts: air spring (no damper) and hard stops, plus
    the limited cylinder force.

    Inputs ``strut_state`` (8: strokes [m] FL, FR, RL, RR, then stroke
    rates [m/s]) and ``valve_force`` (4) [N]: the force the valve and
    pressure loop ask of each cylinder. Output ``force_breakdown`` (12)
    [N]: air spring, hard stops, cylinder (the delivered, limited force);
    their sum is the strut force (:func:`build_active_struts`)."""

    def __init__(self, passive: ChassisSuspension, limits: CylinderLimits):
        super().__init__()
        self.passive = passive
        self.limits = limits
        self._state = self.DeclareVectorInputPort("strut_state", 8)
        self._valve = self.DeclareVectorInputPort("valve_force", 4)
        self.DeclareVectorOutputPort("force_breakdown", 12, self._calc)

    def _calc(self, context, output: BasicVector):
        x = self._state.Eval(context)
        s, v = x[:4], x[4:]
        spring, _, stops = self.passive.forces(s, v)
        cylinder = self.limits.apply(self._valve.Eval(context), s, v)
        output.SetFromVector(np.concatenate([spring, stops, cylinder]))


def valve_system(bandwidth_Hz: float, period_s: float) -> LinearSystem:
    """The valve and pressure loop of the four cylinders: a first-order lag
    of -3 dB bandwidth ``bandwidth_Hz`` [Hz], exactly discretised (zero-
    order hold) at ``period_s`` [s]. Input the commanded force, state and
    output the valve's force [N] (4)."""
    a = np.exp(-2.0 * np.pi * bandwidth_Hz * period_s)
    eye = np.eye(4)
    return LinearSystem(
        A=a * eye,
        B=(1.0 - a) * eye,
        C=eye,
        D=np.zeros((4, 4)),
        time_period=period_s,
    )


def command_delay(control_period_s: float, delay_s: float):
    """The sampled, delayed command: a zero-order hold at the control
    period, or a Drake ``DiscreteTimeDelay`` of the delay's whole number
    of periods (which samples and holds as well)."""
    n = whole_periods(delay_s, control_period_s)
    if n == 0:
        return ZeroOrderHold(control_period_s, 4)
    return DiscreteTimeDelay(control_period_s, n, 4)


def build_active_suspension(
    config: ActuatorConfig,
    passive: ChassisSuspension,
    controller,
    plant_step_s: float,
    semi_active: bool = False,
):
    """The ``active_suspension`` diagram: the controller's command sampled
    every ``config.control_period_s`` and delayed by ``config.delay_s``, the
    valve at the plant step, the limited cylinders beside the air springs.

    ``controller`` is a system with input ``plant_state`` and output
    ``force_command`` (4) [N] (:mod:`.active_control`). Inputs
    ``strut_state`` (8) and ``plant_state``; outputs ``strut_force`` (4)
    [N] and ``force_breakdown`` (12) [N]: air spring, hard stops,
    cylinder."""
    builder = DiagramBuilder()
    control = builder.AddNamedSystem("active_controller", controller)
    delay = builder.AddNamedSystem(
        "cylinder_command_delay",
        command_delay(config.control_period_s, config.delay_s),
    )
    valve = builder.AddNamedSystem(
        "cylinder_valve", valve_system(config.bandwidth_Hz, plant_step_s)
    )
    strut = builder.AddNamedSystem(
        "active_struts",
        ActiveStrut(passive, CylinderLimits(config, semi_active)),
    )
    total = builder.AddNamedSystem(
        "active_strut_force", MatrixGain(np.hstack([np.eye(4)] * 3))
    )
    builder.Connect(
        control.GetOutputPort("force_command"), delay.get_input_port()
    )
    builder.Connect(delay.get_output_port(), valve.get_input_port())
    builder.Connect(valve.get_output_port(), strut.GetInputPort("valve_force"))
    builder.Connect(
        strut.GetOutputPort("force_breakdown"), total.get_input_port()
    )
    builder.ExportInput(strut.GetInputPort("strut_state"), "strut_state")
    builder.ExportInput(control.GetInputPort("plant_state"), "plant_state")
    builder.ExportOutput(total.get_output_port(), "strut_force")
    builder.ExportOutput(
        strut.GetOutputPort("force_breakdown"), "force_breakdown"
    )
    diagram = builder.Build()
    diagram.set_name("active_suspension")
    return diagram
