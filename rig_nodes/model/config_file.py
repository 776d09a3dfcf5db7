"""Reading a YAML config file so that no file, whatever it holds, gets past as a traceback.

A path given as ``--config`` may be a directory, a binary, an empty or a huge file,
text in another encoding, YAML of the wrong shape, or a few lines of YAML aliases
that expand to a billion values. Each is one `ConfigError` naming the file
(`rig_nodes.yaml_text`, the reader of every YAML file of the rig); the schema
checks (config.py) then only ever see a mapping of a sane size.
"""

from __future__ import annotations

from pathlib import Path

from rig_nodes.yaml_text import YamlSpec, read_yaml

# A config is a page of text: anything bigger is not one (and is not read whole).
MAX_CONFIG_BYTES = 1 << 20
# Values of the document with aliases expanded; config/rotor.yaml has ~440.
MAX_CONFIG_VALUES = 100_000
# The rotor config's own words for these two (tests and users know them).
_WORDING = {
    "too_large": "{source}: {size} bytes, larger than {kib} KiB; a config file is a few KiB "
                 "of YAML, refused unread",
    "not_mapping": "{source}: must be a mapping of {expected} (the file holds a YAML "
                   "{node_kind})",
}


def read_yaml_document(path: Path, name: str, sections: tuple[str, ...]) -> dict:
    """The top-level mapping of a `name` ("rotor config") file expected to hold
    `sections`; every file that is not one is a ConfigError of one line."""
    return read_yaml(path, YamlSpec(
        kind=f"{name} file", noun=f"a {name}", max_bytes=MAX_CONFIG_BYTES,
        max_values=MAX_CONFIG_VALUES, expected=f"the sections {', '.join(sections)}",
        wording=_WORDING))
