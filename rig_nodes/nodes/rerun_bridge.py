"""Rerun bridge node: the rig's live topics into a rerun viewer or .rrd file.

    python -m rig_nodes.nodes.rerun_bridge --ros-args --params-file config/rerun_bridge.yaml \\
        -p mode:=save -p path:=reports/rerun/run1.rrd

Subscribes (namespace ``/rig`` by default): ``probes``, ``bearing_forces``,
``shaft_block`` (SampleBlock), ``shafts`` (JointState, speeds only when no
``shaft_block`` arrives) and ``order_tracks`` (OrderTrackArray, from the
analyzer) -- raw, decoded by rig_nodes.viz without rclpy.  Logs them on the
``sim_time`` timeline of the message stamps with the rig's default blueprint,
and the Campbell diagram and mode shapes (static) at start-up.

``mode``: ``save`` writes an .rrd (``path``; no viewer -- headless, what CI
uses), ``spawn`` starts a local viewer, ``serve`` runs a gRPC server
(``grpc_port``; ``web_viewer`` adds a web viewer) for a remote viewer.

Never slows the simulator: subscriptions are best effort (the simulator's
batch flow control waits only for reliable subscribers), messages are only
decoded and queued in the callbacks, and a timer logs what was queued every
``flush_period_s`` in one columnar call per entity.  Blocks DDS dropped show
as sequence gaps, counted per topic on /diagnostics (``reliable:=true``:
reliable keep-all subscriptions make the bridge lossless once matched, at the
price of pacing a batch simulator to the bridge).  A message
that does not decode is counted and skipped.  SIGINT/SIGTERM flush and close
the recording (the .rrd is complete, with its footer) and exit 0.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from rclpy.qos import QoSProfile

from rig_nodes import contract
from rig_nodes.errors import RigError
from rig_nodes.nodes import bag_ros, runtime
from rig_nodes.nodes.readiness import Readiness
from rig_nodes.parameters import RERUN_BRIDGE
from rig_nodes.viz.blueprint import RigLayout, default_blueprint
from rig_nodes.viz.bridge_config import parse_bridge_config
from rig_nodes.viz.live import TOPICS, LiveBridgeCore
from rig_nodes.viz.sink import RerunSink, open_recording

NODE_NAME = contract.RERUN_BRIDGE
DRAIN_LIMIT = 256        # messages taken per wake-up before timers get a turn
#: Best effort + keep-last: a slow bridge loses blocks, never holds the simulator.
#: Reliable + keep-all (``reliable:=true``): DDS flow control makes a batch simulator
#: wait for the bridge to take each block (keep-last would still overwrite unread blocks).
LOSSY_QOS = contract.Qos(reliability="best_effort", history="keep_last")
LOSSLESS_QOS = contract.Qos(reliability="reliable", history="keep_all")


class RerunBridge(runtime.RigNode):
    def __init__(self, **kwargs: Any):
        super().__init__(RERUN_BRIDGE, NODE_NAME, **kwargs)
        self.config = c = parse_bridge_config(self.values)
        system = self._model() if c.model_panels else None
        scene = None
        if system is not None:
            from rig_nodes.viz.model_scene import build_model_scene
            scene = build_model_scene(system, c.view)
        probes = tuple(ch.name for ch in system.probe_channels) if system else ()
        forces = tuple(ch.name for ch in system.bearing_channels) if system else ()
        blueprint = default_blueprint(RigLayout(probes, forces, c.view.bode_orders), scene,
                                      c.view)
        self.sink = RerunSink(open_recording(c.target, blueprint))
        if scene is not None:
            self.sink.log_static(scene.items())
        self.core = LiveBridgeCore(self.sink, c.view, probes + forces)
        qos = runtime.ros_qos(LOSSLESS_QOS if c.reliable else LOSSY_QOS, depth=c.queue_depth)
        self._rig_subscriptions = [self._subscribe(rel, type_name, qos)
                                   for rel, type_name in TOPICS.items()]
        self.readiness = Readiness(self, c.peers, {
            self.resolve_topic_name(rel): sub
            for rel, sub in zip(TOPICS, self._rig_subscriptions)})
        self.readiness.announce_when_matched()
        self._flush_timer = self.create_timer(c.flush_period_s, self._flush)
        self._report_timer = self.create_timer(c.diagnostics_period_s, self._report)
        self._flush_ms = 0.0
        where = str(c.target.path) if c.target.mode == "save" else (c.target.uri or "viewer")
        self.where = where
        self.get_logger().info(
            f"ready: {c.target.mode} -> {where}; {'reliable' if c.reliable else 'best-effort'} "
            f"subscriptions to {', '.join(self.resolve_topic_name(t) for t in TOPICS)}")

    def apply_parameters(self, changed: Mapping[str, Any]) -> None:
        """The flush and diagnostics periods take effect at once."""
        if "flush_period_s" in changed:
            self._flush_timer = self.replace_timer(self._flush_timer,
                                                   changed["flush_period_s"], self._flush)
        if "diagnostics_period_s" in changed:
            self._report_timer = self.replace_timer(
                self._report_timer, changed["diagnostics_period_s"], self._report)
        self.config = replace(self.config, **{k: changed[k] for k in changed
                                              if k in ("flush_period_s",
                                                       "diagnostics_period_s")})

    def _model(self):
        from rig_nodes.model.config import load_rotor_config
        from rig_nodes.model.registry import build_model
        return build_model(self.config.model,
                           load_rotor_config(self.config.rotor_config or None))

    def _subscribe(self, rel: str, type_name: str, qos: QoSProfile):
        msg_type = bag_ros.message_class(type_name)
        subscription = None
        receive = self.core.receive

        def on_message(data: bytes) -> None:
            receive(rel, data)
            handle = subscription.handle
            with handle:  # drain what queued up since the wake-up
                for _ in range(DRAIN_LIMIT):
                    taken = handle.take_message(msg_type, True)
                    if taken is None:
                        break
                    receive(rel, taken[0])
        subscription = self.create_subscription(msg_type, rel, on_message, qos, raw=True)
        return subscription

    def _flush(self) -> None:
        t0 = time.perf_counter()
        try:
            self.core.flush()
        except RigError as exc:      # e.g. disk full under the .rrd: say so, keep running
            self.get_logger().error(f"logging failed: {exc}")
        self._flush_ms = (time.perf_counter() - t0) * 1e3

    def _report(self) -> None:
        core = self.core
        problems = []
        if core.dropped:
            problems.append(f"{core.dropped} block(s) dropped by the best-effort "
                            f"subscriptions (the simulator is never slowed)")
        if core.malformed:
            problems.append(f"{core.malformed} malformed message(s) skipped")
        values = {"mode": self.config.target.mode, "target": self.where,
                  "rows_logged": str(sum(self.sink.rows.values())),
                  "latest_sim_time_s": "" if core.latest_sim_time is None
                  else f"{core.latest_sim_time:.6f}",
                  "flushes": str(core.flushes), "last_flush_ms": f"{self._flush_ms:.2f}"}
        for rel, st in core.stats.items():
            values[f"received {rel}"] = str(st.received)
            values[f"dropped {rel}"] = str(st.dropped)
            values[f"malformed {rel}"] = str(st.malformed)
            if st.last_error:
                values[f"last_error {rel}"] = st.last_error
        self.publish_diagnostics(runtime.WARN if problems else runtime.OK,
                                 "; ".join(problems) if problems else
                                 f"logging to {self.where}", values)

    def close(self, why: str) -> None:
        self.core.close()
        self._report()
        received = ", ".join(f"{rel} {st.received}" for rel, st in self.core.stats.items())
        dropped = ", ".join(f"{rel} {st.dropped}" for rel, st in self.core.stats.items())
        self.get_logger().info(
            f"{why}: closed {self.where}; received: {received}; dropped: {dropped}; "
            f"malformed: {self.core.malformed}; rows logged: {sum(self.sink.rows.values())}")


def main(argv: list[str] | None = None) -> int:
    """Run until SIGINT/SIGTERM; 0 = recording closed, 2 = bad parameters or target."""
    def finish(node, why):
        node.close(f"stopped by {why}")
        return 0
    return runtime.run(NODE_NAME, argv, RerunBridge, finish=finish)


if __name__ == "__main__":
    sys.exit(main())
