"""Joining probe blocks with the shaft-angle blocks of the same samples.

The simulator publishes ``/rig/probes`` and ``/rig/shaft_block`` for the same
samples with the same ``sequence`` and header stamp (docs/conventions.md).
The two topics arrive independently (DDS orders each topic, not the pair), so
`BlockPairer` keeps the few blocks whose partner has not arrived yet and
emits `BlockPair`s in sequence order.

Losses are found per topic from its own sequence numbers (`SequenceWatch`):
a jump from k to k + m + 1 means m blocks of that topic were dropped
(`Loss`).  A block whose partner was lost is discarded when a later pair
completes (its samples cannot be tracked without the angles, or vice
versa).  A sequence or stamp that goes back means the publisher restarted:
pending blocks are dropped and `restarts` counts it, so the consumer can
start a new run; the same block twice (a replay overlap) is ignored.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from rig_nodes.errors import RigError
from rig_nodes.msgs import SampleBlockData

KINDS = ("probes", "shaft")
#: Shaft-block channels holding the unwrapped shaft angles (docs/conventions.md).
ANGLE_CHANNELS = {"lp": "lp_angle", "hp": "hp_angle"}
MAX_PENDING = 256    # blocks kept per topic while their partner is missing


@dataclass(frozen=True)
class Loss:
    kind: str                 # "probes" or "shaft" (or the topic for a single watch)
    first_sequence: int
    count: int


@dataclass
class SequenceWatch:
    """Sequence continuity of one topic: 'next', 'gap', 'restart' or 'duplicate'."""

    kind: str = "probes"
    lost: int = 0
    restarts: int = 0
    duplicates: int = 0
    last_loss: Loss | None = None
    _next: int | None = None
    _last_stamp: int | None = None

    def check(self, block: SampleBlockData) -> str:
        seq, expected = block.sequence, self._next
        status = "next"
        last = self._last_stamp
        if expected is not None and last is not None and (seq < expected or
                                                          block.stamp_ns <= last):
            if seq == expected - 1 and block.stamp_ns == self._last_stamp:
                self.duplicates += 1
                return "duplicate"
            self.restarts += 1
            status, expected = "restart", None
        if expected is not None and seq > expected:
            self.last_loss = Loss(self.kind, expected, seq - expected)
            self.lost += self.last_loss.count
            status = "gap"
        self._next, self._last_stamp = seq + 1, block.stamp_ns
        return status

    def reset(self) -> None:
        self._next = self._last_stamp = None


def angle_columns(shaft_block: SampleBlockData, shafts: Iterable[str]) -> dict[str, np.ndarray]:
    """{shaft: (n,) unwrapped angle, rad} from a shaft block's angle channels."""
    names = shaft_block.channel_names
    out = {}
    for s in shafts:
        ch = ANGLE_CHANNELS[s]
        if ch not in names:
            raise RigError(f"shaft_block.channel_names = {list(names)!r}: no {ch!r} channel; "
                           f"the {s.upper()} orders need it")
        out[s] = shaft_block.data[:, names.index(ch)]
    return out


@dataclass(frozen=True)
class BlockPair:
    probes: SampleBlockData
    shaft: SampleBlockData

    @property
    def sequence(self) -> int:
        return self.probes.sequence

    @property
    def t0(self) -> float:
        return self.probes.t0

    @property
    def n_samples(self) -> int:
        return self.probes.n_samples

    def angles(self, shafts: Iterable[str]) -> dict[str, np.ndarray]:
        return angle_columns(self.shaft, shafts)


@dataclass
class BlockPairer:
    """Feed decoded blocks with `add`; get the completed pairs back in order."""

    max_pending: int = MAX_PENDING
    unpaired: dict[str, int] = field(default_factory=lambda: dict.fromkeys(KINDS, 0))
    restarts: int = 0
    pairs: int = 0

    def __post_init__(self):
        self.watch = {k: SequenceWatch(k) for k in KINDS}
        self._pending: dict[str, dict[int, SampleBlockData]] = {k: {} for k in KINDS}
        self.new_losses: list[Loss] = []

    @property
    def lost(self) -> dict[str, int]:
        return {k: w.lost for k, w in self.watch.items()}

    @property
    def duplicates(self) -> int:
        return sum(w.duplicates for w in self.watch.values())

    def add(self, kind: str, block: SampleBlockData) -> list[BlockPair]:
        """Take one block of `kind` ('probes' or 'shaft'); return the pairs it completes.

        Losses found on the way are appended to `new_losses` (see `take_losses`).
        Two blocks with the same sequence that do not cover the same samples
        raise RigError (both are dropped)."""
        if kind not in KINDS:
            raise RigError(f"kind = {kind!r}: must be one of {', '.join(KINDS)}")
        status = self.watch[kind].check(block)
        if status == "duplicate":
            return []
        if status == "restart":
            self._restart(kind)
        elif status == "gap":
            self.new_losses.append(self.watch[kind].last_loss)
        seq = block.sequence
        other = "shaft" if kind == "probes" else "probes"
        partner = self._pending[other].pop(seq, None)
        if partner is None:
            pending = self._pending[kind]
            pending[seq] = block
            if len(pending) > self.max_pending:
                pending.pop(min(pending))
                self.unpaired[kind] += 1
            return []
        probes, shaft = (block, partner) if kind == "probes" else (partner, block)
        # Older blocks still waiting lost their partner: they can no longer pair.
        for k in KINDS:
            stale = [s for s in self._pending[k] if s < seq]
            for s in stale:
                del self._pending[k][s]
            self.unpaired[k] += len(stale)
        if (probes.stamp_ns, probes.n_samples) != (shaft.stamp_ns, shaft.n_samples) \
                or probes.sample_period != shaft.sample_period:
            self.unpaired["probes"] += 1
            self.unpaired["shaft"] += 1
            raise RigError(
                f"sequence {seq}: probes block (stamp {probes.stamp_ns} ns, {probes.n_samples} "
                f"samples of {probes.sample_period!r} s) and shaft block (stamp "
                f"{shaft.stamp_ns} ns, {shaft.n_samples} samples of {shaft.sample_period!r} "
                "s) must cover the same samples; both dropped")
        self.pairs += 1
        return [BlockPair(probes, shaft)]

    def unexplained_unpaired(self) -> int:
        """Blocks discarded without a partner beyond those whose partner was lost (a
        lost probe block leaves its shaft block alone, which is no further news)."""
        lost = self.lost
        return sum(max(0, self.unpaired[k] - lost["shaft" if k == "probes" else "probes"])
                   for k in KINDS)

    def take_losses(self) -> list[Loss]:
        out, self.new_losses = self.new_losses, []
        return out

    def _restart(self, kind: str) -> None:
        """`kind` went back: both topics start over (the other follows with its own restart
        or, if it already restarted, continues)."""
        self.restarts += 1
        for k in KINDS:
            self.unpaired[k] += len(self._pending[k])
            self._pending[k].clear()
        other = "shaft" if kind == "probes" else "probes"
        self.watch[other].reset()
