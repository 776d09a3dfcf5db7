"""Schedule text to YAML data: one reader for files and inline goals, inside the bounds.

`rig schedule --check`, `rig schedule FILE`, a named schedule on the node and
an inline RunSchedule goal all go through `schedule_data` (files through
`read_schedule_file` first), so the same text gets the same verdict
everywhere. Both are the rig's YAML reader (`rig_nodes.yaml_text`) with the
schedule's bounds (`bounds.MAX_SCHEDULE_BYTES`, `bounds.MAX_YAML_NODES`) and
the project's YAML 1.2 number reading (`5.0e0` is a number).

What is not a schedule is never quoted back: a binary file, text that is not
a mapping, or a text over the size bound is refused with what it is and the
bound, not with its content (a schedule path may point anywhere, e.g. a
symlink to a file outside the rig).
"""

from __future__ import annotations

from pathlib import Path

from rig_nodes.schedule.bounds import MAX_SCHEDULE_BYTES, MAX_YAML_NODES
from rig_nodes.yaml_text import YamlSpec, parse_text, read_text


def _spec(kind: str, noun: str) -> YamlSpec:
    return YamlSpec(kind=kind, noun=noun, max_bytes=MAX_SCHEDULE_BYTES,
                    max_values=MAX_YAML_NODES, expected="a mapping with lp and hp")


def read_schedule_file(path: str | Path, kind: str = "schedule file",
                       noun: str = "a schedule") -> str:
    """The text of a schedule file (size and encoding checked); errors name the file.

    Also reads the speed limits file (`kind`, `noun` say which it is).
    """
    return read_text(path, _spec(kind, noun))


def schedule_data(text, source: str, noun: str = "a schedule") -> dict:
    """The YAML mapping of a schedule text; ConfigError starting with `source` otherwise."""
    return parse_text(text, _spec("schedule", noun), source)
