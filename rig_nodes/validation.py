"""Small checks shared by every config loader and command parser.

Every failure raises `ConfigError` with one message that names the field (a
dotted path such as ``discs.D1.mass``), the offending value, and what is
allowed, so a user can fix the file without reading code.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml

from rig_nodes.errors import ConfigError


def fail(where: str, value: Any, allowed: str) -> ConfigError:
    """Build the one error format used everywhere: field, value, what is allowed."""
    return ConfigError(f"{where} = {value!r}: {allowed}")


class _Loader(yaml.SafeLoader):
    """SafeLoader that reads 2.0e8 and 1e-4 as numbers (YAML 1.2), not strings."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)
                |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def parse_yaml(text: str) -> Any:
    """yaml.safe_load with YAML 1.2 floats; raises yaml.YAMLError."""
    return yaml.load(text, Loader=_Loader)


def load_yaml(path: str | Path, what: str = "config") -> Any:
    """Read a YAML file; a missing file or a syntax error names the file and line."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"{what} file {str(path)!r}: cannot be read ({exc.strerror})") from None
    try:
        return parse_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(f"{what} file {str(path)!r}: malformed YAML{at}: {problem}") from None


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
    allowed = _range_text(low, high, low_open, high_open, unit, integer)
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


def _range_text(low, high, low_open, high_open, unit, integer) -> str:
    kind = "an integer" if integer else "a finite number"
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        parts.append(f"{'<' if high_open else '<='} {high:g}")
    text = f"must be {kind}" + (" " + " and ".join(parts) if parts else "")
    return text + (f" ({unit})" if unit else "")
