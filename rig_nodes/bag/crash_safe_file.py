"""An MCAP output file that, at every instant, ends like a closed MCAP file.

A recorder killed with SIGKILL never writes the MCAP summary and footer, and
readers that insist on a footer (rosbags, ``ros2 bag``) then refuse the whole
bag. So each time the writer hands over data (`flush`, once per chunk), this
file appends it followed by a *provisional tail* -- a DataEnd record, a Footer
that announces no summary (``summary_start = 0``, which tells a reader to scan
the data section) and the closing magic -- and the next flush overwrites that
tail. A file cut off by a kill is therefore a valid, unindexed MCAP file
holding everything flushed before the kill.

Overwriting the tail is done so that the file is valid between any two of the
system calls too (a SIGKILL can land between them): with ``P`` where the old
tail starts and ``B`` the new bytes,

1. the old tail's first 9 bytes become the header of a private record
   (opcode 0x80, which readers skip) spanning exactly ``len(B)`` bytes;
2. the new tail is written at ``P + len(B)`` (the file grows; the private
   record now ends right at the new DataEnd);
3. ``B[9:]`` fills the private record's content;
4. ``B[:9]`` replaces the private header: the new data is in place.

The final flush (the writer's own DataEnd, summary and footer) replaces the
old tail the same way in two steps: everything past the old tail first, then
the first bytes over it, so the old DataEnd stays readable until then. The
caller makes sure the final bytes hold no chunk (flush before finishing), so a
reader of the in-between state finds every chunk it is told about.
"""

from __future__ import annotations

import os
import struct

from rig_nodes.bag.mcap_records import DATA_END, FOOTER, MAGIC, RECORD_HEAD

PRIVATE_OPCODE = 0x80          # MCAP reserves 0x80-0xFF for private records: readers skip them
DATA_END_RECORD = RECORD_HEAD.pack(DATA_END, 4) + struct.pack("<I", 0)   # CRC 0: not computed
FOOTER_NO_SUMMARY = RECORD_HEAD.pack(FOOTER, 20) + struct.pack("<QQI", 0, 0, 0)
PROVISIONAL_TAIL = DATA_END_RECORD + FOOTER_NO_SUMMARY + MAGIC


class CrashSafeFile:
    """The stream `mcap.writer.Writer` writes to: buffered until `flush`, then committed.

    `tell` is the position in the MCAP byte stream (the provisional tail is
    not part of it); `finalize` marks the next flush as the last one.
    """

    def __init__(self, path: os.PathLike | str):
        self.path = path
        # O_EXCL: a bag is never overwritten (the caller checked; this closes the race).
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._committed = 0           # bytes of the MCAP stream on disk (tail excluded)
        self._tail = 0                # bytes of provisional tail after them
        self._pending: list[bytes] = []
        self._pending_size = 0
        self._final = False

    def write(self, data) -> int:
        if not data:
            return 0
        self._pending.append(bytes(data))
        self._pending_size += len(data)
        return len(data)

    def tell(self) -> int:
        return self._committed + self._pending_size

    def fileno(self) -> int:
        return self._fd

    def finalize(self) -> None:
        """The next flush carries the writer's own footer: no provisional tail after it."""
        self._final = True

    def flush(self) -> None:
        if not self._pending:
            return
        parts, size = self._pending, self._pending_size
        self._pending, self._pending_size = [], 0
        if len(parts) > 256:            # IOV_MAX
            parts = [b"".join(parts)]
        while len(parts[0]) < len(PROVISIONAL_TAIL) and len(parts) > 1:
            parts = [parts[0] + parts[1], *parts[2:]]   # the steps below split the first part
        at = self._committed
        if self._final:
            self._commit_final(at, parts, size)
            self._tail = 0
        else:
            self._commit(at, parts, size)
            self._tail = len(PROVISIONAL_TAIL)
        self._committed = at + size

    def close(self) -> None:
        if self._fd >= 0:
            fd, self._fd = self._fd, -1
            os.close(fd)

    # -- internals ------------------------------------------------------------------------

    def _commit(self, at: int, parts: list[bytes], size: int) -> None:
        head = RECORD_HEAD.size
        if not self._tail or size < head:   # nothing to keep valid yet, or no room for it
            self._write([*parts, PROVISIONAL_TAIL], at)
            return
        first = memoryview(parts[0])
        self._write([RECORD_HEAD.pack(PRIVATE_OPCODE, size - head)], at)
        self._write([PROVISIONAL_TAIL], at + size)
        self._write([first[head:], *parts[1:]], at + head)
        self._write([first[:head]], at)

    def _commit_final(self, at: int, parts: list[bytes], size: int) -> None:
        keep = min(self._tail, len(parts[0]))
        first = memoryview(parts[0])
        self._write([first[keep:], *parts[1:]], at + keep)
        self._write([first[:keep]], at)
        os.ftruncate(self._fd, at + size)   # in case the final bytes were the shorter

    def _write(self, parts: list, offset: int) -> None:
        """All of ``parts`` at ``offset``: one pwritev, more only after a short write."""
        parts = [p for p in parts if len(p)]
        while parts:
            n = os.pwritev(self._fd, parts, offset)
            if n <= 0:   # regular files report a full disk as an error, but be sure
                raise OSError(f"wrote nothing at byte {offset}")
            offset += n
            while parts and n >= len(parts[0]):
                n -= len(parts[0])
                parts.pop(0)
            if parts and n:
                parts[0] = memoryview(parts[0])[n:]
