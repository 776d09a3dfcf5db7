"""Order-tracking analyzer node: probe and shaft blocks in, order tracks out.

Subscribes (relative to the node namespace, ``/rig`` by default):
  probes          rig_interfaces/SampleBlock   probe displacements, um
  shaft_block     rig_interfaces/SampleBlock   lp_angle, lp_speed, hp_angle, hp_speed
Publishes:
  order_tracks    rig_interfaces/OrderTrackArray  one message per estimate instant
  /diagnostics    diagnostic_msgs/DiagnosticArray health, dropped blocks, throughput

Both inputs are raw subscriptions (CDR bytes): the samples are decoded as
zero-copy numpy views (rig_nodes.msgs), the blocks of the
two topics are paired by sequence number and stamp (block_pairing), and each
pair goes to a `StreamingOrderTracker` (fixed-lag Kalman smoother; lag_s = 0
gives the causal filter).  The outputs are serialized from a byte template
(rig_nodes.msgs.order_tracks), so the node keeps up with the simulator's batch mode.

Time: every stamp is the data's own (header stamps of the blocks); an
estimate's stamp is the instant it refers to, published ``lag_s`` (or up to
`max_latency_s`) later in data time.  ``use_sim_time`` is set in
config/analyzer.yaml for the node's clock; nothing here waits on it, so a
stopped /clock does not stall the node.

Dropped blocks: a sequence gap on either topic is counted per topic, logged,
reported as WARN on /diagnostics ("lost 2 blocks on /rig/probes (sequence
20..21)"), and the tracker bridges the missing time: estimates within one
settling time of the gap carry QUALITY_DROPPED_INPUT.  A malformed block
(bad CDR, NaN samples, other channels) is rejected the same way and the node
keeps running; so does a block the tracker fails on for any other reason
(logged as one line, counted as ``failed``; the tracker restarts with the next
block).  At standstill (an order below the tracker's minimum frequency) the
order is published with amplitude 0 and QUALITY_LOW_SNR (no estimate), and
tracking resumes when the shafts turn.  When no data has come for `idle_flush_s` (wall clock), or at
SIGINT/SIGTERM, the estimates still held back by the lag are published
(flagged SETTLING at the end of the run).

Run: python -m rig_nodes.nodes.analyzer --ros-args --params-file config/analyzer.yaml
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from rclpy.duration import Duration
from rig_interfaces.msg import OrderTrack, OrderTrackArray, SampleBlock

from rig_nodes import contract
from rig_nodes.analysis import StreamingOrderTracker
from rig_nodes.analysis.block_pairing import BlockPair, BlockPairer, Loss
from rig_nodes.analysis.orders import Order, shafts_of
from rig_nodes.analysis.result import OrderTrackResult
from rig_nodes.errors import RigError
from rig_nodes.msgs import TRACK_FLOATS, OrderTrackArrayEncoder, decode_sample_block, stamp_fields
from rig_nodes.nodes import runtime
from rig_nodes.nodes.readiness import Readiness
from rig_nodes.parameters import ANALYZER
from rig_nodes.units import HZ_PER_RPM

NODE_NAME = contract.ANALYZER
#: The block pairer's kinds -> the topics they come on.
TOPICS = {"probes": contract.PROBES, "shaft": contract.SHAFT_BLOCK}
DRAIN_LIMIT = 256          # messages taken per callback before timers and the loop run
FINAL_ACK_S = 2.0          # at a stop: how long the last estimates may take to be acknowledged
WARN_HOLD_S = 10.0         # diagnostics stay WARN this long (wall) after a loss or reject
#: Parameters of the tracker: a change starts a fresh tracker with the next block.
TRACKER_PARAMETERS = ("bandwidth_hz", "sweep_rate_rpm_per_s", "lag_s", "output_rate_hz",
                      "max_shaft_rpm", "low_snr_phase_deg")


@dataclass(frozen=True)
class AnalyzerParams:
    orders: tuple[Order, ...]
    bandwidth_hz: float           # 0 = automatic
    sweep_rate_rpm_per_s: float
    lag_s: float                  # -1 = one settling time
    output_rate_hz: float
    max_shaft_rpm: float
    low_snr_phase_deg: float
    idle_flush_s: float
    diagnostics_period_s: float
    queue_depth: int
    peers: tuple[str, ...]

    @property
    def sweep_rate_hz_per_s(self) -> float:
        """Sweep rate of the highest tracked order line, Hz/s."""
        top = max(o.max_multiple for o in self.orders)
        return top * self.sweep_rate_rpm_per_s * HZ_PER_RPM


def parse_params(raw: Mapping[str, Any]) -> AnalyzerParams:
    """Validated node parameters (rig_nodes.parameters.ANALYZER); a bad one raises
    RigError naming it."""
    return AnalyzerParams(**ANALYZER.validate(raw))


class Analyzer(runtime.RigNode):
    def __init__(self, **kwargs: Any):
        super().__init__(ANALYZER, NODE_NAME, **kwargs)
        self.params = AnalyzerParams(**self.values)
        self.shafts = shafts_of(self.params.orders)
        self.pairer = BlockPairer()
        self.tracker: StreamingOrderTracker | None = None
        self.encoder: OrderTrackArrayEncoder | None = None
        self.layout: tuple | None = None            # (channels, unit, fs) of the tracker
        self.counts = {"blocks probes": 0, "blocks shaft_block": 0, "pairs": 0,
                       "estimates published": 0, "rejected": 0, "malformed": 0, "failed": 0,
                       "restarts": 0}
        self.lost = {TOPICS[k]: 0 for k in TOPICS}
        self.problems: dict[str, tuple[str, float]] = {}   # kind -> (text, wall time)
        self.last_data_wall = None
        self.pending_output = False                 # estimates held back by the lag
        self.data_time = 0.0
        self.busy_s = 0.0                           # wall time spent decoding and tracking
        self.data_s = 0.0                           # data time processed
        self._diag_wall = time.monotonic()
        self._report_soon = False
        self._unpaired = 0
        qos = runtime.ros_qos(contract.topic(contract.ORDER_TRACKS).qos,
                              depth=self.params.queue_depth)
        # Deep enough for the burst of a batch run (each message is ~3 kB).
        self.tracks_pub = self.create_publisher(OrderTrackArray, contract.ORDER_TRACKS, qos)
        self.topic_names = {k: self.resolve_topic_name(t) for k, t in TOPICS.items()}
        self.subs = {}
        for kind, topic in TOPICS.items():
            self._subscribe(kind, topic, qos)
        # Wired up (rig_nodes/nodes/readiness.py) when the simulator's blocks come in and
        # the recorder and the bridge take the tracks; the simulator starts only then.
        self.readiness = Readiness(self, self.params.peers, {
            self.resolve_topic_name(contract.ORDER_TRACKS): self.tracks_pub,
            **{self.resolve_topic_name(t): self.subs[k] for k, t in TOPICS.items()}})
        self.readiness.announce_when_matched()
        self.get_logger().info(
            f"ready: tracking {', '.join(o.name for o in self.params.orders)} from "
            f"{self.resolve_topic_name(contract.PROBES)} + "
            f"{self.resolve_topic_name(contract.SHAFT_BLOCK)}, {self.params.output_rate_hz:g} "
            f"estimates/s on {self.resolve_topic_name(contract.ORDER_TRACKS)}")

    def apply_parameters(self, changed: Mapping[str, Any]) -> None:
        """The tracker's parameters: what the lag holds is published, and the next block
        starts a fresh tracker with them (its first settling time flagged SETTLING); the
        flush and diagnostics periods at once."""
        self.params = replace(self.params, **changed)
        if any(name in changed for name in TRACKER_PARAMETERS) and self.tracker is not None:
            self._end_run()
            self.tracker = self.layout = None

    # -- input ---------------------------------------------------------------------------
    def _subscribe(self, kind: str, topic: str, qos: Any) -> None:
        def on_message(raw: bytes) -> None:
            self._on_block(kind, raw)
            self._drain()

        self.subs[kind] = self.create_subscription(SampleBlock, topic, on_message, qos,
                                                   raw=True)

    def _drain(self, limit: int = DRAIN_LIMIT) -> bool:
        """Take what queued up since the wake-up, from both topics in turn: the executor
        costs more per wake-up than a block, and taking one topic's backlog first would
        leave the other's partners waiting (a burst could overflow the pairer). False
        when the queues are empty."""
        for _ in range(limit):
            took = False
            for kind, sub in self.subs.items():
                with sub.handle:
                    taken = sub.handle.take_message(SampleBlock, True)
                if taken is not None:
                    took = True
                    self._on_block(kind, taken[0])
            if not took:
                return False
        return True

    def _on_block(self, kind: str, raw: bytes) -> None:
        topic = TOPICS[kind]
        t_start = time.perf_counter()
        self.last_data_wall = time.monotonic()
        self.counts[f"blocks {topic}"] += 1
        try:
            block = decode_sample_block(raw, self.topic_names[kind])
            restarts = self.pairer.restarts
            pairs = self.pairer.add(kind, block)
        except RigError as exc:
            self._reject("malformed", str(exc))
            return
        for loss in self.pairer.take_losses():
            self._lost(loss)
        unpaired = self.pairer.unexplained_unpaired()
        if unpaired > self._unpaired:
            self._problem("unpaired", f"{unpaired} block(s) in all discarded without a "
                                      "partner of the same sequence on the other topic")
            self._unpaired = unpaired
        if self.pairer.restarts != restarts:
            self.counts["restarts"] += 1
            self.get_logger().warning(f"{self.topic_names[kind]}: sequence or stamp "
                                      "went back: the publisher restarted; new run")
            self._end_run()
            self.layout = None                      # a fresh tracker: time starts over
        for pair in pairs:
            self._track(pair)
        self.busy_s += time.perf_counter() - t_start

    def _track(self, pair: BlockPair) -> None:
        self.counts["pairs"] += 1
        probes = pair.probes
        unit = probes.units[0] if len(set(probes.units)) == 1 else "mixed"
        layout = (probes.channel_names, unit, probes.sample_period)
        if layout != self.layout:
            self._end_run()
            try:
                self._new_tracker(layout)
            except RigError as exc:     # e.g. a bandwidth too wide for this sample rate
                self.layout = self.tracker = None
                self._reject("rejected", f"block {pair.sequence}: cannot track "
                                         f"{list(probes.channel_names)} at "
                                         f"{1.0 / probes.sample_period:g} Hz: {exc}")
                return
        try:
            result = self.tracker.process(probes.data, pair.angles(self.shafts), pair.t0)
            self.data_time = pair.t0 + probes.duration
            self.data_s += probes.duration
            self.pending_output = True
            self._publish(result)
        except RigError as exc:
            self._reject("rejected", f"block {pair.sequence}: {exc}")
        except Exception as exc:    # noqa: BLE001 -- one bad block must not stop the analyzer
            # The tracker's state is suspect after an unexpected error: start a fresh one
            # with the next block (its first settling time is flagged SETTLING).
            self.tracker = self.layout = None
            self.pending_output = False
            self._reject("failed", f"block {pair.sequence}: tracker failed "
                                   f"({type(exc).__name__}: {exc}); restarting it")

    def _new_tracker(self, layout: tuple) -> None:
        names, unit, period = layout
        p = self.params
        self.tracker = StreamingOrderTracker(
            names, 1.0 / period, p.orders, p.bandwidth_hz or None,
            None if p.lag_s == -1 else p.lag_s, unit=unit, output_rate_hz=p.output_rate_hz,
            max_order_hz=max(o.max_multiple for o in p.orders) * p.max_shaft_rpm * HZ_PER_RPM,
            sweep_rate_hz_per_s=p.sweep_rate_hz_per_s, low_snr_phase_deg=p.low_snr_phase_deg)
        self.encoder = OrderTrackArrayEncoder(self.get_name(), [o.name for o in p.orders],
                                              names, unit)
        self.layout = layout
        t = self.tracker
        self.get_logger().info(
            f"tracking {len(names)} channels ({unit}) at {1.0 / period:g} Hz: bandwidth "
            f"{t.bandwidth_hz:.3g} Hz, lag {t.lag_s:.3g} s (latency up to "
            f"{t.max_latency_s:.3g} s)")

    def _end_run(self) -> None:
        """Publish what the lag still holds (flagged SETTLING at the end)."""
        if self.tracker is not None and self.pending_output:
            self._publish(self.tracker.flush())
        self.pending_output = False

    # -- problems --------------------------------------------------------------------------
    def _lost(self, loss: Loss) -> None:
        topic = self.topic_names[loss.kind]
        self.lost[TOPICS[loss.kind]] += loss.count
        last = loss.first_sequence + loss.count - 1
        seqs = f"sequence {loss.first_sequence}" + (f"..{last}" if loss.count > 1 else "")
        total = self.lost[TOPICS[loss.kind]]
        text = (f"lost {loss.count} block{'s' if loss.count > 1 else ''} on {topic} ({seqs})"
                + (f", {total} on this topic in all" if total > loss.count else "")
                + "; estimates next to the gap are flagged DROPPED_INPUT")
        self.get_logger().warning(text)
        self._problem(f"lost {topic}", text)

    def _reject(self, what: str, text: str) -> None:
        self.counts[what] += 1
        if self.counts[what] <= 5 or self.counts[what] % 100 == 0:
            self.get_logger().error(f"{what} block skipped ({self.counts[what]} so far): {text}")
        self._problem(what, f"{self.counts[what]} {what} block(s) skipped, the last: {text}")

    def _problem(self, kind: str, text: str) -> None:
        """Remember the latest problem of each kind; diagnostics show them while recent."""
        self.problems[kind] = (text, time.monotonic())
        self._report_soon = True

    # -- output ----------------------------------------------------------------------------
    def _publish(self, result: OrderTrackResult) -> None:
        if not len(result):
            return
        values = np.stack([np.broadcast_to(result.speed_rpm[:, :, None], result.amplitude.shape),
                           np.broadcast_to(result.order_frequency_hz[:, :, None],
                                           result.amplitude.shape),
                           result.amplitude_0pk, result.amplitude_pkpk,
                           result.phase_lag_deg, result.math_phase_deg,
                           _bound_pct(result)], axis=-1)
        n = len(result)
        values = values.reshape(n, -1, len(TRACK_FLOATS))   # order-major tracks
        quality = result.quality.reshape(n, -1)
        # the close-order error bound is NaN where it was not computed (LOW_SNR, young)
        bad = ~np.isfinite(values[:, :, :-1]).all(axis=2)
        if bad.any():
            # The tracker guarantees finite estimates; should one slip through, publish
            # it as no estimate (0, LOW_SNR) rather than a number nobody can use.
            values[:, :, :-1] = np.where(bad[:, :, None], 0.0, values[:, :, :-1])
            values[:, :, -1] = np.where(bad, np.nan, values[:, :, -1])
            quality = np.where(bad, quality | OrderTrack.QUALITY_LOW_SNR, quality).astype(np.uint8)
            self._problem("non-finite", f"{int(bad.sum())} non-finite estimates published "
                                        "as 0 with QUALITY_LOW_SNR")
        lag = 0.0 if math.isinf(result.lag_s) else result.lag_s
        for i in range(n):
            sec, nsec = _stamp(float(result.times[i]))
            self.tracks_pub.publish(self.encoder.encode(sec, nsec, lag, result.bandwidth_hz,
                                                        values[i], quality[i]))
        self.counts["estimates published"] += n

    def housekeeping(self) -> None:
        now = time.monotonic()
        if self.pending_output and self.last_data_wall is not None and \
                now - self.last_data_wall > self.params.idle_flush_s:
            self._end_run()
        period = self.params.diagnostics_period_s
        if now - self._diag_wall >= period or (self._report_soon and
                                                now - self._diag_wall >= 0.1):
            self.diagnostics(now)

    def diagnostics(self, now: float | None = None) -> None:
        now = time.monotonic() if now is None else now
        self._diag_wall, self._report_soon = now, False
        recent = [text for text, at in self.problems.values() if now - at < WARN_HOLD_S]
        t = self.tracker
        if recent:
            level, message = runtime.WARN, "; ".join(recent)
        elif t is None:
            level, message = runtime.OK, "waiting for probe and shaft blocks"
        else:
            level = runtime.OK
            message = (f"tracking {len(t.channel_names)} channels x {len(t.orders)} orders, "
                       f"bandwidth {t.bandwidth_hz:.3g} Hz, lag {t.lag_s:.3g} s")
        values = {**{k.replace(" ", "_"): str(n) for k, n in self.counts.items()},
                  **{f"lost_blocks {self.resolve_topic_name(k)}": str(n)
                     for k, n in self.lost.items()},
                  **{f"unpaired_blocks {self.resolve_topic_name(TOPICS[k])}": str(n)
                     for k, n in self.pairer.unpaired.items()},
                  "data_time_s": f"{self.data_time:.6f}",
                  "processing_rtf": f"{self.data_s / self.busy_s:.1f}" if self.busy_s else "0",
                  "bandwidth_hz": f"{t.bandwidth_hz:.6g}" if t else "",
                  "lag_s": f"{t.lag_s:.6g}" if t else "",
                  "max_latency_s": f"{t.max_latency_s:.6g}" if t else ""}
        self.publish_diagnostics(level, message, values, stamp=_stamp(self.data_time))


def _bound_pct(result: OrderTrackResult) -> np.ndarray:
    """(n, K, C) close-order error bound in percent (the streaming tracker's, error_bound.py);
    NaN where there is none."""
    if result.error_bound_pct is None:
        return np.full(result.amplitude.shape, np.nan)
    return result.error_bound_pct


def _stamp(t: float) -> tuple[int, int]:
    fields = stamp_fields(t)
    return fields["sec"], fields["nanosec"]


def main(argv: list[str] | None = None) -> int:
    """Run until SIGINT/SIGTERM; 0 = stopped, 2 = bad parameters."""
    def finish(node, why):
        # Blocks already delivered are part of the run: track them, publish what the
        # lag holds back, and let the recorder (stopped after this node) take it all.
        for _ in range(10):               # bounded: a producer still running must not hold us
            if not node._drain(limit=node.params.queue_depth):
                break
        node._end_run()
        node.diagnostics()
        node.tracks_pub.wait_for_all_acked(Duration(seconds=FINAL_ACK_S))
        node.get_logger().info(f"stopped by {why}: {node.counts['pairs']} blocks, "
                               f"{node.counts['estimates published']} estimates published")
        return 0
    return runtime.run(NODE_NAME, argv, Analyzer, finish=finish,
                       tick=lambda node: node.housekeeping(), period=0.05)


if __name__ == "__main__":
    sys.exit(main())
