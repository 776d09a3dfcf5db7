"""The ROS glue of recorder and player: QoS conversion and --ros-args building."""

from __future__ import annotations

import pytest

from rig_nodes.bag import INFINITE_NS, QosProfile


@pytest.mark.parametrize("profile", [
    QosProfile(),
    QosProfile(history="keep_all", depth=1, reliability="best_effort",
               durability="transient_local", deadline_ns=2_500_000_000, lifespan_ns=10**10,
               liveliness="manual_by_topic", liveliness_lease_duration_ns=3 * 10**9,
               avoid_ros_namespace_conventions=True),
])
def test_qos_survives_the_trip_through_rclpy(profile):
    from rig_nodes.nodes.bag_ros import bag_qos, rclpy_qos
    assert bag_qos(rclpy_qos(profile)) == profile


def test_discovered_publisher_qos_is_recorded_as_rosbag2_does(rclpy_node):
    """What discovery reports for a default publisher: history unknown, infinite durations."""
    from std_msgs.msg import String

    from rig_nodes.nodes.bag_ros import bag_qos, type_hash_text
    rclpy_node.create_publisher(String, "/qos_probe", 10)
    info, = rclpy_node.get_publishers_info_by_topic("/qos_probe")
    recorded = bag_qos(info.qos_profile)
    assert (recorded.history, recorded.depth, recorded.reliability, recorded.durability) == \
        ("unknown", 0, "reliable", "volatile")
    assert recorded.deadline_ns == recorded.lifespan_ns == INFINITE_NS
    from rig_nodes.bag import load_definition
    assert type_hash_text(info.topic_type_hash) == load_definition("std_msgs/msg/String").type_hash


@pytest.mark.parametrize("value", ["/tmp/my bag", "123", "true", "it's", "a: b", "[x]"])
def test_ros_arguments_keep_strings_strings(ros_domain_id, value):
    import rclpy
    from rcl_interfaces.msg import ParameterDescriptor
    from rclpy.signals import SignalHandlerOptions

    from rig_nodes.nodes.bag_ros import ros_arguments
    argv = ros_arguments("prog", {"bag": value, "rate": 2.0, "loop": True, "topics": ["/a", "/b"]})
    context = rclpy.Context()
    rclpy.init(args=argv, context=context, domain_id=ros_domain_id,
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = rclpy.create_node("args_probe", context=context)
        dynamic = ParameterDescriptor(dynamic_typing=True)
        got = {name: node.declare_parameter(name, None, dynamic).value
               for name in ("bag", "rate", "loop", "topics")}
        node.destroy_node()
    finally:
        context.try_shutdown()
    assert got == {"bag": value, "rate": 2.0, "loop": True, "topics": ["/a", "/b"]}
