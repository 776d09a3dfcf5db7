"""Schedule text to YAML data: one reader for files and inline goals, inside the bounds.

`rig schedule --check`, `rig schedule FILE`, a named schedule on the node and
an inline RunSchedule goal all go through `schedule_data` (files through
`read_schedule_file` first), so the same text gets the same verdict
everywhere, with the project's YAML 1.2 number reading (`5.0e0` is a number).

What is not a schedule is never quoted back: a binary file, text that is not
a mapping, or a text over the size bound is refused with what it is and the
bound, not with its content (a schedule path may point anywhere, e.g. a
symlink to a file outside the rig).
"""

from __future__ import annotations

import re
import stat
from pathlib import Path

import yaml

from rig_nodes.errors import ConfigError
from rig_nodes.schedule.bounds import MAX_SCHEDULE_BYTES, MAX_YAML_NODES, excerpt
from rig_nodes.validation import parse_yaml

# C0 controls other than tab, LF and CR: never in a YAML text, always in binary files.
_CONTROL = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f]")
_KIB = MAX_SCHEDULE_BYTES // 1024


def read_schedule_file(path: str | Path, kind: str = "schedule file",
                       noun: str = "a schedule") -> str:
    """The text of a schedule file (size and encoding checked); errors name the file.

    Also reads the speed limits file (`kind`, `noun` say which it is).
    """
    path = Path(path)
    what = f"{kind} {str(path)!r}"
    try:
        info = path.stat()
        if not stat.S_ISREG(info.st_mode):
            raise ConfigError(f"{what}: not a regular file")
        _check_size(what, info.st_size)
        with open(path, "rb") as f:
            raw = f.read(MAX_SCHEDULE_BYTES + 1)     # a file growing meanwhile stays bounded
    except OSError as exc:
        raise ConfigError(f"{what}: cannot be read ({exc.strerror})") from None
    _check_size(what, len(raw))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{what}: not {noun}: binary data (not UTF-8 text at byte "
                          f"{exc.start}); {noun} is a YAML text file") from None
    return text


def schedule_data(text, source: str, noun: str = "a schedule") -> dict:
    """The YAML mapping of a schedule text; ConfigError starting with `source` otherwise."""
    if not isinstance(text, str):
        raise ConfigError(f"{source}: not text ({type(text).__name__})")
    _check_size(source, len(text.encode("utf-8", "surrogatepass")))   # before any parsing
    if not text.strip():
        raise ConfigError(f"{source}: empty; expected a schedule mapping with lp and hp")
    control = _CONTROL.search(text)
    if control:
        raise ConfigError(f"{source}: not {noun}: binary data (control character "
                          f"{ord(control.group()):#04x} at character {control.start()}); "
                          f"{noun} is YAML text")
    try:
        data = parse_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(f"{source}: malformed YAML{at}: {_short(problem)}") from None
    except RecursionError:
        raise ConfigError(f"{source}: nested too deeply to be {noun}") from None
    _check_nodes(source, data)
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: not {noun}: the YAML is {_kind(data)}, expected a "
                          "mapping with lp and hp")
    return data


def _check_size(what: str, size: int) -> None:
    if size > MAX_SCHEDULE_BYTES:
        raise ConfigError(f"{what}: {size} bytes; a schedule is at most {MAX_SCHEDULE_BYTES} "
                          f"bytes ({_KIB} KiB), refused unread")


def _check_nodes(source: str, data) -> None:
    """At most MAX_YAML_NODES nodes, each use of an alias counted (the "billion laughs":
    a few aliased lists that reference each other stand for an exponential tree)."""
    count, stack = 0, [data]
    while stack:
        node = stack.pop()
        count += 1
        if count > MAX_YAML_NODES:
            raise ConfigError(f"{source}: more than {MAX_YAML_NODES} YAML values (each use of "
                              f"an alias counts); at most {MAX_YAML_NODES}")
        if isinstance(node, dict):
            stack.extend(node.values())
        elif isinstance(node, list):
            stack.extend(node)


def _kind(data) -> str:
    if data is None:
        return "empty (null)"
    return {str: "a text string", list: "a list", int: "a number", float: "a number",
            bool: "a boolean"}.get(type(data), f"a {type(data).__name__}")


def _short(problem: str) -> str:
    """A parser's problem statement, which may quote the text (an alias name), kept short."""
    return problem if len(problem) <= 80 else excerpt(problem)
