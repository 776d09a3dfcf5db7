"""Core of the rerun bridge node (no ROS): raw messages in, batched rerun logging out.

The node hands every received message's CDR bytes to `LiveBridgeCore.receive`
(cheap: decode and queue) and calls `flush` on a timer; a flush joins the
queued blocks of each topic into runs and logs them with one ``send_columns``
per entity, so the cost per flush hardly depends on how many blocks came in.
That is what lets the bridge keep up with the simulator in batch mode; when
it still cannot, the node's best-effort subscriptions drop blocks in DDS and
the sequence gaps are counted here (`TopicStats.dropped`) -- the simulator
is never slowed down.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from rig_nodes import contract, msgs
from rig_nodes.errors import RigError
from rig_nodes.viz.options import ViewOptions
from rig_nodes.viz.orders import series_from_messages
from rig_nodes.viz.rig_logger import RigLogger
from rig_nodes.viz.sink import RerunSink
from rig_nodes.viz.streams import contiguous_runs

#: topic (relative to the rig namespace) -> message type: what the contract wires to the bridge
TOPICS = {w.relative: w.type for w in contract.WIRING if contract.RERUN_BRIDGE in w.subscribers}
_DECODE = {contract.PROBES: msgs.decode_sample_block,
           contract.BEARING_FORCES: msgs.decode_sample_block,
           contract.SHAFT_BLOCK: msgs.decode_sample_block,
           contract.SHAFTS: msgs.decode_joint_state,
           contract.ORDER_TRACKS: msgs.decode_order_track_array}


@dataclass
class TopicStats:
    received: int = 0          # decoded and queued
    malformed: int = 0         # did not decode / failed a check; skipped
    dropped: int = 0           # sequence numbers skipped (SampleBlock topics)
    first_sequence: int | None = None
    last_sequence: int | None = None
    last_error: str = ""


class LiveBridgeCore:
    def __init__(self, sink: RerunSink, options: ViewOptions | None = None,
                 channel_order: Sequence[str] = ()):
        self.sink = sink
        self.logger = RigLogger(options, channel_order)
        self.stats = {rel: TopicStats() for rel in TOPICS}
        self._pending: dict[str, list] = {rel: [] for rel in TOPICS}
        self.latest_sim_time: float | None = None   # of the newest sample logged
        self.flushes = 0

    def receive(self, rel: str, raw: bytes) -> None:
        """One message of topic `rel`; a bad one is counted, never raised."""
        st = self.stats[rel]
        try:
            item = _DECODE[rel](raw, f"{rel} message")
        except RigError as exc:
            st.malformed += 1
            st.last_error = str(exc)
            return
        st.received += 1
        seq = getattr(item, "sequence", None)
        if seq is not None:
            if st.first_sequence is None:
                st.first_sequence = seq
            elif st.last_sequence is not None and seq > st.last_sequence + 1:
                st.dropped += seq - st.last_sequence - 1
            st.last_sequence = seq   # a smaller one: the source restarted; count afresh
        self._pending[rel].append(item)

    def flush(self) -> int:
        """Log everything queued; returns the number of rows sent."""
        before = sum(self.sink.rows.values())
        p = self._pending
        for rel, convert in ((contract.PROBES, self.logger.probes),
                             (contract.BEARING_FORCES, self.logger.forces),
                             (contract.SHAFT_BLOCK, self.logger.shaft_run)):
            blocks, p[rel] = p[rel], []
            for run in contiguous_runs(blocks):
                self.sink.send(convert(run))
                end = run.end_index * run.dt
                self.latest_sim_time = end if self.latest_sim_time is None else \
                    max(self.latest_sim_time, end)
        states, p[contract.SHAFTS] = p[contract.SHAFTS], []
        if self.stats[contract.SHAFT_BLOCK].received == 0:    # JointState speeds only as a fallback
            self.sink.send(self.logger.joint_states(states))
        arrays, p[contract.ORDER_TRACKS] = p[contract.ORDER_TRACKS], []
        if arrays:
            self.sink.send(self.logger.order_series(series_from_messages(arrays)))
        self.flushes += 1
        return sum(self.sink.rows.values()) - before

    @property
    def dropped(self) -> int:
        return sum(s.dropped for s in self.stats.values())

    @property
    def malformed(self) -> int:
        return sum(s.malformed for s in self.stats.values())

    def close(self) -> None:
        self.flush()
        self.sink.send(self.logger.finish())     # spectrum rows still waiting for a speed
        self.sink.close()
