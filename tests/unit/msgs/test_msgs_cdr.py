"""The project's CDR codec (rig_nodes.msgs) against rclpy's serializer, and its checks.

rclpy is only the independent reference (serialize_message /
deserialize_message); the codec imports no ROS module.  rclpy leaves the
alignment padding uninitialised, so bytes are compared through the values
each side reads and through the lengths, never padding byte for padding byte.
Within the codec, the template encoders (simulator, analyzer) and the generic
layout writer are two independent ways to the same bytes: they must agree
exactly.  Frame ids of 0..4 characters move every later field through all
four alignment phases; odd channel names, empty arrays and trailing payload
padding are covered for every type.
"""

from __future__ import annotations

import array
import math
from dataclasses import replace

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rig_interfaces.msg import (
    KeyphasorEvents,
    OrderTrack,
    OrderTrackArray,
    SampleBlock,
    ScheduleState,
)
from sensor_msgs.msg import JointState

from rig_nodes import msgs
from rig_nodes.errors import RigError
from rig_nodes.msgs.stamps import seconds, stamp_fields

FRAME_IDS = ["", "s", "si", "sim", "simulator"]          # NUL-terminated lengths 1..5, 10
CHANNELS = [("D1_x", "D1_y", "D3_x"), ("lp_angle", "lp_speed", "hp_angle", "hp_speed"),
            ("a",), ("a", "bb", "ccc", "dddd", "eeeee")]
ORDERS = ("1xLP", "1xHP", "2xLP", "2xHP")


def rclpy_block(n=5, channels=CHANNELS[0], frame_id="simulator", stamp=(12, 345_000_000),
                seq=41, period=5e-5, seed=1):
    data = np.random.default_rng(seed).standard_normal((n, len(channels)))
    msg = SampleBlock(sequence=seq, sample_period=period, n_samples=n,
                      channel_names=list(channels),
                      units=[("rad/s" if c.endswith("speed") else "um") for c in channels])
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    msg.header.frame_id = frame_id
    msg.data = array.array("d", data.tobytes())
    return msg, data


# -- SampleBlock: the simulator's encoder ------------------------------------------------------
@pytest.mark.parametrize("frame_id", FRAME_IDS)
@pytest.mark.parametrize("channels", CHANNELS)
@pytest.mark.parametrize("n", [0, 1, 7, 1000])
def test_sample_block_encoder_writes_what_rclpy_writes(frame_id, channels, n):
    ref, data = rclpy_block(n, channels, frame_id, stamp=(12, 345_000_000), seq=99)
    enc = msgs.SampleBlockEncoder(frame_id, channels, list(ref.units))
    raw = enc.encode(12, 345_000_000, 99, 5e-5, data)
    assert deserialize_message(raw, SampleBlock) == ref
    expected = serialize_message(ref)
    assert len(raw) == len(expected)
    assert raw[:16] == expected[:16]                 # header, stamp, frame_id length
    if n:
        # the samples, then data32's count (0)
        assert raw[-8 * data.size - 4:] == expected[-8 * data.size - 4:]
        assert raw[-4:] == bytes(4)
    # the generic layout writer is an independent way to the same bytes
    values = msgs.sample_block_values(12.345, 5e-5, 99, channels, ref.units, data, frame_id)
    assert raw == msgs.encode(values, msgs.SAMPLE_BLOCK)


@pytest.mark.parametrize("frame_id", FRAME_IDS)
@pytest.mark.parametrize("channels", CHANNELS)
@pytest.mark.parametrize("n", [0, 1, 7, 1000])
def test_float32_sample_blocks_are_what_rclpy_writes_and_decode_to_the_float32_values(
        frame_id, channels, n):
    ref, data = rclpy_block(n, channels, frame_id, stamp=(12, 345_000_000), seq=99)
    ref.data = array.array("d")
    ref.data32 = array.array("f", data.astype(np.float32).tobytes())
    enc = msgs.SampleBlockEncoder(frame_id, channels, list(ref.units), precision="float32")
    raw = enc.encode(12, 345_000_000, 99, 5e-5, data)
    expected = serialize_message(ref)
    assert deserialize_message(raw, SampleBlock) == ref
    # the same bytes up to rclpy's slack at the end (the empty float64[] data sized as if
    # 8-aligned; not written here, see the encoder), its padding bytes left unset
    assert 0 <= len(expected) - len(raw) <= 4
    assert raw[:16] == expected[:16]
    assert raw[-4 * data.size - 4:] == expected[len(raw) - 4 * data.size - 4:len(raw)]
    values = msgs.sample_block_values(12.345, 5e-5, 99, channels, ref.units, data, frame_id,
                                      precision="float32")
    generic = msgs.encode(values, msgs.SAMPLE_BLOCK)
    assert generic[:len(raw)] == raw and generic[len(raw):] == bytes(len(generic) - len(raw))
    b = msgs.decode_sample_block(raw)
    assert b.data.dtype == np.float64 and b.data.shape == (n, len(channels))
    assert np.array_equal(b.data, data.astype(np.float32).astype(np.float64))
    if n:      # float32: within half a unit in the last place, 2^-24 relative
        assert np.all(np.abs(b.data - data) <= 2.0 ** -24 * np.abs(data))


def test_a_sample_block_from_before_data32_decodes():
    """Messages of the definition before data32 (every bag recorded until then) end
    after their float64 data, perhaps padded: complete, they decode. Without float64
    samples a message must carry data32."""
    ref, data = rclpy_block(7)
    raw = serialize_message(ref)
    old = raw[:-4]                                     # no data32 count
    assert raw[-4:] == bytes(4)
    for cut in (old, old + bytes(2)):
        assert np.array_equal(msgs.decode_sample_block(cut).data, data)
    empty, _ = rclpy_block(0)
    with pytest.raises(RigError, match=r"SampleBlock\.data32: message truncated"):
        msgs.decode_sample_block(serialize_message(empty)[:-8])


def test_a_sample_block_with_samples_in_both_fields_is_refused():
    ref, data = rclpy_block(3)
    ref.data32 = array.array("f", data.astype(np.float32).tobytes())
    with pytest.raises(RigError, match=r"data32 = <9 values>: must be empty when data holds"):
        msgs.decode_sample_block(serialize_message(ref))
    ref.data = array.array("d")
    ref.data32 = array.array("f", [1.0, 2.0])
    with pytest.raises(RigError, match=r"\.data32 = <2 values>: must hold n_samples x channels"):
        msgs.decode_sample_block(serialize_message(ref))


def test_sample_block_encoder_takes_any_float_array_and_refuses_other_shapes():
    enc = msgs.SampleBlockEncoder("sim", ["a", "b"], ["um", "um"])
    data = np.arange(12, dtype=np.float32).reshape(2, 6)[:, ::2].T      # (3, 2), strided
    msg = deserialize_message(enc.encode(1, 2, 3, 1e-3, data), SampleBlock)
    np.testing.assert_array_equal(np.asarray(msg.data).reshape(3, 2), data)
    with pytest.raises(ValueError, match=r"samples must be \(n, 2\), got \(3, 3\)"):
        enc.encode(1, 2, 3, 1e-3, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="one unit per channel"):
        msgs.SampleBlockEncoder("sim", ["a", "b"], ["um"])


# -- SampleBlock: the decoder ------------------------------------------------------------------
@pytest.mark.parametrize("frame_id", FRAME_IDS)
@pytest.mark.parametrize("channels", CHANNELS)
@pytest.mark.parametrize("n", [0, 1, 7])
@pytest.mark.parametrize("trailing", [0, 3])                 # DDS pads payloads to 4 bytes
def test_sample_block_decodes_what_rclpy_writes(frame_id, channels, n, trailing):
    msg, data = rclpy_block(n, channels, frame_id)
    b = msgs.decode_sample_block(serialize_message(msg) + bytes(trailing))
    assert (b.stamp_ns, b.frame_id, b.sequence, b.sample_period) == \
        (12_345_000_000, frame_id, 41, 5e-5)
    assert b.channel_names == channels and b.units == tuple(msg.units)
    np.testing.assert_array_equal(b.data, data)                # sample-major (n, C)
    assert b.data.shape == (n, len(channels)) and b.n_samples == n
    assert b.t0 == 12.345 and b.duration == n * 5e-5
    assert b.first_index == 246_900                            # 12.345 s / 50 us


def test_decoded_data_is_a_read_only_view_of_the_message_bytes():
    msg, _ = rclpy_block(n=1000, channels=[f"c{i}" for i in range(8)])
    b = msgs.decode_sample_block(serialize_message(msg))
    assert not b.data.flags.owndata and not b.data.flags.writeable


def test_topics_with_other_channels_interleaved_decode_each_their_own():
    """The channel-name cache must never hand one topic's names to another, also when
    both string sections start at the same offset."""
    probes = [rclpy_block(4, ("P1_x", "P1_y"), "sim", seq=k, seed=k)[0] for k in range(3)]
    forces = [rclpy_block(4, ("B1_y", "B1_z"), "sim", seq=k, seed=k)[0] for k in range(3)]
    longer = [rclpy_block(4, ("P1_x", "P1_yy"), "sim", seq=k, seed=k)[0] for k in range(3)]
    for p, f, g in zip(probes, forces, longer):
        for msg in (p, f, g):
            b = msgs.decode_sample_block(serialize_message(msg))
            assert b.channel_names == tuple(msg.channel_names)
            np.testing.assert_array_equal(b.data.ravel(), msg.data)


# -- the other messages: generic layouts both ways ---------------------------------------------
def joint_states():
    out = []
    for frame_id in FRAME_IDS[:4]:
        for pos, vel, eff in [([], [3.0, 4.5], []), ([1.0, 2.0], [], []), ([], [], []),
                              ([1.0, 2.0], [3.0, 4.5], [0.5, 0.25])]:
            msg = JointState(name=["lp123", "hp"], position=pos, velocity=vel, effort=eff)
            msg.header.frame_id = frame_id
            msg.header.stamp.sec, msg.header.stamp.nanosec = 7, 5
            out.append(msg)
    return out


def keyphasor_events():
    out = []
    for frame_id, shaft, times in [("", "hp", [0.1, 0.11, 0.12]), ("s", "lp", []),
                                   ("si", "hp", [2.5]), ("sim", "lp", [1.0, 1.5])]:
        msg = KeyphasorEvents(sequence=3, shaft=shaft, first_revolution=17, times=times)
        msg.header.frame_id = frame_id
        msg.header.stamp.sec, msg.header.stamp.nanosec = 2, 999_999_999
        out.append(msg)
    return out


def order_track_arrays():
    track = OrderTrack(channel="D1_x", order="1xLP", speed_rpm=3528.0, frequency_hz=58.8,
                       amplitude_0pk=21.5, amplitude_pkpk=43.0, unit="um", phase_lag_deg=91.0,
                       math_phase_deg=-91.0, quality=5, error_bound_pct=0.35)
    odd = OrderTrack(channel="B4_yy", order="2xHP", unit="N", quality=0)
    out = []
    for frame_id, tracks in zip(FRAME_IDS, ([], [track], [odd], [track, odd], [odd, track])):
        msg = OrderTrackArray(lag_s=0.5, bandwidth_hz=2.0, tracks=tracks)
        msg.header.frame_id = frame_id
        msg.header.stamp.sec, msg.header.stamp.nanosec = 3, 250_000_000
        out.append(msg)
    return out


def schedule_states():
    return [ScheduleState(schedule=name, state="running", progress=0.25, elapsed_s=12.5,
                          lp_setpoint_rpm=3000.0, hp_setpoint_rpm=4500.0, message=text)
            for name, text in [("runup", ""), ("", "ab"), ("coastdown", "abc")]]


CASES = ([(m, msgs.JOINT_STATE) for m in joint_states()]
         + [(m, msgs.KEYPHASOR_EVENTS) for m in keyphasor_events()]
         + [(m, msgs.ORDER_TRACK_ARRAY) for m in order_track_arrays()]
         + [(m, msgs.SCHEDULE_STATE) for m in schedule_states()]
         + [(rclpy_block(n, ch, f)[0], msgs.SAMPLE_BLOCK)
            for n, ch, f in [(0, CHANNELS[2], ""), (3, CHANNELS[3], "si")]])


@pytest.mark.parametrize("msg,layout", CASES)
@pytest.mark.parametrize("trailing", [0, 1, 3])
def test_every_layout_round_trips_through_rclpy(msg, layout, trailing):
    raw = serialize_message(msg)
    values = msgs.decode(raw + bytes(trailing), layout, type(msg).__name__)
    mine = msgs.encode(values, layout)
    assert len(mine) == len(raw)                   # no padding at the end either
    assert deserialize_message(mine, type(msg)) == msg
    assert msgs.encode(msgs.decode(mine, layout, "again"), layout) == mine


def test_joint_state_decode_keeps_empty_fields_empty():
    for msg in joint_states():
        js = msgs.decode_joint_state(serialize_message(msg))
        assert js.t == 7.000000005
        assert js.position == dict(zip(msg.name, msg.position))
        assert js.velocity == dict(zip(msg.name, msg.velocity))
    raw = msgs.encode(msgs.joint_state_values(1.5, ["lp", "hp"], [1.0, 2.0], [3.0]),
                      msgs.JOINT_STATE)
    with pytest.raises(RigError, match=r"JointState\.velocity = \[3\.0\]: must be empty or "
                                       r"have one value per name \['lp', 'hp'\]"):
        msgs.decode_joint_state(raw)


def test_keyphasor_events_decode():
    for msg in keyphasor_events():
        kp = msgs.decode_keyphasor_events(serialize_message(msg))
        assert (kp.stamp_ns, kp.sequence, kp.shaft, kp.first_revolution) == \
            (2_999_999_999, 3, msg.shaft, 17)
        np.testing.assert_array_equal(kp.times, msg.times)
    values = msgs.keyphasor_values(0.25, 4, "lp", 9, [0.3, 0.31])
    back = deserialize_message(msgs.encode(values, msgs.KEYPHASOR_EVENTS), KeyphasorEvents)
    assert (back.header.stamp.nanosec, back.sequence, back.shaft, back.first_revolution,
            list(back.times)) == (250_000_000, 4, "lp", 9, [0.3, 0.31])


def test_order_track_array_values_and_decode():
    tracks = [dict(channel="D1_x", order="1xLP", speed_rpm=3528.0, frequency_hz=58.8,
                   amplitude_0pk=21.5, amplitude_pkpk=43.0, unit="um", phase_lag_deg=91.0,
                   math_phase_deg=-91.0, quality=5, error_bound_pct=0.25),
              dict(channel="B4_y", order="2xHP", unit="N", quality=0)]
    values = msgs.order_track_array_values(3.25, tracks, lag_s=0.5, bandwidth_hz=2.0)
    msg = deserialize_message(msgs.encode(values, msgs.ORDER_TRACK_ARRAY), OrderTrackArray)
    assert (msg.lag_s, msg.bandwidth_hz, len(msg.tracks)) == (0.5, 2.0, 2)
    assert (msg.tracks[0].amplitude_pkpk, msg.tracks[0].quality) == (43.0, 5)
    assert (msg.tracks[1].speed_rpm, msg.tracks[1].unit) == (0.0, "N")
    arr = msgs.decode_order_track_array(serialize_message(msg))
    assert arr.t == 3.25
    assert arr.tracks[0] == msgs.OrderTrackRow("D1_x", "1xLP", 3528.0, 43.0, "um", 91.0, 5, 0.25)
    assert arr.tracks[1].error_bound_pct != arr.tracks[1].error_bound_pct   # NaN: not given
    assert replace(arr.tracks[1], error_bound_pct=0.0) == \
        msgs.OrderTrackRow("B4_y", "2xHP", 0.0, 0.0, "N", 0.0, 0, 0.0)
    values["tracks"][1]["order"] = ""
    with pytest.raises(RigError, match=r"tracks\[1\]: channel 'B4_y' and order '' must be"):
        msgs.decode_order_track_array(msgs.encode(values, msgs.ORDER_TRACK_ARRAY))


def test_an_order_track_array_from_before_error_bound_pct_decodes():
    """Bags recorded before OrderTrack.error_bound_pct hold tracks that end at quality:
    they decode, the bound NaN; a message that fits neither layout is refused."""
    for msg in order_track_arrays():
        tracks = [{name: getattr(t, name) for name, _ in msgs.ORDER_TRACK_V1}
                  for t in msg.tracks]
        old = msgs.encode({"header": {"stamp": {"sec": 3, "nanosec": 250_000_000},
                                      "frame_id": msg.header.frame_id},
                           "lag_s": 0.5, "bandwidth_hz": 2.0, "tracks": tracks},
                          msgs.ORDER_TRACK_ARRAY_V1)
        if msg.tracks:
            assert len(old) < len(serialize_message(msg))      # 8 bytes less per track
        arr = msgs.decode_order_track_array(old)
        new = msgs.decode_order_track_array(serialize_message(msg))
        assert arr.t == new.t == 3.25 and len(arr.tracks) == len(msg.tracks)
        for a, b, t in zip(arr.tracks, new.tracks, msg.tracks):
            assert math.isnan(a.error_bound_pct)
            assert replace(a, error_bound_pct=0.0) == replace(b, error_bound_pct=0.0)
            assert b.error_bound_pct == t.error_bound_pct
    with pytest.raises(RigError, match=r"^OrderTrackArray"):
        msgs.decode_order_track_array(serialize_message(order_track_arrays()[3]) + bytes(16))


def test_schedule_name():
    for msg in schedule_states():
        assert msgs.decode_schedule_name(serialize_message(msg)) == msg.schedule


# -- OrderTrackArray: the analyzer's template encoder ------------------------------------------
@pytest.mark.parametrize("frame_id", FRAME_IDS)
@pytest.mark.parametrize("channels,unit", [(["D1_x", "D1_y", "D22_x"], "um"),
                                           (["B1_y"], "N"), (["S1_xx", "a"], "um/s")])
def test_order_track_array_encoder_writes_what_rclpy_reads(frame_id, channels, unit):
    enc = msgs.OrderTrackArrayEncoder(frame_id, ORDERS, channels, unit)
    rng = np.random.default_rng(len(frame_id))
    values = rng.standard_normal((enc.n_tracks, len(msgs.TRACK_FLOATS)))
    quality = rng.integers(0, 16, enc.n_tracks).astype(np.uint8)
    raw = enc.encode(7, 123_456_789, 0.447, 2.236, values, quality)
    msg = deserialize_message(raw, OrderTrackArray)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == \
        (7, 123_456_789, frame_id)
    assert (msg.lag_s, msg.bandwidth_hz, len(msg.tracks)) == (0.447, 2.236, 4 * len(channels))
    for i, t in enumerate(msg.tracks):
        order, channel = divmod(i, len(channels))
        assert (t.order, t.channel, t.unit) == (ORDERS[order], channels[channel], unit)
        assert [getattr(t, f) for f in msgs.TRACK_FLOATS] == list(values[i])
        assert t.quality == quality[i]
    assert len(serialize_message(msg)) == len(raw)
    # same bytes as the generic writer from the same fields
    tracks = [dict(zip(msgs.TRACK_FLOATS, values[i]), channel=t.channel, order=t.order,
                   unit=unit, quality=int(quality[i])) for i, t in enumerate(msg.tracks)]
    generic = msgs.order_track_array_values(7.123456789, tracks, 0.447, 2.236, frame_id)
    assert raw == msgs.encode(generic, msgs.ORDER_TRACK_ARRAY)


# -- bad input ---------------------------------------------------------------------------------
@pytest.mark.parametrize("msg,decoder", [
    (rclpy_block(3, CHANNELS[3], "si")[0], msgs.decode_sample_block),
    (keyphasor_events()[0], msgs.decode_keyphasor_events),
    (order_track_arrays()[3], msgs.decode_order_track_array),
    (joint_states()[3], msgs.decode_joint_state),
    (schedule_states()[2], msgs.decode_schedule_name)])
def test_every_cut_is_refused_naming_the_message(msg, decoder):
    raw = serialize_message(msg)
    whole = decoder(raw)
    # A SampleBlock with float64 samples may end after them (the definition before
    # data32): a cut in its last field, data32's empty count, loses nothing.
    complete = len(raw) - 4 if decoder is msgs.decode_sample_block else len(raw)
    for cut in range(len(raw)):
        if cut >= complete:
            assert np.array_equal(decoder(raw[:cut], "a message").data, whole.data)
            continue
        with pytest.raises(RigError, match=r"^a message[.:]"):
            decoder(raw[:cut], "a message")


def test_truncation_names_the_field_and_the_bytes():
    msg, _ = rclpy_block(n=4, channels=("D1_x", "D1_y", "D2_x"), frame_id="sim")
    raw = serialize_message(msg)
    assert len(raw) == 216                # data: bytes 116..211, data32's count 212..215
    with pytest.raises(RigError, match=r"SampleBlock\.data: message truncated \(203 bytes; "
                                       r"the field needs bytes 116\.\.211\)"):
        msgs.decode_sample_block(raw[:-13])
    with pytest.raises(RigError, match=r"channel_names\[1\]: string length 5 does not fit "
                                       r"in the 2 bytes left"):
        msgs.decode_sample_block(raw[:58])


def test_inconsistent_blocks_are_refused_with_the_numbers():
    data = np.ones((5, 3))
    cases = [
        (dict(n_samples=6), r"data = <15 values>: must hold n_samples x channels = "
                            r"6 x 3 = 18 values"),
        (dict(units=["um", "um"]), r"units = \['um', 'um'\]: must have one unit per channel"),
        (dict(sample_period=float("nan")), r"sample_period = nan: must be a finite number > 0"),
        (dict(sample_period=0.0), r"sample_period = 0\.0: must be a finite number > 0"),
        (dict(channel_names=["a", "b", "a"]), r"channel_names = \['a', 'b', 'a'\]: names "
                                              r"must be distinct"),
        (dict(channel_names=[], units=[], n_samples=0, data=np.zeros(0)),
         r"channel_names = \[\]: must name at least one channel"),
        (dict(header={"stamp": {"sec": 1, "nanosec": 1_000_000_000}, "frame_id": ""}),
         r"header\.stamp\.nanosec = 1000000000: must be 0\.\.999999999"),
    ]
    for change, message in cases:
        values = msgs.sample_block_values(0.0, 5e-5, 0, ["a", "b", "c"], ["um"] * 3, data)
        values.update(change)
        with pytest.raises(RigError, match=r"^SampleBlock\." + message):
            msgs.decode_sample_block(msgs.encode(values, msgs.SAMPLE_BLOCK))
    # a good block after the refused ones still decodes (nothing bad was cached)
    values = msgs.sample_block_values(0.0, 5e-5, 0, ["a", "b", "c"], ["um"] * 3, data)
    assert msgs.decode_sample_block(msgs.encode(values, msgs.SAMPLE_BLOCK)).n_samples == 5


def test_corrupt_lengths_and_text_are_refused_before_allocating():
    msg, _ = rclpy_block(n=2, channels=("a",), frame_id="")
    raw = bytearray(serialize_message(msg))
    raw[12:16] = (0xFFFFFFF0).to_bytes(4, "little")           # frame_id length
    with pytest.raises(RigError, match=r"header\.frame_id: string length 4294967280 does not "
                                       r"fit in the \d+ bytes left"):
        msgs.decode_sample_block(bytes(raw))
    sched = bytearray(serialize_message(ScheduleState(schedule="ab")))
    assert sched[24:26] == b"ab"
    sched[24:26] = b"\xff\xfe"                                # not UTF-8
    with pytest.raises(RigError, match=r"ScheduleState\.schedule: string is not UTF-8"):
        msgs.decode_schedule_name(bytes(sched))


def test_other_encapsulations_are_refused():
    msg, _ = rclpy_block()
    raw = bytearray(serialize_message(msg))
    raw[1] = 0x00                                             # CDR big endian
    with pytest.raises(RigError, match="encapsulation 0000 is not plain CDR little endian"):
        msgs.decode_sample_block(bytes(raw))
    with pytest.raises(RigError, match="2 bytes is shorter than the 4-byte encapsulation"):
        msgs.decode_sample_block(b"\x00\x01")


# -- stamps ------------------------------------------------------------------------------------
@pytest.mark.parametrize("t", [0.0, 12.345, 3.25, 1e-9, 2.9999999999, 1_700_000_000.123456789])
def test_stamp_fields_round_trip_to_the_nanosecond(t):
    f = stamp_fields(t)
    assert 0 <= f["nanosec"] < 1_000_000_000
    assert abs(seconds(f["sec"] * 1_000_000_000 + f["nanosec"]) - t) <= 0.5e-9 + 1e-16 * t
