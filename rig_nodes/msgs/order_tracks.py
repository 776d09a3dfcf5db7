"""rig_interfaces/OrderTrackArray: the analyzer's template encoder and the viewer's decoder.

An OrderTrackArray of 8 channels x 4 orders is 32 nested OrderTrack
messages; building them as rclpy objects costs ~0.5 ms each, which the
analyzer would pay hundreds of times per second in a batch run.  For fixed
channels, orders, unit and frame_id every string -- and so every field
offset -- is the same in every message, so `OrderTrackArrayEncoder` lays the
bytes out once and each message is that template with the stamp, lag,
bandwidth, the seven float64 fields and the quality of each track written in
place.  Tracks are order-major: all channels of the first order, then the
next order.

Layout (XCDR1 LE): Header, float64 lag_s, float64 bandwidth_hz, OrderTrack[]
tracks; OrderTrack = string channel, string order, float64 speed_rpm,
float64 frequency_hz, float64 amplitude_0pk, float64 amplitude_pkpk, string
unit, float64 phase_lag_deg, float64 math_phase_deg, uint8 quality, float64
error_bound_pct.  error_bound_pct (the close-order error bound,
analysis/error_bound.py) came later: bags recorded before it hold OrderTracks
that end at quality; `decode_order_track_array` reads both and gives NaN for
the missing bound.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rig_nodes.errors import RigError
from rig_nodes.msgs import layouts
from rig_nodes.msgs.cdr import CdrReader, CdrWriter
from rig_nodes.msgs.stamps import header_stamp_ns, header_values, seconds

#: the float64 fields of one OrderTrack, in the order `encode` takes them
TRACK_FLOATS = ("speed_rpm", "frequency_hz", "amplitude_0pk", "amplitude_pkpk",
                "phase_lag_deg", "math_phase_deg", "error_bound_pct")
_STAMP = struct.Struct("<iI")
_F64 = struct.Struct("<d")


class OrderTrackArrayEncoder:
    """Bytes of OrderTrackArray messages for fixed orders x channels."""

    def __init__(self, frame_id: str, orders: Sequence[str], channels: Sequence[str], unit: str):
        self.orders, self.channels = tuple(orders), tuple(channels)
        w = CdrWriter()
        self._stamp = w.slot(8, align=4)
        w.string(frame_id)
        self._lag = w.slot(8)
        self._bandwidth = w.slot(8)
        w.u32(len(self.orders) * len(self.channels))
        floats, quality = [], []
        for order in self.orders:
            for channel in self.channels:
                w.string(channel)
                w.string(order)
                first = [w.slot(8) for _ in range(4)]         # speed .. amplitude_pkpk
                w.string(unit)
                phases = [w.slot(8), w.slot(8)]
                quality.append(w.slot(1))
                floats.append(first + phases + [w.slot(8)])    # .. error_bound_pct
        self._template = bytes(w.buf)
        # byte index of every float64 byte: (tracks * 7, 8), and of every quality byte
        self._float_bytes = (np.array(floats, dtype=np.intp).reshape(-1, 1)
                             + np.arange(8)).astype(np.intp)
        self._quality = np.array(quality, dtype=np.intp)

    @property
    def n_tracks(self) -> int:
        return len(self._quality)

    def encode(self, stamp_sec: int, stamp_nanosec: int, lag_s: float, bandwidth_hz: float,
               values: np.ndarray, quality: np.ndarray) -> bytes:
        """values: (n_tracks, 7) in `TRACK_FLOATS` order; quality: (n_tracks,) uint8;
        tracks order-major (index = order * n_channels + channel)."""
        buf = bytearray(self._template)
        _STAMP.pack_into(buf, self._stamp, stamp_sec, stamp_nanosec)
        _F64.pack_into(buf, self._lag, lag_s)
        _F64.pack_into(buf, self._bandwidth, bandwidth_hz)
        view = np.frombuffer(buf, dtype=np.uint8)
        vals = np.ascontiguousarray(values, dtype="<f8").reshape(-1)
        view[self._float_bytes] = vals.view(np.uint8).reshape(-1, 8)
        view[self._quality] = np.asarray(quality, dtype=np.uint8).reshape(-1)
        return bytes(buf)


@dataclass(frozen=True)
class OrderTrackRow:
    """The fields of one OrderTrack the viewer draws."""

    channel: str
    order: str
    speed_rpm: float
    amplitude_pkpk: float
    unit: str
    phase_lag_deg: float
    quality: int
    error_bound_pct: float = math.nan   # %, close-order error bound; NaN: not computed


@dataclass(frozen=True)
class OrderTrackArrayData:
    t: float                         # s, the instant the estimates refer to
    tracks: tuple[OrderTrackRow, ...]


def decode_order_track_array(raw: bytes, what: str = "OrderTrackArray") -> OrderTrackArrayData:
    m = _read_either(raw, what)
    rows = tuple(OrderTrackRow(t["channel"], t["order"], t["speed_rpm"], t["amplitude_pkpk"],
                               t["unit"], t["phase_lag_deg"], t["quality"],
                               t.get("error_bound_pct", math.nan))
                 for t in m["tracks"])
    for i, row in enumerate(rows):
        if not row.channel or not row.order:
            raise RigError(f"{what}.tracks[{i}]: channel {row.channel!r} and order "
                           f"{row.order!r} must be non-empty")
    return OrderTrackArrayData(seconds(header_stamp_ns(m["header"], what)), rows)


def _read_either(raw: bytes, what: str) -> dict:
    """The message in the current layout, or in the one before error_bound_pct (the
    tracks of such a message end at quality).  A message read in the wrong layout cannot
    end where the buffer does: each track is 8 bytes longer or shorter (and a string
    length lands on float bytes), so the layout that uses up the buffer (up to its
    alignment padding) is the one it was written in."""
    try:
        r = CdrReader(raw, what)
        m = r.read(layouts.ORDER_TRACK_ARRAY)
        if r.left < 8:
            return m
    except RigError as exc:
        first: RigError | None = exc
    else:
        first = None
    try:
        r = CdrReader(raw, what)
        m = r.read(layouts.ORDER_TRACK_ARRAY_V1)
        if r.left < 8:
            return m
    except RigError:
        pass
    if first is not None:
        raise first
    raise RigError(f"{what}: {len(raw)} bytes that are neither an OrderTrackArray nor one "
                   "recorded before OrderTrack.error_bound_pct (trailing bytes)")


def order_track_array_values(t: float, tracks: Sequence[dict], lag_s: float = 0.0,
                             bandwidth_hz: float = 0.0, frame_id: str = "") -> dict:
    """The field dict for `cdr.encode`; `tracks`: dicts of OrderTrack fields (missing
    numbers are 0, a missing error_bound_pct NaN, missing strings '')."""
    full = []
    for tr in tracks:
        row = {name: (0 if kind == "uint8" else 0.0 if kind == "float64" else "")
               for name, kind in layouts.ORDER_TRACK}
        row["error_bound_pct"] = math.nan            # not computed unless given
        row.update(tr)
        full.append(row)
    return {"header": header_values(t, frame_id), "lag_s": float(lag_s),
            "bandwidth_hz": float(bandwidth_hz), "tracks": full}
