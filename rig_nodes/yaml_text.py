"""One bounded reader for every YAML file and text the rig reads.

Rotor configs, schedules (files and inline goals), the speed limits file,
launch files and other config files all go through `read_yaml` (a file) or
`parse_text` (a text), so whatever a path points at (a directory, a device, a
binary, a huge or empty file, text in another encoding) or a text holds
(deep nesting, a few lines of aliases that stand for 10^9 values, an integer
of thousands of digits, a key written twice, the wrong shape) is one
`ConfigError` line naming the file or source, what is wrong and what is
allowed, and never a traceback, a hang or the file's content quoted back.

The caller gives what it reads as a `YamlSpec`: its name in messages, its
bounds (bytes of text, YAML values with each use of an alias counted), what
the top level must be, and the YAML loader (`Yaml12Loader` by default: the
rig's YAML 1.2 numbers, ``5.0e0`` and ``1e-4`` are floats; launch files use
PyYAML's `yaml.SafeLoader`, as ``ros2 launch`` does).

In order, each check before the work it protects: a regular file, its size
(refused unread), UTF-8 text without control characters (else "binary
data"), not empty, a parse (errors with line, column and the parser's problem
cut to `EXCERPT_CHARS`), the number of values, no key twice in one mapping,
the top-level kind (mapping or not), then the values are built.

The texts of the errors are `MESSAGES`; a caller whose wording tests pin may
replace some (`YamlSpec.wording`) with the same fields.
"""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rig_nodes.errors import ConfigError

#: Characters of a parser's problem statement (which may quote the text) kept in a message.
EXCERPT_CHARS = 80


class Yaml12Loader(yaml.SafeLoader):
    """SafeLoader that reads 2.0e8 and 1e-4 as numbers (YAML 1.2), not strings."""


Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)
                |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def parse_yaml(text: str) -> Any:
    """yaml.safe_load with YAML 1.2 floats and no checks (trusted text); raises yaml.YAMLError."""
    return yaml.load(text, Loader=Yaml12Loader)


#: Every error, by name. Fields of every one: source (a file as "<kind> '<path>'", or the
#: text's source), file (the path, or the source), noun, expected; the others as noted.
MESSAGES: dict[str, str] = {
    "not_regular": "{source}: not a regular file (a directory or a device?); {noun} is a "
                   "YAML text file",
    "unreadable": "{source}: cannot be read ({reason})",
    "too_large": "{source}: {size} bytes; {noun} is at most {limit} bytes ({kib} KiB), "
                 "refused unread",
    # detail: "a NUL byte at offset 8", "control byte 0x1a at offset 6", "not UTF-8 text at
    # byte 0": the first of them in a file that is not UTF-8 and holds a control byte
    "binary_file": "{source}: not {noun}: binary data ({detail}); {noun} is a YAML text file",
    "not_utf8": "{source}: not UTF-8 text (byte {byte:#04x} at offset {offset}); {noun} is a "
                "YAML text file in UTF-8",
    "not_text": "{source}: not text ({type}); {noun} is YAML text",
    # char: "control character 0x07", "character U+FFFE"
    "binary_text": "{source}: not {noun}: binary data ({char} at character {offset}); {noun} "
                   "is YAML text",
    "empty": "{source}: empty; expected {expected}",
    "no_content": "{source}: no YAML content (only comments or blank lines); expected "
                  "{expected}",
    # at: " at line 3, column 7" (or ""), line: 3 (or 1), problem: the parser's, cut short
    "malformed": "{source}: malformed YAML{at}: {problem}",
    "too_deep": "{source}: nested too deeply to be {noun} (lists or mappings hundreds of "
                "levels deep; {noun} nests a few)",
    # count: "expands to 4.3e+08 values through YAML aliases" or "holds 123456 values"
    "too_many": "{source}: more than {limit} YAML values: {count}; at most {limit} (each use "
                "of an alias counts)",
    # key: its repr (cut short), line, first: the lines of its second and first use
    "duplicate_key": "{source}: key {key} at line {line} appears twice in one mapping (first "
                     "at line {first}); a key may appear once per mapping",
    "bad_value": "{source}: unreadable value{at} ({problem})",
    # kind: "a list", "a text string", "a number", ...; node_kind: "list", "string", "scalar"
    "not_mapping": "{source}: not {noun}: the YAML is {kind}, expected {expected}",
}


@dataclass(frozen=True)
class YamlSpec:
    """What a caller reads: its name in messages, its bounds and what it must be."""

    kind: str                 # "schedule file": a file is named "schedule file '<path>'"
    noun: str                 # "a schedule": "not a schedule: binary data (...)"
    max_bytes: int            # UTF-8 bytes of the text; a larger file is refused unread
    max_values: int           # YAML values, each use of an alias counted
    expected: str             # what it holds, for the messages: "a mapping with lp and hp"
    mapping: bool = True      # the top level must be a mapping
    loader: type = Yaml12Loader
    wording: Mapping[str, str] = field(default_factory=dict)   # replaces MESSAGES entries

    def source(self, path: str | Path) -> str:
        return f"{self.kind} {str(path)!r}"


#: Builds the value from the loader and the checked root node (default: construct it).
Build = Callable[[yaml.SafeLoader, yaml.Node], Any]

# C0 controls other than tab, LF and CR, and DEL: in binary files, never in YAML text.
_CONTROL_BYTES = re.compile(rb"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f]")
# What a YAML text may not hold (PyYAML's Reader refuses exactly these).
_NOT_YAML = re.compile("[^\x09\x0a\x0d\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd"
                       "\U00010000-\U0010ffff]")
_MERGE = "tag:yaml.org,2002:merge"
_KINDS = {"str": ("a text string", "string"), "int": ("a number", "scalar"),
          "float": ("a number", "scalar"), "bool": ("a boolean", "scalar"),
          "null": ("empty (null)", "scalar"), "timestamp": ("a date", "scalar"),
          "binary": ("binary data", "scalar"), "seq": ("a list", "list"),
          "set": ("a set", "set"), "omap": ("an ordered mapping", "list"),
          "pairs": ("a list of pairs", "list"), "map": ("a mapping", "mapping")}


class _Say:
    """The one-line errors of one file or text."""

    def __init__(self, spec: YamlSpec, source: str, file: str):
        self.spec, self.fields = spec, {"source": source, "file": file, "noun": spec.noun,
                                        "expected": spec.expected}

    def __call__(self, name: str, **fields) -> ConfigError:
        template = self.spec.wording.get(name, MESSAGES[name])
        return ConfigError(template.format(**self.fields, **fields))


def read_yaml(path: str | Path, spec: YamlSpec, build: Build | None = None) -> Any:
    """The checked YAML value of the file at `path` (see the module's docstring)."""
    return parse_text(read_text(path, spec), spec, spec.source(path), file=str(path),
                      build=build)


def read_text(path: str | Path, spec: YamlSpec) -> str:
    """The UTF-8 text of a regular file of at most `spec.max_bytes` bytes (a larger one is
    refused unread); a file that is not UTF-8 is binary data (it holds a control byte)
    or text in another encoding. Control characters in UTF-8 text: `parse_text`."""
    say = _Say(spec, spec.source(path), str(path))
    try:
        # O_NONBLOCK: a FIFO put in the file's place after a check must not hang the open;
        # the checks are then on what was opened.
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise say("unreadable", reason=exc.strerror or type(exc).__name__) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise say("not_regular")
        if info.st_size > spec.max_bytes:
            raise _too_large(say, spec, info.st_size)
        with os.fdopen(fd, "rb", closefd=False) as f:
            raw = f.read(spec.max_bytes + 1)      # a file growing meanwhile stays bounded
    except OSError as exc:
        raise say("unreadable", reason=exc.strerror or type(exc).__name__) from None
    finally:
        os.close(fd)
    if len(raw) > spec.max_bytes:
        raise _too_large(say, spec, len(raw))
    try:
        return raw.decode("utf-8")        # control characters: parse_text, as for any text
    except UnicodeDecodeError as exc:
        bad = exc.start
    control = _CONTROL_BYTES.search(raw)
    if control is None:                   # text in another encoding (latin-1, UTF-16 ...)
        raise say("not_utf8", byte=raw[bad], offset=bad) from None
    if control.start() < bad:
        at = control.start()
        what = "a NUL byte" if raw[at] == 0 else f"control byte {raw[at]:#04x}"
        raise say("binary_file", detail=f"{what} at offset {at}") from None
    raise say("binary_file", detail=f"not UTF-8 text at byte {bad}") from None


def parse_text(text: Any, spec: YamlSpec, source: str, *, file: str | None = None,
               build: Build | None = None) -> Any:
    """The checked YAML value of `text`; every error is a ConfigError starting with `source`.

    `build(loader, root)` makes the value from the checked root node (default: the
    loader's construction); its ConfigErrors pass unchanged, its parser errors,
    RecursionErrors and ValueErrors become this reader's one-line errors.
    """
    say = _Say(spec, source, source if file is None else file)
    if not isinstance(text, str):
        raise say("not_text", type=type(text).__name__)
    size = len(text.encode("utf-8", "surrogatepass"))       # before any parsing
    if size > spec.max_bytes:
        raise _too_large(say, spec, size)
    if not text.strip():
        raise say("empty")
    bad = _NOT_YAML.search(text)
    if bad:
        raise say("binary_text", char=_char_name(bad.group()), offset=bad.start())
    loader, root = spec.loader(text), None
    try:
        root = loader.get_single_node()
        if root is None:
            raise say("no_content")
        values, distinct = _census(loader, root, say)
        if values > spec.max_values:
            count = (f"expands to {values:.3g} values through YAML aliases" if values > distinct
                     else f"holds {values} values")
            raise say("too_many", count=count, limit=spec.max_values)
        kind, node_kind = _kind(root)
        if spec.mapping and not (isinstance(root, yaml.MappingNode)
                                 and root.tag == "tag:yaml.org,2002:map"):
            raise say("not_mapping", kind=kind, node_kind=node_kind)
        return loader.construct_document(root) if build is None else build(loader, root)
    except ConfigError:
        raise
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc)
        raise say("malformed", at=_at(mark), line=mark.line + 1 if mark else 1,
                  problem=_short(problem)) from None
    except RecursionError:
        raise say("too_deep") from None
    except ValueError as exc:      # e.g. an integer of more than 4300 digits, 2024-02-30
        mark = _bad_scalar(loader, root) if root is not None else None
        # (Python's words, not the text's: "Exceeds the limit (4300 digits) ...")
        raise say("bad_value", at=_at(mark), problem=_short(str(exc).split(";")[0], 120)) \
            from None
    finally:
        loader.dispose()


def _at(mark: yaml.Mark | None) -> str:
    return f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""


def _too_large(say: _Say, spec: YamlSpec, size: int) -> ConfigError:
    return say("too_large", size=size, limit=spec.max_bytes, kib=f"{spec.max_bytes / 1024:g}")


def _census(loader: yaml.SafeLoader, root: yaml.Node, say: _Say) -> tuple[int, int]:
    """(values with each use of an alias counted, distinct nodes) of the document, in one
    visit per distinct node (aliases share nodes: a 1 KiB text can stand for 10^9
    values, the "billion laughs"); a key written twice in one mapping is refused."""
    sizes: dict[int, int] = {}

    def size(node: yaml.Node) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        sizes[key] = 1                    # a node inside itself (&a [*a]) counts once there
        if isinstance(node, yaml.MappingNode):
            _check_keys(loader, node, say)
            total = 1 + sum(size(value) for _, value in node.value)
        elif isinstance(node, yaml.SequenceNode):
            total = 1 + sum(size(item) for item in node.value)
        else:
            total = 1
        sizes[key] = total
        return total

    return size(root), len(sizes)


def _check_keys(loader: yaml.SafeLoader, node: yaml.MappingNode, say: _Say) -> None:
    """No key twice in one mapping (a dict keeps the last one silently). Merge keys
    (``<<: *base``) are not duplicates: the mapping's own keys win, as in YAML."""
    first: dict[Any, int] = {}
    for key_node, _ in node.value:
        if key_node.tag == _MERGE or not isinstance(key_node, yaml.ScalarNode):
            continue                      # (a list as a key: refused when constructed)
        key = loader.construct_object(key_node)
        line = key_node.start_mark.line + 1
        if key in first:
            raise say("duplicate_key", key=_short(repr(key)), line=line, first=first[key])
        first[key] = line


def _bad_scalar(loader: yaml.SafeLoader, root: yaml.Node) -> yaml.Mark | None:
    """Where the first scalar is that the loader cannot build (after a ValueError)."""
    loader.recursive_objects = {}     # (what the failed construction left marked)
    seen, stack = set(), [root]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.ScalarNode):
            try:
                loader.construct_object(node)
            except ValueError:
                return node.start_mark
            except yaml.YAMLError:
                continue
        elif isinstance(node, yaml.MappingNode):
            stack.extend(n for pair in reversed(node.value) for n in reversed(pair))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend(reversed(node.value))
    return None


def _kind(node: yaml.Node) -> tuple[str, str]:
    """("a list", "list"): what a node is, in words and as YAML calls it."""
    name = node.tag.rpartition(":")[2] if node.tag.startswith("tag:yaml.org,2002:") else ""
    if name in _KINDS:
        return _KINDS[name]
    if isinstance(node, yaml.MappingNode):
        return "a tagged mapping", "mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a tagged list", "list"
    return "a tagged scalar", "scalar"


def _char_name(char: str) -> str:
    code = ord(char)
    return f"control character {code:#04x}" if code < 0xa0 else f"character U+{code:04X}"


def _short(problem: str, limit: int = EXCERPT_CHARS) -> str:
    """A parser's problem statement on one line, at most about `limit` characters."""
    line = problem.strip().splitlines()[0] if problem.strip() else "no detail"
    if len(line) <= limit:
        return line
    return f"{line[:limit]}... ({len(line)} characters)"
