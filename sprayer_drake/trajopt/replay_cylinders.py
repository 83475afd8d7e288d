"""Active cylinders that replay an optimised force plan in the full model.

Built from Drake primitives only (no Python in the step loop)::

    plan forces (zero-order hold, the plan's own hold) ──┐
    plan stroke, stroke rate (first-order hold) ─────────┤ mux ─► gains ─►
    strut_state (measured stroke, stroke rate) ──────────┘     strut_force
                                                                force_breakdown

    strut_force = F_plan(t) + kp (s_plan - s) + kd (sdot_plan - sdot)

The light stroke feedback keeps the open-loop plan from drifting: the
cylinders alone have no stiffness, so any difference between the reduced
model and the full one (boom dynamics, the hydroelastic tires' nonlinearity,
lateral load) would otherwise integrate into the stroke. Its share of the
force is logged (``cylinder_feedback_force_C_N``) and reported.
"""

import numpy as np
import pandas as pd
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain, Multiplexer, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from sprayer_drake.air_spring import CORNERS

BREAKDOWN_NAMES = ("cylinder_feedforward_force", "cylinder_feedback_force",
                   None)
"""RunLog column stems of the three force_breakdown blocks (None: unused)."""


def plan_trajectories(plan: pd.DataFrame):
    """(forces ZOH (4), stroke + rate FOH (8)) trajectories of a plan."""
    t = plan["time_s"].to_numpy()
    forces = np.vstack([plan[f"cylinder_force_{c}_N"] for c in CORNERS])
    strokes = np.vstack([1e-3 * plan[f"stroke_{c}_mm"] for c in CORNERS]
                        + [1e-3 * plan[f"stroke_rate_{c}_mm_s"]
                           for c in CORNERS])
    return (PiecewisePolynomial.ZeroOrderHold(t, forces),
            PiecewisePolynomial.FirstOrderHold(t, strokes))


def build_cylinder_replay(plan: pd.DataFrame, kp_N_m: float,
                          kd_N_s_m: float):
    """The ``active_cylinders`` diagram: input ``strut_state`` (8), outputs
    ``strut_force`` (4) and ``force_breakdown`` (12: feedforward, feedback,
    zeros) [N]."""
    forces, strokes = plan_trajectories(plan)
    builder = DiagramBuilder()
    ff = builder.AddNamedSystem("plan_forces", TrajectorySource(forces))
    ref = builder.AddNamedSystem("plan_strokes", TrajectorySource(strokes))
    mux = builder.AddNamedSystem("cylinder_mux", Multiplexer([4, 8, 8]))
    builder.Connect(ff.get_output_port(), mux.get_input_port(0))
    builder.Connect(ref.get_output_port(), mux.get_input_port(1))
    K = np.hstack([kp_N_m * np.eye(4), kd_N_s_m * np.eye(4)])
    I, Z = np.eye(4), np.zeros((4, 8))
    total = np.hstack([I, K, -K])
    breakdown = np.vstack([np.hstack([I, Z, Z]),
                           np.hstack([np.zeros((4, 4)), K, -K]),
                           np.zeros((4, 20))])
    force = builder.AddNamedSystem("cylinder_force", MatrixGain(total))
    parts = builder.AddNamedSystem("cylinder_force_breakdown",
                                   MatrixGain(breakdown))
    builder.Connect(mux.get_output_port(), force.get_input_port())
    builder.Connect(mux.get_output_port(), parts.get_input_port())
    builder.ExportInput(mux.get_input_port(2), "strut_state")
    builder.ExportOutput(force.get_output_port(), "strut_force")
    builder.ExportOutput(parts.get_output_port(), "force_breakdown")
    diagram = builder.Build()
    diagram.set_name("active_cylinders")
    return diagram
