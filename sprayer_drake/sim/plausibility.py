"""What makes a run a failure rather than a result: the state became
non-finite or diverged, the machine rolled over, left its terrain, or lost
every tire's contact; or the run outlasted its wall-time budget.
:class:`PlausibilityMonitor` checks a running simulation between its
advances and raises :class:`~sprayer_drake.core.errors.SimulationFailed`,
so such a run writes nothing and is reported as failed."""

from __future__ import annotations

import math
import time

import numpy as np

from sprayer_drake.core.errors import SimulationFailed
from sprayer_drake.core.naming import CORNERS

MAX_PLAUSIBLE_SPEED_M_S = 60.0
"""A body faster than ten times this has diverged [m/s]."""
MAX_TILT_DEG = 60.0
"""A chassis tilted further (roll and pitch together) has rolled over
[deg]: far past the static tipping angle of any sprayer."""
CONTACT_LOAD_N = 1.0
"""A tire carrying less is off the ground [N]."""
LOST_CONTACT_CHECKS = 2
"""Every regular tire off the ground at this many checks in a row (1 s at
the 0.5 s check interval): the machine has lost the terrain (a jump over a
crest lasts a fraction of a second)."""


class PlausibilityMonitor:
    """The checks of one running :class:`~sprayer_drake.sim.diagram.
    SprayerDiagram` (see the module docstring)."""

    def __init__(self, sd, max_wall_s: float | None = None):
        self.sd = sd
        self.max_wall_s = max_wall_s
        self.started = time.perf_counter()
        self.off_ground = 0
        self._tire_load = sd.tire_load

    def check(self, root_context, t: float) -> None:
        """Raise SimulationFailed if the state at ``t`` [s] is not a
        machine on its terrain."""
        sd = self.sd
        plant, model = sd.plant, sd.model
        pc = plant.GetMyContextFromRoot(root_context)
        q, v = plant.GetPositions(pc), plant.GetVelocities(pc)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            raise SimulationFailed("state became non-finite", time_s=t)
        if np.max(np.abs(v)) > MAX_PLAUSIBLE_SPEED_M_S * 10:
            raise SimulationFailed(
                "state diverged (implausible velocity)", time_s=t
            )
        R = plant.EvalBodyPoseInWorld(pc, model.chassis).rotation().matrix()
        tilt = math.degrees(math.acos(float(np.clip(R[2, 2], -1.0, 1.0))))
        if tilt > MAX_TILT_DEG:
            raise SimulationFailed(
                f"the machine rolled over (chassis tilted {tilt:.0f} deg)",
                time_s=t,
            )
        e = sd.terrain.extent
        for c in CORNERS:
            x, y, _ = plant.EvalBodyPoseInWorld(
                pc, model.corners[c].wheel
            ).translation()
            if not (e.x_min <= x <= e.x_max and e.y_min <= y <= e.y_max):
                raise SimulationFailed(
                    f"the machine left the terrain (the {c} wheel is at x = "
                    f"{x:.1f} m, y = {y:.1f} m; the terrain spans x "
                    f"{e.x_min:g}..{e.x_max:g} m, y {e.y_min:g}..{e.y_max:g}"
                    " m)",
                    time_s=t,
                )
        loads = self._tire_load.Eval(
            self._tire_load.get_system().GetMyContextFromRoot(root_context)
        )[:4]
        self.off_ground = (
            self.off_ground + 1 if np.all(loads < CONTACT_LOAD_N) else 0
        )
        if self.off_ground >= LOST_CONTACT_CHECKS:
            raise SimulationFailed(
                "every tire lost contact with the terrain", time_s=t
            )
        if self.max_wall_s is not None and (
            time.perf_counter() - self.started > self.max_wall_s
        ):
            raise SimulationFailed(
                f"stopped at its wall-time budget of {self.max_wall_s:g} s",
                time_s=t,
            )
