"""Bags of float32 SampleBlocks (rig_interfaces/SampleBlock.data32) open in other readers.

The simulator publishes probes and bearing forces as float32 (sim.BLOCK_PRECISION).
A bag written by the rig's writer, the way the recorder does, is read by the
rosbags library with nothing but what the bag holds (its message definitions),
and the samples it decodes are the float32 values the rig's decoder returns.
"""

from __future__ import annotations

import numpy as np
import pytest

from rig_nodes.bag import BagReader, BagWriter
from rig_nodes.msgs import SampleBlockEncoder, decode_sample_block
from rig_nodes.msgs.layouts import SAMPLE_BLOCK_TYPE
from rig_nodes.ros_env import ensure_ros_environment
from rig_nodes.sim import BLOCK_PRECISION

ensure_ros_environment()

CHANNELS = ["D1_x", "D1_y", "D2_x"]


def blocks(n_blocks=5, n=200):
    rng = np.random.default_rng(3)
    return [30.0 * np.cos(np.arange(n)[:, None] * 0.1 + np.arange(len(CHANNELS)))
            + 0.05 * rng.standard_normal((n, len(CHANNELS))) for _ in range(n_blocks)]


@pytest.fixture
def bag(tmp_path):
    enc = SampleBlockEncoder("simulator", CHANNELS, ["um"] * len(CHANNELS),
                             precision=BLOCK_PRECISION["probes"])
    data = blocks()
    with BagWriter(tmp_path / "b") as writer:
        topic = writer.add_topic("/rig/probes", SAMPLE_BLOCK_TYPE)
        for k, x in enumerate(data):
            writer.write(topic, enc.encode(0, 10_000_000 * k, k, 5e-5, x), 10_000_000 * (k + 1))
    return tmp_path / "b", data


def test_the_simulator_sends_probes_and_forces_as_float32_and_shafts_as_float64():
    assert BLOCK_PRECISION == {"probes": "float32", "bearing_forces": "float32",
                               "shaft_block": "float64"}


def test_the_rigs_reader_returns_the_float32_samples(bag):
    path, data = bag
    with BagReader(path) as reader:
        got = [decode_sample_block(m.data).data for m in reader.messages()]
    assert len(got) == len(data)
    for g, x in zip(got, data):
        assert np.array_equal(g, x.astype(np.float32).astype(np.float64))
        assert np.abs(g - x).max() < 1e-5           # um: float32 on a 30 um signal


def test_rosbags_opens_the_bag_and_decodes_data32_from_its_definitions(bag):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    path, data = bag
    store = get_typestore(Stores.EMPTY)
    with Reader(path) as reader:
        (conn,) = reader.connections
        assert conn.msgtype == SAMPLE_BLOCK_TYPE
        assert "float32[] data32" in conn.msgdef.data
        store.register(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        decoded = [store.deserialize_cdr(raw, conn.msgtype)
                   for _, _, raw in reader.messages(connections=[conn])]
    assert len(decoded) == len(data)
    for msg, x in zip(decoded, data):
        assert list(msg.channel_names) == CHANNELS and msg.n_samples == len(x)
        assert msg.data.size == 0
        assert np.array_equal(msg.data32, x.astype(np.float32).ravel())
