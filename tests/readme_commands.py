"""The command blocks of README.md, read the way a reader copies them.

Shared by tests/unit/setup/test_setup_files.py (the setup/test commands and .ci/run
agree) and tests/ros/test_readme_commands.py (every README command runs);
importable by name because pyproject.toml puts tests/ on pytest's pythonpath.

* Command blocks are fenced blocks marked bash/sh/shell/console or unmarked
  (other languages, e.g. ```yaml, are not commands) and indented blocks (four
  spaces or a tab after a blank line or a heading, as in CommonMark; the
  README has no lists that could hold indented paragraphs).
* A command is a line of such a block starting with ``rig ``, ``./rig ``,
  ``.venv/bin/rig `` or ``ros2 ``; a ``#`` at the start of a word outside
  quotes starts a comment. Other non-blank, non-comment lines are reported
  separately (`Readme.other_lines`) so a test can insist that it knows them.
* ``[...]`` outside quotes marks an optional part (documentation syntax, not
  shell): `forms` gives the command without the optional parts and, when it
  differs, with every optional part that is concrete.
"""

from __future__ import annotations

import re
import shlex
from collections.abc import Collection, Mapping
from dataclasses import dataclass

#: Programs whose lines are README commands; all but ros2 are the rig's own CLI.
RIG_PROGRAMS = ("rig", "./rig", ".venv/bin/rig")
PROGRAMS = RIG_PROGRAMS + ("ros2",)
SHELL_INFO = {"", "bash", "sh", "shell", "console"}
#: Written in an optional part, this means "and so on": never concrete.
ELLIPSIS = "..."


@dataclass(frozen=True)
class Command:
    line: int          # 1-based line number in the README
    chapter: str       # the nearest "## " heading above ("" on the first screen)
    section: str       # the nearest heading above
    text: str          # the command as written, comment and surrounding blanks removed

    @property
    def program(self) -> str:
        return self.text.split()[0]

    @property
    def key(self) -> str:
        """The text with the rig's program spelt ``rig`` (``./rig X``, ``.venv/bin/rig X``
        and ``rig X`` run the same command) and blanks collapsed: the classification key."""
        words = self.text.split()
        if words[0] in RIG_PROGRAMS:
            words[0] = "rig"
        return " ".join(words)


@dataclass(frozen=True)
class Readme:
    commands: list[Command]
    other_lines: list[Command]     # non-command lines of shell blocks


def strip_comment(line: str) -> str:
    """``line`` without a shell comment (``#`` starting a word, outside quotes)."""
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i].rstrip()
    return line.rstrip()


def _blocks(markdown: str):
    """(chapter, section, [(line number, text), ...]) of every shell code block, in order.

    ``section`` is the nearest heading above; ``chapter`` the nearest ``## `` heading
    ("" before the first one: the first screen)."""
    chapter, section, fence, info, block = "", "", None, "", []
    seen_level2 = False
    indented: list | None = None
    previous = ""                       # the previous line outside fenced blocks
    for number, line in enumerate(markdown.splitlines(), 1):
        if fence is not None:
            if line.strip().startswith(fence) and not line.strip().strip(fence[0]):
                if info in SHELL_INFO:
                    yield chapter, section, block
                fence = None
                previous = ""
            else:
                block.append((number, line))
            continue
        is_indented = line.startswith(("    ", "\t"))
        if indented is not None:
            if is_indented or not line.strip():
                indented.append((number, line))
                continue
            yield chapter, section, indented
            indented = None
        fenced = re.match(r"^ {0,3}(`{3,}|~{3,})\s*([^`\s]*)", line)
        if fenced:
            fence, info, block = fenced.group(1), fenced.group(2).lower(), []
            continue
        heading = re.match(r"^ {0,3}(#{1,6})\s+(.*?)\s*#*\s*$", line)
        if heading:
            level, section = len(heading.group(1)), heading.group(2)
            if level == 2:
                chapter, seen_level2 = section, True
            elif level == 1 and seen_level2:
                chapter = "# " + section        # a new top-level part: no "## " chapter
        elif is_indented and line.strip() and (not previous.strip() or
                                                re.match(r"^ {0,3}#{1,6}\s", previous)):
            indented = [(number, line)]
        previous = line
    if indented is not None:
        yield chapter, section, indented
    if fence is not None:
        raise ValueError(f"README: a code block ({fence}) is not closed")


def read_readme(markdown: str) -> Readme:
    commands, other = [], []
    for chapter, section, lines in _blocks(markdown):
        for number, raw in lines:
            text = strip_comment(raw).strip()
            if not text:
                continue
            entry = Command(number, chapter, section, text)
            (commands if text.split()[0] in PROGRAMS else other).append(entry)
    return Readme(commands, other)


def section_commands(markdown: str, heading: str | None) -> list[str]:
    """The lines (comments stripped) of the code blocks of the ``## heading`` section, up
    to the next heading of level 1 or 2; ``heading=None``: the first screen, everything
    before the first ``## ``."""
    chapter = "" if heading is None else heading
    if heading is not None and not re.search(rf"^ {{0,3}}## +{re.escape(heading)}\s*$",
                                             markdown, re.M):
        raise AssertionError(f"README has no '## {heading}' section")
    readme = read_readme(markdown)
    lines = sorted(readme.commands + readme.other_lines, key=lambda c: c.line)
    return [c.text for c in lines if c.chapter == chapter]


@dataclass(frozen=True)
class _Part:
    optional: bool
    words: list[str]


def _parts(text: str) -> list[_Part]:
    """Split at ``[`` / ``]`` outside quotes; each part's words as the shell reads them."""
    parts, current, quote, depth = [], [], None, 0

    def close(optional: bool) -> None:
        chunk = "".join(current).strip()
        if chunk:
            parts.append(_Part(optional, shlex.split(chunk)))
        current.clear()

    for ch in text:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch == "[":
            if depth:
                raise ValueError(f"{text!r}: nested [...] is not supported")
            close(False)
            depth = 1
            continue
        elif ch == "]":
            if not depth:
                raise ValueError(f"{text!r}: ']' without '['")
            close(True)
            depth = 0
            continue
        current.append(ch)
    if quote or depth:
        raise ValueError(f"{text!r}: unbalanced {'quote' if quote else '['}")
    close(False)
    return parts


def forms(text: str, placeholders: Mapping[str, str | None] = {},
          omit: Collection[str] = ()) -> list[list[str]]:
    """The argv lists to run for one README command.

    ``placeholders`` maps a word of the README (``BAG``, ``DIR``) to what the
    test puts there, or to None when it has no concrete value; ``...`` never
    has one. The first form leaves out every optional part; the second (only
    when different) keeps each optional part whose words are all concrete and
    whose first word is not in ``omit`` (e.g. ``--spawn``, which opens a window).
    A placeholder without a value outside ``[...]`` is an error.
    """
    def concrete(words: list[str]) -> bool:
        return all(w != ELLIPSIS and placeholders.get(w, "") is not None for w in words)

    def substitute(words: list[str]) -> list[str]:
        return [placeholders[w] if w in placeholders else w for w in words]

    parts = _parts(text)
    for part in parts:
        if not part.optional and not concrete(part.words):
            missing = [w for w in part.words if w == ELLIPSIS or placeholders.get(w, "") is None]
            raise ValueError(f"{text!r}: {missing} must be given but the test has no value")
    minimal = [w for p in parts if not p.optional for w in substitute(p.words)]
    full = [w for p in parts
            if not p.optional or (concrete(p.words) and p.words[0] not in omit)
            for w in substitute(p.words)]
    return [minimal] if full == minimal else [minimal, full]
