"""Small checks shared by every config loader and command parser.

Every failure raises `ConfigError` with one message that names the field (a
dotted path such as ``discs.D1.mass``), the offending value, and what is
allowed, so a user can fix the file without reading code.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from rig_nodes.errors import ConfigError

# parse_yaml: yaml.safe_load with YAML 1.2 floats (2.0e8 and 1e-4 are numbers), unchecked.
from rig_nodes.yaml_text import YamlSpec, parse_yaml, read_yaml  # noqa: F401


def fail(where: str, value: Any, allowed: str) -> ConfigError:
    """Build the one error format used everywhere: field, value, what is allowed."""
    return ConfigError(f"{where} = {value!r}: {allowed}")


# Config files the rig reads itself other than the rotor config, the schedules and the
# launch files (which have their own bounds), e.g. a node's parameter file read by a
# test or a script: a page or two of YAML, as config/*.yaml are (2-16 KiB).
MAX_YAML_FILE_BYTES = 1 << 20
MAX_YAML_FILE_VALUES = 100_000


def load_yaml(path: str | Path, what: str = "config") -> dict:
    """The top-level mapping of a `what` ("config") YAML file, read by the rig's one
    bounded reader (`rig_nodes.yaml_text`): anything else is one ConfigError line
    naming the file (missing, binary, too large, malformed with line and column, ...).
    Numbers are read as YAML 1.2 (`parse_yaml`)."""
    return read_yaml(path, YamlSpec(kind=f"{what} file", noun=f"a {what} file",
                                    max_bytes=MAX_YAML_FILE_BYTES,
                                    max_values=MAX_YAML_FILE_VALUES, expected="a mapping"))


def check_keys(where: str, mapping: Any, required: Iterable[str],
               optional: Iterable[str] = ()) -> Mapping:
    """A mapping with exactly the required keys plus any of the optional ones."""
    required, optional = list(required), list(optional)
    if not isinstance(mapping, Mapping):
        raise fail(where or "<top level>", mapping, "must be a mapping")
    allowed = required + optional
    unknown = [k for k in mapping if k not in allowed]
    if unknown:
        raise ConfigError(f"{_join(where, unknown[0])}: unknown key; allowed keys here: "
                          f"{', '.join(allowed)}")
    missing = [k for k in required if k not in mapping]
    if missing:
        raise ConfigError(f"{_join(where, missing[0])}: missing key (required: "
                          f"{', '.join(required)})")
    return mapping


def number(where: str, value: Any, *, low: float | None = None, high: float | None = None,
           low_open: bool = False, high_open: bool = False, unit: str = "",
           integer: bool = False) -> float:
    """A finite real number inside [low, high] (or open ends); returns it as float/int."""
    allowed = range_text(low, high, low_open, high_open, unit, integer)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise fail(where, value, allowed)
    try:
        as_float = float(value)
    except OverflowError:        # an int beyond any float (YAML reads 10**400 exactly)
        raise fail(where, f"{str(value)[:12]}... ({len(str(value))} digits)", allowed) from None
    if integer and not as_float.is_integer():
        raise fail(where, value, allowed)
    if not math.isfinite(as_float):
        raise fail(where, value, allowed)
    if low is not None and (value < low or (low_open and value == low)):
        raise fail(where, value, allowed)
    if high is not None and (value > high or (high_open and value == high)):
        raise fail(where, value, allowed)
    return int(value) if integer else float(value)


def positive(where: str, value: Any, unit: str = "") -> float:
    return number(where, value, low=0.0, low_open=True, unit=unit)


def non_negative(where: str, value: Any, unit: str = "") -> float:
    return number(where, value, low=0.0, unit=unit)


def choice(where: str, value: Any, options: Iterable[str]) -> str:
    options = list(options)
    if value not in options:
        raise fail(where, value, f"must be one of {', '.join(map(str, options))}")
    return value


def string(where: str, value: Any) -> str:
    if not isinstance(value, str) or not value:
        raise fail(where, value, "must be a non-empty string")
    return value


def _join(where: str, key: Any) -> str:
    return f"{where}.{key}" if where else str(key)


def range_text(low: float | None, high: float | None, low_open: bool = False,
               high_open: bool = False, unit: str = "", integer: bool = False) -> str:
    """What `number` allows, in words ("must be a finite number > 0 and <= 10 (Hz)")."""
    kind = "an integer" if integer else "a finite number"
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        parts.append(f"{'<' if high_open else '<='} {high:g}")
    text = f"must be {kind}" + (" " + " and ".join(parts) if parts else "")
    return text + (f" ({unit})" if unit else "")
