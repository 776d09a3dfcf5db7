"""Recorder node: every (or the selected) topic into a rosbag2-layout MCAP bag.

    python -m rig_nodes.nodes.recorder --ros-args -p output:=bags/run1 \\
        -p "topics:=[/rig/probes, /rig/shafts]" -p use_sim_time:=true

Parameters (all optional):

``output``             bag directory; default ``bags/rig_<date>-<time>`` of the repo
``topics``             topics to record; default all (as ``ros2 bag record -a``)
``use_sim_time``       stamp and size the bag in sim time (as ``ros2 bag record --use-sim-time``)
``compression``        MCAP chunk compression: none (default), lz4, zstd
``chunk_interval``     s, a chunk is written at least this often (SIGKILL loses <= this)
``fsync_interval``     s, fsync at most this often (0: every chunk)
``discovery_period``   s, how often new topics are looked for
``diagnostics_period`` s, how often /diagnostics gets the recorder's counts
``queue_depth``        subscription depth (messages), enough for bursts of blocks

Subscriptions: at start, to every topic of the rig (`rig_nodes.contract.WIRING`,
or those of them selected), with the QoS that matches the rig's publishers
(`RIG_OFFER`) -- before those exist, so that nothing they send is missed once
matched; then to every other topic as discovery finds it
(``get_topic_names_and_types``), with the QoS that matches all its publishers
(rosbag2's rule). Subscriptions are raw (CDR bytes). A topic's channel goes
into the bag with its first message, with the QoS its publishers offer (from
discovery).

Readiness: once the subscriptions are created the node logs one line
``ready: recording N topics to BAG ...``; `Recorder.publisher_counts` gives,
per subscription, how many publishers it is matched with (also on
/diagnostics as ``publishers <topic>``), `Recorder.subscriptions_by_topic` the
subscriptions themselves. In a rig launch (parameter ``peers``) it announces
itself on /rig/ready once matched with its peers' publishers
(`rig_nodes.nodes.readiness`), which the simulator waits for.

Time: log time is the receive time. On wall time it is the DDS receive
timestamp, and messages of all subscriptions are taken together and stored in
receive order, so that the file's order is its log-time order (a reader that
scans a killed bag without an index, like rosbags, needs that). With
``use_sim_time`` it is the sim time at receipt -- the value of the last /clock
that came before the message, which is what the node clock reads -- worked
out from the order in which the messages were sent (their source
timestamps), once a short window (`SIM_TIME_WINDOW_S`) has let late
deliveries arrive. Not from rclpy's clock: its depth-1 /clock subscription is
updated once per executor wake-up and would stamp a whole burst of blocks with
one time; nor from the receive timestamps: DDS hands different topics over on
different threads, and on a loaded machine blocks were seen arriving after
/clock messages sent up to 0.3 s of sim time later. Publish time is the
publisher's source timestamp (wall clock), as rosbag2 writes it; the header
stamps stay inside the payload.

Each wake-up drains the subscriptions (up to `DRAIN_LIMIT` messages each)
instead of taking one message: rclpy's executor costs more per wake-up than
writing a 13 kB block, so draining is what lets the recorder keep up with
thousands of blocks per second.

SIGINT/SIGTERM close the bag whole (summary, metadata.yaml) and exit 0 (`rig
record`: 128 + the signal number, 130 for Ctrl-C). A write error (disk full)
is logged and reported on /diagnostics; the node keeps running, counts what
it could not store, and exits 1 when stopped.
"""

from __future__ import annotations

import itertools
import signal
import struct
import sys
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from rig_nodes import contract
from rig_nodes.bag import (
    BagWriter,
    MessageDefinition,
    QosProfile,
    WriterOptions,
    adapt_request_to_offers,
    load_definition,
    timestamped_bag_path,
)
from rig_nodes.errors import RigError
from rig_nodes.nodes import bag_ros, runtime
from rig_nodes.nodes.readiness import Readiness
from rig_nodes.parameters import RECORDER
from rig_nodes.paths import BAGS_DIR

DRAIN_LIMIT = 256   # per subscription and wake-up; then let timers (flush, diagnostics) run
#: Sim time: a message is stored in send order this long after it was received, s.
SIM_TIME_WINDOW_S = 0.25
NODE_NAME = "rig_recorder"
CLOCK_TOPIC = contract.CLOCK
#: What the publishers of the rig's topics (rig_nodes.contract.WIRING) offer: every
#: one of them is reliable and volatile (simulator DATA_QOS and /clock, analyzer,
#: speed node); the request is adapted from it (adapt_request_to_offers).
RIG_OFFER = QosProfile(history="keep_last", depth=contract.RELIABLE_QOS.depth,
                       reliability=contract.RELIABLE_QOS.reliability,
                       durability=contract.RELIABLE_QOS.durability)


@dataclass(frozen=True)
class RecorderConfig:
    output: Path
    topics: tuple[str, ...]
    compression: str
    chunk_interval: float
    fsync_interval: float
    discovery_period: float
    diagnostics_period: float
    queue_depth: int
    peers: tuple[str, ...]


def parse_config(values: Mapping[str, Any], option: Callable[[str], str] = str
                 ) -> RecorderConfig:
    """Validated parameters (rig_nodes.parameters.RECORDER); a bad one raises ConfigError
    naming it (as ``option(name)``: ``rig record`` names its command-line options)."""
    p = RECORDER.validate(values, option)
    return RecorderConfig(**{**p, "output": Path(p["output"]).expanduser() if p["output"]
                             else timestamped_bag_path(BAGS_DIR), "topics": p["topics"] or ()})


def main(argv: list[str] | None = None, *, program: str = NODE_NAME,
         option: Callable[[str], str] = str, exit_by_signal: bool = False) -> int:
    """Run until SIGINT/SIGTERM; 0 = bag closed whole (``exit_by_signal``: 128 + the
    signal's number instead, as a shell command reports it), 1 = data lost, 2 = bad
    setup (bad parameter or unusable output folder: nothing was recorded)."""
    def finish(node: Recorder, why: str | None) -> int:
        status = node.close(f"stopped by {why}")
        if exit_by_signal and status == 0 and why:
            return 128 + signal.Signals[why].value
        return status
    return runtime.run(program, argv, lambda: Recorder(option), finish=finish)


def clock_ns(data: bytes) -> int | None:
    """The time in a serialized rosgraph_msgs/Clock (CDR: header, int32 sec, uint32 nanosec)."""
    if len(data) < 12 or data[0] != 0:
        return None
    sec, nanosec = struct.unpack_from("<iI" if data[1] & 1 else ">iI", data, 4)
    return sec * 1_000_000_000 + nanosec


@dataclass(frozen=True)
class _Entry:
    """A message taken from a subscription, waiting for its turn to be stored."""

    key: int            # merge order: receive time (wall time) or send time (sim time)
    order: int          # take order, among equal keys
    rec: _Recorded
    data: bytes
    received: int       # DDS receive timestamp, ns
    sent: int           # publisher's source timestamp, ns
    sequence: int


@dataclass
class _Recorded:
    """One subscription: a topic being recorded, or /clock for the sim time only."""

    name: str
    type_name: str
    msg_type: type
    declared: tuple[QosProfile, ...]     # what its publishers are expected to offer
    record: bool = True
    subscription: object = None
    topic_id: int | None = None          # bag channel, added with the first message
    warned: set[str] = field(default_factory=set)


class Recorder(runtime.RigNode):
    """Thin: subscriptions and receive-order merging here, bytes to `BagWriter`."""

    def __init__(self, option: Callable[[str], str] = str):
        super().__init__(RECORDER, NODE_NAME, namespace=None, option=option)
        self.config = parse_config(self.values, option)
        self.sim_time = bool(self.get_parameter("use_sim_time").value)
        self.writer = BagWriter(self.config.output, WriterOptions(
            compression=self.config.compression, chunk_interval=self.config.chunk_interval,
            fsync_interval=self.config.fsync_interval))
        self._subs: dict[str, _Recorded] = {}
        #: topic -> its subscription, filled as topics are subscribed (readiness reads it)
        self.subscriptions_by_topic: dict[str, object] = {}
        self._skipped: set[str] = set()
        self._held: list[_Entry] = []        # taken, not yet in order to be stored
        self._order = itertools.count()
        self._sim_ns = 0                     # sim time: the last /clock stored
        self._lost = 0
        self._last_report = (time.monotonic(), 0)
        which = ", ".join(self.config.topics) if self.config.topics else "all topics"
        self.get_logger().info(f"recording {which} to {self.config.output}")
        self._subscribe_known_topics()
        self._discovery_timer = self.create_timer(self.config.discovery_period, self._discover)
        self._report_timer = self.create_timer(self.config.diagnostics_period, self._report)
        # Chunks of quiet topics must reach the disk on time too, and messages held back
        # at a horizon must not wait for the next message.
        self.create_timer(min(0.1, self.config.chunk_interval / 2), self._on_timer)
        self.get_logger().info(self._ready_line())
        # In a rig launch: announce on /rig/ready once matched with the publishers among
        # its peers (rig_nodes.nodes.readiness); the simulator waits for that.
        self.readiness = Readiness(self, self.config.peers, self.subscriptions_by_topic)
        self.readiness.announce_when_matched()
        self._discover()

    def apply_parameters(self, changed: Mapping[str, Any]) -> None:
        """The discovery and diagnostics periods take effect at once."""
        if "discovery_period" in changed:
            self._discovery_timer = self.replace_timer(
                self._discovery_timer, changed["discovery_period"], self._discover)
        if "diagnostics_period" in changed:
            self._report_timer = self.replace_timer(
                self._report_timer, changed["diagnostics_period"], self._report)
        self.config = replace(self.config, **changed)

    # -- readiness ----------------------------------------------------------------------

    def publisher_counts(self) -> dict[str, int]:
        """Per subscription (topic name), how many publishers it is matched with now."""
        return {name: sub.get_publisher_count()
                for name, sub in self.subscriptions_by_topic.items()}

    def matched(self, topics: Iterable[str] | None = None) -> bool:
        """True when every one of ``topics`` (default: every subscription) has a publisher."""
        counts = self.publisher_counts()
        return all(counts.get(name, 0) > 0 for name in (topics or counts))

    def _ready_line(self) -> str:
        recorded = [name for name, rec in self._subs.items() if rec.record]
        wanted = set(self.config.topics)
        later = sorted(wanted - set(recorded)) if wanted else []
        more = ("other topics as they are discovered" if not wanted else
                f"waiting for {', '.join(later)}" if later else "no others")
        clock = ("sim time (log time follows /clock)" if self.sim_time else "wall time")
        return (f"ready: recording {len(recorded)} topics to {self.config.output} on "
                f"{clock}: {', '.join(recorded) or 'none yet'}; {more}")

    # -- subscriptions ------------------------------------------------------------------

    def _subscribe_known_topics(self) -> None:
        wanted = set(self.config.topics)
        for topic in contract.WIRING:
            if not wanted or topic.name in wanted:
                self._subscribe(topic.name, topic.type, (RIG_OFFER,))
        if self.sim_time and CLOCK_TOPIC not in self._subs:
            # Not recorded, but the sim time of every message comes from it.
            clock = contract.topic(CLOCK_TOPIC)
            self._subscribe(CLOCK_TOPIC, clock.type, (RIG_OFFER,), record=False)

    def _discover(self) -> None:
        wanted = set(self.config.topics)
        for name, types in self.get_topic_names_and_types():
            if name in self._skipped or (wanted and name not in wanted):
                continue
            if name in self._subs:
                self._check_publishers(self._subs[name], types)
                continue
            if len(types) != 1:
                self._skip(name, f"has several types {types}; a bag topic has one")
                continue
            publishers = self.get_publishers_info_by_topic(name)
            if publishers:  # else wait: the offered QoS decides how to subscribe
                self._subscribe(name, types[0],
                                tuple(bag_ros.bag_qos(p.qos_profile) for p in publishers))

    def _subscribe(self, name: str, type_name: str, offered: tuple[QosProfile, ...],
                   record: bool = True) -> None:
        try:
            msg_type = bag_ros.message_class(type_name)
        except RigError as exc:
            self._skip(name, str(exc))
            return
        rec = _Recorded(name, type_name, msg_type, offered, record)

        def on_message(data: bytes, info: dict) -> None:
            self._held.append(self._entry(rec, data, info))
            self._drain()

        qos = bag_ros.rclpy_qos(adapt_request_to_offers(offered, self.config.queue_depth))
        rec.subscription = self.create_subscription(msg_type, name, on_message, qos, raw=True)
        self._subs[name] = rec
        self.subscriptions_by_topic[name] = rec.subscription
        self.get_logger().info(f"{'recording' if record else 'following'} {name} "
                               f"[{type_name}] ({qos.reliability.short_key}, "
                               f"{qos.durability.short_key})")

    def _check_publishers(self, rec: _Recorded, types: list[str]) -> None:
        """A topic subscribed in advance: say once if a publisher cannot be matched."""
        others = [t for t in types if t != rec.type_name]
        if others and "type" not in rec.warned:
            rec.warned.add("type")
            self.get_logger().warning(f"{rec.name}: also published as {others}; only "
                                      f"{rec.type_name} is recorded")
        request = adapt_request_to_offers(rec.declared, self.config.queue_depth)
        for info in self.get_publishers_info_by_topic(rec.name):
            offer = bag_ros.bag_qos(info.qos_profile)
            for policy, needs, weaker in (("reliability", "reliable", "best_effort"),
                                          ("durability", "transient_local", "volatile")):
                if getattr(request, policy) == needs and getattr(offer, policy) == weaker \
                        and policy not in rec.warned:
                    rec.warned.add(policy)
                    self.get_logger().warning(
                        f"{rec.name}: a publisher ({info.node_namespace.rstrip('/')}/"
                        f"{info.node_name}) offers {weaker}, the recorder requests {needs} "
                        f"(the rig's QoS): its messages are not recorded")

    def _skip(self, name: str, why: str) -> None:
        self._skipped.add(name)
        self.get_logger().warning(f"not recording {name}: {why}")

    # -- receiving: all subscriptions, merged in time order -----------------------------

    def _entry(self, rec: _Recorded, data: bytes, info: dict) -> _Entry:
        received = info.get("received_timestamp") or time.time_ns()
        sent = info.get("source_timestamp") or received
        # Wall time: merged (and logged) by receive time. Sim time: merged by send time,
        # which orders /clock and data as the simulator published them.
        key = sent if self.sim_time else received
        return _Entry(key, next(self._order), rec, data, received, sent,
                      info.get("publication_sequence_number") or 0)

    def _drain(self, final: bool = False) -> int:
        """Take what every subscription holds and store what can be ordered; returns how
        many messages were taken (``final``: store everything).

        Wall time: a message received after the drain began may have an earlier one
        of another topic behind it (the drain has passed that topic already), so
        it waits for the next wake-up. Sim time: messages are stored in the order
        they were sent, once received `SIM_TIME_WINDOW_S` ago -- DDS hands over
        the topics on different threads, and on a loaded machine a block was seen
        to arrive after /clock messages sent tens of milliseconds after it.
        """
        now = horizon = time.time_ns()
        taken_count = 0
        batch = self._held
        for rec in self._subs.values():
            handle, last = rec.subscription.handle, None
            with handle:
                for _ in range(DRAIN_LIMIT):
                    taken = handle.take_message(rec.msg_type, True)
                    if taken is None:
                        break
                    last = self._entry(rec, *taken)
                    batch.append(last)
                    taken_count += 1
                else:   # more queued, all sent or received after `last`
                    horizon = min(horizon, last.key)
        batch.sort(key=lambda e: (e.key, e.order))
        if final:
            ready = len(batch)
        elif self.sim_time:
            settled = now - int(SIM_TIME_WINDOW_S * 1e9)
            ready = next((i for i, e in enumerate(batch)
                          if e.received > settled or e.key >= horizon), len(batch))
        else:
            ready = next((i for i, e in enumerate(batch) if e.key > horizon), len(batch))
        self._held = batch[ready:]
        for entry in batch[:ready]:
            self._process(entry)
        return taken_count

    def _process(self, e: _Entry) -> None:
        rec = e.rec
        if self.sim_time and rec.name == CLOCK_TOPIC:
            value = clock_ns(e.data)
            if value is not None:
                if value < self._sim_ns and "clock" not in rec.warned:
                    rec.warned.add("clock")
                    self.get_logger().warning(
                        f"/clock went back from {self._sim_ns / 1e9:.6f} s to "
                        f"{value / 1e9:.6f} s (a new simulation?); log times follow it")
                self._sim_ns = value
        if rec.record:
            log_time = self._sim_ns if self.sim_time else e.received
            self._store(rec, e.data, log_time, e.sent, e.sequence)

    # -- writing ------------------------------------------------------------------------

    def _store(self, rec: _Recorded, data: bytes, log_time: int, publish_time: int,
               sequence: int) -> None:
        if self.writer.failed:
            self._lost += 1
            return
        try:
            if rec.topic_id is None:
                rec.topic_id = self._add_channel(rec)
            self.writer.write(rec.topic_id, data, log_time, publish_time, sequence)
        except RigError as exc:
            self._lost += 1
            if self.writer.failed:
                self._writer_failed(exc)
            elif "channel" not in rec.warned:
                rec.warned.add("channel")
                self.get_logger().error(f"{rec.name}: {exc}; not recorded")

    def _add_channel(self, rec: _Recorded) -> int:
        """The bag channel of a topic, with the QoS its publishers offer (discovery)."""
        publishers = self.get_publishers_info_by_topic(rec.name)
        offered = tuple(bag_ros.bag_qos(p.qos_profile) for p in publishers) or rec.declared
        announced = next((bag_ros.type_hash_text(p.topic_type_hash) for p in publishers), "")
        try:
            definition = load_definition(rec.type_name)
        except RigError as exc:
            self.get_logger().warning(f"{rec.name}: recording without a schema ({exc})")
            definition = MessageDefinition(rec.type_name, "", "", "")
        if announced and definition.type_hash and announced != definition.type_hash:
            self.get_logger().warning(
                f"{rec.name}: publisher's {rec.type_name} hash {announced} differs from the "
                f"installed definition's {definition.type_hash}; the bag's schema may not "
                f"match the data")
        if not definition.type_hash and announced:
            definition = MessageDefinition(definition.type_name, definition.encoding,
                                           definition.text, announced)
        return self.writer.add_topic(rec.name, rec.type_name, offered, definition=definition)

    def _on_timer(self) -> None:
        if self._held:
            self._drain()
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
                  "time": "sim" if self.sim_time else "wall",
                  **{f"count {topic}": str(n) for topic, n in self.writer.topic_counts().items()},
                  **{f"publishers {topic}": str(n)
                     for topic, n in self.publisher_counts().items()}}
        recorded = sum(1 for rec in self._subs.values() if rec.record)
        self.publish_diagnostics(runtime.ERROR if failed else runtime.OK,
                                 str(failed) if failed else f"recording {recorded} topics",
                                 values)

    def close(self, why: str) -> int:
        """Store what was received, close the bag whole; 0 when everything received
        was stored, else 1."""
        while self._drain(final=True):
            pass   # what DDS delivered before the stop is recorded too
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
