"""``rig record`` and ``rig replay`` as a user runs them: Ctrl-C, and options out of bounds.

Each command is the console script spawned in its own process group, exactly
as the README writes it. Ctrl-C is SIGINT to the process group (what a
terminal sends); the tests wait for the command's readiness line or for data,
never a fixed time, and check the exit code (130), that nothing was printed
as a traceback, that no process of the group is left, and the bag. Timeouts
are safeguards against hangs.
"""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

from rig_nodes.bag import BagReader, BagWriter, read_metadata_file
from rig_nodes.paths import CONFIG_DIR
from rig_nodes.ros_env import venv_python

RIG = Path(venv_python()).parent / "rig"
T0_NS = 1_800_000_000_000_000_000
TICK_NS = 20_000_000                    # 50 messages per second of bag time


def chatter(i: int) -> bytes:
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String
    data = serialize_message(String(data=f"tick {i}"))
    return data + b"\0" * (-len(data) % 4)


def make_bag(path: Path, ticks: int, early_only: int = 0) -> Path:
    """``/chatter`` every tick; ``/early`` (also String) on the first ``early_only`` ticks."""
    with BagWriter(path) as bag:
        ids = {t: bag.add_topic(t, "std_msgs/msg/String") for t in ("/chatter", "/early")}
        for i in range(ticks):
            bag.write(ids["/chatter"], chatter(i), T0_NS + i * TICK_NS)
            if i < early_only:
                bag.write(ids["/early"], chatter(i), T0_NS + i * TICK_NS + 1)
    return path


def interrupt(child) -> int:
    """Ctrl-C: SIGINT to the process group; the exit code."""
    os.killpg(child.pid, signal.SIGINT)
    child.signals_sent.append("SIGINT")
    code = child.popen.wait(timeout=30)
    assert not child._group_alive(), f"{child.describe()} left processes behind"
    return code


def assert_clean_stop(child, code: int) -> None:
    assert code == 130, child.logs()
    assert "Traceback" not in child.stderr() + child.stdout(), child.logs()


def rosbags_counts(bag: Path) -> dict[str, int]:
    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        counted: dict[str, int] = {}
        for connection, _, _ in reader.messages():
            counted[connection.topic] = counted.get(connection.topic, 0) + 1
        assert counted == {c.topic: c.msgcount for c in reader.connections if c.msgcount}
        return counted


# -- rig record --------------------------------------------------------------------------

def test_ctrl_c_of_rig_record_at_start_up_closes_an_empty_bag(spawn, tmp_path):
    bag = tmp_path / "bag"
    record = spawn([RIG, "record", "-o", bag, "--topics", "/rig/probes"], name="rig-record")
    record.wait_for_output("ready: recording 1 topics", stream="stderr")
    assert_clean_stop(record, interrupt(record))
    assert "stopped by SIGINT" in record.stderr()
    with BagReader(bag) as reader:
        assert reader.complete and reader.message_count == 0
    assert rosbags_counts(bag) == {}


def test_ctrl_c_of_rig_record_mid_run_closes_the_bag_whole(spawn, spin_until, tmp_path):
    bag = tmp_path / "bag"
    record = spawn([RIG, "record", "-o", bag], name="rig-record")
    record.wait_for_output("ready: recording", stream="stderr")
    sim = spawn.module("rig_nodes.nodes.simulator", "--ros-args", "--params-file",
                       str(CONFIG_DIR / "simulator.yaml"), "-p", "realtime:=true",
                       "-p", "realtime_rate:=2.0", "-p", "min_subscribers:=1",
                       name="simulator")
    sim.wait_for_output("ready:", stream="stderr")

    def recorded_blocks() -> int:   # metadata.yaml is refreshed while recording
        meta = read_metadata_file(bag)
        return next((t.message_count for t in meta.topics if t.name == "/rig/probes"), 0)
    spin_until(lambda: recorded_blocks() >= 5, timeout=60,
               what="5 blocks in the bag's metadata.yaml", watch=[record, sim])
    assert_clean_stop(record, interrupt(record))
    with BagReader(bag) as reader:
        assert reader.complete
        blocks = list(reader.messages(["/rig/probes"]))
        counts = {name: t.message_count for name, t in reader.topics.items()
                  if t.message_count}
    assert rosbags_counts(bag) == counts
    # Subscribed before the simulator existed: the bag has its blocks from the first one.
    from rig_nodes.msgs import decode_sample_block
    sequences = [decode_sample_block(m.data, "probes").sequence for m in blocks]
    assert sequences == list(range(len(sequences))) and len(sequences) >= 5


@pytest.mark.parametrize("args, message", [
    (["--topics", "rig/probes"], "--topics = ['rig/probes']: 'rig/probes' is not a full "
                                 "topic name"),
    (["--topics", "/rig/pro bes"], "is not a full topic name"),
])
def test_rig_record_refuses_bad_options(spawn, tmp_path, args, message):
    record = spawn([RIG, "record", "-o", tmp_path / "bag", *args], name="rig-record")
    assert record.popen.wait(timeout=60) == 2
    lines = [line for line in record.stderr().splitlines() if line.strip()]
    assert lines == [lines[0]] and lines[0].startswith("rig record: error: ") and \
        message in lines[0], record.logs()
    assert not (tmp_path / "bag").exists()


def test_rig_record_never_overwrites_a_bag(spawn, tmp_path):
    make_bag(tmp_path / "bag", 3)
    record = spawn([RIG, "record", "-o", tmp_path / "bag"], name="rig-record")
    assert record.popen.wait(timeout=60) == 2
    assert "rig record: error: bag" in record.stderr() and "already exists" in record.stderr()


# -- rig replay --------------------------------------------------------------------------

def test_ctrl_c_of_rig_replay_at_start_up_stops_at_once(spawn, tmp_path):
    bag = make_bag(tmp_path / "bag", 50)
    replay = spawn([RIG, "replay", bag, "--wait-for-subscribers", "1"], name="rig-replay")
    replay.wait_for_output("ready: playing 50 messages on 2 topics", stream="stderr")
    assert_clean_stop(replay, interrupt(replay))
    assert "stopped by SIGINT: played 0 messages" in replay.stderr()


def test_ctrl_c_of_rig_replay_mid_run_stops_it(spawn, spin_until, rclpy_node, tmp_path):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String
    ticks = 500                                            # 10 s of bag time
    bag = make_bag(tmp_path / "bag", ticks)
    got = []
    rclpy_node.create_subscription(String, "/chatter", lambda m: got.append(m.data),
                                   QoSProfile(depth=1000,
                                              reliability=ReliabilityPolicy.RELIABLE))
    replay = spawn([RIG, "replay", bag, "--topics", "/chatter", "--wait-for-subscribers", "1"],
                   name="rig-replay")
    spin_until(lambda: len(got) >= 10, timeout=60, what="10 replayed messages",
               watch=[replay])
    assert_clean_stop(replay, interrupt(replay))
    assert got[:10] == [f"tick {i}" for i in range(10)] and len(got) < ticks
    played = int(replay.stderr().split("stopped by SIGINT: played ")[1].split()[0])
    assert len(got) <= played < ticks


@pytest.mark.parametrize("args, message", [
    (["--start", "1e9"], "--start = 1000000000.0: beyond the end of bag"),
    (["--start", "1.5"], "--start = 1.5: beyond the end of bag"),
    (["--start", "0.5", "--topics", "/early"], "--start = 0.5: no message of /early at or "
                                               "after it"),
    (["--rate", "0"], "--rate = 0.0: must be a finite number > 0 and <= 1000"),
    (["--rate", "1e4"], "--rate = 10000.0: must be a finite number > 0 and <= 1000"),
    (["--rate", "nan"], "--rate = nan: must be a finite number"),
    (["--topics", "/nope"], "--topics = ['/nope']: not in bag"),
    (["--topics", "chatter"], "--topics = ['chatter']: 'chatter' is not a full topic name"),
    (["--clock-rate", "-5"], "--clock-rate = -5.0: must be a finite number > 0"),
    (["--wait-for-subscribers", "5000"], "--wait-for-subscribers = 5000: must be an integer"),
    (["--delay", "1e7"], "--delay = 10000000.0: must be a finite number >= 0 and <= 3600"),
])
def test_rig_replay_options_out_of_bounds_name_option_value_and_bound(spawn, tmp_path, args,
                                                                       message):
    bag = make_bag(tmp_path / "bag", 50, early_only=10)     # 0.98 s; /early up to 0.18 s
    replay = spawn([RIG, "replay", bag, *args], name="rig-replay")
    assert replay.popen.wait(timeout=60) == 2
    lines = [line for line in replay.stderr().splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("rig replay: error: "), replay.logs()
    assert message in lines[0], replay.logs()
    if "beyond the end" in message:
        assert "whose duration is 0.980 s; allowed 0 .. 0.980 s" in lines[0]
    if "not in bag" in message:
        assert "it has /chatter, /early" in lines[0]
