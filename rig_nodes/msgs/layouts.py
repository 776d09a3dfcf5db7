"""Field layouts (cdr.py) and type names of the messages the rig reads and writes.

Written out from the .msg files of rig_interfaces (ros_ws/src/rig_interfaces),
std_msgs and sensor_msgs, so the numpy codecs are built at import without reading
files; tests/unit/msgs/test_msgs_layouts.py derives each from the installed .msg
text and compares them field by field, tests/unit/msgs/test_msgs_cdr.py checks the
bytes against rclpy's serializer.
"""

from __future__ import annotations

from rig_nodes import contract
from rig_nodes.msgs.cdr import Layout

# The type names are the contract's (declared once, there).
SAMPLE_BLOCK_TYPE = contract.SAMPLE_BLOCK_TYPE
KEYPHASOR_EVENTS_TYPE = contract.KEYPHASOR_TYPE
ORDER_TRACK_ARRAY_TYPE = contract.ORDER_TRACK_ARRAY_TYPE
SCHEDULE_STATE_TYPE = contract.SCHEDULE_STATE_TYPE
JOINT_STATE_TYPE = contract.JOINT_STATE_TYPE

TIME: Layout = (("sec", "int32"), ("nanosec", "uint32"))
HEADER: Layout = (("stamp", TIME), ("frame_id", "string"))

SAMPLE_BLOCK: Layout = (
    ("header", HEADER), ("sequence", "uint64"), ("sample_period", "float64"),
    ("channel_names", "string[]"), ("units", "string[]"), ("n_samples", "uint32"),
    ("data", "float64[]"), ("data32", "float32[]"))
KEYPHASOR_EVENTS: Layout = (
    ("header", HEADER), ("sequence", "uint64"), ("shaft", "string"),
    ("first_revolution", "uint64"), ("times", "float64[]"))
ORDER_TRACK: Layout = (
    ("channel", "string"), ("order", "string"), ("speed_rpm", "float64"),
    ("frequency_hz", "float64"), ("amplitude_0pk", "float64"), ("amplitude_pkpk", "float64"),
    ("unit", "string"), ("phase_lag_deg", "float64"), ("math_phase_deg", "float64"),
    ("quality", "uint8"), ("error_bound_pct", "float64"))
# OrderTrack as recorded before error_bound_pct (order_tracks.py decodes both)
ORDER_TRACK_V1: Layout = ORDER_TRACK[:-1]
ORDER_TRACK_ARRAY: Layout = (
    ("header", HEADER), ("lag_s", "float64"), ("bandwidth_hz", "float64"),
    ("tracks", [ORDER_TRACK]))
ORDER_TRACK_ARRAY_V1: Layout = (
    ("header", HEADER), ("lag_s", "float64"), ("bandwidth_hz", "float64"),
    ("tracks", [ORDER_TRACK_V1]))
SCHEDULE_STATE: Layout = (
    ("header", HEADER), ("schedule", "string"), ("state", "string"), ("progress", "float64"),
    ("elapsed_s", "float64"), ("lp_setpoint_rpm", "float64"), ("hp_setpoint_rpm", "float64"),
    ("message", "string"))
JOINT_STATE: Layout = (
    ("header", HEADER), ("name", "string[]"), ("position", "float64[]"),
    ("velocity", "float64[]"), ("effort", "float64[]"))
