"""YAML documents as trees that remember the file and line of every value.

Launch-file errors must say where the bad key is (``file:line``), which plain
``yaml.safe_load`` forgets. Values are built with PyYAML's safe resolver,
exactly as ``launch_yaml`` (which uses ``yaml.safe_load``) sees them, so a
file means the same here and under ``ros2 launch``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rig_nodes.errors import ConfigError
from rig_nodes.yaml_text import YamlSpec, read_yaml


@dataclass(frozen=True)
class YNode:
    """One YAML value: a dict of YNodes, a list of YNodes or a scalar, and where it is."""

    value: Any
    file: str
    line: int                      # 1-based
    key_lines: dict[str, int] = field(default_factory=dict)   # mappings: line of each key

    @property
    def where(self) -> str:
        return f"{self.file}:{self.line}"

    def key_where(self, key: str) -> str:
        return f"{self.file}:{self.key_lines.get(key, self.line)}"

    def is_mapping(self) -> bool:
        return isinstance(self.value, dict)

    def is_sequence(self) -> bool:
        return isinstance(self.value, list)

    def plain(self) -> Any:
        """The value without positions (for messages and non-string scalars)."""
        if isinstance(self.value, dict):
            return {k: v.plain() for k, v in self.value.items()}
        if isinstance(self.value, list):
            return [v.plain() for v in self.value]
        return self.value


# A launch file is a page of actions (config/rig.launch.yaml: 5 KiB, ~250 values);
# each file of an include chain gets these bounds.
MAX_LAUNCH_BYTES = 1 << 20
MAX_LAUNCH_VALUES = 100_000
LAUNCH_FILE = YamlSpec(
    kind="launch file", noun="a launch file", max_bytes=MAX_LAUNCH_BYTES,
    max_values=MAX_LAUNCH_VALUES, expected="a mapping with the single key 'launch'",
    loader=yaml.SafeLoader,            # YAML 1.1, as launch_yaml reads the same file
    wording={                          # launch errors are file:line
        "empty": "{file}:1: launch file is empty",
        "no_content": "{file}:1: launch file is empty (only comments or blank lines)",
        "malformed": "{file}:{line}: malformed YAML: {problem}",
        "duplicate_key": "{file}:{line}: key {key} appears twice in one mapping (first at "
                         "line {first})",
    })


def load_yaml_tree(path: str | Path) -> YNode:
    """Read ``path`` into a YNode tree with the rig's bounded YAML reader
    (`rig_nodes.yaml_text`): every file that is not a launch mapping of sane size, and
    a key written twice, is one ConfigError line."""
    file = str(path)
    return read_yaml(path, LAUNCH_FILE, lambda loader, root: _convert(loader, root, file, {}))


def _convert(loader: yaml.SafeLoader, node: yaml.Node, file: str,
             done: dict[int, YNode]) -> YNode:
    """``done``: nodes converted already (an alias reuses its anchor's node, converted once)."""
    if id(node) in done:
        return done[id(node)]
    done[id(node)] = converted = _convert_new(loader, node, file, done)
    return converted


def _convert_new(loader: yaml.SafeLoader, node: yaml.Node, file: str,
                 done: dict[int, YNode]) -> YNode:
    line = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        # Merge keys (<<: *anchor) work as in safe_load: the mapping's own keys win (the
        # reader refused a key written twice).
        loader.flatten_mapping(node)
        items: dict[str, YNode] = {}
        key_lines: dict[str, int] = {}
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            if not isinstance(key, str):
                raise ConfigError(f"{file}:{key_node.start_mark.line + 1}: key {key!r}: keys "
                                  "must be strings")
            items[key] = _convert(loader, value_node, file, done)
            key_lines[key] = key_node.start_mark.line + 1
        return YNode(items, file, line, key_lines)
    if isinstance(node, yaml.SequenceNode):
        return YNode([_convert(loader, item, file, done) for item in node.value], file, line)
    return YNode(loader.construct_object(node, deep=True), file, line)
