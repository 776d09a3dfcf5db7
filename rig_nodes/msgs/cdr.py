"""Plain CDR (XCDR1, little endian): the ROS 2 wire format, read and written without ROS.

A serialized ROS 2 message is a 4-byte encapsulation header (``00 01 00 00``
= CDR little endian) followed by the fields in declaration order.  Each
primitive is aligned to its own size, counted from the end of the header
(not from the start of the buffer); a string is a uint32 length (including
the terminating NUL) and the bytes with the NUL; a sequence is a uint32
count and the elements.  An empty ``float64[]`` is its count alone (no
8-byte alignment for zero elements), but rclpy sizes its buffer with a
calculation that does align there, so a message with an empty array in it
comes out of ``serialize_message`` with up to 4 slack bytes per such array
at the end; `CdrWriter` reproduces that length (with zeros).  A DDS payload
may also come padded to a multiple of 4.  Readers ignore whatever follows the
last field.

`CdrReader` reads fields one by one with bounds checks, so a cut or corrupt
message raises `RigError` naming the message and the field; ``float64[]``
comes back as a read-only numpy view of the buffer (no copy).  `CdrWriter`
appends fields to a byte template and can reserve aligned slots, which the
fast encoders fill in place per message.  `decode` / `encode` run either one
over a layout (layouts.py) for the messages without a fast path.

A layout is a tuple of ``(name, kind)``; kind is a `PRIMITIVES` name,
``"string"``, ``"string[]"``, ``"float64[]"``, ``"float32[]"``, a nested layout (a struct), or
a one-element list holding a layout (a sequence of structs).
"""

from __future__ import annotations

import struct
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from rig_nodes.errors import RigError

ENCAPSULATION_LE = b"\x00\x01\x00\x00"   # CDR, little endian, no options
HEADER_SIZE = 4

#: primitive kind -> its little-endian struct (size = alignment)
PRIMITIVES: dict[str, struct.Struct] = {
    "uint8": struct.Struct("<B"), "int32": struct.Struct("<i"), "uint32": struct.Struct("<I"),
    "uint64": struct.Struct("<Q"), "float64": struct.Struct("<d"),
}
_U32, _U64, _F64, _I32 = (PRIMITIVES[k] for k in ("uint32", "uint64", "float64", "int32"))

Layout = tuple[tuple[str, Any], ...]
Kind = str | Layout | list


class CdrReader:
    """Sequential reader over one serialized message; `what` names it in errors."""

    __slots__ = ("buf", "pos", "what")

    def __init__(self, raw: bytes, what: str):
        if len(raw) < HEADER_SIZE:
            raise RigError(f"{what}: CDR payload of {len(raw)} bytes is shorter than the "
                           f"{HEADER_SIZE}-byte encapsulation header")
        if bytes(raw[:2]) != ENCAPSULATION_LE[:2]:
            raise RigError(f"{what}: encapsulation {bytes(raw[:2]).hex()} is not plain CDR "
                           "little endian (0001, what ROS 2 writes); only that is supported")
        self.buf = memoryview(raw)
        self.pos = HEADER_SIZE
        self.what = what

    def take(self, size: int, align: int, field: str) -> int:
        """Skip the padding to `align`, claim `size` bytes; their offset in the buffer."""
        at = self.pos + (-(self.pos - HEADER_SIZE) % align)
        if at + size > len(self.buf):
            raise RigError(f"{self.what}.{field}: message truncated ({len(self.buf)} bytes; "
                           f"the field needs bytes {at}..{at + size - 1}); the message is "
                           f"cut or is not a {self.what}")
        self.pos = at + size
        return at

    def primitive(self, kind: str, field: str):
        s = PRIMITIVES[kind]
        return s.unpack_from(self.buf, self.take(s.size, s.size, field))[0]

    # the hot-path primitives, without the table look-up
    def i32(self, field: str) -> int:
        return _I32.unpack_from(self.buf, self.take(4, 4, field))[0]

    def u32(self, field: str) -> int:
        return _U32.unpack_from(self.buf, self.take(4, 4, field))[0]

    def u64(self, field: str) -> int:
        return _U64.unpack_from(self.buf, self.take(8, 8, field))[0]

    def f64(self, field: str) -> float:
        return _F64.unpack_from(self.buf, self.take(8, 8, field))[0]

    def count(self, field: str, item_size: int, what: str = "sequence length") -> int:
        """A uint32 length, checked against the bytes left (each item takes >= item_size):
        a corrupt length is refused before anything is allocated."""
        n = self.u32(field)
        left = len(self.buf) - self.pos
        if n * item_size > left:
            raise RigError(f"{self.what}.{field}: {what} {n} does not fit in the {left} "
                           "bytes left; the message is cut or corrupt")
        return n

    def string(self, field: str) -> str:
        n = self.count(field, 1, "string length")
        if n == 0:
            return ""                  # some writers send length 0 for an empty string
        at = self.take(n, 1, field)
        try:
            return bytes(self.buf[at:at + n - 1]).decode("utf-8")
        except UnicodeDecodeError:
            raise RigError(f"{self.what}.{field}: string is not UTF-8 "
                           f"({bytes(self.buf[at:at + min(n - 1, 40)])!r})") from None

    def strings(self, field: str) -> tuple[str, ...]:
        return tuple(self.string(f"{field}[{i}]") for i in range(self.count(field, 4)))

    def f64_array(self, field: str) -> np.ndarray:
        """A float64[] as a view of the buffer (read-only when the buffer is bytes);
        nothing is allocated, so `take` checks the length (and names the bytes)."""
        n = self.u32(field)
        at = self.take(8 * n, 8 if n else 1, field)
        return np.frombuffer(self.buf, dtype="<f8", count=n, offset=at)

    def f32_array(self, field: str) -> np.ndarray:
        """A float32[] as a view of the buffer, like `f64_array`."""
        n = self.u32(field)
        at = self.take(4 * n, 4 if n else 1, field)
        return np.frombuffer(self.buf, dtype="<f4", count=n, offset=at)

    @property
    def left(self) -> int:
        """Bytes after the current position (slack, padding or fields a newer writer added)."""
        return len(self.buf) - self.pos

    def read(self, layout: Layout, prefix: str = "") -> dict[str, Any]:
        """The fields of `layout` as a dict (nested dicts, lists of dicts, numpy views)."""
        out: dict[str, Any] = {}
        for name, kind in layout:
            field = prefix + name
            if isinstance(kind, str):
                if kind in PRIMITIVES:
                    out[name] = self.primitive(kind, field)
                elif kind == "string":
                    out[name] = self.string(field)
                elif kind == "string[]":
                    out[name] = self.strings(field)
                elif kind == "float64[]":
                    out[name] = self.f64_array(field)
                elif kind == "float32[]":
                    out[name] = self.f32_array(field)
                else:
                    raise AssertionError(f"layout kind {kind!r}")
            elif isinstance(kind, list):
                out[name] = [self.read(kind[0], f"{field}[{i}].")
                             for i in range(self.count(field, 1))]
            else:
                out[name] = self.read(kind, field + ".")
        return out


class CdrWriter:
    """Builds one serialized message (or a template of one) field by field."""

    def __init__(self):
        self.buf = bytearray(ENCAPSULATION_LE)
        # Body size as rclpy's size calculation counts it: like `size`, but an empty
        # float64[] is aligned to 8 as well.  The message is padded to it at the end.
        self._rclpy_size = 0

    @property
    def size(self) -> int:
        """Bytes after the encapsulation header: what alignment counts from."""
        return len(self.buf) - HEADER_SIZE

    def padding(self, align: int) -> int:
        return -self.size % align

    def _put(self, data: bytes, align: int) -> int:
        """Append `data` aligned to `align`; its offset in the message."""
        self.buf += bytes(self.padding(align))
        at = len(self.buf)
        self.buf += data
        self._rclpy_size += -self._rclpy_size % align + len(data)
        return at

    def align(self, align: int) -> None:
        self._put(b"", align)

    def slot(self, size: int, align: int | None = None) -> int:
        """Reserve `size` zero bytes aligned to `align` (default: `size`); their offset
        in the message, for `struct.pack_into` later."""
        return self._put(bytes(size), size if align is None else align)

    def primitive(self, kind: str, value) -> None:
        s = PRIMITIVES[kind]
        self._put(s.pack(value), s.size)

    def u32(self, value: int) -> None:
        self._put(_U32.pack(value), 4)

    def string(self, text: str) -> None:
        data = text.encode("utf-8") + b"\x00"
        self.u32(len(data))
        self._put(data, 1)

    def strings(self, items: Sequence[str]) -> None:
        self.u32(len(items))
        for text in items:
            self.string(text)

    def f64_array(self, values) -> None:
        arr = np.ascontiguousarray(values, dtype="<f8").reshape(-1)
        self.u32(arr.size)
        if arr.size:
            self._put(arr.tobytes(), 8)
        else:
            self._rclpy_size += -self._rclpy_size % 8

    def f32_array(self, values) -> None:
        arr = np.ascontiguousarray(values, dtype="<f4").reshape(-1)
        self.u32(arr.size)
        if arr.size:
            self._put(arr.tobytes(), 4)

    def write(self, layout: Layout, values: Mapping[str, Any]) -> None:
        for name, kind in layout:
            value = values[name]
            if isinstance(kind, str):
                if kind in PRIMITIVES:
                    self.primitive(kind, value)
                elif kind == "string":
                    self.string(value)
                elif kind == "string[]":
                    self.strings(value)
                elif kind == "float64[]":
                    self.f64_array(value)
                elif kind == "float32[]":
                    self.f32_array(value)
                else:
                    raise AssertionError(f"layout kind {kind!r}")
            elif isinstance(kind, list):
                self.u32(len(value))
                for item in value:
                    self.write(kind[0], item)
            else:
                self.write(kind, value)

    def to_bytes(self) -> bytes:
        """The message, as long as rclpy makes it (slack bytes zero)."""
        return bytes(self.buf) + bytes(self._rclpy_size - self.size)


def decode(raw: bytes, layout: Layout, what: str) -> dict[str, Any]:
    """Fields of one serialized message as a dict; trailing bytes are ignored."""
    return CdrReader(raw, what).read(layout)


def encode(values: Mapping[str, Any], layout: Layout) -> bytes:
    """Serialize a dict shaped like `decode`'s output (the bytes rclpy would send)."""
    writer = CdrWriter()
    writer.write(layout, values)
    return writer.to_bytes()
