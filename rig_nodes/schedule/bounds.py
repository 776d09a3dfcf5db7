"""Size bounds of everything the speed node takes in, and short excerpts of echoed input.

Why: every request must be answered in bounded time and memory, and a refusal
must not carry the offending input back out (a 5 MB goal echoed on
/rig/schedule_state at 2 Hz fills the bag at 10 MB/s).  The bounds are checked
before the expensive step they protect: the size of a text before it is
parsed, list lengths before they are walked, the number of linear pieces and
the total time while a schedule is expanded (a `sequence` with a large
`repeat`, YAML aliases that reuse one node many times).

Every bound is far above what a real schedule needs: the default run-up has
3 segments and 4 knots over 60 s.
"""

from __future__ import annotations

import reprlib

#: Largest schedule text (an inline goal or a file), UTF-8 bytes; refused unparsed.
MAX_SCHEDULE_BYTES = 64 * 1024
#: Longest schedule name (a goal's `name`, a file's `name:` key), characters.
MAX_NAME_CHARS = 64
#: Longest `description:` of a schedule, characters.
MAX_DESCRIPTION_CHARS = 1000
#: YAML nodes (mappings, lists, scalars) of a schedule, counting every use of an alias.
MAX_YAML_NODES = 50_000
#: Entries of any one list in a schedule (segments, speeds, dwells, points, table rows).
MAX_LIST_ITEMS = 10_000
#: How deep `sequence` segments may nest.
MAX_NESTING = 8
#: Largest `repeat` of a sequence.
MAX_REPEAT = 10_000
#: Linear pieces of one shaft's track once sequences are expanded (and HP compiled).
MAX_PIECES = 10_000
#: Longest schedule, s of schedule time (24 h).
MAX_DURATION_S = 86_400.0
#: Characters of input quoted in a message.
EXCERPT_CHARS = 80
#: Longest message the node publishes or returns (a last safety net), characters.
MAX_MESSAGE_CHARS = 1000

# Bounded work on any value, however large or deeply shared: a few items per level.
_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict = 3, 4, 4, 4
_REPR.maxstring, _REPR.maxother = EXCERPT_CHARS, EXCERPT_CHARS


def excerpt(value, limit: int = EXCERPT_CHARS) -> str:
    """repr(value) cut to about `limit` characters (in bounded time), saying how long it was."""
    if isinstance(value, str) and len(value) > limit:
        return f"{value[:limit]!r}... ({len(value)} characters)"
    text = _REPR.repr(value)
    if len(text) > limit:
        text = text[:limit] + "..."
    if isinstance(value, (list, tuple, dict)) and len(value) > _REPR.maxlist:
        text += f" ({len(value)} entries)"
    return text


class Excerpt:
    """Stands in for a value in an error message: its repr is `excerpt(value)`."""

    __slots__ = ("value",)

    def __init__(self, value):
        self.value = value

    def __repr__(self) -> str:
        return excerpt(self.value)


def clip(value):
    """`value` itself if short (numbers, short text), else an `Excerpt` of it.

    Hand this to the validation helpers: a valid number passes unchanged, and
    anything they refuse is quoted short (a long string or a list is never a
    valid number, so wrapping it changes no verdict).
    """
    if value is None or isinstance(value, (bool, int, float)):
        return value
    if isinstance(value, str) and len(value) <= EXCERPT_CHARS:
        return value
    return Excerpt(value)


def bounded(message: str, limit: int = MAX_MESSAGE_CHARS) -> str:
    """`message` cut to `limit` characters (what the node publishes is never longer)."""
    if len(message) <= limit:
        return message
    return message[:limit - 30] + f"... ({len(message)} characters)"
