"""Turn the diagram's logs into the RunLog: one pandas row per sample.

Column names and meanings are fixed by docs/schema.md. Everything is
computed vectorised from the logged plant state and the logged
force/contact outputs; nothing here runs inside the simulation.

Angles: roll and pitch are the Z-Y-X (yaw-pitch-roll) Euler angles of the
chassis frame in world; positive roll lowers the right side, positive pitch
lowers the nose. Rates are the chassis angular velocity expressed in the
chassis frame (what a body-mounted gyro measures): x = roll rate,
y = pitch rate.
"""

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from sprayer_drake.core.naming import CORNERS
from sprayer_drake.sim.diagram import desired_velocity_sign

RUNLOG_SCHEMA_VERSION = 1


def rotation_matrices(quat_wxyz: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions (w, x, y, z) -> (N, 3, 3) rotation matrices."""
    q = quat_wxyz / np.linalg.norm(quat_wxyz, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack(
        [
            np.stack(
                [
                    1 - 2 * (y * y + z * z),
                    2 * (x * y - w * z),
                    2 * (x * z + w * y),
                ],
                axis=-1,
            ),
            np.stack(
                [
                    2 * (x * y + w * z),
                    1 - 2 * (x * x + z * z),
                    2 * (y * z - w * x),
                ],
                axis=-1,
            ),
            np.stack(
                [
                    2 * (x * z - w * y),
                    2 * (y * z + w * x),
                    1 - 2 * (x * x + y * y),
                ],
                axis=-1,
            ),
        ],
        axis=1,
    )


def roll_pitch_rad(R_WC: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Z-Y-X Euler roll and pitch [rad] of (N, 3, 3) rotations."""
    roll = np.arctan2(R_WC[:, 2, 1], R_WC[:, 2, 2])
    pitch = -np.arcsin(np.clip(R_WC[:, 2, 0], -1.0, 1.0))
    return roll, pitch


def _apply(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("nij,nj->ni", R, v)


def _apply_transpose(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("nji,nj->ni", R, v)


@dataclass
class Samples:
    """What the loggers recorded, one row per sample, and the chassis pose
    computed from it once for every column group."""

    t: np.ndarray
    x: np.ndarray
    """Plant state (N, nx): positions then velocities."""
    q: np.ndarray
    v: np.ndarray
    tire_fz: np.ndarray
    """Vertical load on every tire (N, n_tires) [N]."""
    actuation: np.ndarray
    """Net actuation (N, nu), PD terms included."""
    controls: np.ndarray
    """The control_mux (N, 4 + 1 + n_sensors + 1 + 6)."""
    blocks: list
    """The strut force breakdown: three (N, 4) arrays [N]."""
    R_WC: np.ndarray
    p_WC: np.ndarray
    w_W: np.ndarray
    v_WC: np.ndarray
    plant_context: Any
    """A default context of the plant, for frames fixed in the chassis."""


ColumnGroup = Callable[[Any, Samples], dict]
"""sd, samples -> {column: values}: one subsystem's RunLog columns."""
COLUMN_GROUPS: dict[str, tuple[ColumnGroup, tuple[str, ...]]] = {}
"""Each subsystem's column group and the columns it declares, by group
name, in RunLog order (``C`` a corner, ``S`` a boom sensor, ``P`` a boom
contact point). The suspension variant's own columns come after the
corners' (:meth:`~sprayer_drake.suspension.variants.base.
SuspensionVariant.column_names`); docs/schema.md documents every one
(tests/test_runlog.py checks both)."""


def column_group(name: str, *declared: str):
    """Register a column group that declares ``declared``."""

    def register(fn: ColumnGroup) -> ColumnGroup:
        COLUMN_GROUPS[name] = (fn, declared)
        return fn

    return register


def _samples(sd, ctx) -> Samples:
    plant, chassis = sd.plant, sd.model.chassis
    state_log = sd.loggers["state_logger"].FindLog(ctx)
    x = state_log.data().T
    nq = plant.num_positions()
    q, v = x[:, :nq], x[:, nq:]
    iq = chassis.floating_positions_start()
    iv = chassis.floating_velocities_start_in_v()
    if "strut_force_logger" in sd.loggers:
        forces = sd.loggers["strut_force_logger"].FindLog(ctx).data().T
        blocks = [forces[:, 0:4], forces[:, 4:8], forces[:, 8:12]]
    else:
        # the force law is a function of the logged strut state alone: the
        # same numbers the suspension system applied at each logged step
        strut_q = np.column_stack(
            [q[:, j.position_start()] for j in sd.model.strut_joints]
        )
        strut_v = np.column_stack(
            [v[:, j.velocity_start()] for j in sd.model.strut_joints]
        )
        blocks = [
            np.broadcast_to(f, strut_q.shape)
            for f in sd.suspension.forces(strut_q, strut_v)
        ]
    return Samples(
        t=state_log.sample_times(),
        x=x,
        q=q,
        v=v,
        tire_fz=sd.loggers["tire_load_logger"].FindLog(ctx).data().T,
        actuation=sd.loggers["actuation_logger"].FindLog(ctx).data().T,
        controls=sd.loggers["control_logger"].FindLog(ctx).data().T,
        blocks=blocks,
        R_WC=rotation_matrices(q[:, iq : iq + 4]),
        p_WC=q[:, iq + 4 : iq + 7],
        w_W=v[:, iv : iv + 3],
        v_WC=v[:, iv + 3 : iv + 6],
        plant_context=plant.CreateDefaultContext(),
    )


@column_group(
    "chassis",
    "time_s",
    "x_m",
    "y_m",
    "speed_m_s",
    "chassis_roll_deg",
    "chassis_pitch_deg",
    "chassis_roll_rate_deg_s",
    "chassis_pitch_rate_deg_s",
)
def _chassis(sd, s: Samples) -> dict:
    roll, pitch = roll_pitch_rad(s.R_WC)
    w_C = _apply_transpose(s.R_WC, s.w_W)
    forward_W = s.R_WC[:, :, 0]
    return {
        "time_s": s.t,
        "x_m": s.p_WC[:, 0],
        "y_m": s.p_WC[:, 1],
        "speed_m_s": np.einsum("ni,ni->n", s.v_WC, forward_W),
        "chassis_roll_deg": np.degrees(roll),
        "chassis_pitch_deg": np.degrees(pitch),
        "chassis_roll_rate_deg_s": np.degrees(w_C[:, 0]),
        "chassis_pitch_rate_deg_s": np.degrees(w_C[:, 1]),
    }


@column_group(
    "corners",
    "stroke_C_mm",
    "stroke_rate_C_mm_s",
    "tire_fz_C_N",
    "corner_height_C_mm",
    "cylinder_force_C_N",
)
def _corners(sd, s: Samples) -> dict:
    model, plant_context = sd.model, s.plant_context
    cols = {}
    for i, c in enumerate(CORNERS):
        corner = model.corners[c]
        joint = corner.strut
        p_C_corner = corner.corner_frame.CalcPose(
            plant_context, model.chassis.body_frame()
        ).translation()
        p_W_corner = s.p_WC + _apply(
            s.R_WC, np.tile(p_C_corner, (len(s.t), 1))
        )
        ground = sd.terrain.height(p_W_corner[:, 0], p_W_corner[:, 1])
        cols[f"stroke_{c}_mm"] = 1e3 * s.q[:, joint.position_start()]
        cols[f"stroke_rate_{c}_mm_s"] = 1e3 * s.v[:, joint.velocity_start()]
        cols[f"tire_fz_{c}_N"] = s.tire_fz[:, i]
        cols[f"corner_height_{c}_mm"] = 1e3 * (p_W_corner[:, 2] - ground)
        cols[f"cylinder_force_{c}_N"] = sum(
            s.blocks[k][:, i] for k in sd.variant.cylinder_blocks
        )
    return cols


@column_group("suspension")
def _suspension(sd, s: Samples) -> dict:
    """The suspension variant's own columns (its force breakdown, and
    what else it adds: :mod:`sprayer_drake.suspension.variants`)."""
    return sd.variant.log_columns(
        sd.plant, s.q, s.tire_fz, s.actuation, s.blocks
    )


BOOM_ACTUATORS = (
    ("boom_lift", "boom_lift_force_N"),
    ("boom_tilt_left", "boom_tilt_left_torque_N_m"),
    ("boom_tilt_right", "boom_tilt_right_torque_N_m"),
)
BOOM_JOINTS = (
    ("boom_lift", "boom_lift_mm", 1e3),
    ("boom_roll", "boom_roll_deg", 180 / np.pi),
    ("boom_tilt_left", "boom_tilt_left_deg", 180 / np.pi),
    ("boom_tilt_right", "boom_tilt_right_deg", 180 / np.pi),
)


@column_group(
    "boom",
    *(column for _, column in BOOM_ACTUATORS),
    "boom_height_S_mm",
    "boom_contact_force_P_N",
    "boom_point_height_P_mm",
    "breakaway_angle_L_deg",
    "breakaway_angle_R_deg",
)
def _boom(sd, s: Samples) -> dict:
    plant, model = sd.plant, sd.model
    cols = {}
    for name, column in BOOM_ACTUATORS:
        actuator = plant.GetJointActuatorByName(name, model.instance)
        cols[column] = s.actuation[:, actuator.input_start()]
    boom = sd.boom_geometry.heights_from_positions(plant, s.q)
    for i, name in enumerate(sd.sensor_names):
        cols[f"boom_height_{name}_mm"] = 1e3 * boom[:, i]
    if sd.boom_contact is not None:
        # the contact force law is a function of the logged state alone
        force, height = sd.boom_contact.contact_from_states(plant, s.x)
        for i, p in enumerate(sd.boom_contact.names):
            cols[f"boom_contact_force_{p}_N"] = force[:, i]
            cols[f"boom_point_height_{p}_mm"] = 1e3 * height[:, i]
    for side, joint in sd.breakaway_joints.items():
        cols[f"breakaway_angle_{side}_deg"] = np.degrees(
            s.q[:, joint.position_start()]
        )
    return cols


@column_group(
    "control",
    "drive_torque_C_N_m",
    "speed_reference_m_s",
    "boom_height_measured_S_mm",
    "boom_sensors_valid",
    "boom_lift_cmd_mm",
    "boom_tilt_left_cmd_deg",
    "boom_tilt_right_cmd_deg",
    "boom_lift_cmd_rate_mm_s",
    "boom_tilt_left_cmd_rate_deg_s",
    "boom_tilt_right_cmd_rate_deg_s",
    *(column for _, column, _ in BOOM_JOINTS),
)
def _control(sd, s: Samples) -> dict:
    controls, n_s = s.controls, len(sd.sensor_names)
    cols = {
        f"drive_torque_{c}_N_m": controls[:, i] for i, c in enumerate(CORNERS)
    }
    cols["speed_reference_m_s"] = controls[:, 4]
    for i, name in enumerate(sd.sensor_names):
        cols[f"boom_height_measured_{name}_mm"] = 1e3 * controls[:, 5 + i]
    cols["boom_sensors_valid"] = controls[:, 5 + n_s]
    desired = controls[:, 6 + n_s :]
    # the rates the controller meant (under CENIC it sends them negated)
    vd_sign = desired_velocity_sign(sd.scenario)
    for i, loop in enumerate(sd.cylinder_order):
        unit, scale = ("mm", 1e3) if loop == "lift" else ("deg", 180 / np.pi)
        cols[f"boom_{loop}_cmd_{unit}"] = scale * desired[:, i]
        cols[f"boom_{loop}_cmd_rate_{unit}_s"] = (
            scale * vd_sign * desired[:, 3 + i]
        )
    for joint, column, scale in BOOM_JOINTS:
        j = sd.plant.GetJointByName(joint, sd.model.instance)
        cols[column] = scale * s.q[:, j.position_start()]
    return cols


@column_group(
    "cab",
    "cab_acc_x_m_s2",
    "cab_acc_y_m_s2",
    "cab_acc_z_m_s2",
    "cab_specific_force_x_m_s2",
    "cab_specific_force_y_m_s2",
    "cab_specific_force_z_m_s2",
)
def _cab(sd, s: Samples) -> dict:
    """Operator seat point: velocity in world, differentiated in time, then
    expressed in the cab frame (kinematic acceleration, no gravity); and
    what a seat accelerometer reads: the specific force a - g, in the cab
    frame (at rest, level: +g along z; tilted, g's share along x and y)."""
    plant, model = sd.plant, sd.model
    plant_context = s.plant_context
    chassis_frame = model.chassis.body_frame()
    p_C_seat = model.seat.CalcPose(plant_context, chassis_frame).translation()
    R_C_cab = (
        model.cab.body_frame()
        .CalcPose(plant_context, chassis_frame)
        .rotation()
        .matrix()
    )
    r_W = _apply(s.R_WC, np.tile(p_C_seat, (len(s.t), 1)))
    v_seat_W = s.v_WC + np.cross(s.w_W, r_W)
    if len(s.t) > 1:
        a_seat_W = np.gradient(v_seat_W, s.t, axis=0)
    else:
        a_seat_W = np.zeros_like(v_seat_W)
    R_W_cab = s.R_WC @ R_C_cab
    a_cab = _apply_transpose(R_W_cab, a_seat_W)
    g_W = plant.gravity_field().gravity_vector()
    f_cab = _apply_transpose(R_W_cab, a_seat_W - g_W[None, :])
    cols = {f"cab_acc_{a}_m_s2": a_cab[:, i] for i, a in enumerate("xyz")}
    for i, axis in enumerate("xyz"):
        cols[f"cab_specific_force_{axis}_m_s2"] = f_cab[:, i]
    return cols


def declared_columns(sd) -> list[str]:
    """Every column template the diagram's subsystems declare (see
    :data:`COLUMN_GROUPS`), its suspension variant's included."""
    declared = [c for _, columns in COLUMN_GROUPS.values() for c in columns]
    return declared + sd.variant.column_names()


def make_runlog(sd, ctx) -> pd.DataFrame:
    """Build the RunLog DataFrame from a simulated :class:`SprayerDiagram`:
    each subsystem's column group (:data:`COLUMN_GROUPS`) on what the
    loggers recorded.

    ``ctx`` is the diagram's root context after the simulation; the loggers'
    data are read from it.
    """
    samples = _samples(sd, ctx)
    cols: dict = {}
    for group, _ in COLUMN_GROUPS.values():
        cols.update(group(sd, samples))
    log = pd.DataFrame(cols)
    log.attrs["schema_version"] = RUNLOG_SCHEMA_VERSION
    return log
