"""Recording a batch simulation on sim time: the bag starts at sim time 0 and lasts the run.

The recorder (``rig record --use-sim-time``, as a user runs it) subscribes to
the rig's topics before the simulator exists; the simulator then runs a
schedule in batch mode (as fast as its subscribers take). The bag must hold
every block and every /clock from the first one, stamped in sim time: a
block's log time is the sim time at which it was received, so within one
block period of its own header stamp. Timeouts are safeguards, never speed
assertions.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from rig_nodes.bag import BagReader, read_metadata_file
from rig_nodes.paths import CONFIG_DIR
from rig_nodes.ros_env import venv_python

SIM_S = 3.0                    # sim duration of the run
BLOCK_S = 0.1                  # block period: 2000 samples at 20 kHz (config/simulator.yaml)
BLOCKS = round(SIM_S / BLOCK_S)
BLOCK_TOPICS = ("/rig/probes", "/rig/bearing_forces", "/rig/shaft_block", "/rig/shafts")


def stamp_ns(raw: bytes, type_name: str) -> int:
    from rclpy.serialization import deserialize_message

    from rig_nodes.nodes.bag_ros import message_class
    msg = deserialize_message(raw, message_class(type_name))
    t = msg.clock if type_name == "rosgraph_msgs/msg/Clock" else msg.header.stamp
    return t.sec * 1_000_000_000 + t.nanosec


@pytest.fixture
def recorded(spawn, tmp_path):
    """A bag of a SIM_S batch run-up recorded on sim time; (bag, recorder's stderr)."""
    bag = tmp_path / "bag"
    rig = Path(venv_python()).parent / "rig"
    recorder = spawn([rig, "record", "-o", bag, "--use-sim-time"], name="rig-record")
    recorder.wait_for_output("ready: recording", stream="stderr")
    sim = spawn.module("rig_nodes.nodes.simulator", "--ros-args", "--params-file",
                       str(CONFIG_DIR / "simulator.yaml"), "-p", "realtime:=false",
                       "-p", f"duration_s:={SIM_S}", "-p", "schedule:=runup",
                       "-p", "min_subscribers:=1", name="simulator")
    assert sim.popen.wait(timeout=120) == 0, sim.logs()
    # The simulator waited for the recorder to acknowledge everything before exiting.
    assert recorder.stop() == 130 and recorder.signals_sent == ["SIGINT"]
    return bag, recorder.stderr()


def test_batch_run_is_recorded_from_sim_time_0_on_sim_time(recorded):
    bag, log = recorded
    from rig_nodes.contract import WIRING
    assert f"ready: recording {len(WIRING)} topics" in log and "on sim time" in log
    with BagReader(bag) as reader:
        assert reader.complete
        messages = list(reader.messages())
        topics = reader.topics
    by_topic = {t: [m for m in messages if m.topic == t] for t in topics}

    # Every /clock, from the first block on: T, 2T, ..., SIM_S; its log time is its value.
    clock = by_topic["/clock"]
    values = [stamp_ns(m.data, "rosgraph_msgs/msg/Clock") for m in clock]
    assert values == [round(k * BLOCK_S * 1e9) for k in range(1, BLOCKS + 1)]
    assert [m.log_time_ns for m in clock] == values

    # Every block, each logged within one block period of its own stamp (sim time).
    for topic in BLOCK_TOPICS:
        blocks = by_topic[topic]
        assert len(blocks) == BLOCKS, topic
        stamps = [stamp_ns(m.data, topics[topic].type_name) for m in blocks]
        late = [(m.log_time_ns - s) / 1e9 for m, s in zip(blocks, stamps)]
        assert all(-BLOCK_S - 1e-9 <= d <= BLOCK_S + 1e-9 for d in late), f"{topic}: {late}"
        assert blocks[0].log_time_ns <= BLOCK_S * 1e9, topic
    print("first log times (sim s): " + ", ".join(
        f"{t} {by_topic[t][0].log_time_ns / 1e9:.3f}" for t in ("/clock", *BLOCK_TOPICS)))

    # The bag is stamped and sized in sim time: starts at 0, lasts the run.
    meta = read_metadata_file(bag)
    assert meta.starting_time_ns <= BLOCK_S * 1e9
    assert meta.duration_ns / 1e9 == pytest.approx(SIM_S, abs=BLOCK_S)
    assert [m.log_time_ns for m in messages] == sorted(m.log_time_ns for m in messages)
    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        assert (reader.duration - 1) / 1e9 == pytest.approx(SIM_S, abs=BLOCK_S)
        assert {c.topic: c.msgcount for c in reader.connections}["/clock"] == BLOCKS
