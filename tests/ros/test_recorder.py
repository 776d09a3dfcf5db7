"""Recorder node end to end: a publisher process -> recorder process -> bag on disk.

The publisher serializes each message once, publishes those bytes and writes
them to a file, so the test can compare the bag byte for byte with what went
out. Timeouts are safeguards against hangs, never speed assertions.
"""

from __future__ import annotations

import os
import pickle
import signal
import textwrap
import time
import warnings
from pathlib import Path

import pytest

from rig_nodes.bag import BagReader
from rig_nodes.ros_env import venv_python

PUBLISHER = textwrap.dedent('''
    """Publish COUNT messages per topic at RATE Hz (COUNT 0: until stopped); log the bytes."""
    import pickle, signal, sys, time
    import rclpy, rclpy.signals
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import serialize_message
    from rig_interfaces.msg import SampleBlock
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    out_path, count, rate, topics = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4:]
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node("bag_test_publisher")
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    types = {"/chatter": String, "/rig/shafts": JointState, "/rig/probes": SampleBlock}
    pubs = {t: node.create_publisher(types[t], t, qos) for t in topics}

    def make(topic, i):
        if topic == "/chatter":
            return String(data=f"hello {i}")
        if topic == "/rig/shafts":
            m = JointState(name=["lp", "hp"], position=[0.1 * i, 0.2 * i],
                           velocity=[300.0, 450.0], effort=[0.0, 0.0])
        else:  # a probe block as the simulator sends it: 200 samples x 8 channels
            m = SampleBlock(sequence=i, sample_period=5e-5, n_samples=200,
                            channel_names=[f"P{k}_{a}" for k in range(4) for a in "xy"],
                            units=["um"] * 8, data=[float(i + k) for k in range(1600)])
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(i * 10_000_000, 10**9)
        return m

    while any(p.get_subscription_count() == 0 for p in pubs.values()):
        time.sleep(0.02)   # the recorder has not subscribed yet
    print("SUBSCRIBED", flush=True)
    sent = {t: [] for t in topics}
    t0, i = time.monotonic(), 0
    while not stop and (count == 0 or i < count):
        for topic, pub in pubs.items():
            data = serialize_message(make(topic, i))
            pub.publish(data)
            sent[topic].append((time.time_ns(), data))
        i += 1
        time.sleep(max(0.0, t0 + i / rate - time.monotonic()))
    with open(out_path, "wb") as f:
        pickle.dump(sent, f)
    for pub in pubs.values():   # a stopped run's recorder may be gone: do not wait long
        pub.wait_for_all_acked(rclpy.duration.Duration(seconds=0.5 if stop else 5))
    print("DONE", i, flush=True)
''')

TOPICS = ["/chatter", "/rig/shafts", "/rig/probes"]


@pytest.fixture
def publisher_script(tmp_path):
    path = tmp_path / "publisher.py"
    path.write_text(PUBLISHER)
    return path


def diagnostics_counts(rclpy_node):
    """Latest per-topic counts the recorder reported on /diagnostics."""
    from diagnostic_msgs.msg import DiagnosticArray
    latest: dict[str, int] = {}

    def on_diagnostics(msg):
        for status in msg.status:
            if status.name.endswith("rig_recorder"):   # the node's fully qualified name
                latest.clear()
                latest.update({kv.key: kv.value for kv in status.values})
    rclpy_node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 10)
    return latest


def on_the_wire(data: bytes) -> bytes:
    """DDS delivers a serialized payload padded with zeros to a multiple of 4 bytes."""
    return data + b"\0" * (-len(data) % 4)


def read_bag(path: Path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with BagReader(path) as reader:
            messages = list(reader.messages())
            complete, topics = reader.complete, reader.topics
    return messages, complete, topics, [str(w.message) for w in caught]


def test_bag_holds_exactly_what_was_published_and_closes_on_sigint(
        spawn, spin_until, rclpy_node, publisher_script, tmp_path):
    bag = tmp_path / "bag"
    recorder = spawn.module("rig_nodes.nodes.recorder", "--ros-args", "-p", f"output:={bag}",
                            "-p", f"topics:=[{', '.join(TOPICS)}]",
                            "-p", "diagnostics_period:=0.2", name="recorder")
    counts = diagnostics_counts(rclpy_node)
    publisher = spawn.script(publisher_script, str(tmp_path / "sent.pkl"), "150", "200",
                             *TOPICS, name="publisher")
    publisher.wait_for_output("DONE", timeout=60)
    spin_until(lambda: all(counts.get(f"count {t}") == "150" for t in TOPICS), timeout=30,
               what="the recorder's /diagnostics to report 150 messages per topic",
               watch=[recorder])
    assert int(counts["messages_lost"]) == 0 and int(counts["bytes_written"]) > 150 * 12_800

    assert recorder.stop() == 0 and recorder.signals_sent == ["SIGINT"]
    assert "closed, 450 messages on 3 topics" in recorder.stderr()

    sent = pickle.loads((tmp_path / "sent.pkl").read_bytes())
    messages, complete, topics, warned = read_bag(bag)
    assert complete and not warned and (bag / "metadata.yaml").exists()
    for topic in TOPICS:
        recorded = [m for m in messages if m.topic == topic]
        assert [m.data for m in recorded] == [on_the_wire(data) for _, data in sent[topic]]
        # log time = receive time, publish time = the publisher's source timestamp
        assert all(m.publish_time_ns <= m.log_time_ns for m in recorded)
        assert topics[topic].offered_qos[0].reliability == "reliable"
    assert [m.log_time_ns for m in messages] == sorted(m.log_time_ns for m in messages)
    from rosbags.highlevel import AnyReader
    with AnyReader([bag]) as reader:   # the SampleBlock schema is in the bag itself
        assert {c.topic: c.msgcount for c in reader.connections} == {t: 150 for t in TOPICS}
        probe = next(c for c in reader.connections if c.topic == "/rig/probes")
        last = list(reader.messages([probe]))[-1]
        block = reader.deserialize(last[2], probe.msgtype)
    assert (block.sequence, block.n_samples, block.data[-1]) == (149, 200, 149.0 + 1599)


def test_kill_9_leaves_a_bag_rosbags_opens_missing_at_most_about_a_second(
        spawn, spin_until, rclpy_node, publisher_script, tmp_path):
    bag = tmp_path / "bag"
    rig = Path(venv_python()).parent / "rig"   # the console script, as a user runs it
    recorder = spawn([rig, "record", "-o", bag, "--topics", "/rig/probes"], name="rig-record")
    counts = diagnostics_counts(rclpy_node)
    publisher = spawn.script(publisher_script, str(tmp_path / "sent.pkl"), "0", "200",
                             "/rig/probes", name="publisher")
    publisher.wait_for_output("SUBSCRIBED", timeout=60)
    spin_until(lambda: int(counts.get("count /rig/probes", 0)) >= 300, timeout=60,
               what="300 recorded blocks", watch=[recorder, publisher])
    killed_at = time.time_ns()
    os.killpg(recorder.pid, signal.SIGKILL)
    recorder.popen.wait(timeout=10)
    publisher.stop()

    messages, complete, _, warned = read_bag(bag)
    assert not complete and warned and all("byte" in w for w in warned)
    sent = pickle.loads((tmp_path / "sent.pkl").read_bytes())["/rig/probes"]
    # What is there is exactly the start of what was sent: no gap, no corruption.
    assert [m.data for m in messages] == [on_the_wire(data) for _, data in sent[:len(messages)]]
    sent_before_kill = [t for t, _ in sent if t <= killed_at]
    lost_s = (sent_before_kill[-1] - messages[-1].publish_time_ns) / 1e9
    print(f"kill -9: {len(messages)} blocks kept, the last {lost_s:.3f} s before the kill lost")
    assert len(messages) >= 300 and lost_s <= 1.0, f"{lost_s:.3f} s of blocks lost"

    # rosbags (like ros2 bag) needs metadata.yaml and a footer: both are there.
    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        seen = [(t, bytes(d)) for _, t, d in reader.messages()]
        said_count, said_duration = reader.message_count, reader.duration - 1
        said_topic = {c.topic: c.msgcount for c in reader.connections}
    assert [d for _, d in seen] == [m.data for m in messages]
    # metadata.yaml trails the file by at most about a second of data.
    assert said_topic == {"/rig/probes": said_count} and said_count <= len(seen)
    behind_s = (seen[-1][0] - seen[said_count - 1][0]) / 1e9
    duration_s = (seen[-1][0] - seen[0][0]) / 1e9
    print(f"kill -9: metadata.yaml says {said_count} of {len(seen)} messages, "
          f"{said_duration / 1e9:.3f} of {duration_s:.3f} s ({behind_s:.3f} s behind)")
    assert behind_s <= 1.0 and 0 <= duration_s - said_duration / 1e9 <= 1.0


@pytest.mark.parametrize("param, message", [
    ("compression:=gzip", "compression = 'gzip': must be one of none, lz4, zstd"),
    ("chunk_interval:=-1.0", "chunk_interval = -1.0: must be a finite number > 0"),
    ("queue_depth:=0", "queue_depth = 0: must be an integer >= 1"),
])
def test_bad_parameters_exit_2_naming_the_parameter(spawn, tmp_path, param, message):
    recorder = spawn.module("rig_nodes.nodes.recorder", "--ros-args", "-p",
                            f"output:={tmp_path / 'bag'}", "-p", param, name="recorder")
    assert recorder.popen.wait(timeout=30) == 2
    assert message in recorder.stderr()
    assert not (tmp_path / "bag").exists()


def test_unwritable_output_exits_2_naming_the_path(spawn, tmp_path):
    (tmp_path / "file").write_text("not a directory")
    recorder = spawn.module("rig_nodes.nodes.recorder", "--ros-args", "-p",
                            f"output:={tmp_path / 'file' / 'bag'}", name="recorder")
    assert recorder.popen.wait(timeout=30) == 2
    assert f"bag '{tmp_path / 'file' / 'bag'}': cannot be created" in recorder.stderr()


def test_sigterm_also_closes_the_bag_whole(spawn, tmp_path, rclpy_node, spin_until):
    from rclpy.duration import Duration
    from std_msgs.msg import String
    bag = tmp_path / "bag"
    pub = rclpy_node.create_publisher(String, "/sigterm_test", 10)
    recorder = spawn.module("rig_nodes.nodes.recorder", "--ros-args", "-p", f"output:={bag}",
                            name="recorder")
    recorder.wait_for_output("recording /sigterm_test", stream="stderr", timeout=60)
    spin_until(lambda: pub.get_subscription_count() > 0, what="the recorder matched",
               watch=[recorder])
    pub.publish(String(data="last words"))
    # Acknowledged: in the recorder's hands, so a SIGTERM now must not lose it.
    assert pub.wait_for_all_acked(Duration(seconds=30))
    os.killpg(recorder.pid, signal.SIGTERM)
    assert recorder.popen.wait(timeout=30) == 0
    assert "stopped by SIGTERM" in recorder.stderr()
    with BagReader(bag) as reader:
        assert reader.complete
        assert reader.topics["/sigterm_test"].message_count == 1
