"""BagWriter output checked by independent readers: rosbags, the mcap library, YAML.

rosbags' AnyReader builds its types from the schemas in our bag (no default
typestore), recomputes each RIHS01 hash from them and compares it with the
``type_description_hash`` we stored -- so it checks definition text and hash
together -- then decodes the CDR that rclpy produced.
"""

from __future__ import annotations

import pytest
import yaml

from rig_nodes.bag import BagReader, WriterOptions
from rig_nodes.bag.metadata import NO_START_NS

from bag_fixtures import HAS_SAMPLE_BLOCK, T0_NS, TOPICS, make_messages, write_bag

N = 30  # messages per topic


@pytest.fixture(scope="module")
def messages():
    return make_messages(N)


@pytest.fixture(scope="module", params=["none", "lz4", "zstd"])
def bag(request, tmp_path_factory, messages):
    path = tmp_path_factory.mktemp(request.param) / "run1"
    return write_bag(path, messages, WriterOptions(compression=request.param, chunk_size=4096))


def test_layout_is_rosbag2s(bag):
    assert sorted(p.name for p in bag.iterdir()) == ["metadata.yaml", "run1_0.mcap"]


def test_rosbags_reads_types_counts_times_and_values(bag, messages):
    from rosbags.highlevel import AnyReader
    with AnyReader([bag]) as reader:   # no default typestore: types come from our schemas
        connections = {c.topic: c for c in reader.connections}
        assert {t: (c.msgtype, c.msgcount) for t, c in connections.items()} == \
            {topic: (type_name, N) for topic, type_name, _, _ in TOPICS}
        got = [(c.topic, t, reader.deserialize(raw, c.msgtype))
               for c, t, raw in reader.messages()]
    assert [(topic, t) for topic, t, _ in got] == [(m.topic, m.log_time_ns) for m in messages]
    for (topic, _, decoded), written in zip(got, messages):
        if topic == "/chatter":
            assert decoded.data == written.value
        elif topic == "/rig/shafts":
            assert list(decoded.name) == ["lp", "hp"]
            assert tuple(decoded.position) == pytest.approx(written.value, abs=0)
        elif topic == "/clock":
            assert decoded.clock.sec * 1_000_000_000 + decoded.clock.nanosec == written.value
        else:
            assert (decoded.sequence, decoded.data[-1]) == written.value


def test_metadata_yaml_has_rosbag2_v9_fields(bag, messages):
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    first, last = messages[0].log_time_ns, messages[-1].log_time_ns
    assert info["version"] == 9
    assert info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["run1_0.mcap"]
    assert info["message_count"] == N * len(TOPICS)
    assert info["starting_time"] == {"nanoseconds_since_epoch": first}
    assert info["duration"] == {"nanoseconds": last - first}
    assert info["files"] == [{"path": "run1_0.mcap",
                              "starting_time": {"nanoseconds_since_epoch": first},
                              "duration": {"nanoseconds": last - first},
                              "message_count": N * len(TOPICS)}]
    assert info["compression_format"] == "" and info["compression_mode"] == ""
    assert info["custom_data"] is None and info["ros_distro"] == "jazzy"
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert set(topics) == {topic for topic, _, _, _ in TOPICS}
    for topic, type_name, _, qos in TOPICS:
        meta = topics[topic]["topic_metadata"]
        assert topics[topic]["message_count"] == N
        assert (meta["type"], meta["serialization_format"]) == (type_name, "cdr")
        assert meta["type_description_hash"].startswith("RIHS01_")
        assert len(meta["type_description_hash"]) == 7 + 64
        assert meta["offered_qos_profiles"] == [q.to_dict() for q in qos]
    clock_qos = topics["/clock"]["topic_metadata"]["offered_qos_profiles"][0]
    # rmw strings (format 9), infinite durations as RMW_DURATION_INFINITE
    assert clock_qos["durability"] == "transient_local" and clock_qos["history"] == "unknown"
    assert clock_qos["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert clock_qos["lifespan"] == {"sec": 10, "nsec": 0}


def test_mcap_library_validates_summary_and_records(bag, messages):
    from mcap.reader import make_reader
    with open(bag / "run1_0.mcap", "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        summary = reader.get_summary()
        assert (header.profile, header.library.startswith("rig_nodes")) == ("ros2", True)
        stats = summary.statistics
        assert stats.message_count == len(messages)
        assert (stats.message_start_time, stats.message_end_time) == \
            (messages[0].log_time_ns, messages[-1].log_time_ns)
        assert stats.chunk_count == len(summary.chunk_indexes) > 1
        by_topic = {c.topic: c for c in summary.channels.values()}
        for topic, type_name, _, _ in TOPICS:
            channel = by_topic[topic]
            schema = summary.schemas[channel.schema_id]
            assert (schema.name, schema.encoding, channel.message_encoding) == \
                (type_name, "ros2msg", "cdr")
            assert set(channel.metadata) == {"offered_qos_profiles", "topic_type_hash"}
            assert stats.channel_message_counts[channel.id] == N
        records = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
        decoded = [(c.topic, m.log_time, m.publish_time, bytes(m.data))
                   for _, c, m in reader.iter_messages(log_time_order=True)]
    assert [(m.topic, m.log_time_ns, m.log_time_ns + 7, m.data) for m in messages] == decoded
    # Written after opening and again before closing, like rosbag2; the last one is final.
    assert len(records) == 2 and all(r.metadata["ROS_DISTRO"] == "jazzy" for r in records)
    final = yaml.safe_load(records[-1].metadata["serialized_metadata"])
    on_disk = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert final == on_disk
    assert yaml.safe_load(records[0].metadata["serialized_metadata"])["message_count"] == 0


def test_channel_qos_metadata_is_the_yaml_rosbag2_writes(bag):
    from mcap.reader import make_reader
    with open(bag / "run1_0.mcap", "rb") as f:
        channels = {c.topic: c for c in make_reader(f).get_summary().channels.values()}
    text = channels["/clock"].metadata["offered_qos_profiles"]
    assert text.startswith("- history: unknown\n  depth: 0\n  reliability: reliable\n")
    assert "  deadline:\n    sec: 9223372036\n    nsec: 854775807\n" in text
    assert yaml.safe_load(text)[0]["durability"] == "transient_local"


def test_bag_reader_agrees_with_what_was_written(bag, messages):
    with BagReader(bag) as reader:
        assert reader.complete and not reader.damage
        got = list(reader.messages())
        assert {t: i.message_count for t, i in reader.topics.items()} == \
            {topic: N for topic, _, _, _ in TOPICS}
        assert reader.metadata.message_count == len(messages)
    assert [(m.topic, m.type_name, m.data, m.log_time_ns, m.publish_time_ns) for m in got] == \
        [(m.topic, m.type_name, m.data, m.log_time_ns, m.log_time_ns + 7) for m in messages]


def test_topic_filter_and_start_time(bag, messages):
    start = T0_NS + (N // 2) * 10_000_000
    with BagReader(bag) as reader:
        got = [(m.topic, m.log_time_ns) for m in reader.messages(["/clock", "/chatter"], start)]
    assert got == [(m.topic, m.log_time_ns) for m in messages
                   if m.topic in ("/clock", "/chatter") and m.log_time_ns >= start]
    assert len(got) == 2 * (N - N // 2)


def test_unknown_topic_filter_names_the_topics_the_bag_has(bag):
    from rig_nodes.errors import RigError
    with BagReader(bag) as reader, pytest.raises(RigError, match=r"/nope.*/chatter"):
        list(reader.messages(["/nope"]))


def test_log_time_order_across_overlapping_chunks(tmp_path):
    """Chunks whose time ranges overlap still come out merged in log-time order."""
    from mcap.reader import make_reader
    messages = make_messages(12)
    # Receive times out of order (as with several DDS threads): swap neighbours.
    shuffled = [m for pair in zip(messages[1::2], messages[0::2]) for m in pair]
    bag = write_bag(tmp_path / "ooo", shuffled, flush_every=5)
    with BagReader(bag) as reader:
        got = [m.log_time_ns for m in reader.messages()]
    with open(bag / "ooo_0.mcap", "rb") as f:
        expected = [m.log_time for _, _, m in make_reader(f).iter_messages(log_time_order=True)]
    assert got == expected == sorted(m.log_time_ns for m in messages)


def test_empty_bag_metadata_matches_rosbag2(tmp_path):
    from rig_nodes.bag import BagWriter
    with BagWriter(tmp_path / "empty") as bag:
        bag.add_topic("/chatter", "std_msgs/msg/String")
    info = yaml.safe_load((tmp_path / "empty" / "metadata.yaml").read_text())
    info = info["rosbag2_bagfile_information"]
    assert (info["message_count"], info["duration"]["nanoseconds"]) == (0, 0)
    assert info["starting_time"]["nanoseconds_since_epoch"] == NO_START_NS
    with BagReader(tmp_path / "empty") as reader:
        assert list(reader.messages()) == [] and reader.topics["/chatter"].message_count == 0


@pytest.mark.skipif(not HAS_SAMPLE_BLOCK, reason="rig_interfaces not installed yet")
def test_sample_block_is_in_the_bag(bag):
    with BagReader(bag) as reader:
        info = reader.topics["/rig/probes"]
    assert info.definition.encoding == "ros2msg"
    assert "float64[] data" in info.definition.text
    assert "MSG: std_msgs/Header" in info.definition.text


def test_timestamped_names_follow_rosbag2_and_never_collide(tmp_path):
    from datetime import datetime

    from rig_nodes.bag import timestamped_bag_path
    when = datetime(2025, 3, 4, 5, 6, 7)
    first = timestamped_bag_path(tmp_path, when)
    assert first.name == "rig_2025_03_04-05_06_07"
    first.mkdir()
    assert timestamped_bag_path(tmp_path, when).name == "rig_2025_03_04-05_06_07-1"
