"""Probe samples and shaft angles of a recorded run, read from a rosbag2 MCAP bag.

`read_bag_record(path)` reads ``/rig/probes`` with the shaft angles of the
same samples -- from ``/rig/shaft_block`` when the bag has it, otherwise
reconstructed from ``/rig/keyphasor`` events (`angle_from_keyphasor`) -- and
returns the samples as contiguous `Segment`s.  A segment ends where blocks are
missing (a sequence gap on either topic, or a time gap), where keyphasor
revolutions are missing, or where the publisher restarted.

Damage is not fatal: a truncated or partly corrupt bag is read up to the
damage (`BagReader`), a malformed message or a block with other channels or
another sample rate is skipped, and each of these becomes one line in
`BagRecord.warnings` (and a warning when the caller asks for it).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rig_nodes import contract
from rig_nodes.analysis.block_pairing import BlockPairer, SequenceWatch, angle_columns
from rig_nodes.analysis.keyphasor import angle_from_keyphasor
from rig_nodes.bag import BagDamage, BagDamageWarning, BagReader
from rig_nodes.errors import RigError
from rig_nodes.msgs import (
    SampleBlockData,
    decode_keyphasor_events,
    decode_sample_block,
    decode_schedule_name,
)

PROBES_TOPIC = contract.rig_name(contract.PROBES)
SHAFT_TOPIC = contract.rig_name(contract.SHAFT_BLOCK)
KEYPHASOR_TOPIC = contract.rig_name(contract.KEYPHASOR)
SCHEDULE_TOPIC = contract.rig_name(contract.SCHEDULE_STATE)
SAMPLE_BLOCK = "rig_interfaces/msg/SampleBlock"
KEYPHASOR_EVENTS = "rig_interfaces/msg/KeyphasorEvents"
SCHEDULE_STATE = "rig_interfaces/msg/ScheduleState"
SHAFTS = ("lp", "hp")


class BagAnalysisWarning(UserWarning):
    """Part of a bag could not be used; the message says what and why."""


@dataclass
class Segment:
    """Contiguous samples: probes (n, C) in the probe unit, unwrapped angles (rad)."""

    t0: float
    probes: np.ndarray
    angles: dict[str, np.ndarray]

    @property
    def n_samples(self) -> int:
        return self.probes.shape[0]


@dataclass
class BagRecord:
    path: Path
    channel_names: tuple[str, ...]
    unit: str
    fs_hz: float
    segments: list[Segment]
    angle_source: str                  # "shaft_block" or "keyphasor"
    blocks: int                        # probe blocks used
    lost_blocks: dict[str, int]        # topic -> blocks missing (sequence gaps)
    schedule_name: str | None          # last schedule seen on /rig/schedule_state
    bag_complete: bool
    warnings: list[str] = field(default_factory=list)

    @property
    def n_samples(self) -> int:
        return sum(s.n_samples for s in self.segments)

    @property
    def duration_s(self) -> float:
        return self.n_samples / self.fs_hz

    @property
    def gaps(self) -> list[tuple[float, float]]:
        """(end of a segment, start of the next) for every break in the record, s."""
        return [(a.t0 + a.n_samples / self.fs_hz, b.t0)
                for a, b in zip(self.segments, self.segments[1:])]


class _Log:
    """Collects warning lines; optionally re-emits them as Python warnings."""

    def __init__(self, emit: bool):
        self.lines: list[str] = []
        self.emit = emit

    def damage(self, d: BagDamage) -> None:
        self.lines.append(f"bag damaged: {d}; analysed up to the damage")
        if self.emit:
            warnings.warn(self.lines[-1], BagDamageWarning, stacklevel=3)

    def __call__(self, text: str) -> None:
        self.lines.append(text)
        if self.emit:
            warnings.warn(text, BagAnalysisWarning, stacklevel=3)


class _Assembler:
    """Builds contiguous segments from blocks in time order (one channel set, one rate)."""

    def __init__(self, log: _Log):
        self.log = log
        self.names: tuple[str, ...] | None = None
        self.units: tuple[str, ...] = ()
        self.period: float | None = None
        self.runs: list[list[tuple[SampleBlockData, SampleBlockData | None]]] = []
        self.skipped = 0

    def accepts(self, block: SampleBlockData) -> bool:
        if self.names is None:
            self.names, self.units, self.period = block.channel_names, block.units, \
                block.sample_period
            return True
        if block.channel_names != self.names or \
                abs(block.sample_period - self.period) > 1e-9 * self.period:
            self.skipped += 1
            if self.skipped == 1:
                self.log(f"{PROBES_TOPIC}: block {block.sequence} has channels "
                         f"{list(block.channel_names)} at {1 / block.sample_period:g} Hz; the "
                         f"record started with {list(self.names)} at {1 / self.period:g} Hz; "
                         "such blocks are skipped")
            return False
        return True

    def add(self, probes: SampleBlockData, shaft: SampleBlockData | None,
            new_run: bool) -> None:
        if not self.runs or new_run or not self._continues(probes):
            self.runs.append([])
        self.runs[-1].append((probes, shaft))

    def _continues(self, block: SampleBlockData) -> bool:
        last = self.runs[-1][-1][0] if self.runs[-1] else None
        if last is None:
            return True
        expected = last.t0 + last.duration
        return abs(block.t0 - expected) < 0.5 * self.period and \
            block.sequence == last.sequence + 1


def read_bag_record(bag_path, *, probes_topic: str = PROBES_TOPIC,
                    shaft_topic: str = SHAFT_TOPIC, keyphasor_topic: str = KEYPHASOR_TOPIC,
                    shafts=SHAFTS, emit_warnings: bool = True) -> BagRecord:
    """Read one run from a bag (see the module doc).  Raises RigError for a bag that
    is missing, has no probe topic, or has no usable angle source."""
    log = _Log(emit_warnings)
    path = Path(bag_path)
    with BagReader(path, on_damage=log.damage) as reader:
        topics = reader.topics
        _check_topic(path, topics, probes_topic, SAMPLE_BLOCK, "the probe samples")
        if shaft_topic in topics and topics[shaft_topic].message_count > 0:
            _check_topic(path, topics, shaft_topic, SAMPLE_BLOCK, "the shaft angles")
            collector = _Collector(log, probes_topic, shaft_topic, None)
        elif keyphasor_topic in topics:
            _check_topic(path, topics, keyphasor_topic, KEYPHASOR_EVENTS, "keyphasor events")
            collector = _Collector(log, probes_topic, None, keyphasor_topic)
        else:
            raise RigError(f"bag {str(path)!r}: no shaft angles: needs {shaft_topic} "
                           f"({SAMPLE_BLOCK}) or {keyphasor_topic} ({KEYPHASOR_EVENTS}); "
                           f"topics in the bag: {', '.join(sorted(topics)) or 'none'}")
        wanted = [probes_topic, shaft_topic if collector.paired else keyphasor_topic]
        if SCHEDULE_TOPIC in topics and topics[SCHEDULE_TOPIC].type_name == SCHEDULE_STATE:
            wanted.append(SCHEDULE_TOPIC)
        for m in reader.messages(topics=wanted):
            collector.feed(m.topic, m.data, m.log_time_ns)
        complete = reader.complete
    return collector.record(path, shafts, complete)


class _Collector:
    """Decodes the bag's messages in log-time order and groups the blocks into runs."""

    def __init__(self, log: _Log, probes_topic: str, shaft_topic: str | None,
                 keyphasor_topic: str | None):
        self.log, self.probes_topic = log, probes_topic
        self.shaft_topic, self.keyphasor_topic = shaft_topic, keyphasor_topic
        self.asm = _Assembler(log)
        self.pairer, self.watch = BlockPairer(), SequenceWatch()
        self.events: dict[str, list[tuple[int, np.ndarray]]] = {s: [] for s in SHAFTS}
        self.schedule: str | None = None
        self.bad = 0

    @property
    def paired(self) -> bool:
        return self.shaft_topic is not None

    def feed(self, topic: str, data: bytes, log_time_ns: int) -> None:
        try:
            if topic == SCHEDULE_TOPIC:
                self.schedule = decode_schedule_name(data, topic) or self.schedule
                return
            if topic == self.keyphasor_topic:
                kp = decode_keyphasor_events(data, topic)
                if kp.shaft in self.events and len(kp.times):
                    self.events[kp.shaft].append((kp.first_revolution, kp.times.copy()))
                return
            block = decode_sample_block(data, topic)
        except RigError as exc:
            self.bad += 1
            if self.bad <= 3:
                self.log(f"{topic}: message logged at {log_time_ns} ns skipped: {exc}")
            return
        if topic == self.probes_topic and not self.asm.accepts(block):
            return
        if not self.paired:
            status = self.watch.check(block)
            if status != "duplicate":
                self.asm.add(block, None, status == "restart")
            return
        restarts = self.pairer.restarts
        try:
            pairs = self.pairer.add("probes" if topic == self.probes_topic else "shaft", block)
        except RigError as exc:
            self.log(f"{topic}: {exc}")
            return
        for pair in pairs:
            self.asm.add(pair.probes, pair.shaft, self.pairer.restarts != restarts)

    def record(self, path: Path, shafts, complete: bool) -> BagRecord:
        log, asm, pairer = self.log, self.asm, self.pairer
        if self.bad > 3:
            log(f"{self.bad} malformed messages skipped in all")
        if self.paired and pairer.unexplained_unpaired():
            log(f"blocks without a partner of the same sequence on the other topic, skipped: "
                f"{self.probes_topic}: {pairer.unpaired['probes']}, {self.shaft_topic}: "
                f"{pairer.unpaired['shaft']}")
        lost = {self.probes_topic: pairer.lost["probes"] if self.paired else self.watch.lost}
        if self.paired:
            lost[self.shaft_topic] = pairer.lost["shaft"]
        for topic, n in lost.items():
            if n:
                log(f"{topic}: {n} blocks missing (sequence gaps); the record is split there "
                    "and the estimates next to each gap are flagged DROPPED_INPUT")
        if asm.names is None or not asm.runs:
            raise RigError(f"bag {str(path)!r}: {self.probes_topic} has no usable blocks"
                           + (" with shaft angles" if self.paired else ""))
        fs = 1.0 / asm.period
        unit = asm.units[0] if len(set(asm.units)) == 1 else "mixed"
        if self.paired:
            segments = [_shaft_segment(run, shafts) for run in asm.runs]
        else:
            segments = _keyphasor_segments(asm.runs, self.events, shafts, fs, log)
        return BagRecord(path, asm.names, unit, fs, [s for s in segments if s.n_samples],
                         "shaft_block" if self.paired else "keyphasor",
                         sum(len(r) for r in asm.runs), lost, self.schedule, complete,
                         log.lines)


def _check_topic(path: Path, topics, name: str, type_name: str, what: str) -> None:
    if name not in topics:
        raise RigError(f"bag {str(path)!r}: no {name} topic ({type_name}, {what}); topics in "
                       f"the bag: {', '.join(sorted(topics)) or 'none'}")
    if topics[name].type_name != type_name:
        raise RigError(f"bag {str(path)!r}: topic {name} has type {topics[name].type_name}; "
                       f"must be {type_name}")


def _shaft_segment(run, shafts) -> Segment:
    probes = np.concatenate([p.data for p, _ in run])
    cols = [angle_columns(sh, shafts) for _, sh in run]
    angles = {s: np.concatenate([c[s] for c in cols]) for s in shafts}
    return Segment(run[0][0].t0, probes, angles)


def _keyphasor_segments(runs, events, shafts, fs: float, log: _Log) -> list[Segment]:
    """Angles from the events; a segment is cut where revolutions are missing."""
    knots = {}
    for s in shafts:
        if not events[s]:
            raise RigError(f"{KEYPHASOR_TOPIC}: no events for shaft {s!r}; the {s.upper()} "
                           "orders need its angle (or record /rig/shaft_block)")
        events[s].sort(key=lambda e: e[0])
        revs = np.concatenate([first + np.arange(len(t)) for first, t in events[s]])
        times = np.concatenate([t for _, t in events[s]])
        knots[s] = (revs, times)
    out = []
    for run in runs:
        probes = np.concatenate([p.data for p, _ in run])
        t = run[0][0].t0 + np.arange(len(probes)) / fs
        pieces = _covered_pieces(t, knots, log)
        for lo, hi, ev in pieces:
            angles = {s: angle_from_keyphasor(ev[s][1], t[lo:hi], int(ev[s][0][0]))
                      for s in shafts}
            out.append(Segment(float(t[lo]), probes[lo:hi].copy(), angles))
    return out


def _covered_pieces(t: np.ndarray, knots, log: _Log):
    """Sample ranges [lo, hi) whose every shaft has consecutive revolutions around them,
    with the (revolutions, times) events to build each range's angles from."""
    cuts = []                                  # (t_from, t_to): no angle known in between
    for s, (revs, times) in knots.items():
        jumps = np.nonzero(np.diff(revs) != 1)[0]
        for j in jumps:
            cuts.append((times[j], times[j + 1]))
            log(f"{KEYPHASOR_TOPIC}: shaft {s} revolutions {int(revs[j]) + 1}.."
                f"{int(revs[j + 1]) - 1} missing ({times[j]:.6f}..{times[j + 1]:.6f} s); "
                "the record is cut there")
    usable = np.ones(len(t), bool)
    for a, b in cuts:
        usable &= ~((t > a) & (t < b))
    edges = np.diff(np.concatenate([[0], usable.astype(np.int8), [0]]))
    pieces = []
    for lo, hi in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]):
        ev = {}
        t_lo, t_hi = t[lo], t[hi - 1]
        for s, (revs, times) in knots.items():
            # The consecutive run of events that covers most of the piece (one event
            # beyond each end is used when it belongs to the run: no extrapolation).
            runs = np.split(np.arange(len(revs)), np.nonzero(np.diff(revs) != 1)[0] + 1)
            cover = [min(times[r[-1]], t_hi) - max(times[r[0]], t_lo) for r in runs]
            best = runs[int(np.argmax(cover))]
            inside = best[(times[best] >= t_lo) & (times[best] <= t_hi)]
            first = max(int(inside[0]) - 1 if len(inside) else int(best[0]), int(best[0]))
            last = min(int(inside[-1]) + 1 if len(inside) else int(best[-1]), int(best[-1]))
            if last - first < 1:
                break
            ev[s] = (revs[first:last + 1], times[first:last + 1])
        else:
            pieces.append((int(lo), int(hi), ev))
            continue
        log(f"{KEYPHASOR_TOPIC}: fewer than 2 keyphasor events around {t[lo]:.3f}.."
            f"{t[hi - 1]:.3f} s (shaft stopped or too slow); those samples are skipped")
    return pieces

