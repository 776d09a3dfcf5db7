"""Deterministic test content for the bag tests: messages serialized by rclpy.

Shared by tests/unit/bag/test_bag*.py (imported by module name: pyproject.toml puts
tests/support on pytest's path). rclpy is used only to serialize; the bag core under
test never imports it.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path

from rig_nodes.bag import BagWriter, QosProfile, WriterOptions

T0_NS = 1_700_000_000_000_000_000   # a plausible epoch time, to exercise 64-bit stamps
HAS_SAMPLE_BLOCK = importlib.util.find_spec("rig_interfaces") is not None

RELIABLE = QosProfile(history="unknown", depth=0)          # as discovery reports a publisher
LATCHED = QosProfile(history="unknown", depth=0, durability="transient_local",
                     lifespan_ns=10_000_000_000)


@dataclass(frozen=True)
class Written:
    topic: str
    type_name: str
    data: bytes
    log_time_ns: int
    value: object        # what the payload should decode to (checked per type)


def _string(i: int):
    from std_msgs.msg import String
    text = f"message {i:04d} on /chatter"
    return String(data=text), text


def _joint_state(i: int):
    from sensor_msgs.msg import JointState
    msg = JointState(name=["lp", "hp"], position=[0.01 * i, 0.02 * i],
                     velocity=[100.0 + i, 150.0 + i], effort=[0.5, -0.5])
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 1000 * i
    return msg, (0.01 * i, 0.02 * i)


def _clock(i: int):
    from rosgraph_msgs.msg import Clock
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = divmod(5_000_000 * i, 1_000_000_000)
    return msg, 5_000_000 * i


def _sample_block(i: int):
    from rig_interfaces.msg import SampleBlock
    n_samples, channels = 20, ["D1_x", "D1_y", "D3_x", "D3_y"]
    data = [float(i * 1000 + k) for k in range(n_samples * len(channels))]
    msg = SampleBlock(sequence=i, sample_period=5e-5, channel_names=channels,
                      units=["um"] * len(channels), n_samples=n_samples, data=data)
    return msg, (i, data[-1])


# (topic, type, maker, offered QoS) -- the rig's topic names and types
TOPICS = [
    ("/chatter", "std_msgs/msg/String", _string, (RELIABLE,)),
    ("/rig/shafts", "sensor_msgs/msg/JointState", _joint_state, (RELIABLE, RELIABLE)),
    ("/clock", "rosgraph_msgs/msg/Clock", _clock, (LATCHED,)),
]
if HAS_SAMPLE_BLOCK:
    TOPICS.append(("/rig/probes", "rig_interfaces/msg/SampleBlock", _sample_block, (RELIABLE,)))


def make_messages(count: int, period_ns: int = 10_000_000) -> list[Written]:
    """``count`` messages per topic, topics interleaved, log times strictly increasing."""
    from rclpy.serialization import serialize_message
    out = []
    for i in range(count):
        for k, (topic, type_name, maker, _) in enumerate(TOPICS):
            msg, value = maker(i)
            out.append(Written(topic, type_name, serialize_message(msg),
                               T0_NS + i * period_ns + k * 1000, value))
    return out


def write_bag(path: Path, messages: list[Written], options: WriterOptions | None = None,
              flush_every: int = 0) -> Path:
    """A closed bag of ``messages``; ``flush_every`` > 0 ends a chunk after that many."""
    with BagWriter(path, options) as bag:
        ids = {topic: bag.add_topic(topic, type_name, qos)
               for topic, type_name, _, qos in TOPICS}
        for n, m in enumerate(messages, 1):
            bag.write(ids[m.topic], m.data, m.log_time_ns, m.log_time_ns + 7)
            if flush_every and n % flush_every == 0:
                bag.flush()  # a chunk boundary at a known message
    return path
