"""Repair a bag so that every reader opens it: ``rig bag reindex`` (as ``ros2 bag reindex``).

* An MCAP file without an intact summary (recorder killed, file cut, a
  corrupt chunk) is rewritten: everything `BagReader` recovers from it goes,
  in log-time order with its original times, sequence numbers, schemas,
  channel QoS and type hashes, into a new file of the same name with a
  summary and chunk indexes. The original is kept next to it as
  ``<name>.orig`` (``<name>.orig-1``, ... if that exists) unless
  ``keep_original=False``; the new file replaces it only once it is complete.
* ``metadata.yaml`` is then rebuilt from the files (missing, unreadable or
  stale alike), keeping the old one's ``custom_data``.

Don't run it on a bag that is still being recorded. Each step taken is
returned as one line of text.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import replace
from pathlib import Path

from rig_nodes.bag.metadata import METADATA_FILE, ROS_DISTRO, write_metadata_file
from rig_nodes.bag.reader import BagDamage, BagReader
from rig_nodes.bag.writer import BagWriter, WriterOptions
from rig_nodes.errors import RigError

BACKUP_SUFFIX = ".orig"


def reindex(bag: str | Path, keep_original: bool = True) -> list[str]:
    """Repair ``bag`` (a bag directory) in place; returns what was done, one line each."""
    bag = Path(bag)
    if bag.is_file():
        raise RigError(f"bag = {str(bag)!r}: is a file; give the bag directory (the folder "
                       f"with the .mcap file, where metadata.yaml goes)")
    damage: list[BagDamage] = []
    with BagReader(bag, on_damage=damage.append) as reader:
        old_meta = reader.metadata_file
        broken = [f for f in reader.files if not f.intact]
        recovered = bool(reader.topics)
    problem = next((str(d) for d in damage if d.kind == "damage"), None)
    if broken and not recovered and problem:   # cut before its first channel record
        raise RigError(f"bag {str(bag)!r}: nothing to recover ({problem})")
    done = [_repair(f.path, [d for d in damage if d.file == str(f.path)], keep_original)
            for f in broken]
    with BagReader(bag, on_damage=lambda d: None) as reader:
        meta = reader.mcap_metadata()
    if old_meta is not None:
        meta = replace(meta, custom_data=old_meta.custom_data)
    if old_meta == meta:
        done.append(f"{METADATA_FILE}: up to date ({_describe(meta)})")
    else:
        write_metadata_file(bag, meta)
        before = ("was missing or unreadable" if old_meta is None else
                  f"said {old_meta.message_count} messages, "
                  f"{old_meta.duration_ns / 1e9:.3f} s")
        done.append(f"{METADATA_FILE}: written, {_describe(meta)} (it {before})")
    return done


def _repair(path: Path, damage: list[BagDamage], keep_original: bool) -> str:
    """Rewrite one MCAP file with a summary; the line saying what was found and done."""
    with BagReader(path, on_damage=lambda d: None) as source:
        work = path.parent / f".reindex-{os.getpid()}"
        try:
            writer = BagWriter(work, WriterOptions(chunk_interval=3600.0, metadata_interval=60.0),
                               clock=lambda: 0.0, file_name=path.name,
                               ros_distro=source.metadata.ros_distro or ROS_DISTRO)
            try:
                ids = {name: writer.add_topic(name, t.type_name, t.offered_qos,
                                              definition=t.definition,
                                              serialization_format=t.serialization_format)
                       for name, t in source.topics.items()}
                for m in source.messages():
                    writer.write(ids[m.topic], m.data, m.log_time_ns, m.publish_time_ns,
                                 m.sequence)
            finally:
                meta = writer.close()
            backup = _backup_name(path) if keep_original else None
            if backup is not None:
                os.replace(path, backup)
            os.replace(work / path.name, path)
        finally:
            shutil.rmtree(work, ignore_errors=True)
    found = "; ".join(d.description for d in damage if d.kind != "stale") or "no summary"
    kept = f"the original kept as {backup.name}" if backup else "the original deleted"
    return (f"{path.name}: {found} -> rewritten with a summary: {_describe(meta)} "
            f"({kept})")


def _describe(meta) -> str:
    return (f"{meta.message_count} messages on {len(meta.topics)} topics, "
            f"{meta.duration_ns / 1e9:.3f} s")


def _backup_name(path: Path) -> Path:
    candidate, n = path.with_name(path.name + BACKUP_SUFFIX), 0
    while candidate.exists():
        n += 1
        candidate = path.with_name(f"{path.name}{BACKUP_SUFFIX}-{n}")
    return candidate
