"""rig_interfaces/SampleBlock straight between numpy arrays and CDR bytes.

A block of 1000 samples x 22 channels is 176 kB.  Through rclpy message
objects it costs several copies (numpy -> array -> C struct -> CDR) and
~64 us per float64[] conversion; a raw subscription hands over the CDR
bytes and ``publisher.publish(bytes)`` sends them as they are, so the hot
paths skip the objects:

* `SampleBlockEncoder` (simulator): the constant part of a topic's messages
  (frame_id, channel names, units) is laid out once; per block the stamp,
  sequence, period and counts are written into a copy of that small template
  and the samples are copied once, after it.
* `decode_sample_block` (analyzer, bag analysis, viewer): the samples are a
  zero-copy ``numpy.frombuffer`` view, the scalars are read with `struct`, and
  a topic's channel names and units -- the same bytes block after block --
  are recognised by one comparison instead of parsed again.

Layout (XCDR1 LE): Header{stamp{int32 sec, uint32 nanosec}, string
frame_id}, uint64 sequence, float64 sample_period, string[] channel_names,
string[] units, uint32 n_samples, float64[] data, float32[] data32 (the samples,
sample-major ``x[i * n_channels + c]``, in one of the two: data32 for half the bytes
where float32 is precise enough, e.g. the simulator's probes and bearing forces).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rig_nodes.errors import RigError
from rig_nodes.msgs.cdr import CdrReader, CdrWriter
from rig_nodes.msgs.stamps import header_values, seconds, stamp_ns

_STAMP = struct.Struct("<iI")
_SEQUENCE_PERIOD = struct.Struct("<Qd")
_COUNTS = struct.Struct("<II")          # n_samples, then the length of data


@dataclass(frozen=True)
class SampleBlockData:
    """One decoded SampleBlock; ``data[i, c]`` is channel c at ``t0 + i * sample_period``."""

    stamp_ns: int                    # sim time of the first sample (header stamp), ns
    frame_id: str
    sequence: int
    sample_period: float             # s
    channel_names: tuple[str, ...]
    units: tuple[str, ...]
    data: np.ndarray                 # (n_samples, n_channels) float64; a read-only view

    @property
    def t0(self) -> float:
        """Time of the first sample, s."""
        return seconds(self.stamp_ns)

    @property
    def n_samples(self) -> int:
        return self.data.shape[0]

    @property
    def duration(self) -> float:
        """n_samples x sample_period, s."""
        return self.n_samples * self.sample_period

    @property
    def first_index(self) -> int:
        """Global sample number of the first sample, t0 / sample_period (sim time
        starts at sample 0)."""
        return int(round(self.t0 / self.sample_period))


# A topic's channel names and units repeat from block to block.  The bytes of the
# last few string sections are kept and compared (one memcmp) instead of parsing and
# checking the strings again; CDR is self-delimiting, so equal bytes at the same
# offset decode to the same fields.  Entries: (offset, bytes, names, units).
_STRING_CACHE: list[tuple[int, bytes, tuple[str, ...], tuple[str, ...]]] = []
_STRING_CACHE_SIZE = 4


def _names_and_units(r: CdrReader) -> tuple[tuple[str, ...], tuple[str, ...]]:
    at = r.pos
    for start, cached, names, units in _STRING_CACHE:
        if at == start and r.buf[at:at + len(cached)] == cached:
            r.pos = at + len(cached)
            return names, units
    names = r.strings("channel_names")
    units = r.strings("units")
    what = r.what
    if not names:
        raise RigError(f"{what}.channel_names = []: must name at least one channel")
    if len(units) != len(names):
        raise RigError(f"{what}.units = {list(units)!r}: must have one unit per channel "
                       f"({len(names)} channels {list(names)!r})")
    if len(set(names)) != len(names):
        raise RigError(f"{what}.channel_names = {list(names)!r}: names must be distinct")
    _STRING_CACHE.insert(0, (at, bytes(r.buf[at:r.pos]), names, units))
    del _STRING_CACHE[_STRING_CACHE_SIZE:]
    return names, units


def decode_sample_block(raw: bytes, what: str = "SampleBlock") -> SampleBlockData:
    """Decode and check one serialized SampleBlock; a bad one raises `RigError`
    naming the field, the value and what is allowed."""
    r = CdrReader(raw, what)
    stamp = stamp_ns(r.i32("header.stamp.sec"), r.u32("header.stamp.nanosec"),
                     f"{what}.header.stamp")
    frame = r.string("header.frame_id")
    seq = r.u64("sequence")
    period = r.f64("sample_period")
    names, units = _names_and_units(r)
    n = r.u32("n_samples")
    flat = r.f64_array("data")
    # data32 (float32 samples) came later: a message of the definition before it (every
    # bag recorded until then) ends after non-empty float64 data, perhaps with up to 3
    # bytes of padding. Such a message is complete: it holds its samples, and data32
    # would be empty. Without float64 samples, data32 must be there.
    flat32 = flat[:0] if flat.size and r.left < 4 else r.f32_array("data32")
    if not (math.isfinite(period) and period > 0.0):
        raise RigError(f"{what}.sample_period = {period!r}: must be a finite number > 0 (s)")
    if flat.size and flat32.size:
        raise RigError(f"{what}.data32 = <{flat32.size} values>: must be empty when data "
                       f"holds the samples ({flat.size} values); the samples go in one of them")
    if flat32.size:
        flat = flat32.astype(np.float64)
        field = "data32"
    else:
        field = "data"
    if flat.size != n * len(names):
        raise RigError(f"{what}.{field} = <{flat.size} values>: must hold n_samples x channels "
                       f"= {n} x {len(names)} = {n * len(names)} values (sample-major)")
    return SampleBlockData(stamp, frame, seq, period, names, units, flat.reshape(n, len(names)))


class SampleBlockEncoder:
    """Serializes rig_interfaces/SampleBlock for one topic's fixed channels, the samples
    in `data` (precision "float64") or in `data32` ("float32", half the bytes)."""

    def __init__(self, frame_id: str, channel_names: Sequence[str], units: Sequence[str],
                 precision: str = "float64"):
        if len(channel_names) != len(units):
            raise ValueError("one unit per channel")
        if precision not in ("float64", "float32"):
            raise ValueError(f"precision {precision!r}: float64 or float32")
        self.n_channels = len(channel_names)
        self.precision = precision
        w = CdrWriter()
        self._stamp = w.slot(8, align=4)
        w.string(frame_id)
        self._sequence = w.slot(8)               # sequence, then sample_period: both 8-aligned
        w.slot(8)
        w.strings(list(channel_names))
        w.strings(list(units))
        self._counts = w.slot(8, align=4)        # n_samples, len(data)
        self._template = bytes(w.buf)
        # float64 data start 8-aligned.  rclpy sizes an empty float64[] as if aligned to 8
        # too: these bytes are then slack at the end (cdr.py), same length either way.
        self._data_pad = bytes(w.padding(8))

    def encode(self, sec: int, nanosec: int, sequence: int, sample_period: float,
               samples: np.ndarray) -> bytes:
        """samples: (n, n_channels) floats -> serialized message bytes."""
        n = samples.shape[0]
        if samples.shape != (n, self.n_channels):
            raise ValueError(f"samples must be (n, {self.n_channels}), got {samples.shape}")
        head = bytearray(self._template)
        _STAMP.pack_into(head, self._stamp, sec, nanosec)
        _SEQUENCE_PERIOD.pack_into(head, self._sequence, sequence, sample_period)
        if self.precision == "float64":
            data = np.ascontiguousarray(samples, dtype="<f8")
            _COUNTS.pack_into(head, self._counts, n, data.size)
            # data32 empty: its count right after the (8-aligned, 8-byte) samples
            if data.size:
                return b"".join((head, self._data_pad, data.data, _EMPTY_COUNT))
            return b"".join((head, _EMPTY_COUNT, self._data_pad))
        data32 = np.ascontiguousarray(samples, dtype="<f4")
        _COUNTS.pack_into(head, self._counts, n, 0)
        # No slack after the samples: rclpy's serialize_message would add up to 4 bytes
        # (its size of the empty float64[] data, as if 8-aligned), which readers that
        # check the length, as rosbags does, refuse; rclpy reads these bytes the same.
        return b"".join((head, _U32.pack(data32.size), data32.data))


_EMPTY_COUNT = bytes(4)
_U32 = struct.Struct("<I")


def sample_block_values(t0: float, dt: float, sequence: int, channel_names: Sequence[str],
                        units: Sequence[str], samples: np.ndarray, frame_id: str = "",
                        precision: str = "float64") -> dict:
    """The field dict of a SampleBlock for `cdr.encode` (tests, simulated bags); the
    samples in `data` (precision "float64") or `data32` ("float32")."""
    samples = np.asarray(samples, dtype=float)
    empty = np.zeros(0)
    return {"header": header_values(t0, frame_id), "sequence": int(sequence),
            "sample_period": float(dt), "channel_names": list(channel_names),
            "units": list(units), "n_samples": int(samples.shape[0]),
            "data": samples if precision == "float64" else empty,
            "data32": samples if precision == "float32" else empty}

