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

import numpy as np
import pandas as pd

from sprayer_drake.core.naming import CORNERS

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


def make_runlog(sd, ctx) -> pd.DataFrame:
    """Build the RunLog DataFrame from a simulated :class:`SprayerDiagram`.

    ``ctx`` is the diagram's root context after the simulation; the loggers'
    data are read from it.
    """
    plant, model = sd.plant, sd.model
    state_log = sd.loggers["state_logger"].FindLog(ctx)
    t = state_log.sample_times()
    x = state_log.data().T
    nq = plant.num_positions()
    q, v = x[:, :nq], x[:, nq:]

    chassis = model.chassis
    iq = chassis.floating_positions_start()
    iv = chassis.floating_velocities_start_in_v()
    R_WC = rotation_matrices(q[:, iq : iq + 4])
    p_WC = q[:, iq + 4 : iq + 7]
    w_W = v[:, iv : iv + 3]
    v_WC = v[:, iv + 3 : iv + 6]

    plant_context = plant.CreateDefaultContext()
    chassis_frame = chassis.body_frame()

    roll, pitch = roll_pitch_rad(R_WC)
    w_C = _apply_transpose(R_WC, w_W)
    forward_W = R_WC[:, :, 0]
    cols = {
        "time_s": t,
        "x_m": p_WC[:, 0],
        "y_m": p_WC[:, 1],
        "speed_m_s": np.einsum("ni,ni->n", v_WC, forward_W),
        "chassis_roll_deg": np.degrees(roll),
        "chassis_pitch_deg": np.degrees(pitch),
        "chassis_roll_rate_deg_s": np.degrees(w_C[:, 0]),
        "chassis_pitch_rate_deg_s": np.degrees(w_C[:, 1]),
    }

    if "strut_force_logger" in sd.loggers:
        forces = sd.loggers["strut_force_logger"].FindLog(ctx).data().T
        blocks = [forces[:, 0:4], forces[:, 4:8], forces[:, 8:12]]
    else:
        # the force law is a function of the logged strut state alone: the
        # same numbers the suspension system applied at each logged step
        strut_q = np.column_stack(
            [q[:, j.position_start()] for j in model.strut_joints]
        )
        strut_v = np.column_stack(
            [v[:, j.velocity_start()] for j in model.strut_joints]
        )
        blocks = [
            np.broadcast_to(f, strut_q.shape)
            for f in sd.suspension.forces(strut_q, strut_v)
        ]
    tire_fz = sd.loggers["tire_load_logger"].FindLog(ctx).data().T
    for i, c in enumerate(CORNERS):
        corner = model.corners[c]
        joint = corner.strut
        p_C_corner = corner.corner_frame.CalcPose(
            plant_context, chassis_frame
        ).translation()
        p_W_corner = p_WC + _apply(R_WC, np.tile(p_C_corner, (len(t), 1)))
        ground = sd.terrain.height(p_W_corner[:, 0], p_W_corner[:, 1])
        cols[f"stroke_{c}_mm"] = 1e3 * q[:, joint.position_start()]
        cols[f"stroke_rate_{c}_mm_s"] = 1e3 * v[:, joint.velocity_start()]
        cols[f"tire_fz_{c}_N"] = tire_fz[:, i]
        cols[f"corner_height_{c}_mm"] = 1e3 * (p_W_corner[:, 2] - ground)
        cols[f"cylinder_force_{c}_N"] = sum(
            blocks[k][:, i] for k in sd.variant.cylinder_blocks
        )

    actuation = sd.loggers["actuation_logger"].FindLog(ctx).data().T
    # the suspension variant's own columns (its force breakdown, and what
    # else it adds: sprayer_drake.suspension.variants)
    cols.update(sd.variant.log_columns(plant, q, tire_fz, actuation, blocks))
    for name, column in (
        ("boom_lift", "boom_lift_force_N"),
        ("boom_tilt_left", "boom_tilt_left_torque_N_m"),
        ("boom_tilt_right", "boom_tilt_right_torque_N_m"),
    ):
        actuator = plant.GetJointActuatorByName(name, model.instance)
        cols[column] = actuation[:, actuator.input_start()]

    boom = sd.boom_geometry.heights_from_positions(plant, q)
    for i, s in enumerate(sd.sensor_names):
        cols[f"boom_height_{s}_mm"] = 1e3 * boom[:, i]

    if sd.boom_contact is not None:
        # the contact force law is a function of the logged state alone
        force, height = sd.boom_contact.contact_from_states(plant, x)
        for i, p in enumerate(sd.boom_contact.names):
            cols[f"boom_contact_force_{p}_N"] = force[:, i]
            cols[f"boom_point_height_{p}_mm"] = 1e3 * height[:, i]
    for side, joint in sd.breakaway_joints.items():
        cols[f"breakaway_angle_{side}_deg"] = np.degrees(
            q[:, joint.position_start()]
        )

    controls = sd.loggers["control_logger"].FindLog(ctx).data().T
    n_s = len(sd.sensor_names)
    for i, c in enumerate(CORNERS):
        cols[f"drive_torque_{c}_N_m"] = controls[:, i]
    cols["speed_reference_m_s"] = controls[:, 4]
    for i, s in enumerate(sd.sensor_names):
        cols[f"boom_height_measured_{s}_mm"] = 1e3 * controls[:, 5 + i]
    cols["boom_sensors_valid"] = controls[:, 5 + n_s]
    desired = controls[:, 6 + n_s :]
    for i, loop in enumerate(sd.cylinder_order):
        unit, scale = ("mm", 1e3) if loop == "lift" else ("deg", 180 / np.pi)
        cols[f"boom_{loop}_cmd_{unit}"] = scale * desired[:, i]
        cols[f"boom_{loop}_cmd_rate_{unit}_s"] = scale * desired[:, 3 + i]
    for joint, column, scale in (
        ("boom_lift", "boom_lift_mm", 1e3),
        ("boom_roll", "boom_roll_deg", 180 / np.pi),
        ("boom_tilt_left", "boom_tilt_left_deg", 180 / np.pi),
        ("boom_tilt_right", "boom_tilt_right_deg", 180 / np.pi),
    ):
        j = plant.GetJointByName(joint, model.instance)
        cols[column] = scale * q[:, j.position_start()]

    # Operator seat point: velocity in world, differentiated in time, then
    # expressed in the cab frame (kinematic acceleration, no gravity).
    p_C_seat = model.seat.CalcPose(plant_context, chassis_frame).translation()
    R_C_cab = (
        model.cab.body_frame()
        .CalcPose(plant_context, chassis_frame)
        .rotation()
        .matrix()
    )
    r_W = _apply(R_WC, np.tile(p_C_seat, (len(t), 1)))
    v_seat_W = v_WC + np.cross(w_W, r_W)
    if len(t) > 1:
        a_seat_W = np.gradient(v_seat_W, t, axis=0)
    else:
        a_seat_W = np.zeros_like(v_seat_W)
    R_W_cab = R_WC @ R_C_cab
    a_cab = _apply_transpose(R_W_cab, a_seat_W)
    # What a seat accelerometer reads: the specific force a - g, in the cab
    # frame (at rest, level: +g along z; tilted, g's share along x and y).
    g_W = plant.gravity_field().gravity_vector()
    f_cab = _apply_transpose(R_W_cab, a_seat_W - g_W[None, :])
    for i, axis in enumerate("xyz"):
        cols[f"cab_acc_{axis}_m_s2"] = a_cab[:, i]
    for i, axis in enumerate("xyz"):
        cols[f"cab_specific_force_{axis}_m_s2"] = f_cab[:, i]

    log = pd.DataFrame(cols)
    log.attrs["schema_version"] = RUNLOG_SCHEMA_VERSION
    return log
