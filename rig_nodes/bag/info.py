"""What a bag holds, for people: ``rig bag info`` (like ``ros2 bag info``).

Counts and times come from the MCAP files (`BagReader`), so a bag whose
recorder was killed, or that was cut, is described as far as it is readable,
with what is wrong with it. Times read as sim time (seconds from 0) when the
bag was recorded on sim time, else as local date and time.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from rig_nodes.bag.metadata import METADATA_FILE
from rig_nodes.bag.reader import BagDamage, BagReader

#: Log times below this (1973 in ns since the epoch) are sim time, not wall-clock time.
WALL_CLOCK_NS = 10**17


@dataclass
class BagInfo:
    path: Path
    files: list[dict]
    state: str                   # "closed ...", "not closed ...", "damaged ..."
    metadata_yaml: str           # "up to date", "missing", "trails the file ...", ...
    message_count: int
    start_ns: int | None
    duration_ns: int
    topics: list[dict]
    damage: list[BagDamage] = field(default_factory=list)

    @property
    def sim_time(self) -> bool:
        return self.start_ns is not None and self.start_ns < WALL_CLOCK_NS

    @property
    def damaged(self) -> bool:
        """Data is missing or unreadable (a bag that was only not closed is whole)."""
        return self.state.startswith("damaged")

    def to_dict(self) -> dict:
        return {"bag": str(self.path), "files": self.files, "state": self.state,
                "metadata_yaml": self.metadata_yaml, "message_count": self.message_count,
                "time_base": "sim" if self.sim_time else "wall",
                "start_s": None if self.start_ns is None else self.start_ns / 1e9,
                "duration_s": self.duration_ns / 1e9, "topics": self.topics,
                "damage": [str(d) for d in self.damage]}

    def text(self) -> str:
        size = sum(f["bytes"] for f in self.files)
        lines = [f"bag:        {self.path} ({len(self.files)} file"
                 f"{'s' if len(self.files) != 1 else ''}, {_size(size)})",
                 f"state:      {self.state}",
                 f"{METADATA_FILE}: {self.metadata_yaml}",
                 f"time:       {self._span()}",
                 f"duration:   {self.duration_ns / 1e9:.3f} s",
                 f"messages:   {self.message_count}",
                 f"topics:     {len(self.topics)}"]
        if self.topics:
            width = max(len(t["name"]) for t in self.topics)
            type_width = max(len(t["type"]) for t in self.topics)
            for t in self.topics:
                rate = f"{t['rate_hz']:.1f} Hz" if t["rate_hz"] is not None else "-"
                lines.append(f"  {t['name']:<{width}}  {t['type']:<{type_width}}  "
                             f"{t['message_count']:>8} msgs  {rate:>10}  {t['qos']}")
        lines += [f"problem:    {d}" for d in self.damage]
        return "\n".join(lines)

    def _span(self) -> str:
        if self.start_ns is None:
            return "no messages"
        end_ns = self.start_ns + self.duration_ns
        if self.sim_time:
            return f"sim time {self.start_ns / 1e9:.3f} .. {end_ns / 1e9:.3f} s"
        start, end = (datetime.fromtimestamp(t / 1e9) for t in (self.start_ns, end_ns))
        return (f"{start:%Y-%m-%d %H:%M:%S.%f}"[:-3] + " .. " +
                f"{end:%Y-%m-%d %H:%M:%S.%f}"[:-3] + " (local time)")


def bag_info(path: str | Path) -> BagInfo:
    """Describe the bag at ``path``; RigError when it is not a readable bag at all."""
    damage: list[BagDamage] = []
    with BagReader(path, on_damage=damage.append) as reader:
        meta = reader.metadata
        count = reader.message_count
        duration = meta.duration_ns if count else 0
        topics = [{"name": t.name, "type": t.type_name, "message_count": t.message_count,
                   "rate_hz": (t.message_count - 1) / (duration / 1e9)
                   if duration and t.message_count > 1 else None,
                   "qos": _qos_text(t.offered_qos)}
                  for t in sorted(reader.topics.values(), key=lambda t: t.name)]
        files = [{"name": f.path.name, "bytes": f.size, "intact": f.intact}
                 for f in reader.files]
        kinds = {d.kind for d in damage if not d.file.endswith(METADATA_FILE)}
        state = ("damaged (read up to the damage; `rig bag reindex` writes a repaired copy)"
                 if "damage" in kinds else
                 "not closed (being recorded, or its recorder was killed); every message it "
                 "wrote is readable" if "unclosed" in kinds else "closed")
        return BagInfo(Path(path), files, state, _metadata_state(reader, damage), count,
                       meta.starting_time_ns if count else None, duration, topics, damage)


def _metadata_state(reader: BagReader, damage: list[BagDamage]) -> str:
    if not reader.path.is_dir():
        return "none (a lone MCAP file)"
    if any(d.file.endswith(METADATA_FILE) and d.kind == "damage" for d in damage):
        return "unreadable (`rig bag reindex` rewrites it)"
    said = reader.metadata_file
    if said is None:
        return "missing (`rig bag reindex` writes it)"
    if said.message_count != reader.message_count:
        return (f"says {said.message_count} messages, the file holds {reader.message_count}"
                f" (`rig bag reindex` rewrites it)")
    return "agrees with the file"


def _qos_text(offered) -> str:
    if not offered:
        return ""
    first = offered[0]
    return f"{first.reliability}, {first.durability}"


def _size(n: int) -> str:
    for unit in ("B", "kB", "MB", "GB"):
        if n < 1000 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000
    return f"{n:.1f} GB"
