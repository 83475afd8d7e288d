"""Units: the RunLog's kinematics conventions and schema."""

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix

from sprayer_drake.core.naming import CORNERS
from sprayer_drake.sim.runlog import roll_pitch_rad, rotation_matrices

SCHEMA = (
    [
        "time_s",
        "x_m",
        "speed_m_s",
        "chassis_roll_deg",
        "chassis_pitch_deg",
        "chassis_roll_rate_deg_s",
        "chassis_pitch_rate_deg_s",
        "cab_acc_x_m_s2",
        "cab_acc_y_m_s2",
        "cab_acc_z_m_s2",
    ]
    + [
        f"{k}_{c}_{u}"
        for c in CORNERS
        for k, u in (
            ("stroke", "mm"),
            ("stroke_rate", "mm_s"),
            ("tire_fz", "N"),
            ("corner_height", "mm"),
            ("cylinder_force", "N"),
        )
    ]
    + [
        f"boom_height_{s}_mm"
        for s in ("L_outer", "L_inner", "center", "R_inner", "R_outer")
    ]
)


@pytest.mark.parametrize(
    "rpy",
    [(0.1, 0.0, 0.0), (0.0, -0.2, 0.0), (0.05, 0.1, 1.2), (-0.3, 0.2, -2.5)],
)
def test_quaternion_to_rotation_and_euler(rpy):
    R = RotationMatrix(RollPitchYaw(*rpy))
    q = R.ToQuaternion()
    mats = rotation_matrices(np.array([[q.w(), q.x(), q.y(), q.z()]]))
    np.testing.assert_allclose(mats[0], R.matrix(), atol=1e-12)
    roll, pitch = roll_pitch_rad(mats)
    assert roll[0] == pytest.approx(rpy[0])
    assert pitch[0] == pytest.approx(rpy[1])


def test_positive_roll_lowers_the_right_side():
    R = RotationMatrix(RollPitchYaw(0.1, 0.0, 0.0)).matrix()
    right_side = R @ np.array([0.0, -1.0, 0.0])  # y left, so -y is right
    assert right_side[2] < 0


def test_positive_pitch_lowers_the_nose():
    R = RotationMatrix(RollPitchYaw(0.0, 0.1, 0.0)).matrix()
    nose = R @ np.array([1.0, 0.0, 0.0])
    assert nose[2] < 0


def test_runlog_has_the_design_schema(settled_flat):
    missing = [c for c in SCHEMA if c not in settled_flat.columns]
    assert not missing
    assert settled_flat["time_s"].is_monotonic_increasing
    assert np.all(np.isfinite(settled_flat[SCHEMA].to_numpy()))


def test_cab_acceleration_excludes_gravity(settled_flat):
    """At rest the seat acceleration is ~0, not 9.81 m/s^2 in z. The floor is
    a small lateral limit cycle of the machine on its tires, steps of about
    0.07 m/s^2 (docs/simulation.md, "standing still")."""
    late = settled_flat[settled_flat["time_s"] >= 3.0]
    for axis in "xyz":
        assert late[f"cab_acc_{axis}_m_s2"].abs().max() < 0.1
    assert abs(late["cab_acc_z_m_s2"].mean()) < 0.01
    # the seat accelerometer reads gravity's reaction: +g along the cab's z
    assert late["cab_specific_force_z_m_s2"].mean() == pytest.approx(
        9.81, abs=0.01
    )
    for axis in "xy":
        assert late[f"cab_specific_force_{axis}_m_s2"].abs().max() < 0.1
