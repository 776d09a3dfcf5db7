"""Recorder node: every (or the selected) topic into a rosbag2-layout MCAP bag.

    python -m rig_nodes.nodes.recorder --ros-args -p output:=bags/run1 \\
        -p "topics:=[/rig/probes, /rig/shafts]"

Parameters (all optional):

``output``             bag directory; default ``bags/rig_<date>-<time>`` of the repo
``topics``             topics to record; default all (as ``ros2 bag record -a``)
``compression``        MCAP chunk compression: none (default), lz4, zstd
``chunk_interval``     s, a chunk is written at least this often (SIGKILL loses <= this)
``fsync_interval``     s, fsync at most this often (0: every chunk)
``discovery_period``   s, how often new topics are looked for
``diagnostics_period`` s, how often /diagnostics gets the recorder's counts
``queue_depth``        subscription depth (messages), enough for bursts of blocks

Topics are discovered with ``get_topic_names_and_types``; each is subscribed
raw (CDR bytes, no deserialization) with the QoS that matches all its
publishers (rosbag2's rule), and the publishers' offered QoS is stored in the
bag. Log time is the DDS receive time, publish time the source timestamp; the
header stamp (sim time) stays inside the payload.

Each callback drains its subscription (up to `DRAIN_LIMIT` messages) instead
of taking one message per executor wake-up: rclpy's executor costs more per
wake-up than writing a 13 kB block, so draining is what lets the recorder keep
up with thousands of blocks per second.

SIGINT/SIGTERM close the bag whole (summary, metadata.yaml) and exit 0. A
write error (disk full) is logged and reported on /diagnostics; the node keeps
running, counts what it could not store, and exits 1 when stopped.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from rig_nodes.bag import (BagWriter, MessageDefinition, WriterOptions, adapt_request_to_offers,
                           load_definition, timestamped_bag_path)
from rig_nodes.bag.writer import COMPRESSIONS
from rig_nodes.errors import RigError
from rig_nodes.nodes import bag_ros
from rig_nodes.nodes.readiness import Readiness
from rig_nodes.paths import BAGS_DIR
from rig_nodes.ros_env import ensure_ros_environment
from rig_nodes.validation import choice, non_negative, number, positive

DRAIN_LIMIT = 256   # then let timers (chunk flush, diagnostics) run
NODE_NAME = "rig_recorder"


@dataclass(frozen=True)
class RecorderConfig:
    output: Path
    topics: tuple[str, ...]
    compression: str = "none"
    chunk_interval: float = 0.5
    fsync_interval: float = 1.0
    discovery_period: float = 0.5
    diagnostics_period: float = 1.0
    queue_depth: int = 1000


def parse_config(values: dict) -> RecorderConfig:
    """Validated parameters; a bad one raises ConfigError naming it."""
    output = values.get("output") or ""
    if not isinstance(output, str):
        raise RigError(f"output = {output!r}: must be a directory path (string)")
    return RecorderConfig(
        output=Path(output).expanduser() if output else timestamped_bag_path(BAGS_DIR),
        topics=bag_ros.string_list("topics", values.get("topics")),
        compression=choice("compression", values.get("compression", "none"), COMPRESSIONS),
        chunk_interval=positive("chunk_interval", values.get("chunk_interval", 0.5), "s"),
        fsync_interval=non_negative("fsync_interval", values.get("fsync_interval", 1.0), "s"),
        discovery_period=positive("discovery_period", values.get("discovery_period", 0.5), "s"),
        diagnostics_period=positive("diagnostics_period",
                                    values.get("diagnostics_period", 1.0), "s"),
        queue_depth=number("queue_depth", values.get("queue_depth", 1000), low=1,
                           high=1_000_000, integer=True))


def main(argv: list[str] | None = None) -> int:
    """Run until SIGINT/SIGTERM; 0 = bag closed whole, 1 = data lost, 2 = bad setup
    (bad parameter or unusable output folder: nothing was recorded)."""
    ensure_ros_environment()
    return bag_ros.spin_until_stopped(NODE_NAME, argv, Recorder,
                                      lambda node, why: node.close(f"stopped by {why}"))


class Recorder(Node):
    """Thin: discovery and subscriptions here, bytes to `rig_nodes.bag.BagWriter`."""

    def __init__(self):
        super().__init__(NODE_NAME)
        defaults = RecorderConfig(Path(), ())
        values = {name: bag_ros.declare(self, name, default) for name, default in (
            ("output", ""), ("topics", None), ("compression", defaults.compression),
            ("chunk_interval", defaults.chunk_interval),
            ("fsync_interval", defaults.fsync_interval),
            ("discovery_period", defaults.discovery_period),
            ("diagnostics_period", defaults.diagnostics_period),
            ("queue_depth", defaults.queue_depth))}
        self.config = parse_config(values)
        self.writer = BagWriter(self.config.output, WriterOptions(
            compression=self.config.compression, chunk_interval=self.config.chunk_interval,
            fsync_interval=self.config.fsync_interval))
        self._recorded: dict[str, object] = {}
        self._skipped: set[str] = set()
        self._lost = 0
        self._last_report = (time.monotonic(), 0)
        self._diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_timer(self.config.discovery_period, self._discover)
        self.create_timer(self.config.diagnostics_period, self._report)
        # Chunks of quiet topics must reach the disk on time too.
        self.create_timer(min(0.1, self.config.chunk_interval / 2), self._flush_if_due)
        which = ", ".join(self.config.topics) if self.config.topics else "all topics"
        self.get_logger().info(f"recording {which} to {self.config.output}")
        self._discover()
        # Wired up (rig_nodes/nodes/readiness.py) once it takes every rig topic from its
        # publishers; the simulator starts sim time only then, so the bag starts at 0.
        self.readiness = Readiness(self, bag_ros.declare(self, "peers", ""), self._recorded)
        self.readiness.announce_when_matched()

    # -- discovery ----------------------------------------------------------------------

    def _discover(self) -> None:
        wanted = set(self.config.topics)
        for name, types in self.get_topic_names_and_types():
            if name in self._recorded or name in self._skipped:
                continue
            if wanted and name not in wanted:
                continue
            if len(types) != 1:
                self._skip(name, f"has several types {types}; a bag topic has one")
                continue
            publishers = self.get_publishers_info_by_topic(name)
            if publishers:  # else wait: the offered QoS decides how to subscribe
                self._subscribe(name, types[0], publishers)

    def _subscribe(self, name: str, type_name: str, publishers) -> None:
        try:
            msg_type = bag_ros.message_class(type_name)
        except RigError as exc:
            self._skip(name, str(exc))
            return
        offered = [bag_ros.bag_qos(p.qos_profile) for p in publishers]
        announced = next((bag_ros.type_hash_text(p.topic_type_hash) for p in publishers), "")
        try:
            definition = load_definition(type_name)
        except RigError as exc:
            self.get_logger().warning(f"{name}: recording without a schema ({exc})")
            definition = MessageDefinition(type_name, "", "", announced)
        if announced and definition.type_hash and announced != definition.type_hash:
            self.get_logger().warning(
                f"{name}: publisher's {type_name} hash {announced} differs from the installed "
                f"definition's {definition.type_hash}; the bag's schema may not match the data")
        try:
            topic_id = self.writer.add_topic(name, type_name, offered, definition=definition)
        except RigError as exc:
            if self.writer.failed:
                self._writer_failed(exc)
            else:
                self._skip(name, str(exc))
            return
        subscription = None

        def on_message(data: bytes, info: dict) -> None:
            self._store(topic_id, data, info)
            handle = subscription.handle
            with handle:  # drain what has queued up since the wake-up
                for _ in range(DRAIN_LIMIT):
                    taken = handle.take_message(msg_type, True)
                    if taken is None:
                        break
                    self._store(topic_id, *taken)

        qos = bag_ros.rclpy_qos(adapt_request_to_offers(offered, self.config.queue_depth))
        subscription = self.create_subscription(msg_type, name, on_message, qos, raw=True)
        self._recorded[name] = subscription
        self.get_logger().info(f"recording {name} [{type_name}] "
                               f"({qos.reliability.short_key}, {qos.durability.short_key})")

    def _skip(self, name: str, why: str) -> None:
        self._skipped.add(name)
        self.get_logger().warning(f"not recording {name}: {why}")

    # -- writing ------------------------------------------------------------------------

    def _store(self, topic_id: int, data: bytes, info: dict) -> None:
        if self.writer.failed:
            self._lost += 1
            return
        received = info.get("received_timestamp") or time.time_ns()
        try:
            self.writer.write(topic_id, data, received, info.get("source_timestamp") or received,
                              info.get("publication_sequence_number") or 0)
        except RigError as exc:
            self._lost += 1
            self._writer_failed(exc)

    def _flush_if_due(self) -> None:
        try:
            self.writer.flush_if_due()
        except RigError as exc:
            self._writer_failed(exc)

    def _writer_failed(self, exc: RigError) -> None:
        """Once: say what happened; the node stays up so the error is seen, and counts."""
        self.get_logger().error(f"{exc}; the node keeps running and counts what it cannot "
                                f"store; free space or fix the folder, then record anew")
        self._report()

    # -- reporting ----------------------------------------------------------------------

    def _report(self) -> None:
        now, count = time.monotonic(), self.writer.message_count
        then, before = self._last_report
        self._last_report = (now, count)
        rate = (count - before) / (now - then) if now > then else 0.0
        failed = self.writer.failed
        values = {"bag": str(self.config.output), "messages_written": str(count),
                  "bytes_written": str(self.writer.bytes_written),
                  "messages_per_s": f"{rate:.1f}", "messages_lost": str(self._lost),
                  **{f"count {topic}": str(n) for topic, n in self.writer.topic_counts().items()}}
        status = DiagnosticStatus(
            level=DiagnosticStatus.ERROR if failed else DiagnosticStatus.OK,
            name=f"{NODE_NAME}: recorder", hardware_id=self.get_fully_qualified_name(),
            message=str(failed) if failed else f"recording {len(self._recorded)} topics",
            values=[KeyValue(key=k, value=v) for k, v in values.items()])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.get_clock().now().to_msg()
        self._diagnostics.publish(msg)

    def close(self, why: str) -> int:
        """Close the bag whole; 0 when everything received was stored, else 1."""
        try:
            metadata = self.writer.close()
        except RigError as exc:
            self.get_logger().error(f"{exc}")
            return 1
        if self._lost:
            self.get_logger().error(f"{self._lost} messages could not be stored")
            return 1
        self.get_logger().info(
            f"{why}: bag {self.config.output} closed, {metadata.message_count} messages on "
            f"{len(metadata.topics)} topics")
        return 0


if __name__ == "__main__":
    sys.exit(main())
