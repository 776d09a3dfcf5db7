"""Reading a YAML config file so that no file, whatever it holds, gets past as a traceback.

A path given as ``--config`` may be a directory, a binary, an empty or a huge file,
text in another encoding, YAML of the wrong shape, or a few lines of YAML aliases
that expand to a billion values. Each is one `ConfigError` naming the file; the
schema checks (config.py) then only ever see a mapping of a sane size.
"""

from __future__ import annotations

import stat
from pathlib import Path
from typing import Any

from rig_nodes import validation as v
from rig_nodes.errors import ConfigError

# A config is a page of text: anything bigger is not one (and is not read whole).
MAX_CONFIG_BYTES = 1 << 20
# Values of the document with aliases expanded; config/rotor.yaml has ~440.
MAX_CONFIG_VALUES = 100_000


def read_yaml_document(path: Path, name: str, sections: tuple[str, ...]) -> dict:
    """The top-level mapping of a `name` ("rotor config") file expected to hold
    `sections`; every file that is not one is a ConfigError of one line."""
    what = f"{name} file {str(path)!r}"
    try:
        info = path.stat()
        if not stat.S_ISREG(info.st_mode):
            raise ConfigError(f"{what}: not a regular file (a directory or a device?)")
        with open(path, "rb") as f:
            data = f.read(MAX_CONFIG_BYTES + 1)
    except OSError as exc:
        raise ConfigError(f"{what}: cannot be read ({exc.strerror})") from None
    if len(data) > MAX_CONFIG_BYTES:
        raise ConfigError(f"{what}: larger than {MAX_CONFIG_BYTES // 1024} KiB; a config "
                          f"file is a few KiB of YAML")
    nul = data.find(b"\0")
    if nul >= 0:
        raise ConfigError(f"{what}: binary data (a NUL byte at offset {nul}); expected YAML "
                          f"text")
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{what}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                          f"{exc.start}); expected YAML text") from None
    if not data.strip():
        raise ConfigError(f"{what}: empty; expected the sections {', '.join(sections)}")
    try:
        parsed = v.load_yaml(path, name)   # (re-reads the small, checked file)
    except ConfigError:
        raise
    except RecursionError:
        raise ConfigError(f"{what}: nested too deeply for a config file") from None
    except ValueError as exc:    # e.g. an integer literal of thousands of digits
        raise ConfigError(f"{what}: unreadable value ({str(exc)[:100]})") from None
    if parsed is None:
        raise ConfigError(f"{what}: no YAML content (only comments or blank lines); expected "
                          f"the sections {', '.join(sections)}")
    if not isinstance(parsed, dict):
        kind = {list: "list", str: "string"}.get(type(parsed), "scalar")
        raise ConfigError(f"{what}: must be a mapping of the sections {', '.join(sections)} "
                          f"(the file holds a YAML {kind})")
    # YAML aliases share nodes: a 1 KiB file can stand for 10^9 values ("billion
    # laughs"), which no check and no error message should walk or print.
    try:
        size = _expanded_size(parsed, {})
    except RecursionError:
        raise ConfigError(f"{what}: nested too deeply for a config file") from None
    if size > MAX_CONFIG_VALUES:
        raise ConfigError(f"{what}: expands to {size:.3g} values through YAML aliases; at "
                          f"most {MAX_CONFIG_VALUES} (a rotor config has a few hundred)")
    return parsed


def _expanded_size(node: Any, memo: dict) -> float:
    """Number of values of a parsed document with every alias expanded (memoised on
    the shared objects, so it costs one visit per distinct node)."""
    if not isinstance(node, (dict, list)):
        return 1
    key = id(node)
    if key not in memo:
        memo[key] = 1                     # (a recursive alias counts once)
        items = node.values() if isinstance(node, dict) else node
        memo[key] = 1 + sum(_expanded_size(x, memo) for x in items)
    return memo[key]
