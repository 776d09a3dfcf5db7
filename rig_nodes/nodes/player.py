"""Player node: republish a bag's CDR bytes with the recorded timing.

    python -m rig_nodes.nodes.player --ros-args -p bag:=bags/run1 -p rate:=2.0 -p clock:=true

Parameters:

``bag``                  bag directory or .mcap file (required)
``rate``                 playback speed factor; gaps between messages are divided by it
``loop``                 start over at the end
``topics``               only these topics (default: all)
``start``                s after the bag's first message to begin at
``clock``                publish /clock (see below)
``clock_rate``           Hz (wall time) of a synthesized /clock
``queue_depth``          publisher depth (messages)
``wait_for_subscribers`` before playing, wait until every publisher has this many
                         subscriptions (at most ``wait_timeout`` s); 0 = don't wait
``delay``                s to wait before the first message (discovery settles)

Publishers use the recorded offered QoS when all recorded publishers agreed
(else reliable/volatile), with keep-last ``queue_depth``, like ``ros2 bag
play``. Payloads are published as recorded, byte for byte.

/clock, chosen so that a live analyzer fed by a replay sees the sim time it
saw live: the rig's simulator publishes sim time on /clock and stamps its
blocks with it, while a bag's log times are the recorder's wall-clock receive
times. So a recorded /clock topic is simply replayed with everything else (at
``rate`` it runs ``rate`` times faster, consistent with the block stamps); with
``clock:=true`` it is replayed even when ``topics`` leaves it out. Only a bag
without /clock gets one synthesized from the log time, at ``clock_rate``, as
``ros2 bag play --clock`` does.

A damaged bag (truncated, corrupt chunk) is played up to the damage; each
loss is logged as a warning saying what was lost and where.

Options are checked against the bag before anything is published: a start
beyond the bag's end, or after the last message of the selected topics, a
topic the bag does not have, a rate or a wait out of range is an error naming
the option, the value and what the bag allows (exit 2). Once the publishers
exist the node logs ``ready: playing N messages ...``. SIGINT/SIGTERM stop it
at once (no waiting for acknowledgements); exit 0 (``rig replay``: 128 + the
signal number, 130 for Ctrl-C).
"""

from __future__ import annotations

import signal
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from rclpy.duration import Duration
from rosgraph_msgs.msg import Clock

from rig_nodes import contract
from rig_nodes.bag import BagDamage, BagReader, adapt_offer_to_recorded
from rig_nodes.errors import RigError
from rig_nodes.nodes import bag_ros, runtime
from rig_nodes.parameters import PLAYER

NODE_NAME = "rig_player"
CLOCK_TOPIC = contract.CLOCK
#: Longest sleep between checks for a stop signal, s.
MAX_SLEEP = 0.05


@dataclass(frozen=True)
class PlayerConfig:
    bag: Path
    rate: float
    loop: bool
    topics: tuple[str, ...]
    start: float
    clock: bool
    clock_rate: float
    queue_depth: int
    wait_for_subscribers: int
    wait_timeout: float
    delay: float


def parse_config(values: Mapping[str, Any], option: Callable[[str], str] = str
                 ) -> PlayerConfig:
    """Validated parameters (rig_nodes.parameters.PLAYER); a bad one raises ConfigError
    naming it as ``option(name)`` (``rig replay`` names its command-line options)."""
    p = PLAYER.validate(values, option)
    if not p["bag"]:
        raise RigError(f"{option('bag')} = {p['bag']!r}: required, the bag directory or "
                       f".mcap file to play")
    return PlayerConfig(**{**p, "bag": Path(p["bag"]).expanduser(),
                           "topics": p["topics"] or ()})


def main(argv: list[str] | None = None, *, program: str = NODE_NAME,
         option: Callable[[str], str] = str, exit_by_signal: bool = False) -> int:
    """Play the bag (once, or until stopped with loop); 0 on success (``exit_by_signal``:
    128 + the number of the signal that stopped it), 2 on bad input."""
    def loop(node: Player) -> int:
        try:
            node.play()
        finally:
            node.close(wait_for_acks=not node.stop.is_set())
        if exit_by_signal and node.stop.received:
            return 128 + signal.Signals[node.stop.received].value
        return 0
    return runtime.run(program, argv, lambda: Player(option), loop=loop)


class Player(runtime.RigNode):
    """Thin: bytes from `rig_nodes.bag.BagReader` to raw publishers, on schedule."""

    def __init__(self, option: Callable[[str], str] = str):
        super().__init__(PLAYER, NODE_NAME, namespace=None, option=option)
        self._option = option
        self.config = parse_config(self.values, option)
        self._stop = self.stop
        self._publishers_by_topic: dict = {}
        self.reader = BagReader(self.config.bag, on_damage=self._warn_damage)
        try:
            if not self.reader.message_count:
                raise RigError(f"bag {str(self.config.bag)!r}: has no messages to play")
            self._selected = self._select_topics()
            self._first_ns = self._check_start()
            self._publishers_by_topic = self._create_publishers()
        except RigError:
            self.reader.close()
            raise
        self._synthesize_clock = self.config.clock and CLOCK_TOPIC not in self.reader.topics
        self._clock_publisher = (self.create_publisher(Clock, CLOCK_TOPIC, 10)
                                 if self._synthesize_clock else None)
        self.published = 0
        count = sum(self.reader.topics[t].message_count for t in self._publishers_by_topic)
        self.get_logger().info(
            f"ready: playing {count} messages on {len(self._publishers_by_topic)} topics from "
            f"{self.config.bag} ({self._duration_s():.3f} s of bag time, from "
            f"{self.config.start:g} s, rate {self.config.rate:g}"
            f"{', looping' if self.config.loop else ''})")

    def apply_parameters(self, changed: Mapping[str, Any]) -> None:
        """The rate takes effect at once: the bag position reached is kept, what follows
        plays at the new rate."""
        self.config = replace(self.config, **changed)

    def _warn_damage(self, damage: BagDamage) -> None:
        self.get_logger().warning(f"damaged bag, playing what is readable: {damage}")

    def _duration_s(self) -> float:
        return (self.reader.end_time_ns - self.reader.start_time_ns) / 1e9

    def _check_start(self) -> int:
        """The log time to start at; a start with nothing after it is an error."""
        start, duration = self.config.start, self._duration_s()
        where = f"{self._option('start')} = {start!r}"
        if start * 1e9 > self.reader.end_time_ns - self.reader.start_time_ns:
            raise RigError(f"{where}: beyond the end of bag {str(self.config.bag)!r}, whose "
                           f"duration is {duration:.3f} s; allowed 0 .. {duration:.3f} s")
        first = self.reader.start_time_ns + int(round(start * 1e9))
        if self.config.topics and next(self.reader.messages(self._selected, start_ns=first),
                                       None) is None:
            raise RigError(f"{where}: no message of {', '.join(self._selected)} at or after "
                           f"it in bag {str(self.config.bag)!r} (duration {duration:.3f} s)")
        return first

    def _select_topics(self) -> list[str]:
        if not self.config.topics:
            return list(self.reader.topics)
        missing = sorted(set(self.config.topics) - set(self.reader.topics))
        if missing:
            raise RigError(f"{self._option('topics')} = {missing}: not in bag "
                           f"{str(self.config.bag)!r}; it has "
                           f"{', '.join(sorted(self.reader.topics)) or 'no topics'}")
        selected = list(self.config.topics)
        if self.config.clock and CLOCK_TOPIC in self.reader.topics and \
                CLOCK_TOPIC not in selected:
            selected.append(CLOCK_TOPIC)  # clock:=true always brings the recorded sim time
        return selected

    def _create_publishers(self) -> dict:
        publishers = {}
        for name in self._selected:
            info = self.reader.topics[name]
            try:
                msg_type = bag_ros.message_class(info.type_name)
            except RigError as exc:
                self.get_logger().warning(f"not playing {name}: {exc}")
                continue
            qos = bag_ros.rclpy_qos(adapt_offer_to_recorded(info.offered_qos,
                                                            self.config.queue_depth))
            publishers[name] = self.create_publisher(msg_type, name, qos)
        if not publishers:
            raise RigError(f"bag {str(self.config.bag)!r}: none of the topics "
                           f"{self._selected} can be played")
        return publishers

    # -- playing ------------------------------------------------------------------------

    def play(self) -> None:
        self._wait_for_subscribers()
        if not (self.config.delay and self._stop.wait(self.config.delay)):
            self._play()
        how = f"stopped by {self._stop.received}" if self._stop.is_set() else "done"
        self.get_logger().info(f"{how}: played {self.published} messages from "
                               f"{self.config.bag}")

    def _play(self) -> None:
        first = self._first_ns
        while not self._stop.is_set():
            before = self.published
            self._play_once(first)
            if not self.config.loop:
                break
            if self.published == before:
                self.get_logger().warning(f"nothing to play after start = {self.config.start} s"
                                          f"; not looping over an empty selection")
                break

    def _play_once(self, first_ns: int) -> None:
        """One pass; message at log time t goes out at wall t0 + (t - first)/rate. A new
        rate (live parameter) moves t0 so that the bag time reached stays where it is."""
        rate = self.config.rate
        t0 = time.monotonic()
        clock_period = 1.0 / self.config.clock_rate
        next_tick = t0
        for message in self.reader.messages(self._publishers_by_topic, start_ns=first_ns):
            while True:  # sleep until due, ticking /clock and watching for a stop
                now = time.monotonic()
                if self.config.rate != rate:
                    reached = (now - t0) * rate
                    rate = self.config.rate
                    t0 = now - reached / rate
                    next_tick = now
                due = t0 + (message.log_time_ns - first_ns) / 1e9 / rate
                if self._clock_publisher is not None and next_tick <= min(now, due):
                    self._publish_clock(first_ns + int((next_tick - t0) * rate * 1e9))
                    next_tick += clock_period
                    continue
                if now >= due or self._stop.is_set():
                    break
                wake = min(due, next_tick) if self._clock_publisher else due
                time.sleep(min(max(wake - now, 0.0), MAX_SLEEP))
            if self._stop.is_set():
                return
            if self._clock_publisher is not None:
                self._publish_clock(message.log_time_ns)
            self._publishers_by_topic[message.topic].publish(message.data)
            self.published += 1

    def _publish_clock(self, bag_time_ns: int) -> None:
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(bag_time_ns, 1_000_000_000)
        self._clock_publisher.publish(msg)

    def _wait_for_subscribers(self) -> None:
        wanted = self.config.wait_for_subscribers
        if not wanted:
            return
        deadline = time.monotonic() + self.config.wait_timeout
        while not self._stop.is_set():
            waiting = [name for name, pub in self._publishers_by_topic.items()
                       if pub.get_subscription_count() < wanted]
            if not waiting:
                return
            if time.monotonic() > deadline:
                self.get_logger().warning(f"playing without subscribers on {waiting} after "
                                          f"{self.config.wait_timeout} s")
                return
            time.sleep(0.02)

    def close(self, wait_for_acks: bool = True) -> None:
        """Give reliable subscribers the last messages before the process ends (not
        when stopped: Ctrl-C means now)."""
        if wait_for_acks:
            for publisher in self._publishers_by_topic.values():
                publisher.wait_for_all_acked(Duration(seconds=2))
        self.reader.close()


if __name__ == "__main__":
    sys.exit(main())
