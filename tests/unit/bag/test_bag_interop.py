"""BagReader on bags other writers made: rosbags' rosbag2 writer, an unchunked MCAP."""

from __future__ import annotations

from rig_nodes.bag import BagReader

from bag_fixtures import TOPICS, make_messages


def test_reads_a_bag_written_by_rosbags(tmp_path):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    typestore = get_typestore(Stores.ROS2_JAZZY)
    messages = [m for m in make_messages(10) if m.topic != "/rig/probes"]  # not in its store
    with Writer(tmp_path / "theirs", version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {topic: writer.add_connection(topic, type_name, typestore=typestore)
                       for topic, type_name, _, _ in TOPICS if topic != "/rig/probes"}
        for m in messages:
            writer.write(connections[m.topic], m.log_time_ns, m.data)
    with BagReader(tmp_path / "theirs") as reader:
        assert reader.complete
        assert {t: (i.type_name, i.message_count) for t, i in reader.topics.items()} == \
            {topic: (type_name, 10) for topic, type_name, _, _ in TOPICS
             if topic != "/rig/probes"}
        got = [(m.topic, m.data, m.log_time_ns) for m in reader.messages()]
    assert got == [(m.topic, m.data, m.log_time_ns) for m in messages]


def test_reads_an_unchunked_mcap_file(tmp_path):
    """rosbag2's 'fastwrite' preset writes messages outside chunks."""
    from mcap.writer import Writer
    messages = make_messages(5)
    path = tmp_path / "fast.mcap"
    with open(path, "wb") as f:
        writer = Writer(f, use_chunking=False)
        writer.start(profile="ros2", library="test")
        channels = {}
        for topic, type_name, _, _ in TOPICS:
            schema = writer.register_schema(type_name, "ros2msg", b"")
            channels[topic] = writer.register_channel(topic, "cdr", schema)
        for m in reversed(messages):   # written newest first: the reader must sort
            writer.add_message(channels[m.topic], m.log_time_ns, m.data, m.log_time_ns)
        writer.finish()
    with BagReader(path) as reader:
        got = [(m.topic, m.type_name, m.data) for m in reader.messages()]
        assert reader.complete and reader.message_count == len(messages)
    assert got == [(m.topic, m.type_name, m.data) for m in messages]
