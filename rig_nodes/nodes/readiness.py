"""Readiness of a rig node: its endpoints matched with its peers, then announced.

Why matching and not "the node is in the graph": DDS discovery is neither
instant nor symmetric, and a reliable volatile publisher gives a reader that
it has not matched yet nothing, ever. So a node counts as ready only when,
for every endpoint `rig_nodes.contract.endpoints_of` lists for it in this
launch,

* every expected peer node shows an endpoint of the other role on that topic
  in this node's view of the graph, and
* this endpoint's own matched count (`get_subscription_count` of a publisher,
  `get_publisher_count` of a subscription) has reached the number of such
  endpoints in the graph: the graph (ros_discovery_info) can run ahead of the
  DDS match, the count cannot.

A ready node publishes its fully qualified name on `contract.READY_TOPIC`
(transient local, so a launcher or a simulator that joins later still hears
it). The simulator starts sim time only when its own endpoints are matched
and every peer has announced itself: then nothing is published before all
its takers are listening, in both directions of each pair (each side checks
its own end).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from rig_nodes.contract import READY_TOPIC, Endpoint, endpoints_of, parse_peers, rig_name

READY_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: A keyless topic is one instance: a reader of depth 1 would keep only the last of
#: several announcements that arrive between two spins.
READY_LISTEN_QOS = QoSProfile(depth=100, history=HistoryPolicy.KEEP_LAST,
                              reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: How often a node re-checks its matches until it is ready, s (wall time).
CHECK_PERIOD_S = 0.05
#: How often a node that is not ready yet logs what it waits for, s.
REPORT_PERIOD_S = 10.0


class Readiness:
    """Tracks one node's endpoints against its peers; announces once when all match."""

    def __init__(self, node: Node, peers: str | tuple[str, ...],
                 endpoints: Mapping[str, object]):
        """``peers``: the node's checked `peers` parameter (the launch's rig nodes, ()
        when the node runs alone; its text is parsed); ``endpoints``: topic name
        (absolute) -> this node's rclpy
        publisher or subscription on it (read at each check: a node that creates its
        endpoints as it goes, such as the recorder, passes the dict it fills)."""
        self.node = node
        self.peers = peers if isinstance(peers, tuple) else parse_peers(peers)
        self.expected = endpoints_of(node.get_name(), self.peers)
        self._handles = endpoints
        self._pub = node.create_publisher(String, READY_TOPIC, READY_QOS)
        self._announced_peers: set[str] = set()
        node.create_subscription(String, READY_TOPIC, self._on_ready, READY_LISTEN_QOS)
        self.announced = False

    # --- state ----------------------------------------------------------------------
    def missing(self) -> list[str]:
        """What is not matched yet, one short phrase each ([] = wired up)."""
        out = []
        for endpoint in self.expected:
            out.extend(self._missing_at(endpoint))
        return out

    def peers_not_ready(self, among: Iterable[str] | None = None) -> list[str]:
        names = self.peers if among is None else tuple(among)
        me = self.node.get_name()
        return [p for p in names if p != me and rig_name(p) not in self._announced_peers]

    def announce(self) -> None:
        """Say "ready" once (log line and READY_TOPIC)."""
        if self.announced:
            return
        self.announced = True
        fqn = self.node.get_fully_qualified_name()
        self._pub.publish(String(data=fqn))
        wired = ", ".join(f"{e.topic} {'to' if e.role == 'publisher' else 'from'} "
                          f"{'+'.join(e.peers)}" for e in self.expected) or "no peers"
        self.node.get_logger().info(f"wired up: {wired}")

    def announce_when_matched(self) -> None:
        """A timer announces as soon as `missing()` is empty (nodes that only wait);
        while it waits, the log says for what every REPORT_PERIOD_S."""
        timer = None
        started = time.monotonic()
        reported = [started]

        def check() -> None:
            missing = self.missing()
            if not missing:
                self.announce()
                timer.cancel()
            elif time.monotonic() - reported[0] >= REPORT_PERIOD_S:
                reported[0] = time.monotonic()
                self.node.get_logger().warning(
                    f"not wired up after {reported[0] - started:.0f} s: " + "; ".join(missing))
        # Wall time: on sim time a node timer would wait for /clock, which starts only
        # once everyone is ready.
        timer = self.node.create_timer(CHECK_PERIOD_S, check,
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))

    # --- internals -------------------------------------------------------------------
    def _on_ready(self, msg: String) -> None:
        self._announced_peers.add(msg.data)

    def _missing_at(self, endpoint: Endpoint) -> list[str]:
        handle = self._handles.get(endpoint.topic)
        if handle is None:
            return [f"no {endpoint.role} of {endpoint.topic} yet"]
        if endpoint.role == "publisher":
            infos = self.node.get_subscriptions_info_by_topic(endpoint.topic)
            matched: Callable[[], int] = handle.get_subscription_count
            other = "subscription"
        else:
            infos = self.node.get_publishers_info_by_topic(endpoint.topic)
            matched = handle.get_publisher_count
            other = "publisher"
        me = self.node.get_fully_qualified_name()
        seen = [f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in infos]
        seen = [s for s in seen if s != me]
        out = [f"{other} of {endpoint.topic} by {rig_name(p)} not discovered"
               for p in endpoint.peers if rig_name(p) not in seen]
        count = matched()
        if not out and count < len(seen):
            out.append(f"{endpoint.topic}: {count} of {len(seen)} {other}s matched")
        return out
