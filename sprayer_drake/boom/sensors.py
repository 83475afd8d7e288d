"""Boom-height sensing.

:class:`BoomHeightGeometry` is the truth: where each ultrasonic sensor point
is above the terrain directly beneath it. Drake has no ray cast, so the
height is answered from the terrain's own ``height(x, y)`` at the sensor
point's (x, y): the vertical distance a sensor pointing straight down would
report on locally flat ground.

:class:`UltrasonicSensors` is the instrument: it samples that truth at its
own rate, delivers each reading a fixed latency later, adds optional
Gaussian noise, and reports its readings valid only once its
initialisation time has passed (the paper's sensors initialise during the
first 5 s).
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import Value
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, LeafSystem

from sprayer_drake.boom.kinematics import point_kinematics
from sprayer_drake.core.errors import InputError
from sprayer_drake.core.protocol import INITIALISATION_S
from sprayer_drake.terrain.grid import GridTerrain


@dataclass
class SensorConfig:
    """Ultrasonic boom-height sensors."""

    sample_period_s: float = 0.02
    """Measurement period [s] (50 Hz)."""
    latency_s: float = 0.02
    """Measurement latency [s], a whole number of sample periods (>= the
    7.4 ms acoustic round trip at 1.27 m, plus processing)."""
    noise_std_m: float = 0.0
    """Gaussian measurement noise [m] (0: off, reproducible runs)."""
    noise_seed: int = 0
    """Seed of the noise generator."""
    initialisation_s: float = INITIALISATION_S
    """Readings are valid (the controller acts) from this time on [s]
    (paper: the sensors initialise during the first 5 s)."""
    positions_y_m: dict[str, float] = field(default_factory=dict)
    """Optional lateral positions [m] (world y at the design pose) of the
    named sensors, replacing the SDF's: L_* on the left wing, R_* on the
    right wing, center on the suspended centerframe."""


@dataclass(frozen=True)
class SensorMount:
    """A sensor point fixed on a body."""

    name: str
    body_index: int
    p_BS: np.ndarray
    """Position of the sensor point in the body frame [m]."""


def sensor_mounts(
    plant, model, positions_y_m: dict | None = None, source: str = "scenario"
) -> list[SensorMount]:
    """The sensor points of the SDF, with lateral positions optionally
    moved to ``positions_y_m`` (world y at the design pose [m]). A sensor
    outside its boom (between hinge and tip) or off the centerframe is an
    InputError."""
    context = plant.CreateDefaultContext()
    mounts = []
    for name, frame in model.sensor_frames.items():
        body = frame.body()
        X_WS = frame.CalcPoseInWorld(context)
        p_BS = frame.GetFixedPoseInBodyFrame().translation().copy()
        if positions_y_m and name in positions_y_m:
            y = positions_y_m[name]
            _check_on_boom(plant, model, context, name, y, source)
            if name != "center":
                body = _wing_section_at(plant, model, context, name, y)
            # the SDF's point, moved sideways to y (world, design pose)
            p_WS = X_WS.translation().copy()
            p_WS[1] = y
            p_BS = body.EvalPoseInWorld(context).inverse().multiply(p_WS)
        mounts.append(SensorMount(name, int(body.index()), p_BS))
    return mounts


def _wing_section_at(plant, model, context, name, y):
    """The wing body under lateral position ``y``: the breakaway outer
    section beyond its hinge, else the main wing."""
    side = "left" if name.startswith("L_") else "right"
    wing = plant.GetBodyByName(f"boom_{side}", model.instance)
    outer_name = f"boom_{side}_outer"
    if not plant.HasBodyNamed(outer_name, model.instance):
        return wing
    outer = plant.GetBodyByName(outer_name, model.instance)
    hinge_y = outer.EvalPoseInWorld(context).translation()[1]
    return outer if abs(y) >= abs(hinge_y) else wing


def _check_on_boom(plant, model, context, name, y, source):
    field = f"sensors.positions_y_m.{name}"
    if name == "center":
        half = 1.0  # suspended centerframe half-width (sdf/sprayer.sdf)
        if abs(y) > half:
            raise InputError(
                f"{y} m is off the suspended centerframe (|y| <= {half} m)",
                source=source,
                field=field,
            )
        return
    side = "left" if name.startswith("L_") else "right"
    hinge = (
        plant.GetBodyByName(f"boom_{side}", model.instance)
        .EvalPoseInWorld(context)
        .translation()[1]
    )
    tip = (
        plant.GetFrameByName(f"boom_{side}_tip", model.instance)
        .CalcPoseInWorld(context)
        .translation()[1]
    )
    lo, hi = sorted((hinge, tip))
    if not lo <= y <= hi:
        raise InputError(
            f"{y} m is outside the {side} boom (y from {lo:g} to {hi:g} m)",
            source=source,
            field=field,
        )


class BoomHeightGeometry(LeafSystem):
    """True boom height at each sensor point [m] (no sampling, no noise).

    Input port ``body_poses`` (the plant's vector of body poses in world).
    Output port ``boom_height`` (n): sensor z minus terrain height beneath.
    Evaluated only when something (the sensor model) asks for it; a run's
    log computes the same heights afterwards from the logged positions
    (:meth:`heights_from_positions`).
    """

    def __init__(self, mounts: list[SensorMount], terrain: GridTerrain):
        super().__init__()
        self.names = tuple(m.name for m in mounts)
        self.mounts = tuple(mounts)
        self._terrain = terrain
        self._bodies = [m.body_index for m in mounts]
        self._p_BS = [m.p_BS for m in mounts]
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", Value([RigidTransform()])
        )
        self.DeclareVectorOutputPort(
            "boom_height", len(self.names), self._calc
        )

    def sensor_positions_W(self, context) -> np.ndarray:
        """World positions of the sensor points [m], shape (n, 3)."""
        poses = self._poses.Eval(context)
        return np.array(
            [poses[b].multiply(p) for b, p in zip(self._bodies, self._p_BS)]
        )

    def _calc(self, context, output: BasicVector):
        p = self.sensor_positions_W(context)
        output.SetFromVector(p[:, 2] - self._terrain.height(p[:, 0], p[:, 1]))

    def heights_from_positions(self, plant, q: np.ndarray) -> np.ndarray:
        """The same true heights [m], shape (N, n), for N plant position
        vectors ``q`` (N, nq), e.g. a logged run: what the output port
        reports in a context with those positions (the heights depend on
        the positions only), without a Python call per step in the
        simulation."""
        p, _ = point_kinematics(
            plant, self._bodies, np.array(self._p_BS), q, with_velocities=False
        )
        return p[..., 2] - self._terrain.height(p[..., 0], p[..., 1])


class UltrasonicSensors(LeafSystem):
    """Sampled, delayed, optionally noisy boom-height readings.

    Input port ``true_height`` (n) [m]: from :class:`BoomHeightGeometry`.
    Output port ``measured_height`` (n) [m]: the reading taken
    ``latency_s`` earlier (the first readings repeat the first sample).
    Output port ``valid`` (1): 1 once ``config.initialisation_s`` has
    passed.

    Readings are taken every ``sample_period_s`` (a periodic discrete
    update, so the truth is evaluated only then). The noise generator is
    seeded from ``noise_seed`` and advances once per sample.
    """

    def __init__(self, n: int, config: SensorConfig):
        super().__init__()
        self.n = n
        self.config = config
        self.initialisation_s = config.initialisation_s
        self.delay_samples = int(
            round(config.latency_s / config.sample_period_s)
        )
        self._rng = np.random.default_rng(config.noise_seed)
        self._truth = self.DeclareVectorInputPort("true_height", n)
        # state: [count, delay line of (delay + 1) samples, newest last]
        self.DeclareDiscreteState(1 + n * (self.delay_samples + 1))
        self.DeclarePeriodicDiscreteUpdateEvent(
            config.sample_period_s, 0.0, self._sample
        )
        self.DeclareVectorOutputPort(
            "measured_height",
            n,
            self._output_measured,
            prerequisites_of_calc={self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "valid",
            1,
            self._output_valid,
            prerequisites_of_calc={self.time_ticket(), self.xd_ticket()},
        )

    def _sample(self, context, discrete_state):
        x = context.get_discrete_state_vector().CopyToVector()
        reading = np.array(self._truth.Eval(context), dtype=float)
        if self.config.noise_std_m > 0:
            reading = reading + self._rng.normal(
                0.0, self.config.noise_std_m, self.n
            )
        line = x[1:].reshape(self.delay_samples + 1, self.n)
        if x[0] == 0:
            line[:] = reading  # before any reading: the first one
        else:
            line = np.roll(line, -1, axis=0)
            line[-1] = reading
        discrete_state.get_mutable_vector().SetFromVector(
            np.concatenate([[x[0] + 1], line.ravel()])
        )

    def _output_measured(self, context, output: BasicVector):
        x = context.get_discrete_state_vector().CopyToVector()
        output.SetFromVector(x[1 : 1 + self.n])  # the oldest reading

    def _output_valid(self, context, output: BasicVector):
        # at every plant step: the sample count alone, not the whole line
        samples = context.get_discrete_state_vector().GetAtIndex(0)
        ready = samples > 0 and context.get_time() >= self.initialisation_s
        output.SetAtIndex(0, 1.0 if ready else 0.0)
