"""Names the whole package shares, in their fixed order."""

CORNERS = ("FL", "FR", "RL", "RR")
"""Suspension corners: front left, front right, rear left, rear right. Every
per-corner array, port and column follows this order."""

BOOM_SENSORS = ("L_outer", "L_inner", "center", "R_inner", "R_outer")
"""The ultrasonic boom-height sensors (sdf/sprayer.sdf frames
``sensor_<name>``), left tip to right tip."""
