"""Read rosbag2-layout MCAP bags, including ones a crash or a bad disk damaged.

``BagReader(path)`` takes a bag directory (with or without ``metadata.yaml``)
or a single ``.mcap`` file and yields `BagMessage` tuples in log-time order.

A complete file is indexed from its summary (chunk indexes, channels,
statistics). A file without a valid summary -- the recorder was killed, the
disk filled up, the copy was cut short -- is indexed by walking its records
from the start; everything up to the damage is read:

* a chunk cut off by the end of the file gives back every message whose
  bytes are all there (for lz4/zstd chunks: whatever decompresses);
* a chunk whose CRC does not match, or that does not decompress, is skipped
  and the walk continues after it (its length field framed it correctly);
* bytes that do not form a record end the walk.

A file that ends with a footer announcing no summary -- what `BagWriter`
leaves on disk while it records, and so after a SIGKILL -- is read whole by
walking and reported as not closed (kind ``"unclosed"``: nothing is missing
from the file, only the data its writer had not yet flushed).

Each loss is reported once as a `BagDamage` (file, byte offset, what was
lost, how many messages when the bag's own indexes tell) through the
``on_damage`` callback -- by default a `BagDamageWarning` -- and kept in
`BagReader.damage`. A ``metadata.yaml`` whose counts disagree with an intact
MCAP file is reported too (kind ``"stale"``) and the file's counts are used.
"""

from __future__ import annotations

import heapq
import re
import struct
import warnings
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

from rig_nodes.bag import mcap_records as rec
from rig_nodes.bag.metadata import (
    METADATA_FILE,
    NO_START_NS,
    BagMetadata,
    TopicRecord,
    read_metadata_file,
)
from rig_nodes.bag.msgdefs import MessageDefinition
from rig_nodes.bag.qos import QosProfile, parse_profiles
from rig_nodes.errors import RigError, StorageError

_OPCODE_NAMES = {
    rec.HEADER: "header", rec.FOOTER: "footer", rec.SCHEMA: "schema", rec.CHANNEL: "channel",
    rec.MESSAGE: "message", rec.CHUNK: "chunk", rec.MESSAGE_INDEX: "message index",
    rec.CHUNK_INDEX: "chunk index", rec.ATTACHMENT: "attachment",
    rec.ATTACHMENT_INDEX: "attachment index", rec.STATISTICS: "statistics",
    rec.METADATA: "metadata", rec.METADATA_INDEX: "metadata index",
    rec.SUMMARY_OFFSET: "summary offset", rec.DATA_END: "data end",
}


class BagMessage(NamedTuple):
    topic: str
    type_name: str
    data: bytes               # serialized (CDR) message
    log_time_ns: int          # receive time at the recorder
    publish_time_ns: int
    sequence: int


@dataclass(frozen=True)
class TopicInfo:
    name: str
    type_name: str
    serialization_format: str
    offered_qos: tuple[QosProfile, ...]
    type_hash: str
    definition: MessageDefinition
    message_count: int        # as indexed at open (a chunk found corrupt later is not subtracted)


@dataclass(frozen=True)
class StorageFile:
    path: Path
    size: int                 # bytes
    intact: bool              # closed whole (summary) and found undamaged


@dataclass(frozen=True)
class BagDamage:
    """One loss found in a bag; ``str()`` is the warning text."""

    file: str
    offset: int
    description: str
    lost_messages: int | None = None   # None: the bag does not say how many
    #: "damage" (cut, corrupt), "unclosed" (readable whole, but its writer never closed
    #: it: killed or still recording) or "stale" (metadata.yaml disagrees with the file)
    kind: str = "damage"

    def __str__(self) -> str:
        return f"bag file {self.file!r}, byte {self.offset}: {self.description}"


class BagDamageWarning(UserWarning):
    """A bag was read only partly; the message says what was lost and where."""


def _warn(damage: BagDamage) -> None:
    warnings.warn(str(damage), BagDamageWarning, stacklevel=4)


@dataclass
class _Chunk:
    """A group of message records: a Chunk record, or a run of records outside chunks."""

    file: _McapFile
    offset: int                  # of the first record
    length: int                  # bytes available from offset
    start_ns: int
    end_ns: int
    compressed: bool             # a Chunk record (else loose records)
    truncated: bool = False      # the file ends inside it
    channels: set[int] | None = None
    message_count: int | None = None
    message_index_offsets: dict[int, int] = field(default_factory=dict)  # from the summary
    bad: bool = False            # found unreadable (and reported)
    problem: str = ""            # why it is unreadable, when found while indexing


@dataclass
class _McapFile:
    path: Path
    report: Callable[[BagDamage], None]
    schemas: dict[int, rec.Schema] = field(default_factory=dict)
    channels: dict[int, rec.Channel] = field(default_factory=dict)
    chunks: list[_Chunk] = field(default_factory=list)
    channel_counts: dict[int, int] = field(default_factory=dict)
    metadata_records: list[tuple[str, dict[str, str]]] = field(default_factory=list)
    complete: bool | None = False   # None while walking a file whose summary is intact

    def __post_init__(self):
        try:
            self.handle = open(self.path, "rb")
            self.size = self.path.stat().st_size
        except OSError as exc:
            raise StorageError(f"bag file {str(self.path)!r}: cannot be read ({exc.strerror})") \
                from None
        head = self.read(0, len(rec.MAGIC))
        if head != rec.MAGIC:
            if rec.MAGIC.startswith(head):
                self.damaged(0, "the file ends inside the MCAP magic; it holds no data", None)
                return
            self.handle.close()
            raise RigError(f"bag file {str(self.path)!r}: not an MCAP file (starts with "
                           f"{head[:8]!r}, MCAP files start with {rec.MAGIC!r})")
        if not self._index_from_summary():
            self._index_by_walking()
        elif self.complete is None:
            # An intact summary without chunk indexes (unchunked file, e.g. rosbag2's
            # "fastwrite" preset): its messages are found by walking the data section.
            self._index_by_walking()
            self.complete = True

    # -- byte access ------------------------------------------------------------------

    def read(self, offset: int, size: int) -> bytes:
        self.handle.seek(offset)
        return self.handle.read(size)

    def damaged(self, offset: int, description: str, lost: int | None) -> None:
        self.report(BagDamage(str(self.path), offset, description, lost))

    # -- indexing ---------------------------------------------------------------------

    def _index_from_summary(self) -> bool:
        """Use the summary when the file ends with a footer whose CRC checks out."""
        footer_at = self.size - len(rec.MAGIC) - rec.FOOTER_RECORD_SIZE
        if footer_at < len(rec.MAGIC) or self.read(self.size - 8, 8) != rec.MAGIC:
            return False
        footer = self.read(footer_at, rec.FOOTER_RECORD_SIZE)
        opcode, length = rec.RECORD_HEAD.unpack_from(footer)
        if opcode != rec.FOOTER or length != rec.FOOTER_CONTENT.size:
            return False
        summary_start, _, crc = rec.FOOTER_CONTENT.unpack_from(footer, rec.RECORD_HEAD.size)
        if not len(rec.MAGIC) <= summary_start <= footer_at:
            return False
        summary = self.read(summary_start, footer_at - summary_start) if summary_start else b""
        try:
            rec.check_crc(summary + footer[:rec.RECORD_HEAD.size + 16], crc)
            indexes, stats = self._parse_summary(summary)
        except (rec.Corrupt, rec.Truncated, struct.error):
            self.schemas.clear()
            self.channels.clear()
            self.metadata_records.clear()
            return False
        if stats is None:
            return False   # no statistics: nothing tells what the file holds; walk it
        if stats.message_count and not indexes:
            self.complete = None   # intact, but the messages are outside chunks
            return True
        self.channel_counts = dict(stats.channel_message_counts)
        for index in indexes:
            self.chunks.append(_Chunk(
                self, index.chunk_offset, index.chunk_length, index.start_ns, index.end_ns,
                compressed=True, channels=set(index.message_index_offsets) or None,
                message_index_offsets=index.message_index_offsets))
        self.complete = True
        return True

    def _parse_summary(self, summary: bytes):
        indexes, stats = [], None
        for opcode, start, end in rec.iter_records(summary):
            content = memoryview(summary)[start:end]
            if opcode is None:
                if start != len(summary):
                    raise rec.Truncated()
            elif opcode == rec.SCHEMA:
                schema = rec.parse_schema(content)
                self.schemas[schema.id] = schema
            elif opcode == rec.CHANNEL:
                channel = rec.parse_channel(content)
                self.channels[channel.id] = channel
            elif opcode == rec.CHUNK_INDEX:
                indexes.append(rec.parse_chunk_index(content))
            elif opcode == rec.STATISTICS:
                stats = rec.parse_statistics(content)
            elif opcode == rec.METADATA_INDEX:
                offset, length = struct.unpack_from("<QQ", content)
                self._read_metadata_record(offset, length)
        return indexes, stats

    def _read_metadata_record(self, offset: int, length: int) -> None:
        raw = self.read(offset, length)
        opcode, size = rec.RECORD_HEAD.unpack_from(raw)
        if opcode != rec.METADATA or size + rec.RECORD_HEAD.size != length:
            raise rec.Corrupt("metadata index does not point at a metadata record")
        self.metadata_records.append(rec.parse_metadata(memoryview(raw)[rec.RECORD_HEAD.size:]))

    def _index_by_walking(self) -> None:
        """Index the data section record by record, stopping at the first damage."""
        pos = len(rec.MAGIC)
        loose: _Chunk | None = None
        last_chunk: _Chunk | None = None
        head = rec.RECORD_HEAD
        while True:
            if pos >= self.size:
                self.damaged(pos, "the file ends without the MCAP summary: the recorder did not "
                                  "close the bag (killed, or out of disk space); messages it "
                                  "had not yet written are lost", None)
                break
            head_bytes = self.read(pos, head.size)
            if len(head_bytes) < head.size:
                if self.read(pos, 8) == rec.MAGIC[:self.size - pos]:
                    break  # the closing magic, cut short: nothing of value is missing
                self.damaged(pos, "the file ends inside a record header", None)
                break
            opcode, length = head.unpack(head_bytes)
            content_at, end = pos + head.size, pos + head.size + length
            if opcode == rec.MAGIC[0] and self.read(pos, 8) == rec.MAGIC:
                break  # closing magic after the footer
            if opcode not in rec.KNOWN_OPCODES and end > self.size:
                self.damaged(pos, f"bytes that are not an MCAP record (opcode {opcode:#04x}, "
                                  f"length {length}); the rest of the file "
                                  f"({self.size - pos} bytes) cannot be read", None)
                break
            if end > self.size:
                if opcode == rec.CHUNK:
                    self._add_cut_chunk(pos, content_at)
                else:
                    name = _OPCODE_NAMES.get(opcode, "unknown")
                    self.damaged(pos, f"the file ends inside a {name} record (it needs "
                                      f"{length} bytes, {self.size - content_at} are there); "
                                      f"anything written after it is lost (the bag was not "
                                      f"closed)", None)
                break
            if opcode != rec.MESSAGE and loose is not None:
                loose = None
            try:
                loose, last_chunk, done = self._index_record(opcode, pos, content_at, length,
                                                             loose, last_chunk)
            except (rec.Corrupt, rec.Truncated, struct.error):
                name = _OPCODE_NAMES.get(opcode, "unknown")
                self.damaged(pos, f"a {name} record that does not parse; the rest of the file "
                                  f"({self.size - pos} bytes) cannot be read", None)
                break
            if done:
                break
            pos = end
        self._report_bad_chunks()

    def _index_record(self, opcode: int, pos: int, content_at: int, length: int,
                      loose: _Chunk | None, last_chunk: _Chunk | None):
        """Take note of one whole record; returns (loose run, last chunk, stop walking)."""
        end = content_at + length
        if opcode == rec.MESSAGE:
            content = self.read(content_at, rec.MESSAGE_FIXED.size)
            channel, _, log_time, _ = rec.MESSAGE_FIXED.unpack(content)
            if loose is None:
                loose = _Chunk(self, pos, 0, log_time, log_time, compressed=False,
                               channels=set(), message_count=0)
                self.chunks.append(loose)
            loose.length = end - loose.offset
            loose.start_ns, loose.end_ns = min(loose.start_ns, log_time), max(
                loose.end_ns, log_time)
            loose.channels.add(channel)
            loose.message_count += 1
            self._count(channel, 1)
        elif opcode == rec.CHUNK:
            last_chunk = self._add_chunk(pos, content_at, length)
        elif opcode == rec.MESSAGE_INDEX and last_chunk is not None and last_chunk.bad:
            # The index after a corrupt chunk still tells how many messages it held.
            _, n = rec.message_index_count(self.read(content_at, 6))
            last_chunk.message_count = (last_chunk.message_count or 0) + n
        elif opcode in (rec.SCHEMA, rec.CHANNEL):
            self._define(opcode, self.read(content_at, length))
        elif opcode == rec.METADATA:
            self.metadata_records.append(rec.parse_metadata(self.read(content_at, length)))
        elif opcode == rec.DATA_END:
            if self.complete is None:
                pass   # the summary is fine, it just had no chunk index
            elif self._ends_without_summary(end):
                self.report(BagDamage(str(self.path), end, (
                    "the file was not closed (it ends with a footer announcing no summary: "
                    "its recorder is still writing it, or was killed); every message it had "
                    "written was read"), 0, "unclosed"))
            else:
                self.damaged(end, "the MCAP summary after the data section is missing or "
                                  "damaged; all messages were read by scanning the data "
                                  "section", 0)
            return loose, last_chunk, True
        elif opcode == rec.FOOTER:
            return loose, last_chunk, True
        return loose, last_chunk, False

    def _ends_without_summary(self, pos: int) -> bool:
        """A footer with summary start 0 and the closing magic are all that follow ``pos``."""
        if self.size - pos != rec.FOOTER_RECORD_SIZE + len(rec.MAGIC):
            return False
        tail = self.read(pos, rec.FOOTER_RECORD_SIZE + len(rec.MAGIC))
        opcode, length = rec.RECORD_HEAD.unpack_from(tail)
        summary_start, = struct.unpack_from("<Q", tail, rec.RECORD_HEAD.size)
        return (opcode, length, summary_start) == (rec.FOOTER, rec.FOOTER_CONTENT.size, 0) \
            and tail.endswith(rec.MAGIC)

    def _count(self, channel: int, n: int) -> None:
        self.channel_counts[channel] = self.channel_counts.get(channel, 0) + n

    def _define(self, opcode: int, content) -> None:
        if opcode == rec.SCHEMA:
            schema = rec.parse_schema(content)
            self.schemas.setdefault(schema.id, schema)
        else:
            channel = rec.parse_channel(content)
            self.channels.setdefault(channel.id, channel)

    def _add_chunk(self, pos: int, content_at: int, length: int) -> _Chunk:
        """A whole chunk record found by walking: check it now, learn its channels."""
        chunk = _Chunk(self, pos, rec.RECORD_HEAD.size + length, 0, 0, compressed=True)
        self.chunks.append(chunk)
        try:
            header = self.chunk_header(self.read(pos, min(chunk.length, 4096)))
            chunk.start_ns, chunk.end_ns = header.start_ns, header.end_ns
            records = self.chunk_records(chunk)
        except rec.Corrupt as exc:
            chunk.bad, chunk.problem = True, str(exc)
            self._salvage_definitions(chunk)
            return chunk
        chunk.channels, chunk.message_count = self._scan_records(records)
        return chunk

    def _salvage_definitions(self, chunk: _Chunk) -> None:
        """Schema/channel records of a corrupt chunk, so later chunks stay readable.

        Without a summary, a topic's only channel record is in the chunk where
        it first appeared; its messages there are lost either way, but a bit
        flip in a payload leaves the small definition records intact. Records
        that do not parse are ignored.
        """
        try:
            records = self.chunk_records(chunk, verify=False)
        except rec.Corrupt:
            return
        for opcode, start, end in rec.iter_records(records):
            if opcode in (rec.SCHEMA, rec.CHANNEL):
                try:
                    self._define(opcode, memoryview(records)[start:end])
                except (rec.Corrupt, rec.Truncated):
                    continue

    def _add_cut_chunk(self, pos: int, content_at: int) -> None:
        try:
            header = self.chunk_header(self.read(pos, 4096))
        except rec.Corrupt:
            self.damaged(pos, "the file ends inside the header of a chunk; the messages of "
                              "that chunk and anything after it are lost (the bag was not "
                              "closed)", None)
            return
        chunk = _Chunk(self, pos, self.size - pos, header.start_ns, header.end_ns,
                       compressed=True, truncated=True)
        records = self.chunk_records(chunk)
        chunk.channels, chunk.message_count = self._scan_records(records)
        if chunk.message_count:   # the header's span includes the messages that were cut off
            times = [rec.MESSAGE_FIXED.unpack_from(records, start)[2]
                     for opcode, start, _ in rec.iter_records(records) if opcode == rec.MESSAGE]
            chunk.start_ns, chunk.end_ns = min(times), max(times)
        self.chunks.append(chunk)
        kept = chunk.message_count
        self.damaged(pos, f"the file ends inside a chunk ({header.compression or 'uncompressed'},"
                          f" log time {_span(header.start_ns, header.end_ns)}): {kept} of its "
                          f"messages were recovered; the rest of it and anything after it are "
                          f"lost (the bag was not closed)", None)

    def _scan_records(self, records: bytes) -> tuple[set[int], int]:
        channels, count = set(), 0
        for opcode, start, end in rec.iter_records(records):
            if opcode == rec.MESSAGE:
                channel = rec.MESSAGE_FIXED.unpack_from(records, start)[0]
                channels.add(channel)
                count += 1
                self._count(channel, 1)
            elif opcode in (rec.SCHEMA, rec.CHANNEL):
                self._define(opcode, memoryview(records)[start:end])
        return channels, count

    def _report_bad_chunks(self) -> None:
        for chunk in self.chunks:
            if chunk.bad:
                self.report_corrupt(chunk, chunk.problem)

    def report_corrupt(self, chunk: _Chunk, problem: str) -> None:
        lost = chunk.message_count
        if lost is None and chunk.message_index_offsets:
            # The message index records after the chunk say how many it held.
            try:
                lost = sum(rec.message_index_count(self.read(offset + rec.RECORD_HEAD.size, 6))[1]
                           for offset in chunk.message_index_offsets.values())
            except (rec.Truncated, struct.error):
                lost = None
        self.damaged(chunk.offset, f"chunk (log time {_span(chunk.start_ns, chunk.end_ns)}) is "
                                   f"corrupt -- {problem}; skipped, "
                                   f"{'its' if lost is None else lost} messages lost", lost)

    # -- chunk contents ---------------------------------------------------------------

    def chunk_records(self, chunk: _Chunk, verify: bool = True) -> bytes:
        """The (decompressed, CRC-checked) records of a chunk; raises rec.Corrupt."""
        raw = self.read(chunk.offset, chunk.length)
        if not chunk.compressed:
            return raw
        header = self.chunk_header(raw)
        content = memoryview(raw)[rec.RECORD_HEAD.size:]
        data = content[header.records_offset:header.records_offset + header.records_length]
        if chunk.truncated:
            return rec.decompress_prefix(header.compression, data)
        if len(data) != header.records_length:
            raise rec.Corrupt("chunk shorter than its header says")
        records = rec.decompress(header.compression, data, header.uncompressed_size)
        if verify:
            if len(records) != header.uncompressed_size:
                raise rec.Corrupt(f"decompressed to {len(records)} bytes, header says "
                                  f"{header.uncompressed_size}")
            rec.check_crc(records, header.uncompressed_crc)
        return records

    @staticmethod
    def chunk_header(raw: bytes) -> rec.ChunkHeader:
        """The header of the chunk record starting at ``raw[0]``; raises rec.Corrupt."""
        try:
            opcode, _ = rec.RECORD_HEAD.unpack_from(raw)
            if opcode != rec.CHUNK:
                raise rec.Corrupt(f"expected a chunk record, found opcode {opcode:#04x}")
            return rec.parse_chunk_header(memoryview(raw)[rec.RECORD_HEAD.size:])
        except (rec.Truncated, struct.error):
            raise rec.Corrupt("chunk header unreadable") from None

    def close(self) -> None:
        self.handle.close()


class BagReader:
    """Messages and topics of a bag directory (``metadata.yaml`` optional) or ``.mcap`` file."""

    def __init__(self, path: str | Path, *,
                 on_damage: Callable[[BagDamage], None] | None = None):
        self.path = Path(path)
        self.damage: list[BagDamage] = []
        self._on_damage = on_damage or _warn
        self.metadata_file: BagMetadata | None = None
        if self.path.is_dir():
            try:
                self.metadata_file = read_metadata_file(self.path)
            except RigError as exc:
                self._report(BagDamage(str(self.path / METADATA_FILE), 0,
                                       f"ignored, metadata is taken from the MCAP file ({exc})"))
            files = self._storage_files()
        elif self.path.is_file():
            files = [self.path]
        else:
            raise RigError(f"bag {str(self.path)!r}: no such directory or file; give a bag "
                           f"directory (with <name>_0.mcap) or an .mcap file")
        self._files: list[_McapFile] = []
        try:
            for file in files:
                self._files.append(_McapFile(file, self._report))
        except RigError:
            self.close()
            raise
        self._routes = {(i, c.id): (c.topic, self._schema_name(f, c))
                        for i, f in enumerate(self._files) for c in f.channels.values()}
        self.topics: dict[str, TopicInfo] = self._collect_topics()
        self.metadata: BagMetadata = self._metadata()

    # -- public -----------------------------------------------------------------------

    @property
    def complete(self) -> bool:
        """True when every file had an intact summary and nothing was found damaged."""
        return all(f.complete for f in self._files) and not self.damage

    @property
    def message_count(self) -> int:
        return sum(t.message_count for t in self.topics.values())

    @property
    def files(self) -> list[StorageFile]:
        """The MCAP files read, each with whether it is intact (summary, nothing damaged)."""
        return [StorageFile(f.path, f.size, bool(f.complete) and not any(
                    d.file == str(f.path) for d in self.damage)) for f in self._files]

    @property
    def start_time_ns(self) -> int:
        return self.metadata.starting_time_ns

    @property
    def end_time_ns(self) -> int:
        return self.metadata.starting_time_ns + self.metadata.duration_ns

    def messages(self, topics: Iterable[str] | None = None, start_ns: int | None = None,
                 end_ns: int | None = None) -> Iterator[BagMessage]:
        """Messages in log-time order (file order among equal times).

        ``topics``: only these (a name the bag does not have raises RigError);
        ``start_ns``/``end_ns``: only log times in ``[start_ns, end_ns]``.
        """
        wanted = self._wanted_routes(topics)
        chunks = [c for c in self._all_chunks()
                  if not c.bad and (start_ns is None or c.end_ns >= start_ns)
                  and (end_ns is None or c.start_ns <= end_ns)
                  and (c.channels is None or any((self._file_index(c), ch) in wanted
                                                 for ch in c.channels))]
        chunks.sort(key=lambda c: (c.start_ns, self._file_index(c), c.offset))
        heap: list = []
        next_chunk = 0
        while next_chunk < len(chunks) or heap:
            # Open every chunk that may hold a message earlier than the earliest pending one.
            while next_chunk < len(chunks) and (
                    not heap or chunks[next_chunk].start_ns <= heap[0][0]):
                batch = self._chunk_messages(chunks[next_chunk], wanted, start_ns, end_ns)
                if batch:
                    heapq.heappush(heap, (batch[0].log_time_ns, next_chunk, 0, batch))
                next_chunk += 1
            if not heap:
                continue
            _, order, index, batch = heapq.heappop(heap)
            yield batch[index]
            if index + 1 < len(batch):
                heapq.heappush(heap, (batch[index + 1].log_time_ns, order, index + 1, batch))

    def close(self) -> None:
        for file in getattr(self, "_files", []):
            file.close()

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- internals --------------------------------------------------------------------

    def _report(self, damage: BagDamage) -> None:
        self.damage.append(damage)
        self._on_damage(damage)

    def _storage_files(self) -> list[Path]:
        found = sorted(self.path.glob("*.mcap"), key=_split_index)
        if self.metadata_file is not None and self.metadata_file.relative_file_paths:
            listed = [self.path / p for p in self.metadata_file.relative_file_paths]
            missing = [f.name for f in listed if not f.is_file()]
            if not missing:
                return listed
            if found:
                self._report(BagDamage(str(self.path / METADATA_FILE), 0,
                                       f"lists {', '.join(missing)}, which do not exist; "
                                       f"reading {', '.join(f.name for f in found)} instead"))
                self.metadata_file = None
        if not found:
            raise RigError(f"bag {str(self.path)!r}: no .mcap file in the directory")
        return found

    def _all_chunks(self) -> list[_Chunk]:
        return [c for f in self._files for c in f.chunks]

    def _file_index(self, chunk: _Chunk) -> int:
        return self._files.index(chunk.file)

    @staticmethod
    def _schema_name(file: _McapFile, channel: rec.Channel) -> str:
        schema = file.schemas.get(channel.schema_id)
        return schema.name if schema else ""

    def _wanted_routes(self, topics: Iterable[str] | None) -> set[tuple[int, int]]:
        if topics is None:
            return set(self._routes)
        names = set(topics)
        unknown = sorted(names - set(self.topics))
        if unknown:
            raise RigError(f"topics = {unknown}: not in bag {str(self.path)!r}; it has "
                           f"{', '.join(sorted(self.topics)) or 'no topics'}")
        return {key for key, (topic, _) in self._routes.items() if topic in names}

    def _chunk_messages(self, chunk: _Chunk, wanted, start_ns, end_ns) -> list[BagMessage]:
        file_index = self._file_index(chunk)
        try:
            records = chunk.file.chunk_records(chunk)
        except rec.Corrupt as exc:
            chunk.bad = True
            chunk.file.report_corrupt(chunk, str(exc))
            return []
        out = []
        fixed = rec.MESSAGE_FIXED
        routes = self._routes
        for opcode, start, end in rec.iter_records(records):
            if opcode != rec.MESSAGE:
                continue
            channel, sequence, log_time, publish_time = fixed.unpack_from(records, start)
            key = (file_index, channel)
            if key not in wanted or (start_ns is not None and log_time < start_ns) or \
                    (end_ns is not None and log_time > end_ns):
                continue
            topic, type_name = routes[key]
            out.append(BagMessage(topic, type_name, records[start + fixed.size:end], log_time,
                                  publish_time, sequence))
        out.sort(key=lambda m: m.log_time_ns)  # stable: file order among equal times
        return out

    def _collect_topics(self) -> dict[str, TopicInfo]:
        recorded = {t.name: t for t in (self.metadata_file.topics if self.metadata_file else ())}
        topics: dict[str, TopicInfo] = {}
        for file in self._files:
            for channel in file.channels.values():
                schema = file.schemas.get(channel.schema_id)
                type_name = schema.name if schema else ""
                count = file.channel_counts.get(channel.id, 0)
                old = topics.get(channel.topic)
                if old is not None:
                    topics[channel.topic] = _with_count(old, old.message_count + count)
                    continue
                offered = self._offered(channel, recorded.get(channel.topic))
                type_hash = channel.metadata.get("topic_type_hash", "") or (
                    recorded[channel.topic].type_description_hash
                    if channel.topic in recorded else "")
                definition = MessageDefinition(
                    type_name, schema.encoding if schema else "",
                    schema.data.decode("utf-8", errors="surrogateescape") if schema else "",
                    type_hash)
                topics[channel.topic] = TopicInfo(channel.topic, type_name,
                                                  channel.message_encoding, offered, type_hash,
                                                  definition, count)
        return topics

    def _offered(self, channel: rec.Channel, recorded: TopicRecord | None) -> tuple:
        text = channel.metadata.get("offered_qos_profiles")
        if text is not None:
            try:
                return parse_profiles(text, f"{channel.topic}: offered_qos_profiles")
            except RigError as exc:
                self._report(BagDamage(str(self.path), 0, f"QoS of topic {channel.topic!r} "
                                       f"unreadable, using defaults ({exc})", 0))
        return recorded.offered_qos if recorded else ()

    def _metadata(self) -> BagMetadata:
        """metadata.yaml when present and in agreement with intact MCAP files; otherwise
        rebuilt from the MCAP contents."""
        rebuilt = self.mcap_metadata()
        if self.metadata_file is not None and self.complete:
            if _counts(self.metadata_file) == _counts(rebuilt):
                return self.metadata_file
            said = self.metadata_file.message_count
            self._report(BagDamage(str(self.path / METADATA_FILE), 0, (
                f"stale: it says {said} messages, the MCAP file holds {rebuilt.message_count}; "
                f"using the file's counts (`rig bag reindex` rewrites metadata.yaml)"),
                0, "stale"))
        return rebuilt

    def mcap_metadata(self) -> BagMetadata:
        """The bag's metadata as the MCAP files tell it (what reindexing writes)."""
        chunks = [c for c in self._all_chunks() if not c.bad]
        start = min((c.start_ns for c in chunks), default=NO_START_NS)
        end = max((c.end_ns for c in chunks), default=start)
        count = self.message_count
        return BagMetadata(
            relative_file_paths=tuple(f.path.name for f in self._files),
            topics=tuple(TopicRecord(t.name, t.type_name, t.offered_qos, t.type_hash,
                                     t.message_count, t.serialization_format)
                         for t in self.topics.values()),
            message_count=count,
            starting_time_ns=start if count else NO_START_NS,
            duration_ns=end - start if count else 0,
            ros_distro=self._recorded_distro())

    def _recorded_distro(self) -> str:
        for file in self._files:
            for name, values in reversed(file.metadata_records):
                if name == "rosbag2" and values.get("ROS_DISTRO"):
                    return values["ROS_DISTRO"]
        return self.metadata_file.ros_distro if self.metadata_file else ""


def _counts(metadata: BagMetadata) -> tuple:
    return metadata.message_count, sorted((t.name, t.message_count) for t in metadata.topics)


def _with_count(info: TopicInfo, count: int) -> TopicInfo:
    return TopicInfo(info.name, info.type_name, info.serialization_format, info.offered_qos,
                     info.type_hash, info.definition, count)


def _span(start_ns: int, end_ns: int) -> str:
    return f"{start_ns / 1e9:.3f}..{end_ns / 1e9:.3f} s"


def _split_index(path: Path) -> tuple[int, str]:
    match = re.search(r"_(\d+)\.mcap$", path.name)
    return (int(match.group(1)) if match else -1, path.name)
