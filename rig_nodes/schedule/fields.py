"""Field checks of the schedule schema: rig_nodes.validation's, with input quoted short.

The messages keep the project's one format (field, value, what is allowed);
the value is quoted as an excerpt (`bounds.clip`) so that a refusal never
carries a long string or a big list back out, and list lengths are checked
before a list is walked.
"""

from __future__ import annotations

from rig_nodes import validation as v
from rig_nodes.errors import ConfigError
from rig_nodes.schedule.bounds import EXCERPT_CHARS, MAX_LIST_ITEMS, clip, excerpt


def fail(where: str, value, allowed: str) -> ConfigError:
    return v.fail(where, clip(value), allowed)


def number(where: str, value, **kw) -> float:
    return v.number(where, clip(value), **kw)


def positive(where: str, value, unit: str = "") -> float:
    return v.positive(where, clip(value), unit)


def non_negative(where: str, value, unit: str = "") -> float:
    return v.non_negative(where, clip(value), unit)


def choice(where: str, value, options) -> str:
    return v.choice(where, clip(value), options)


def check_keys(where: str, mapping, required, optional=()):
    """validation.check_keys, with an unknown key quoted short (keys are input too)."""
    if isinstance(mapping, dict):
        allowed = (*required, *optional)
        for key in mapping:
            if key not in allowed and not (isinstance(key, str) and len(key) <= EXCERPT_CHARS):
                raise ConfigError(f"{where or '<top level>'}: unknown key {excerpt(key)}; "
                                  f"allowed keys here: {', '.join(allowed)}")
        return v.check_keys(where, mapping, required, optional)
    return v.check_keys(where, clip(mapping), required, optional)


def items(where: str, value, what: str, minimum: int = 1) -> list:
    """A list of `minimum` .. MAX_LIST_ITEMS entries; `what` says what it lists."""
    if not isinstance(value, list) or len(value) < minimum:
        least = "a non-empty list" if minimum == 1 else f"a list of at least {minimum}"
        raise fail(where, value, f"must be {least} {what}")
    if len(value) > MAX_LIST_ITEMS:
        raise ConfigError(f"{where}: {len(value)} entries; at most {MAX_LIST_ITEMS}")
    return value


def hp_ratio_value(raw) -> float:
    """HP/LP of a command that gives LP only: -10..10 and not 0 (negative: a
    counter-rotating HP spool, docs/conventions.md)."""
    ratio = number("hp_ratio", raw, low=-10.0, high=10.0,
                   unit="HP/LP speed ratio; negative: counter-rotating HP")
    if ratio == 0.0:
        raise fail("hp_ratio", raw, "must not be 0 (-10..10; negative: counter-rotating HP)")
    return ratio
