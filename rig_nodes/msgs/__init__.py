"""The rig's messages as CDR bytes, without ROS: one codec for every node and tool.

ROS 2 sends XCDR1 little-endian bytes; a raw subscription hands them over and
``publisher.publish(bytes)`` sends them as they are, so the hot paths skip
rclpy's message objects.  No ROS import here: tests/unit/msgs/test_msgs_cdr.py
checks every layout against rclpy's serializer.

    cdr.py            CdrReader / CdrWriter (alignment, bounds checks), decode / encode
    layouts.py        field layouts and type names of the rig's messages
    sample_block.py   SampleBlockEncoder (simulator), decode_sample_block -> SampleBlockData
    order_tracks.py   OrderTrackArrayEncoder (analyzer), decode_order_track_array (viewer)
    shafts.py         decode_keyphasor_events -> KeyphasorData, decode_joint_state
    schedule_state.py decode_schedule_name
    stamps.py         Header stamps <-> ns <-> s

Every ``decode_*`` raises `RigError` naming the message, the field, the value
and what is allowed, so a caller can count the message as malformed and go on.
"""

from rig_nodes.msgs.cdr import CdrReader, CdrWriter, decode, encode
from rig_nodes.msgs.layouts import (
                                    JOINT_STATE,
                                    JOINT_STATE_TYPE,
                                    KEYPHASOR_EVENTS,
                                    KEYPHASOR_EVENTS_TYPE,
                                    ORDER_TRACK,
                                    ORDER_TRACK_ARRAY,
                                    ORDER_TRACK_ARRAY_TYPE,
                                    ORDER_TRACK_ARRAY_V1,
                                    ORDER_TRACK_V1,
                                    SAMPLE_BLOCK,
                                    SAMPLE_BLOCK_TYPE,
                                    SCHEDULE_STATE,
                                    SCHEDULE_STATE_TYPE,
)
from rig_nodes.msgs.order_tracks import (
                                    TRACK_FLOATS,
                                    OrderTrackArrayData,
                                    OrderTrackArrayEncoder,
                                    OrderTrackRow,
                                    decode_order_track_array,
                                    order_track_array_values,
)
from rig_nodes.msgs.sample_block import (
                                    SampleBlockData,
                                    SampleBlockEncoder,
                                    decode_sample_block,
                                    sample_block_values,
)
from rig_nodes.msgs.schedule_state import decode_schedule_name
from rig_nodes.msgs.shafts import (
                                    JointStateData,
                                    KeyphasorData,
                                    decode_joint_state,
                                    decode_keyphasor_events,
                                    joint_state_values,
                                    keyphasor_values,
)
from rig_nodes.msgs.stamps import stamp_fields

__all__ = [
    "CdrReader", "CdrWriter", "JOINT_STATE", "JOINT_STATE_TYPE", "JointStateData",
    "KEYPHASOR_EVENTS", "KEYPHASOR_EVENTS_TYPE", "KeyphasorData", "ORDER_TRACK",
    "ORDER_TRACK_ARRAY", "ORDER_TRACK_ARRAY_TYPE", "ORDER_TRACK_ARRAY_V1", "ORDER_TRACK_V1",
    "OrderTrackArrayData",
    "OrderTrackArrayEncoder", "OrderTrackRow", "SAMPLE_BLOCK", "SAMPLE_BLOCK_TYPE",
    "SCHEDULE_STATE", "SCHEDULE_STATE_TYPE", "SampleBlockData", "SampleBlockEncoder",
    "TRACK_FLOATS", "decode", "decode_joint_state", "decode_keyphasor_events",
    "decode_order_track_array", "decode_sample_block", "decode_schedule_name", "encode",
    "joint_state_values", "keyphasor_values", "order_track_array_values",
    "sample_block_values", "stamp_fields",
]
