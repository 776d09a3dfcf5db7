"""Write rosbag2-layout MCAP bags: ``<bag>/<bag>_0.mcap`` + ``<bag>/metadata.yaml``.

The bytes follow what ``ros2 bag record -s mcap`` (Jazzy) writes, so ``ros2
bag``, Foxglove and rosbags open our bags: MCAP profile ``ros2``, one schema
per type (encoding ``ros2msg``, rosbag2's concatenated definition), one
channel per topic (message encoding ``cdr``, metadata ``offered_qos_profiles``
and ``topic_type_hash``), a ``rosbag2`` metadata record (``serialized_metadata``
and ``ROS_DISTRO``) after opening and again before closing, and
``metadata.yaml`` (format version 9).

Crash safety: a chunk is closed and handed to the OS when it reaches
``chunk_size`` bytes *or* has been open for ``chunk_interval`` seconds, and
the file then ends with a provisional footer (`crash_safe_file`), so a
recorder killed with SIGKILL leaves a valid MCAP file missing at most about
``chunk_interval`` of data. ``metadata.yaml`` is written when the bag opens
and rewritten (atomically) at most every ``metadata_interval`` seconds with
what has reached the file, so a killed bag opens in readers that need it
(rosbags, ``ros2 bag``) and its counts trail the file by at most about that
much. The file is fsync'ed at most every ``fsync_interval`` seconds (power
loss: plus that). `BagReader` also reads bags cut anywhere. Chunk CRCs are
on, so a reader can tell a damaged chunk from a good one.

Compression defaults to none: probe data (float64 with noisy mantissas) shrinks
by only a few percent with lz4 or zstd, while either halves the writer's
throughput (bench/record.py measures it).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from mcap.writer import CompressionType, Writer

from rig_nodes import __version__
from rig_nodes.bag.crash_safe_file import CrashSafeFile
from rig_nodes.bag.metadata import (
    METADATA_FILE,
    NO_START_NS,
    ROS_DISTRO,
    BagMetadata,
    TopicRecord,
    write_metadata_file,
)
from rig_nodes.bag.msgdefs import MessageDefinition, load_definition
from rig_nodes.bag.qos import QosProfile, dump_profiles
from rig_nodes.errors import RigError, StorageError
from rig_nodes.validation import choice, number, positive

PROFILE = "ros2"
LIBRARY = f"rig_nodes {__version__} (rosbag2 mcap layout)"
COMPRESSIONS = {"none": CompressionType.NONE, "lz4": CompressionType.LZ4,
                "zstd": CompressionType.ZSTD}


@dataclass(frozen=True)
class WriterOptions:
    """How a bag is chunked, compressed and synced; validated on construction."""

    compression: str = "none"
    chunk_size: int = 1 << 20            # bytes of records per chunk (before compression)
    chunk_interval: float = 0.5          # s; upper bound of data a SIGKILL loses
    fsync_interval: float = 1.0          # s; 0 = fsync at every chunk
    metadata_interval: float = 0.5       # s; metadata.yaml trails the file by about this

    def __post_init__(self):
        choice("compression", self.compression, COMPRESSIONS)
        number("chunk_size", self.chunk_size, low=1024, high=1 << 30, integer=True, unit="bytes")
        positive("chunk_interval", self.chunk_interval, unit="s")
        number("fsync_interval", self.fsync_interval, low=0.0, unit="s")
        number("metadata_interval", self.metadata_interval, low=0.0, high=60.0, unit="s")


@dataclass
class _Topic:
    channel_id: int
    record: TopicRecord
    count: int = 0


def timestamped_bag_path(base_dir: str | Path, when: datetime | None = None,
                         prefix: str = "rig") -> Path:
    """``<base_dir>/<prefix>_YYYY_MM_DD-HH_MM_SS`` (rosbag2's naming), made unique.

    Two bags started within the same second get ``-1``, ``-2``... suffixes
    instead of colliding.
    """
    stamp = (when or datetime.now()).strftime("%Y_%m_%d-%H_%M_%S")
    path = Path(base_dir) / f"{prefix}_{stamp}"
    suffix = 0
    while path.exists():
        suffix += 1
        path = Path(base_dir) / f"{prefix}_{stamp}-{suffix}"
    return path


def bag_file_name(bag_dir: Path) -> str:
    """rosbag2's name of the first (only) storage file of a bag directory."""
    return f"{Path(bag_dir).name}_0.mcap"


class BagWriter:
    """One bag being written. Not thread-safe: call it from one thread.

    ``with BagWriter(path) as bag: tid = bag.add_topic(...); bag.write(tid, cdr, t_ns)``.
    Every I/O failure (unwritable folder, disk full) raises RigError naming
    the path; after a failed write the bag refuses further writes, and
    `close` still tries to leave whatever reached the disk readable.
    """

    def __init__(self, path: str | Path, options: WriterOptions | None = None, *,
                 ros_distro: str = ROS_DISTRO,
                 definitions: Callable[[str], MessageDefinition] = load_definition,
                 clock: Callable[[], float] = time.monotonic,
                 file_name: str | None = None):
        self.path = Path(path)
        self.options = options or WriterOptions()
        # file_name: rosbag2's <bag>_0.mcap unless told (a repaired copy keeps its original's)
        self.mcap_path = self.path / (file_name or bag_file_name(self.path))
        self._ros_distro = ros_distro
        self._definitions = definitions
        self._clock = clock
        self._topics: dict[str, _Topic] = {}
        self._by_channel: dict[int, _Topic] = {}
        self._schemas: dict[str, int] = {}
        self._message_count = 0
        self._bytes = 0
        self._start_ns = NO_START_NS
        self._end_ns = 0
        self._chunk_bytes = 0
        self._chunk_opened: float | None = None
        self._last_sync = clock()
        self._durable = _Counts()             # what has reached the file (flushed chunks)
        self._described: _Counts | None = None   # what metadata.yaml says
        self._last_described = clock()
        self._closed = False
        self._failed: RigError | None = None
        self._file = self._create()
        self._mcap = Writer(self._file, chunk_size=1 << 62,  # we decide when chunks end
                            compression=COMPRESSIONS[self.options.compression],
                            enable_crcs=True)
        try:
            self._io(lambda: self._mcap.start(profile=PROFILE, library=LIBRARY), "start")
            self._io(self._write_metadata_record, "start")
            self._io(self._flush_to_disk, "start")
            self._describe()
        except RigError:
            self._closed = True
            try:
                self._file.close()
            except OSError:
                pass  # already reported by the RigError being raised
            raise

    # -- public API ---------------------------------------------------------------------

    def add_topic(self, name: str, type_name: str, offered_qos: Iterable[QosProfile] = (), *,
                  definition: MessageDefinition | None = None,
                  serialization_format: str = "cdr") -> int:
        """Register a topic; returns the id to pass to `write`. Topics are added once."""
        self._check_open()
        if name in self._topics:
            raise RigError(f"bag topic {name!r}: already added (type "
                           f"{self._topics[name].record.type_name})")
        definition = definition or self._definitions(type_name)
        offered = tuple(offered_qos)
        schema_id = self._schemas.get(type_name)
        if schema_id is None:
            schema_id = self._mcap.register_schema(
                name=type_name, encoding=definition.encoding,
                data=definition.text.encode("utf-8", errors="surrogateescape"))
            self._schemas[type_name] = schema_id
        channel_id = self._mcap.register_channel(
            topic=name, message_encoding=serialization_format, schema_id=schema_id,
            metadata={"offered_qos_profiles": dump_profiles(offered),
                      "topic_type_hash": definition.type_hash})
        topic = _Topic(channel_id, TopicRecord(name, type_name, offered, definition.type_hash,
                                               0, serialization_format))
        self._topics[name] = topic
        self._by_channel[channel_id] = topic
        return channel_id

    def write(self, topic_id: int, data: bytes, log_time_ns: int,
              publish_time_ns: int | None = None, sequence: int = 0) -> None:
        """Append one serialized message; ``log_time_ns`` is the receive time."""
        if self._closed or self._failed:
            self._check_open()
        topic = self._by_channel.get(topic_id)
        if topic is None:
            raise RigError(f"bag topic id {topic_id!r}: unknown; add_topic() returns valid ids")
        publish = log_time_ns if publish_time_ns is None else publish_time_ns
        try:
            self._mcap.add_message(topic_id, log_time_ns, data, publish, sequence & 0xFFFFFFFF)
        except OSError as exc:
            self._io_failed(exc, "write")
        topic.count += 1
        self._message_count += 1
        self._bytes += len(data)
        if log_time_ns < self._start_ns:
            self._start_ns = log_time_ns
        if log_time_ns > self._end_ns:
            self._end_ns = log_time_ns
        self._chunk_bytes += len(data) + 32
        if self._chunk_opened is None:
            self._chunk_opened = self._clock()
        if self._chunk_bytes >= self.options.chunk_size:
            self._io(self._end_chunk, "write")
        else:
            self.flush_if_due()

    def flush_if_due(self) -> None:
        """End the open chunk if it is older than ``chunk_interval`` and bring
        metadata.yaml up to date when it is due; call it on a timer too."""
        if self._failed or self._closed:
            return
        if self._chunk_opened is not None and \
                self._clock() - self._chunk_opened >= self.options.chunk_interval:
            self._io(self._end_chunk, "write")
        else:
            self._describe_if_due()

    def flush(self) -> None:
        """End the open chunk now and hand it to the OS (readable even after a SIGKILL)."""
        self._check_open()
        if self._chunk_opened is not None:
            self._io(self._end_chunk, "write")

    def close(self) -> BagMetadata:
        """Finish the MCAP (summary, statistics, footer) and write metadata.yaml."""
        if self._closed:
            return self.metadata()
        self._closed = True
        error = self._failed
        if error is None:
            try:
                # The last chunk and the metadata record reach the file before the final
                # bytes (summary, footer), which then hold no data (see crash_safe_file).
                self._io(self._mcap.flush, "finish")
                self._io(self._write_metadata_record, "finish")
                self._io(self._file.flush, "finish")
                self._file.finalize()
                self._io(self._mcap.finish, "finish")
                self._io(self._flush_to_disk, "finish")
            except RigError as exc:
                error = exc
        try:
            self._file.close()
        except OSError:
            pass  # the error that matters was raised (and kept) by the write before
        if error is not None:
            raise RigError(f"{error} -- bag left without summary; BagReader still reads "
                           f"the data written before the failure (`rig bag reindex` "
                           f"repairs it)")
        metadata = self.metadata()
        write_metadata_file(self.path, metadata)
        return metadata

    def metadata(self) -> BagMetadata:
        """The bag's metadata as of now (what close() writes to metadata.yaml)."""
        return self._metadata_of(self._counts_now())

    def _metadata_of(self, counts: _Counts) -> BagMetadata:
        return BagMetadata(
            relative_file_paths=(self.mcap_path.name,),
            topics=tuple(_record_with_count(t, counts.per_channel.get(t.channel_id, 0))
                         for t in self._topics.values() if t.channel_id in counts.per_channel),
            message_count=counts.messages,
            starting_time_ns=counts.start_ns if counts.messages else NO_START_NS,
            duration_ns=counts.end_ns - counts.start_ns if counts.messages else 0,
            ros_distro=self._ros_distro)

    def _counts_now(self) -> _Counts:
        return _Counts(self._message_count, self._start_ns, self._end_ns,
                       {t.channel_id: t.count for t in self._topics.values()})

    @property
    def message_count(self) -> int:
        return self._message_count

    @property
    def bytes_written(self) -> int:
        """Bytes of message payload accepted so far."""
        return self._bytes

    def topic_counts(self) -> dict[str, int]:
        return {name: t.count for name, t in self._topics.items()}

    @property
    def failed(self) -> RigError | None:
        """The error that stopped this bag, if any."""
        return self._failed

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- internals ------------------------------------------------------------------------

    def _create(self) -> CrashSafeFile:
        if self.path.exists():
            raise RigError(f"bag {str(self.path)!r}: already exists; choose another output "
                           f"directory (a bag is never overwritten)")
        try:
            self.path.mkdir(parents=True)
            return CrashSafeFile(self.mcap_path)
        except OSError as exc:
            raise StorageError(f"bag {str(self.path)!r}: cannot be created ({exc.strerror}); "
                           f"the output directory must be writable") from None

    def _io(self, action: Callable[[], object], what: str) -> None:
        try:
            action()
        except OSError as exc:
            self._io_failed(exc, what)

    def _io_failed(self, exc: OSError, what: str) -> None:
        self._failed = StorageError(f"bag file {str(self.mcap_path)!r}: {what} failed "
                                f"({exc.strerror or exc}); recording stopped")
        raise self._failed from None

    def _check_open(self) -> None:
        if self._failed:
            raise self._failed
        if self._closed:
            raise RigError(f"bag {str(self.path)!r}: already closed")

    def _end_chunk(self) -> None:
        self._mcap.flush()   # ends the chunk and commits it to the file (crash_safe_file)
        self._chunk_bytes = 0
        self._chunk_opened = None
        self._durable = self._counts_now()
        now = self._clock()
        if now - self._last_sync >= self.options.fsync_interval:
            os.fsync(self._file.fileno())
            self._last_sync = now
        self._describe_if_due()

    def _describe_if_due(self) -> None:
        if self._durable != self._described and \
                self._clock() - self._last_described >= self.options.metadata_interval:
            self._describe()

    def _describe(self) -> None:
        """metadata.yaml := what the file holds now (counted at the last chunk written)."""
        durable = self._durable
        try:
            write_metadata_file(self.path, self._metadata_of(durable), fsync=False)
        except RigError as exc:
            self._failed = StorageError(f"{exc}; recording stopped")
            raise self._failed from None
        self._described = durable
        self._last_described = self._clock()

    def _flush_to_disk(self) -> None:
        self._file.flush()
        os.fsync(self._file.fileno())
        self._last_sync = self._clock()

    def _write_metadata_record(self) -> None:
        self._mcap.add_metadata("rosbag2", {"serialized_metadata": self.metadata().serialized(),
                                            "ROS_DISTRO": self._ros_distro})


@dataclass(frozen=True)
class _Counts:
    """Message counts and log-time span at one moment (channel id -> messages)."""

    messages: int = 0
    start_ns: int = NO_START_NS
    end_ns: int = 0
    per_channel: dict = field(default_factory=dict)


def _record_with_count(topic: _Topic, count: int) -> TopicRecord:
    r = topic.record
    return TopicRecord(r.name, r.type_name, r.offered_qos, r.type_description_hash, count,
                       r.serialization_format)


__all__ = ["BagWriter", "WriterOptions", "bag_file_name", "timestamped_bag_path",
           "METADATA_FILE"]
