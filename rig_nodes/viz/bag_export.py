"""A recorded bag -> an .rrd with the rig's blueprint (what ``rig view BAG`` does).

The bag is read once, in log-time order.  SampleBlocks are decoded from
their CDR bytes (no rclpy), joined into contiguous runs and sent in large
columnar batches every `FLUSH_BLOCKS` blocks per topic.  Order tracks come
from the bag's ``<ns>/order_tracks`` when it has them; otherwise they are
computed here with `track_orders` on the full-rate probe samples (angles
from ``shaft_block``, else from the keyphasor events), so the Bode and polar
panels are never empty when the bag has probes and shaft angles.

A damaged bag (recorder killed, file cut) converts up to the damage: the
reader's `BagDamage` reports become warnings in the summary.  A message that
does not decode is counted and skipped; the rest still converts.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from rig_nodes import contract, msgs
from rig_nodes.bag import BagDamage, BagReader
from rig_nodes.errors import RigError
from rig_nodes.model.system import RotorSystem
from rig_nodes.viz import orders as ord_
from rig_nodes.viz.blueprint import RigLayout, default_blueprint
from rig_nodes.viz.model_scene import build_model_scene
from rig_nodes.viz.options import ViewOptions
from rig_nodes.viz.rig_logger import RigLogger
from rig_nodes.viz.sink import RecordingTarget, RerunSink, open_recording
from rig_nodes.viz.streams import SampleRun, contiguous_runs

FLUSH_BLOCKS = 200            # blocks per topic sent together (10 s of 1000-sample blocks)
BLOCK_TOPICS = (contract.PROBES, contract.BEARING_FORCES, contract.SHAFT_BLOCK)
OTHER_TOPICS = (contract.SHAFTS, contract.ORDER_TRACKS, contract.KEYPHASOR)
DECODERS = {**{topic: msgs.decode_sample_block for topic in BLOCK_TOPICS},
            contract.SHAFTS: msgs.decode_joint_state,
            contract.ORDER_TRACKS: msgs.decode_order_track_array,
            contract.KEYPHASOR: msgs.decode_keyphasor_events}
#: What the contract says each topic carries.
EXPECTED_TYPES = {topic: contract.topic(topic).type for topic in (*BLOCK_TOPICS, *OTHER_TOPICS)}


@dataclass
class ExportSummary:
    bag: Path
    output: Path
    sim_seconds: float = 0.0                 # sim time spanned by the sample blocks
    wall_seconds: float = 0.0
    messages: dict[str, int] = field(default_factory=dict)     # decoded, per topic
    malformed: dict[str, int] = field(default_factory=dict)    # skipped, per topic
    rows: dict[str, int] = field(default_factory=dict)         # per entity
    orders_source: str = "none"              # "recorded", "offline" or "none"
    warnings: list[str] = field(default_factory=list)

    @property
    def realtime_factor(self) -> float:
        return self.sim_seconds / self.wall_seconds if self.wall_seconds > 0 else 0.0

    def text(self) -> str:
        lines = [f"{self.output}: {self.sim_seconds:.3f} s of sim time from {self.bag} in "
                 f"{self.wall_seconds:.2f} s ({self.realtime_factor:.1f} x real time)",
                 "messages: " + ", ".join(f"{t} {n}" for t, n in self.messages.items()),
                 f"order tracks: {self.orders_source}"]
        groups: dict[str, int] = {}
        for path, n in self.rows.items():
            root = path.split("/")[0]
            groups[root] = groups.get(root, 0) + n
        lines.append("rows: " + ", ".join(f"{k} {v}" for k, v in sorted(groups.items())))
        return "\n".join(lines)


def default_output(bag: str | Path) -> Path:
    """``<bag dir>/<bag name>.rrd`` (beside the .mcap), or ``<file>.rrd`` for an .mcap file."""
    bag = Path(bag)
    return bag / f"{bag.name}.rrd" if bag.is_dir() else bag.with_suffix(".rrd")


def export_bag(bag: str | Path, output: str | Path | None = None, *,
               namespace: str = "/rig", options: ViewOptions | None = None,
               system: RotorSystem | None = None,
               warn: Callable[[str], None] | None = None) -> ExportSummary:
    """Convert `bag` to an .rrd; `system` (the model) adds the Campbell and mode panels."""
    t_start = time.perf_counter()
    options = options or ViewOptions()
    summary = ExportSummary(Path(bag), Path(output) if output else default_output(bag))
    notes = summary.warnings

    def note(text: str) -> None:
        notes.append(text)
        if warn:
            warn(text)

    def on_damage(damage: BagDamage) -> None:
        note(f"bag damaged, converting up to the damage: {damage}")

    ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
    with BagReader(bag, on_damage=on_damage) as reader:
        topics = {}
        for rel in BLOCK_TOPICS + OTHER_TOPICS:
            info = reader.topics.get(f"{ns}/{rel}")
            if info is None:
                continue
            if info.type_name != EXPECTED_TYPES[rel]:
                note(f"topic {ns}/{rel} has type {info.type_name}, expected "
                     f"{EXPECTED_TYPES[rel]}; not converted")
                continue
            topics[f"{ns}/{rel}"] = rel
        if not topics:
            raise RigError(f"bag {str(bag)!r}: none of the rig's topics under {ns or '/'} "
                           f"({', '.join(BLOCK_TOPICS + OTHER_TOPICS)}); topics in the bag: "
                           f"{', '.join(sorted(reader.topics)) or 'none'}")
        layout = _layout(reader, topics, system, options)
        scene = build_model_scene(system, options) if system is not None else None
        rec = open_recording(RecordingTarget("save", summary.output),
                             default_blueprint(layout, scene, options),
                             recording_id=f"rig-view-{Path(bag).resolve().name}")
        sink = RerunSink(rec)
        try:
            if scene is not None:
                sink.log_static(scene.items())
            _convert(reader, topics, sink, summary, options, note,
                     channel_order=layout.probe_channels + layout.force_channels)
        finally:
            sink.close()
    summary.rows = dict(sink.rows)
    summary.wall_seconds = time.perf_counter() - t_start
    return summary


def _layout(reader: BagReader, topics: dict[str, str], system: RotorSystem | None,
            options: ViewOptions) -> RigLayout:
    """Channels for the blueprint: the first decodable block of each topic, else the model."""
    found = {}
    for topic, rel in topics.items():
        if rel not in (contract.PROBES, contract.BEARING_FORCES):
            continue
        for m in reader.messages([topic]):
            try:
                found[rel] = msgs.decode_sample_block(m.data).channel_names
                break
            except RigError:
                continue
    model_probes = tuple(c.name for c in system.probe_channels) if system else ()
    model_forces = tuple(c.name for c in system.bearing_channels) if system else ()
    return RigLayout(found.get(contract.PROBES, model_probes),
                     found.get(contract.BEARING_FORCES, model_forces),
                     options.bode_orders)


def _convert(reader: BagReader, topics: dict[str, str], sink: RerunSink,
             summary: ExportSummary, options: ViewOptions, note,
             channel_order: tuple[str, ...]) -> None:
    logger = RigLogger(options, channel_order)
    tracks_topic = next((t for t, r in topics.items() if r == contract.ORDER_TRACKS), None)
    # Full-rate probes and angles are kept for offline tracking only when needed.
    keep_for_tracking = tracks_topic is None or reader.topics[tracks_topic].message_count == 0
    pending: dict[str, list] = {rel: [] for rel in topics.values()}
    kept_runs: dict[str, list[SampleRun]] = {contract.PROBES: [], contract.SHAFT_BLOCK: []}
    span = [None, None]            # earliest and latest sample time of any block
    first_error: dict[str, str] = {}

    def flush(rel: str) -> None:
        blocks, pending[rel] = pending[rel], []
        for run in contiguous_runs(blocks):
            lo, hi = run.first_index * run.dt, run.end_index * run.dt
            span[0] = lo if span[0] is None else min(span[0], lo)
            span[1] = hi if span[1] is None else max(span[1], hi)
            if rel == contract.PROBES:
                sink.send(logger.probes(run))
            elif rel == contract.BEARING_FORCES:
                sink.send(logger.forces(run))
            else:
                sink.send(logger.shaft_run(run))
            if keep_for_tracking and rel in kept_runs:
                kept_runs[rel].append(run)

    for m in reader.messages(list(topics)):
        rel = topics[m.topic]
        try:
            item = DECODERS[rel](m.data, f"{m.topic} message")
        except RigError as exc:
            summary.malformed[m.topic] = summary.malformed.get(m.topic, 0) + 1
            first_error.setdefault(m.topic, str(exc))
            continue
        summary.messages[m.topic] = summary.messages.get(m.topic, 0) + 1
        pending[rel].append(item)
        if rel in BLOCK_TOPICS and len(pending[rel]) >= FLUSH_BLOCKS:
            flush(rel)
    for rel in BLOCK_TOPICS:
        if rel in pending:
            flush(rel)
    shaft_block_topic = next((t for t, r in topics.items() if r == contract.SHAFT_BLOCK), "")
    if not summary.messages.get(shaft_block_topic):   # JointState speeds only as a fallback
        sink.send(logger.joint_states(pending.get(contract.SHAFTS, [])))
    sink.send(logger.finish())                       # spectrum rows still waiting
    for topic, n in summary.malformed.items():
        note(f"{topic}: {n} message(s) could not be decoded and were skipped; first: "
             f"{first_error[topic]}")

    if pending.get(contract.ORDER_TRACKS):
        summary.orders_source = "recorded"
        sink.send(logger.order_series(ord_.series_from_messages(pending[contract.ORDER_TRACKS])))
    elif kept_runs[contract.PROBES]:
        # Runs sent in pieces are joined again: the offline smoother wants them whole.
        probe_runs = contiguous_runs(kept_runs[contract.PROBES])
        if kept_runs[contract.SHAFT_BLOCK]:
            angles = ord_.angles_from_shaft_runs(contiguous_runs(kept_runs[contract.SHAFT_BLOCK]))
        else:
            angles = ord_.angles_from_keyphasor(pending.get(contract.KEYPHASOR, []))
        series, problems = ord_.track_runs(probe_runs, angles, options.orders)
        for p in problems:
            note(f"offline order tracking: {p}")
        if series:
            summary.orders_source = "offline"
            sink.send(logger.order_series(series))
    elif tracks_topic is not None and not keep_for_tracking:
        note(f"{tracks_topic}: no usable order tracks; the Bode and polar panels stay empty")
    else:
        note("no probe blocks in the bag: the Bode and polar panels stay empty")
    if span[0] is not None:
        summary.sim_seconds = span[1] - span[0]

