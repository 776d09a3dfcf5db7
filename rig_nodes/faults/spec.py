"""What a fault is, as a user writes it: a kind, its parameters, when it acts.

    FaultSpec(kind="rub", params={"disc": "D2", "clearance_um": 60.0}, start_s=2.0)
    parse_fault("rub:disc=D2,clearance_um=60@2")     # the --fault syntax (``@start[-end]``)
    faults_from_data([...], where="faults")          # the `faults:` list of a schedule file

Every kind declares its parameters (`Param`: name, unit, default, range or
choices, meaning); `check_spec` fills the defaults and refuses an unknown kind,
an unknown key, a value of the wrong type or out of range, naming the field,
the value and what is allowed (rig_nodes.validation's one error format). No ROS,
no numba here: the registry (rig_nodes.faults.registry) and the CLI use it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from rig_nodes import validation as v
from rig_nodes.errors import ConfigError

#: Longest run a fault can be scheduled in (s): a day of sim time.
MAX_TIME_S = 86400.0
#: At most this many faults at once (each costs the kernel a few flops per sample).
MAX_FAULTS = 16
MAX_SPEC_CHARS = 1000


@dataclass(frozen=True)
class Param:
    """One parameter of a fault kind; a number in [low, high] or one of `choices`."""

    name: str
    unit: str
    default: Any
    meaning: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    integer: bool = False

    @property
    def is_name(self) -> bool:
        """A point name (str default, no fixed choices): checked against the model at build."""
        return isinstance(self.default, str) and not self.choices

    def allowed(self) -> str:
        if self.is_name:
            return "a point name of the model (rig faults lists them)"
        if self.choices:
            return "one of " + ", ".join(self.choices)
        return f"{self.low:g}..{self.high:g} {self.unit}".rstrip()

    def check(self, where: str, value: Any) -> Any:
        if self.is_name:
            if isinstance(value, str) and 0 < len(value) <= 64 and value.isprintable():
                return value
            raise v.fail(where, value, f"must be {self.allowed()}")
        if self.choices:
            if isinstance(value, str) and value in self.choices:
                return value
            raise v.fail(where, value, f"must be {self.allowed()}")
        if isinstance(value, str):         # from the command line / the service
            try:
                value = float(value)
            except ValueError:
                raise v.fail(where, value, f"must be a number {self.allowed()}") from None
        return v.number(where, value, low=self.low, high=self.high, unit=self.unit,
                        integer=self.integer)

    def to_dict(self) -> dict:
        d = {"name": self.name, "unit": self.unit, "default": self.default,
             "meaning": self.meaning}
        if self.choices:
            d["choices"] = list(self.choices)
        elif self.is_name:
            d["choices"] = "point name"
        else:
            d["range"] = [self.low, self.high]
        return d


@dataclass(frozen=True)
class FaultSpec:
    """A fault as asked for: kind, parameters (defaults filled by `check_spec`), and the
    sim time at which it starts and (None: never) ends, s."""

    kind: str
    params: dict[str, Any] = field(default_factory=dict)
    start_s: float = 0.0
    end_s: float | None = None

    def active(self, t: float) -> bool:
        return t >= self.start_s and (self.end_s is None or t < self.end_s)

    def to_dict(self) -> dict:
        return {"kind": self.kind, "params": dict(self.params), "start_s": self.start_s,
                "end_s": self.end_s}

    def label(self) -> str:
        """The --fault text that gives this fault back (parse_fault(label()) == self)."""
        params = ",".join(f"{k}={val!r}" if isinstance(val, float) else f"{k}={val}"
                          for k, val in self.params.items())

        def t(x: float) -> str:           # no exponent: '-' separates START-END
            return f"{x:.9f}".rstrip("0").rstrip(".")
        when = "" if not self.start_s and self.end_s is None else f"@{t(self.start_s)}" + (
            "" if self.end_s is None else f"-{t(self.end_s)}")
        return self.kind + (f":{params}" if params else "") + when


def check_spec(spec: FaultSpec, where: str = "fault") -> FaultSpec:
    """The spec with every parameter checked and the defaults filled in."""
    from rig_nodes.faults.registry import KINDS
    kind = KINDS.get(spec.kind) if isinstance(spec.kind, str) else None
    if kind is None:
        raise v.fail(f"{where}.kind", spec.kind, f"must be one of {', '.join(KINDS)}")
    if not isinstance(spec.params, dict):
        raise v.fail(f"{where}.params", spec.params, "must be a mapping of parameter: value")
    known = {p.name: p for p in kind.params}
    for key in spec.params:
        if key not in known:
            raise v.fail(f"{where}.{key}", spec.params[key],
                         f"unknown parameter of {kind.name}; allowed: {', '.join(known)}")
    params = {p.name: p.check(f"{where}.{p.name}", spec.params.get(p.name, p.default))
              for p in kind.params}
    start = v.number(f"{where}.start_s", spec.start_s, low=0.0, high=MAX_TIME_S, unit="s")
    end = spec.end_s
    if end is not None:
        end = v.number(f"{where}.end_s", end, low=start, low_open=True, high=MAX_TIME_S,
                       unit=f"s, after start_s = {start:g}")
    kind.check(params, where)
    return FaultSpec(kind.name, params, start, end)


def parse_fault(text: Any, where: str = "--fault") -> FaultSpec:
    """``KIND[:key=value,...][@START[-END]]`` (times in s of sim time), checked."""
    if not isinstance(text, str) or not text.strip() or len(text) > MAX_SPEC_CHARS:
        raise v.fail(where, text, "must be KIND[:key=value,...][@START[-END]], e.g. "
                                  "rub:disc=D2,clearance_um=60@2.5")
    body, _, when = text.strip().partition("@")
    kind, _, rest = body.partition(":")
    params: dict[str, Any] = {}
    for item in filter(None, (s.strip() for s in rest.split(","))):
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise v.fail(where, text, f"{item!r} is not key=value")
        params[key.strip()] = value.strip()
    start, end = 0.0, None
    if when:
        a, dash, b = when.partition("-")
        try:
            start = float(a)
            end = float(b) if dash else None
        except ValueError:
            raise v.fail(f"{where} time", when, "must be START or START-END in s of sim "
                                                "time") from None
    if not (math.isfinite(start) and (end is None or math.isfinite(end))):
        raise v.fail(f"{where} time", when, "must be finite")
    return check_spec(FaultSpec(kind.strip(), params, start, end), f"{where} {kind.strip()}")


def faults_from_data(data: Any, where: str = "faults") -> list[FaultSpec]:
    """The `faults:` list of a schedule file: ``{kind, start_s, end_s?, <params>...}``."""
    if not isinstance(data, list) or len(data) > MAX_FAULTS:
        raise v.fail(where, data, f"must be a list of at most {MAX_FAULTS} faults, each "
                                  "{kind: KIND, start_s: S, end_s: S (optional), params...}")
    out = []
    for i, item in enumerate(data):
        at = f"{where}[{i}]"
        if not isinstance(item, dict) or "kind" not in item:
            raise v.fail(at, item, "must be a mapping with kind: and start_s: (s)")
        if "start_s" not in item:
            raise v.fail(f"{at}.start_s", None, "missing: the sim time at which the fault "
                                                "starts, s")
        params = {k: val for k, val in item.items() if k not in ("kind", "start_s", "end_s")}
        out.append(check_spec(FaultSpec(item["kind"], params, item["start_s"],
                                        item.get("end_s")), at))
    return out


def check_faults(specs: list[FaultSpec], where: str = "faults") -> list[FaultSpec]:
    if len(specs) > MAX_FAULTS:
        raise ConfigError(f"{where}: {len(specs)} faults: at most {MAX_FAULTS} at once")
    return [check_spec(s, f"{where}[{i}]") for i, s in enumerate(specs)]
