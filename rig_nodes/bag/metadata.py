"""rosbag2's bag metadata (format version 9): ``metadata.yaml`` and its MCAP copy.

``metadata.yaml`` is what ``ros2 bag info`` / ``rosbags`` read first; the same
fields (without the ``rosbag2_bagfile_information`` wrapper) go into the MCAP
metadata record ``rosbag2`` under ``serialized_metadata``, so a lone ``.mcap``
file is self-describing too. Field names, order and nesting follow
``rosbag2_storage/yaml.hpp``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rig_nodes.bag import yaml_block
from rig_nodes.bag.qos import QosProfile, parse_profiles
from rig_nodes.errors import ConfigError, RigError, StorageError
from rig_nodes.validation import check_keys, fail, number, string

VERSION = 9
STORAGE_ID = "mcap"
ROS_DISTRO = "jazzy"
METADATA_FILE = "metadata.yaml"
WRAPPER_KEY = "rosbag2_bagfile_information"
#: rosbag2's starting time of a bag without messages (time_point::max()).
NO_START_NS = 2**63 - 1


@dataclass(frozen=True)
class TopicRecord:
    """One topic of a bag with its message count (``topics_with_message_count`` item)."""

    name: str
    type_name: str
    offered_qos: tuple[QosProfile, ...] = ()
    type_description_hash: str = ""
    message_count: int = 0
    serialization_format: str = "cdr"

    def to_dict(self) -> dict[str, Any]:
        return {
            "topic_metadata": {
                "name": self.name,
                "type": self.type_name,
                "serialization_format": self.serialization_format,
                "offered_qos_profiles": [q.to_dict() for q in self.offered_qos],
                "type_description_hash": self.type_description_hash,
            },
            "message_count": self.message_count,
        }


@dataclass(frozen=True)
class BagMetadata:
    """The fields of a rosbag2 bag's metadata for a single-file MCAP bag."""

    relative_file_paths: tuple[str, ...]
    topics: tuple[TopicRecord, ...]
    message_count: int = 0
    starting_time_ns: int = NO_START_NS
    duration_ns: int = 0
    ros_distro: str = ROS_DISTRO
    custom_data: Mapping[str, str] = field(default_factory=dict)
    version: int = VERSION
    storage_identifier: str = STORAGE_ID
    compression_format: str = ""   # rosbag2 file/message compression; MCAP chunks are separate
    compression_mode: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The map rosbag2 serializes (inside ``rosbag2_bagfile_information``)."""
        files = [{"path": path,
                  "starting_time": {"nanoseconds_since_epoch": self.starting_time_ns},
                  "duration": {"nanoseconds": self.duration_ns},
                  "message_count": self.message_count}
                 for path in self.relative_file_paths]
        return {
            "version": self.version,
            "storage_identifier": self.storage_identifier,
            "duration": {"nanoseconds": self.duration_ns},
            "starting_time": {"nanoseconds_since_epoch": self.starting_time_ns},
            "message_count": self.message_count,
            "topics_with_message_count": [t.to_dict() for t in self.topics],
            "compression_format": self.compression_format,
            "compression_mode": self.compression_mode,
            "relative_file_paths": list(self.relative_file_paths),
            "files": files,
            # yaml-cpp writes an empty map as null.
            "custom_data": dict(self.custom_data) or None,
            "ros_distro": self.ros_distro,
        }

    def serialized(self) -> str:
        """The ``serialized_metadata`` value of the MCAP ``rosbag2`` metadata record."""
        return yaml_block.dump(self.to_dict())

    def yaml_text(self) -> str:
        """The content of ``metadata.yaml``."""
        return yaml_block.dump({WRAPPER_KEY: self.to_dict()}) + "\n"

    @classmethod
    def from_dict(cls, data: Any, where: str = WRAPPER_KEY) -> BagMetadata:
        """Parse format versions 4..9 (QoS as list or as YAML string); bad fields raise."""
        if not isinstance(data, Mapping):
            raise fail(where, data, "must be a mapping")
        version = number(f"{where}.version", data.get("version"), low=1, integer=True)
        if version > VERSION:
            raise fail(f"{where}.version", version, f"this reader knows versions up to {VERSION}")
        storage = data.get("storage_identifier")
        if storage != STORAGE_ID:
            raise fail(f"{where}.storage_identifier", storage, f"only {STORAGE_ID!r} bags are read")
        topics = tuple(_topic_from_dict(item, f"{where}.topics_with_message_count[{i}]")
                       for i, item in enumerate(_list(where, data, "topics_with_message_count")))
        paths = tuple(string(f"{where}.relative_file_paths[{i}]", p)
                      for i, p in enumerate(_list(where, data, "relative_file_paths")))
        custom = data.get("custom_data") or {}
        if not isinstance(custom, Mapping):
            raise fail(f"{where}.custom_data", custom, "must be a mapping of strings or null")
        return cls(
            relative_file_paths=paths,
            topics=topics,
            message_count=number(f"{where}.message_count", data.get("message_count"), low=0,
                                 integer=True),
            starting_time_ns=_nested_int(where, data, "starting_time", "nanoseconds_since_epoch"),
            duration_ns=_nested_int(where, data, "duration", "nanoseconds"),
            ros_distro=str(data.get("ros_distro") or ""),
            custom_data={str(k): str(v) for k, v in custom.items()},
            version=version,
            compression_format=str(data.get("compression_format") or ""),
            compression_mode=str(data.get("compression_mode") or ""),
        )


def write_metadata_file(bag_dir: Path, metadata: BagMetadata, fsync: bool = True) -> Path:
    """Write ``metadata.yaml`` atomically (a reader never sees half a file: a temporary
    file renamed over it). ``fsync=False`` for the refreshes while recording: a rename
    survives a killed process without it, and the data file is synced on its own."""
    path = Path(bag_dir) / METADATA_FILE
    tmp = path.with_name(METADATA_FILE + ".tmp")
    try:
        with open(tmp, "w", encoding="utf-8") as out:
            out.write(metadata.yaml_text())
            if fsync:
                out.flush()
                os.fsync(out.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        raise StorageError(f"bag metadata {str(path)!r}: cannot be written "
                           f"({exc.strerror})") from None
    return path


def _metadata_spec():
    from rig_nodes.yaml_text import YamlSpec
    # rosbag2 writes YAML 1.1 (yaml-cpp); a bag of a few hundred topics is well under 4 MiB.
    return YamlSpec(kind="bag metadata", noun="a bag's metadata", max_bytes=4 * 2**20,
                    max_values=1_000_000, expected=f"a mapping with {WRAPPER_KEY}",
                    loader=yaml.SafeLoader)


METADATA_SPEC = _metadata_spec()


def read_metadata_file(bag_dir: Path) -> BagMetadata | None:
    """The bag's ``metadata.yaml``, or None when there is none (recorder did not close)."""
    path = Path(bag_dir) / METADATA_FILE
    if not path.exists():
        return None
    from rig_nodes.yaml_text import read_yaml
    try:
        # The bounded reader: whatever the path points at (a symlink into /etc, a huge
        # or binary file) is refused without quoting it.
        data = read_yaml(path, METADATA_SPEC)
    except ConfigError as exc:
        raise RigError(f"{exc}") from None
    check_keys("", data, required=(WRAPPER_KEY,))
    try:
        return BagMetadata.from_dict(data[WRAPPER_KEY])
    except RigError as exc:
        raise RigError(f"bag metadata {str(path)!r}: {exc}") from None


def _topic_from_dict(item: Any, where: str) -> TopicRecord:
    if not isinstance(item, Mapping) or not isinstance(item.get("topic_metadata"), Mapping):
        raise fail(where, item, "must be a mapping with topic_metadata and message_count")
    meta = item["topic_metadata"]
    return TopicRecord(
        name=string(f"{where}.topic_metadata.name", meta.get("name")),
        type_name=string(f"{where}.topic_metadata.type", meta.get("type")),
        serialization_format=string(f"{where}.topic_metadata.serialization_format",
                                    meta.get("serialization_format")),
        offered_qos=parse_profiles(meta.get("offered_qos_profiles"),
                                   f"{where}.topic_metadata.offered_qos_profiles"),
        type_description_hash=str(meta.get("type_description_hash") or ""),
        message_count=number(f"{where}.message_count", item.get("message_count"), low=0,
                             integer=True),
    )


def _list(where: str, data: Mapping, key: str) -> Sequence:
    value = data.get(key)
    if value is None:
        return []
    if not isinstance(value, list):
        raise fail(f"{where}.{key}", value, "must be a list")
    return value


def _nested_int(where: str, data: Mapping, key: str, inner: str) -> int:
    value = data.get(key)
    if not isinstance(value, Mapping):
        raise fail(f"{where}.{key}", value, f"must be a mapping with {inner}")
    return number(f"{where}.{key}.{inner}", value.get(inner), low=0, integer=True)
