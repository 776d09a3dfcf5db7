"""Which nodes the ROS graph shows: how the launcher knows that a node is up.

Why the graph and not a node's "ready" log line: it works for every node
whatever it logs (the recorder, the analyzer and the bridge are written by
different people and say different things), and it proves what the other
nodes depend on -- that the node has joined this domain and is discoverable
-- rather than that it reached a line of code. The cost is one DDS
participant in the launcher from just before the nodes start until they are
all up (then it is destroyed, so it does not count against the ~32
participants of a domain for long) and importing rclpy, which happens only
here, in `Launch.start` when the launch file names its nodes.

The watcher has its own rclpy context, no signal handlers (the launcher
handles SIGINT/SIGTERM itself), no parameter services and no /rosout, and
its name starts with ``_`` so that graph tools hide it.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

#: Environment variables that decide which DDS peers a participant finds: the
#: watcher must see the same as the launched nodes, so they are copied from the
#: children's environment into this process before rclpy starts.
DISCOVERY_VARIABLES = (
    "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_STATIC_PEERS", "ROS_LOCALHOST_ONLY",
    "RMW_IMPLEMENTATION", "ROS_LOG_DIR", "AMENT_PREFIX_PATH",
    "FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE", "CYCLONEDDS_URI")


class GraphWatcher:
    """``with GraphWatcher(env) as graph: graph.node_names()`` -> {"/rig/simulator", ...};
    ``graph.ready_names()``: the rig nodes that have announced they are wired up
    (`rig_nodes.nodes.readiness`)."""

    def __init__(self, env: Mapping[str, str]):
        self.env = dict(env)
        self._context = None
        self._node = None
        self._executor = None
        self._ready: set[str] = set()

    def __enter__(self) -> GraphWatcher:
        for key in DISCOVERY_VARIABLES:
            if key in self.env and os.environ.get(key) != self.env[key]:
                os.environ[key] = self.env[key]
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        domain = self.env.get("ROS_DOMAIN_ID")
        self._context = rclpy.Context()
        # args: not sys.argv, whose launch arguments (name:=value) rcl would read as
        # (deprecated) remapping rules for this node.
        rclpy.init(args=["rig_launch"], context=self._context,
                   domain_id=int(domain) if domain else None,
                   signal_handler_options=SignalHandlerOptions.NO)
        self._node = rclpy.create_node(f"_rig_launch_{os.getpid()}", context=self._context,
                                       start_parameter_services=False, enable_rosout=False)
        from rclpy.executors import SingleThreadedExecutor
        from std_msgs.msg import String

        from rig_nodes.contract import READY_TOPIC
        from rig_nodes.nodes.readiness import READY_LISTEN_QOS
        self._node.create_subscription(String, READY_TOPIC,
                                       lambda msg: self._ready.add(msg.data),
                                       READY_LISTEN_QOS)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        return self

    def ready_names(self) -> set[str]:
        """Fully qualified names of the nodes that said they are ready, so far."""
        for _ in range(100):           # take what arrived, without waiting
            before = len(self._ready)
            self._executor.spin_once(timeout_sec=0)
            if len(self._ready) == before:
                break
        return set(self._ready)

    def node_names(self) -> set[str]:
        """Fully qualified names of the nodes discovered so far."""
        return {f"{namespace.rstrip('/')}/{name}"
                for name, namespace in self._node.get_node_names_and_namespaces()}

    def __exit__(self, *exc) -> None:
        if self._executor is not None:
            self._executor.shutdown()
            self._executor = None
        if self._node is not None:
            self._node.destroy_node()
            self._node = None
        if self._context is not None:
            self._context.try_shutdown()
            self._context = None
