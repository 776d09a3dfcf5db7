"""Shaft blocks in float32 relative to a line per channel (SampleBlock data32, the line in data).

The simulator sends its shaft angles and speeds as float32 residuals from each
channel's line through the block's first and last sample (sim.BLOCK_PRECISION
"float32_line"). Checked here: the decoded angles of a run-up far out on the
angle axis (thousands of rad) are within 2^-24 of the residual of their exact
values (< 1e-9 rad), where float32 of the angle itself is ~1e-4 rad off; the
order tracker's phase from the decoded angles is the phase from the exact ones
to < 1e-6 rad; rosbags reads such a bag from the definitions it stores; the
encoder and the generic layout writer make the same bytes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rig_nodes import msgs
from rig_nodes.analysis import track_orders
from rig_nodes.bag import BagReader, BagWriter
from rig_nodes.errors import RigError
from rig_nodes.msgs.layouts import SAMPLE_BLOCK_TYPE
from rig_nodes.ros_env import ensure_ros_environment
from rig_nodes.sim import BLOCK_PRECISION, SHAFT_CHANNELS, SHAFT_UNITS
from rig_nodes.testing import synthetic as sy

ensure_ros_environment()

FS = 20_000.0
BLOCK = 2000                    # the simulator's default block: 0.1 s at 20 kHz


def run_up_shafts(t0: float, duration: float):
    """(n, 4) lp_angle, lp_speed, hp_angle, hp_speed of the default run-up's law (LP
    0 -> 6000 r/min, HP 1.5 x LP, 60 s), from t0 s on: angles of 10^3-10^4 rad."""
    t = t0 + np.arange(int(round(duration * FS))) / FS
    lp_hz0, lp_hz1 = 0.0, 100.0
    lp = sy.ramp_angle(t, lp_hz0, lp_hz1, 60.0)
    w_lp = sy.ramp_speed(t, lp_hz0, lp_hz1, 60.0)
    return t, np.column_stack([lp, w_lp, 1.5 * lp, 1.5 * w_lp])


def encode_blocks(x: np.ndarray, precision: str) -> list[bytes]:
    enc = msgs.SampleBlockEncoder("simulator", SHAFT_CHANNELS, SHAFT_UNITS, precision)
    return [enc.encode(0, 0, k, 1.0 / FS, x[i:i + BLOCK])
            for k, i in enumerate(range(0, len(x), BLOCK))]


def decode_blocks(raws: list[bytes]) -> np.ndarray:
    return np.concatenate([msgs.decode_sample_block(r).data for r in raws])


def test_the_simulator_sends_shaft_blocks_relative_to_a_line():
    assert BLOCK_PRECISION == {"probes": "float32", "bearing_forces": "float32",
                               "shaft_block": "float32_line"}


def test_decoded_angles_keep_float32_of_the_distance_from_the_line():
    _, x = run_up_shafts(50.0, 2.0)               # LP ~ 14 000 rad, HP ~ 21 000 rad
    assert x[:, 2].min() > 1.0e4
    got = decode_blocks(encode_blocks(x, "float32_line"))
    err = np.abs(got - x)
    # the distance from the chord of a block is a T^2 / 8 (a: the acceleration)
    accel = 2 * math.pi * 100.0 / 60.0 * np.array([1.0, 1.5])
    bound = 2.0 ** -24 * accel * (BLOCK / FS) ** 2 / 8 + 4e-16 * np.abs(x[:, [2]]).max()
    assert err[:, 0].max() <= bound[0] and err[:, 2].max() <= bound[1]
    assert err[:, [0, 2]].max() < 1e-9                                  # rad
    assert err[:, [1, 3]].max() < 1e-10                                 # rad/s
    # float32 of the angles themselves: the error the line removes
    plain = decode_blocks(encode_blocks(x, "float32"))
    assert np.abs(plain - x)[:, 2].max() > 1e-4
    # half the bytes of float64: the line adds 2 x (count, padding, 4 float64) per block
    line, f32, f64 = (len(encode_blocks(x[:BLOCK], p)[0])
                      for p in ("float32_line", "float32", "float64"))
    assert f32 < line <= f32 + 2 * (8 + 8 * 4) and line < 0.51 * f64


def test_the_trackers_phase_from_decoded_angles_is_the_exact_phase():
    t, x = run_up_shafts(40.0, 2.0)
    angles = {"lp": x[:, 0], "hp": x[:, 2]}
    rng = np.random.default_rng(5)
    sig = (sy.harmonic(angles["lp"], 1, 20.0 * np.exp(0.4j))
           + sy.harmonic(angles["hp"], 2, 5.0 * np.exp(-1.1j))
           + 0.05 * rng.standard_normal(len(t)))[:, None]
    orders = ("1xLP", "2xHP")

    def phases(ang):
        res = track_orders(sig, ang, FS, orders)
        return np.angle(res.amplitude[:, :, 0])

    exact = phases(angles)
    got = decode_blocks(encode_blocks(x, "float32_line"))
    decoded = phases({"lp": got[:, 0], "hp": got[:, 2]})
    assert np.abs(decoded - exact).max() < 1e-6                          # rad
    plain = decode_blocks(encode_blocks(x, "float32"))
    assert np.abs(phases({"lp": plain[:, 0], "hp": plain[:, 2]}) - exact).max() > 1e-5


def test_non_finite_ends_keep_the_channel_as_plain_float32():
    x = np.column_stack([np.linspace(1e3, 1e3 + 5.0, 50), np.full(50, 100.0),
                         np.r_[np.nan, np.ones(49)], np.r_[np.ones(49), np.inf]])
    got = decode_blocks(encode_blocks(x, "float32_line"))
    assert np.abs(got[:, :2] - x[:, :2]).max() < 1e-9
    assert np.isnan(got[0, 2]) and np.array_equal(got[1:, 2], x[1:, 2])
    assert np.isinf(got[-1, 3]) and np.array_equal(got[:-1, 3], x[:-1, 3])


def test_the_generic_writer_and_the_encoder_make_the_same_bytes():
    _, x = run_up_shafts(10.0, 0.05)
    for frame in ("", "s", "si", "sim"):
        enc = msgs.SampleBlockEncoder(frame, SHAFT_CHANNELS, SHAFT_UNITS, "float32_line")
        raw = enc.encode(10, 0, 3, 1.0 / FS, x)
        values = msgs.sample_block_values(10.0, 1.0 / FS, 3, SHAFT_CHANNELS, SHAFT_UNITS, x,
                                          frame, precision="float32_line")
        assert raw == msgs.encode(values, msgs.SAMPLE_BLOCK)
        fields = msgs.decode(raw, msgs.SAMPLE_BLOCK, "b")
        line = fields["data"]
        assert np.array_equal(line, np.r_[x[0], (x[-1] - x[0]) / (len(x) - 1)])
        assert np.array_equal(msgs.decode_sample_block(raw).data,
                              fields["data32"].reshape(x.shape).astype(float) + line[:4]
                              + np.arange(len(x))[:, None] * line[4:])


def test_an_empty_block_has_no_line():
    enc = msgs.SampleBlockEncoder("sim", SHAFT_CHANNELS, SHAFT_UNITS, "float32_line")
    b = msgs.decode_sample_block(enc.encode(0, 0, 0, 1.0 / FS, np.zeros((0, 4))))
    assert b.data.shape == (0, 4)


def test_a_line_of_the_wrong_length_is_refused():
    _, x = run_up_shafts(0.0, 0.01)
    values = msgs.sample_block_values(0.0, 1.0 / FS, 0, SHAFT_CHANNELS, SHAFT_UNITS, x,
                                      precision="float32_line")
    values["data"] = values["data"][:7]
    with pytest.raises(RigError, match=r"data32 = <800 values>: must be empty when data "
                                       r"holds the samples \(7 values\).*2 x 4 channels = 8"):
        msgs.decode_sample_block(msgs.encode(values, msgs.SAMPLE_BLOCK))


def test_rosbags_reads_the_shaft_blocks_from_the_bags_definitions(tmp_path):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    _, x = run_up_shafts(30.0, 0.5)
    raws = encode_blocks(x, BLOCK_PRECISION["shaft_block"])
    with BagWriter(tmp_path / "b") as writer:
        topic = writer.add_topic("/rig/shaft_block", SAMPLE_BLOCK_TYPE)
        for k, raw in enumerate(raws):
            writer.write(topic, raw, 100_000_000 * (k + 1))
    with BagReader(tmp_path / "b") as reader:
        ours = np.concatenate([msgs.decode_sample_block(m.data).data
                               for m in reader.messages()])
    store = get_typestore(Stores.EMPTY)
    with Reader(tmp_path / "b") as reader:
        (conn,) = reader.connections
        store.register(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        theirs = []
        for _, _, raw in reader.messages(connections=[conn]):
            m = store.deserialize_cdr(raw, conn.msgtype)
            c = len(m.channel_names)
            assert m.data.size == 2 * c                         # the line: origin, step
            r = m.data32.astype(float).reshape(m.n_samples, c)
            theirs.append(r + m.data[:c] + np.arange(m.n_samples)[:, None] * m.data[c:])
    assert np.array_equal(np.concatenate(theirs), ours)
    assert np.abs(ours - x).max() < 1e-9
