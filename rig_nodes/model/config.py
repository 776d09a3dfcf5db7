"""The rotor description (`config/rotor.yaml`, `config/rotors/*.yaml`): schema, validation.

A dual rotor of any topology is described by named parts (the names are the
user's; the paper's rotor uses D1..D4 and B1..B5):

- ``discs``: rigid bodies, each on the ``LP`` or the ``HP`` rotor (paper Eqs. 2-3);
  the order in the file is the order of their 4 DOF (y, z, θy, θz) in q;
- ``supports``: springs/dampers to ground acting on one disc's rigid body at a
  plane (Eq. 5);
- ``inter_shaft_bearing``: springs between an LP body and an HP body at one plane
  (Eq. 6), as many as the rotor has;
- ``connectors``: massless Euler-Bernoulli beams between two points of the rigid
  bodies of one rotor (the coupling and the HP shaft of Eq. 7);
- ``flexible_shafts``: a shaft pinned at two support planes carrying a disc
  between them (Eq. 8), in parallel with those supports;
- ``speed_ratio`` (HP = ratio x LP, negative for a counter-rotating HP spool) or
  ``hp_speed_table`` (HP(LP) in r/min), ``unbalance`` and ``probes``.

Every physical parameter is written as ``{value: ..., unit: ..., meaning: ...}``.
The loader checks the keys, the unit string (so a value typed in mm where m is
expected is caught), a plausible physical range per parameter, relations every
real disc obeys (J_polar <= 2 J_diametral, radius of gyration, eccentricity), the
geometry (every part on an existing body, connector ends and shaft planes in
order) and that the rotor is not a mechanism (every body held). Whether the
parameters together make a plausible rotor is checked on its modes when a model
is built (plausibility.py). It is the only place the file is interpreted; every
model builder takes the `RotorConfig` it returns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from rig_nodes import validation as v
from rig_nodes.errors import ConfigError
from rig_nodes.model.config_file import read_yaml_document
from rig_nodes.model.system import HpSpeedLaw
from rig_nodes.paths import DEFAULT_ROTOR_CONFIG

ROTOR_NAMES = ("LP", "HP")

# Plausible ranges (low, high), SI, for a laboratory or aero-engine rotor. They are
# wide on purpose (a bench rig of a few kg up to a large turbofan's fan rotor); a
# value outside is a typing or unit error, or a rotor this model is not meant for.
POSITION = (0.0, 10.0)        # m from the front of the rig; the longest turbofans are ~7 m
MASS = (1e-3, 1e4)            # kg: a 1 g trim disc .. 10 t (a large fan rotor is ~1 t)
INERTIA = (1e-7, 1e5)         # kg*m^2: 1 g at 10 mm .. 10 t at 3 m radius of gyration
STIFFNESS = (1e3, 1e10)       # N/m: soft rubber mount (1e3) .. squirrel cages (1e5..1e7) ..
                              # stiffest rolling-element bearings and pedestals (1e9)
ANGULAR_STIFFNESS = (1.0, 1e9)   # N*m/rad: a roller bearing resists tilt little (1e3..1e5);
                                 # a duplex ball-bearing pair ~1e7
DAMPING = (0.0, 1e6)          # N*s/m: none .. squeeze-film dampers of large engines (1e4..1e5)
BENDING_STIFFNESS = (1.0, 1e10)  # N*m^2: steel shaft of 5 mm (6 N*m^2) .. 1 m tube (1e10)
# HP/LP: two-spool engines run 1.2..3 co-rotating; counter-rotating spools (some military
# engines, research rigs) the same magnitudes with a minus sign; a rig may run HP slower.
SPEED_RATIO = (-10.0, 10.0)
MIN_ABS_SPEED_RATIO = 0.1
UNBALANCE = (0.0, 10.0)       # kg*m: balanced .. fan-blade-off (a 5 kg blade at 0.8 m = 4 kg*m)
PHASE = (-360.0, 360.0)       # deg: one turn either way
PROBE_OFFSET = (-2.0, 2.0)    # m: probe plane within the length of a disc's rigid body
# Relations a real rigid disc obeys (checked by `check_physics`):
GYRATION_RADIUS = (1e-3, 3.0)   # m, sqrt(J/m): a 2 mm pin .. the largest fan (r ~ 1.7 m)
MAX_ECCENTRICITY = 0.01         # m, U/m of a disc: a fan blade-off is ~8 mm; balancing grade
                                # G40 at 100 r/min is 4 mm
# How many parts a description may have: a rotor of 10 stages per spool and its
# bearings is far below; the lumped model is dense (4 DOF per disc).
MAX_DISCS = 64
MAX_PARTS = 128                  # supports, bearings, connectors, shafts, probes, unbalances
MAX_TABLE_POINTS = 1000          # points of hp_speed_table
MAX_TABLE_RPM = 100_000.0        # = plausibility.MAX_RPM (the model commands' speed bound)
# A lowest K/M eigenvalue below this share of the highest is a free motion (round-off
# of an exact zero is ~1e-16); plausibility.py refuses modes below 1 Hz anyway.
MECHANISM_RTOL = 1e-12
# How far (m) beyond the span of a body's other planes an inter-shaft bearing may sit on
# it: a rigid body's overhang, not a typing error of a metre.
MAX_BEARING_OVERHANG = 0.5

# (key, unit, (low, high)) for the parameters of each section.
DISC_PARAMS = (("x", "m", POSITION), ("mass", "kg", MASS),
               ("diametral_inertia", "kg*m^2", INERTIA),
               ("polar_inertia", "kg*m^2", INERTIA))
SUPPORT_PARAMS = (("x", "m", POSITION), ("ky", "N/m", STIFFNESS), ("kz", "N/m", STIFFNESS),
                  ("cy", "N*s/m", DAMPING), ("cz", "N*s/m", DAMPING))
INTER_SHAFT_PARAMS = (("x", "m", POSITION), ("ky", "N/m", STIFFNESS),
                      ("kz", "N/m", STIFFNESS), ("k_theta", "N*m/rad", ANGULAR_STIFFNESS),
                      ("cy", "N*s/m", DAMPING), ("cz", "N*s/m", DAMPING))
CONNECTOR_PARAMS = (("EI", "N*m^2", BENDING_STIFFNESS),)
FLEXIBLE_SHAFT_PARAMS = (("EI", "N*m^2", BENDING_STIFFNESS),)
UNBALANCE_PARAMS = (("amount", "kg*m", UNBALANCE), ("phase", "deg", PHASE))
PROBE_PARAMS = (("offset", "m", PROBE_OFFSET),)


@dataclass(frozen=True)
class DiscParams:
    name: str
    rotor: str                 # "LP" or "HP": which shaft speed spins it
    x: float                   # m, axial position of the centre
    mass: float                # kg
    diametral_inertia: float   # kg m^2
    polar_inertia: float       # kg m^2


@dataclass(frozen=True)
class SupportParams:
    name: str
    disc: str                  # disc body the support acts on
    x: float                   # m, axial position of the bearing plane
    ky: float
    kz: float
    cy: float
    cz: float


@dataclass(frozen=True)
class InterShaftParams:
    name: str
    lp_disc: str               # LP body of the outer race
    hp_disc: str               # HP body of the inner race
    x: float
    ky: float
    kz: float
    k_theta: float
    cy: float
    cz: float


@dataclass(frozen=True)
class ConnectorParams:
    """Massless beam from (disc1, x1) to (disc2, x2), x1 < x2, both bodies on one rotor."""
    name: str
    disc1: str
    x1: float                  # m, end 1 (a point of disc1's rigid body)
    disc2: str
    x2: float                  # m, end 2 (a point of disc2's rigid body)
    EI: float                  # N m^2

    @property
    def length(self) -> float:
        return self.x2 - self.x1


@dataclass(frozen=True)
class FlexibleShaftParams:
    """Eq. 8: a shaft pinned at the planes of two supports, carrying `disc` between them."""
    name: str
    disc: str
    start_support: str         # support at the front pin plane
    end_support: str           # support at the rear pin plane
    EI: float                  # N m^2


@dataclass(frozen=True)
class UnbalanceParams:
    disc: str
    amount: float              # kg m
    phase_deg: float           # heavy-spot angle from the keyphasor mark, deg


@dataclass(frozen=True)
class ProbeStation:
    name: str
    disc: str
    offset: float              # m, axial offset of the probe plane from the disc centre


@dataclass(frozen=True)
class RotorConfig:
    speed_ratio: float                    # HP/LP (nominal: at the table's top with a table)
    discs: dict[str, DiscParams]
    supports: dict[str, SupportParams]
    inter_shaft_bearings: dict[str, InterShaftParams]
    connectors: dict[str, ConnectorParams]
    flexible_shafts: dict[str, FlexibleShaftParams]
    unbalance: tuple[UnbalanceParams, ...]
    probes: tuple[ProbeStation, ...]
    hp_law: HpSpeedLaw | None = None      # None: HP = speed_ratio x LP
    source: str = "<memory>"
    raw: dict = field(default_factory=dict, repr=False, compare=False)
    extra: dict = field(default_factory=dict, repr=False, compare=False)

    def with_changes(self, **changes) -> RotorConfig:
        return replace(self, **changes)

    @property
    def speed_law(self) -> HpSpeedLaw:
        return self.hp_law if self.hp_law is not None else HpSpeedLaw(self.speed_ratio)

    def discs_of(self, rotor: str) -> list[str]:
        return [n for n, d in self.discs.items() if d.rotor == rotor]

    def rotor_of(self, part: str) -> str:
        """The rotor a disc or a support belongs to (a support: its body's)."""
        if part in self.discs:
            return self.discs[part].rotor
        return self.discs[self.supports[part].disc].rotor


# Optional top-level sections other parts of the rig add to the same file
# (e.g. the FE shaft geometry). Each maps a key to a validator
# ``(section_value, where, discs) -> object`` whose result lands in RotorConfig.extra;
# `discs` maps each rotor to its disc names (what the section may refer to).
def _fe_section(raw: Any, where: str, discs: dict[str, tuple[str, ...]]) -> Any:
    from rig_nodes.model.fe_config import parse_fe_section
    return parse_fe_section(raw, where, discs)


EXTRA_SECTIONS: dict[str, Any] = {"fe": _fe_section}

REQUIRED = ("discs", "supports", "unbalance", "probes")
OPTIONAL = ("speed_ratio", "hp_speed_table", "inter_shaft_bearing", "connectors",
            "flexible_shafts")
TOP_LEVEL = ("speed_ratio", "discs", "supports", "inter_shaft_bearing", "connectors",
             "flexible_shafts", "unbalance", "probes")
# Sections of the paper's fixed layout before the description was general: a file that
# still has them gets told where their content goes now.
LEGACY_SECTIONS = {"coupling": "connectors.coupling (end1: {disc: D1, x: ...}, end2: "
                               "{disc: D2, x: ...}, EI: ...)",
                   "hp_shaft": "connectors.hp_shaft (end1: {disc: D3}, end2: {disc: D4}, "
                               "EI: ...)",
                   "lpt_shaft": "flexible_shafts.lpt_shaft (disc: D2, start_support: B2, "
                                "end_support: B5, EI: ...)"}


def rotor_config_path(path: str | Path | None) -> Path:
    """The file a ``--config`` names: the path itself if it exists, else (relative) the
    same path in the repository (``config/rotors/x.yaml`` from any folder), else a name
    of config/rotors (``counter_rotating`` or ``counter_rotating.yaml``), as schedule
    names resolve in config/schedules; a path found nowhere is returned as given (the
    reader names it)."""
    if path is None:
        return DEFAULT_ROTOR_CONFIG
    p = Path(path)
    if p.exists() or p.is_absolute():
        return p
    rotors = DEFAULT_ROTOR_CONFIG.parent / "rotors"
    for candidate in (DEFAULT_ROTOR_CONFIG.parent.parent / p, rotors / p,
                      rotors / f"{p}.yaml"):
        if candidate.is_file():
            return candidate
    return p


def load_rotor_config(path: str | Path | None = None) -> RotorConfig:
    """Read and validate a rotor config file (the shipped default if no path); a relative
    path or name not found here is looked up as `rotor_config_path` says."""
    path = rotor_config_path(path)
    try:
        data = read_yaml_document(path, "rotor config", TOP_LEVEL)
        return rotor_config_from_dict(data, source=str(path))
    except ConfigError as exc:
        text = str(exc)
        if len(text) > 400:      # a key or value of the file quoted at length: keep one line
            text = f"{text[:200]} ... {text[-150:]}"
        raise ConfigError(text if text.startswith("rotor config file") else f"{path}: {text}") \
            from None


def rotor_config_from_dict(data: Any, source: str = "<memory>") -> RotorConfig:
    if isinstance(data, dict):
        for key, now in LEGACY_SECTIONS.items():
            if key in data:
                raise v.fail(key, "a section of the paper's fixed layout",
                             f"the description is general now: write it as {now} "
                             f"(config/rotors/paper.yaml is the paper's rotor)")
    v.check_keys("", data, REQUIRED, OPTIONAL + tuple(EXTRA_SECTIONS))
    ratio, law = _speed_law(data)

    discs = {}
    for name, raw in _named("discs", data["discs"], MAX_DISCS, min_len=1).items():
        where = f"discs.{name}"
        v.check_keys(where, raw, ("rotor",) + tuple(k for k, _, _ in DISC_PARAMS))
        rotor = v.choice(f"{where}.rotor", raw["rotor"], ROTOR_NAMES)
        p = _params(where, {k: raw[k] for k, _, _ in DISC_PARAMS}, DISC_PARAMS)
        discs[name] = DiscParams(name=name, rotor=rotor, **p)
    for rotor in ROTOR_NAMES:
        if not any(d.rotor == rotor for d in discs.values()):
            raise v.fail("discs", sorted(discs),
                         f"a dual rotor needs at least one disc with rotor: {rotor}")
    names = list(discs)

    supports = {}
    for name, raw in _named("supports", data["supports"], MAX_PARTS, min_len=1).items():
        where = f"supports.{name}"
        v.check_keys(where, raw, ("disc",) + tuple(k for k, _, _ in SUPPORT_PARAMS))
        disc = _disc_ref(f"{where}.disc", raw["disc"], discs)
        p = _params(where, {k: raw[k] for k, _, _ in SUPPORT_PARAMS}, SUPPORT_PARAMS)
        supports[name] = SupportParams(name=name, disc=disc, **p)

    bearings = {}
    for name, raw in _named("inter_shaft_bearing", data.get("inter_shaft_bearing", {}),
                            MAX_PARTS).items():
        where = f"inter_shaft_bearing.{name}"
        v.check_keys(where, raw, ("lp_disc", "hp_disc") + tuple(k for k, _, _ in
                                                                 INTER_SHAFT_PARAMS))
        lp = _disc_ref(f"{where}.lp_disc", raw["lp_disc"], discs, "LP")
        hp = _disc_ref(f"{where}.hp_disc", raw["hp_disc"], discs, "HP")
        p = _params(where, {k: raw[k] for k, _, _ in INTER_SHAFT_PARAMS}, INTER_SHAFT_PARAMS)
        bearings[name] = InterShaftParams(name=name, lp_disc=lp, hp_disc=hp, **p)

    connectors = {}
    for name, raw in _named("connectors", data.get("connectors", {}), MAX_PARTS).items():
        connectors[name] = _connector(f"connectors.{name}", name, raw, discs)

    shafts = {}
    for name, raw in _named("flexible_shafts", data.get("flexible_shafts", {}),
                            MAX_PARTS).items():
        shafts[name] = _flexible_shaft(f"flexible_shafts.{name}", name, raw, discs, supports)

    _unique_names({"discs": discs, "supports": supports, "inter_shaft_bearing": bearings,
                   "connectors": connectors, "flexible_shafts": shafts})
    unbalance = tuple(_unbalance(i, u, names)
                      for i, u in enumerate(_list("unbalance", data["unbalance"])))
    probes = tuple(_probe(i, p, names)
                   for i, p in enumerate(_list("probes", data["probes"], min_len=1)))
    pnames = [p.name for p in probes]
    for i, n in enumerate(pnames):
        if pnames.index(n) != i:
            raise v.fail(f"probes[{i}].name", n, "probe station names must be unique")

    by_rotor = {r: tuple(n for n, d in discs.items() if d.rotor == r) for r in ROTOR_NAMES}
    extra = {k: EXTRA_SECTIONS[k](data[k], k, by_rotor) for k in EXTRA_SECTIONS if k in data}
    cfg = RotorConfig(speed_ratio=ratio, discs=discs, supports=supports,
                      inter_shaft_bearings=bearings, connectors=connectors,
                      flexible_shafts=shafts, unbalance=unbalance, probes=probes, hp_law=law,
                      source=source, raw=data, extra=extra)
    check_geometry(cfg)
    check_physics(cfg)
    check_not_a_mechanism(cfg)
    return cfg


def _speed_law(data: dict) -> tuple[float, HpSpeedLaw | None]:
    """speed_ratio (any sign, |ratio| >= 0.1) or hp_speed_table, exactly one."""
    given = [k for k in ("speed_ratio", "hp_speed_table") if k in data]
    if not given:
        raise ConfigError("speed_ratio: missing key (required: speed_ratio, HP = ratio x LP, "
                          "negative for a counter-rotating HP spool; or hp_speed_table "
                          "instead)")
    if len(given) == 2:
        raise v.fail("hp_speed_table", "given with speed_ratio",
                     "give exactly one of speed_ratio (HP = ratio x LP) or hp_speed_table")
    if given[0] == "speed_ratio":
        ratio = _param("speed_ratio", data["speed_ratio"], "1", SPEED_RATIO)
        if abs(ratio) < MIN_ABS_SPEED_RATIO:
            raise v.fail("speed_ratio.value", ratio,
                         f"must be {SPEED_RATIO[0]:g}..-{MIN_ABS_SPEED_RATIO:g} or "
                         f"{MIN_ABS_SPEED_RATIO:g}..{SPEED_RATIO[1]:g} (1): HP at least a "
                         f"tenth of LP; negative = HP spins against LP (counter-rotating)")
        return ratio, None
    where = "hp_speed_table"
    raw = v.check_keys(where, data[where], ("lp_rpm", "hp_rpm"), ("meaning",))
    cols = {}
    for key in ("lp_rpm", "hp_rpm"):
        col = raw[key]
        if not isinstance(col, list) or not 2 <= len(col) <= MAX_TABLE_POINTS:
            raise v.fail(f"{where}.{key}", _short(col),
                         f"must be a list of 2..{MAX_TABLE_POINTS} speeds in r/min")
        low = 0.0 if key == "lp_rpm" else -MAX_TABLE_RPM
        cols[key] = [v.number(f"{where}.{key}[{i}]", _short(x), low=low, high=MAX_TABLE_RPM,
                              unit="r/min") for i, x in enumerate(col)]
    lp, hp = cols["lp_rpm"], cols["hp_rpm"]
    raw_lp, raw_hp = raw["lp_rpm"], raw["hp_rpm"]          # quoted as written
    if len(lp) != len(hp):
        raise v.fail(f"{where}.hp_rpm", f"{len(hp)} values",
                     f"must have as many values as lp_rpm ({len(lp)})")
    for i in range(1, len(lp)):
        if not lp[i] > lp[i - 1]:
            raise v.fail(f"{where}.lp_rpm[{i}]", raw_lp[i],
                         f"must be greater than lp_rpm[{i - 1}] ({lp[i - 1]:g}): LP ascending")
    if min(hp) < 0 < max(hp):
        raise v.fail(f"{where}.hp_rpm", _short(raw_hp),
                     "must not change sign: the HP spool turns one way (all >= 0 co-rotating, "
                     "all <= 0 counter-rotating)")
    if lp[-1] <= 0 or hp[-1] == 0:
        raise v.fail(f"{where}.hp_rpm[{len(hp) - 1}]", raw_hp[-1],
                     "the table's top point must have LP > 0 and HP != 0")
    law = HpSpeedLaw(hp[-1] / lp[-1], tuple(lp), tuple(hp))
    return law.ratio, law


def _named(where: str, raw: Any, max_len: int, min_len: int = 0) -> dict[str, Any]:
    """A mapping name -> part, names usable in channel names (letters, digits, _)."""
    if not isinstance(raw, dict) or not min_len <= len(raw) <= max_len:
        raise v.fail(where, _short(raw), f"must be a mapping of {min_len}..{max_len} named "
                                         f"parts (name: {{...}})")
    for name in raw:
        if not isinstance(name, str) or not name or not name.replace("_", "").isalnum() \
                or not name.isascii() or len(name) > 40:
            raise v.fail(f"{where}: name", _short(name),
                         "must be 1..40 ASCII letters, digits and _ (names are used in "
                         "channel names)")
    return raw


def _disc_ref(where: str, raw: Any, discs: dict[str, DiscParams],
              rotor: str | None = None) -> str:
    name = v.choice(where, raw, discs)
    if rotor is not None and discs[name].rotor != rotor:
        allowed = [n for n, d in discs.items() if d.rotor == rotor]
        raise v.fail(where, name, f"must be a disc of the {rotor} rotor ({', '.join(allowed)}); "
                                  f"{name} is on the {discs[name].rotor} rotor")
    return name


def _connector(where: str, name: str, raw: Any, discs: dict[str, DiscParams]) -> ConnectorParams:
    v.check_keys(where, raw, ("end1", "end2", "EI"))
    ends = []
    for key in ("end1", "end2"):
        end = v.check_keys(f"{where}.{key}", raw[key], ("disc",), ("x",))
        disc = _disc_ref(f"{where}.{key}.disc", end["disc"], discs)
        x = (_param(f"{where}.{key}.x", end["x"], "m", POSITION) if "x" in end
             else discs[disc].x)
        ends.append((disc, x))
    (d1, x1), (d2, x2) = ends
    if discs[d1].rotor != discs[d2].rotor:
        raise v.fail(f"{where}.end2.disc", d2,
                     f"must be on the {discs[d1].rotor} rotor like end1 ({d1}): a beam "
                     f"connector joins bodies of one rotor; between the rotors use an "
                     f"inter_shaft_bearing")
    if not x2 > x1:
        raise v.fail(f"{where}.end2.x", x2, f"must be greater than end1's x ({x1:g} m): a "
                                            f"connector runs front to rear, positive length")
    ei = _params(where, {"EI": raw["EI"]}, CONNECTOR_PARAMS)["EI"]
    return ConnectorParams(name=name, disc1=d1, x1=x1, disc2=d2, x2=x2, EI=ei)


def _flexible_shaft(where: str, name: str, raw: Any, discs: dict[str, DiscParams],
                    supports: dict[str, SupportParams]) -> FlexibleShaftParams:
    v.check_keys(where, raw, ("disc", "start_support", "end_support", "EI"))
    disc = _disc_ref(f"{where}.disc", raw["disc"], discs)
    start = v.choice(f"{where}.start_support", raw["start_support"], supports)
    end = v.choice(f"{where}.end_support", raw["end_support"], supports)
    ei = _params(where, {"EI": raw["EI"]}, FLEXIBLE_SHAFT_PARAMS)["EI"]
    if start == end:
        raise v.fail(f"{where}.end_support", end,
                     "must differ from start_support: a shaft is pinned at two planes")
    x0, x, x1 = supports[start].x, discs[disc].x, supports[end].x
    if not x0 < x < x1:
        raise v.fail(f"discs.{disc}.x.value", x,
                     f"the disc of {where} must lie strictly between the {start} plane "
                     f"({x0:g} m) and the {end} plane ({x1:g} m), the pinned ends of the "
                     f"flexible shaft")
    for key, s in (("start_support", start), ("end_support", end)):
        if discs[supports[s].disc].rotor != discs[disc].rotor:
            raise v.fail(f"{where}.{key}", s, f"must support the {discs[disc].rotor} rotor "
                                              f"that carries {disc}")
    return FlexibleShaftParams(name=name, disc=disc, start_support=start, end_support=end, EI=ei)


def _unique_names(sections: dict[str, dict]) -> None:
    """Parts share one namespace: bearing-force channels, element and fault lookups."""
    seen: dict[str, str] = {}
    for section, parts in sections.items():
        for name in parts:
            if name in seen:
                raise v.fail(f"{section}.{name}", name,
                             f"is already the name of {seen[name]}.{name}; every disc, "
                             f"support, bearing, connector and shaft needs its own name")
            seen[name] = section


def check_geometry(cfg: RotorConfig) -> None:
    """Planes in order across parts: an inter-shaft bearing lies where both of its
    bodies are (within the axial span of the planes each body already carries), as a
    bearing between two spools must. Each part's own geometry (ends on existing bodies
    of the right rotor, ends in axial order, a flexible shaft's disc between its pins)
    is checked where the part is read."""
    from rig_nodes.model.lumped import body_points
    span: dict[str, list[float]] = {}
    for body, x in body_points(cfg):
        span.setdefault(body, []).append(x)
    for b in cfg.inter_shaft_bearings.values():
        for body in (b.lp_disc, b.hp_disc):
            others = [x for x in span[body] if x != b.x]
            lo, hi = min(others), max(others)
            if not lo - MAX_BEARING_OVERHANG <= b.x <= hi + MAX_BEARING_OVERHANG:
                raise v.fail(f"inter_shaft_bearing.{b.name}.x.value", b.x,
                             f"is {min(abs(b.x - lo), abs(b.x - hi)):.3g} m outside the "
                             f"{body} body (its other planes span {lo:g}..{hi:g} m); a "
                             f"bearing sits on the body it carries, at most "
                             f"{MAX_BEARING_OVERHANG:g} m beyond its span")


def check_not_a_mechanism(cfg: RotorConfig) -> None:
    """Every body held: K positive definite on the M metric (no motion without strain)."""
    from scipy.linalg import eigh

    from rig_nodes.model.lumped import build_lumped
    system = build_lumped(cfg)
    lam, vec = eigh(system.K, system.M)
    if lam[0] > MECHANISM_RTOL * lam[-1]:
        return
    free = vec[:, 0]
    energy = {n: (d.mass * float(np.sum(free[list(d.dofs[:2])] ** 2)),
                  d.diametral_inertia * float(np.sum(free[list(d.dofs[2:])] ** 2)))
              for n, d in system.discs.items()}
    body = max(energy, key=lambda n: sum(energy[n]))
    motion = "translate" if energy[body][0] >= energy[body][1] else "tilt"
    raise v.fail(f"discs.{body}", f"free to {motion}",
                 f"the rotor is a mechanism: {body} can {motion} without straining any "
                 f"support, bearing, connector or flexible shaft; each body must be held "
                 f"(e.g. two supports, or one support and a connector)")


def _list(where: str, value: Any, min_len: int = 0) -> list:
    if not isinstance(value, list) or not min_len <= len(value) <= MAX_PARTS:
        raise v.fail(where, _short(value), f"must be a list with {min_len}..{MAX_PARTS} "
                                           f"entries")
    return value


def _unbalance(i: int, raw: Any, discs: list[str]) -> UnbalanceParams:
    where = f"unbalance[{i}]"
    v.check_keys(where, raw, ("disc", "amount", "phase"))
    disc = v.choice(f"{where}.disc", raw["disc"], discs)
    p = _params(where, {k: raw[k] for k in ("amount", "phase")}, UNBALANCE_PARAMS)
    return UnbalanceParams(disc=disc, amount=p["amount"], phase_deg=p["phase"])


def _probe(i: int, raw: Any, discs: list[str]) -> ProbeStation:
    where = f"probes[{i}]"
    v.check_keys(where, raw, ("name", "disc", "offset"))
    name = v.string(f"{where}.name", raw["name"])
    if not name.replace("_", "").isalnum():
        raise v.fail(f"{where}.name", name, "must contain only letters, digits and _")
    disc = v.choice(f"{where}.disc", raw["disc"], discs)
    offset = _params(where, {"offset": raw["offset"]}, PROBE_PARAMS)["offset"]
    return ProbeStation(name=name, disc=disc, offset=offset)


def _params(where: str, raw: Any, spec) -> dict[str, float]:
    keys = [k for k, _, _ in spec]
    v.check_keys(where, raw, keys)
    return {k: _param(f"{where}.{k}", raw[k], unit, bounds) for k, unit, bounds in spec}


def _param(where: str, raw: Any, unit: str, bounds: tuple[float, float] | None,
           integer: bool = False) -> float:
    """A {value, unit[, meaning]} parameter with the value in bounds (None: any finite)."""
    if not isinstance(raw, dict):
        raise v.fail(where, _short(raw), f"must be a mapping {{value: ..., unit: {unit!r}, "
                                         f"meaning: ...}}")
    v.check_keys(where, raw, ("value", "unit"), ("meaning",))
    if raw["unit"] != unit:
        raise v.fail(f"{where}.unit", _short(raw["unit"]), f"must be {unit!r}")
    value = raw["value"]
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 1e300:
        value = math.inf if value > 0 else -math.inf   # beyond float range: reported as inf
    low, high = bounds if bounds is not None else (None, None)
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        value = _short(value)
    return v.number(f"{where}.value", value, low=low, high=high, unit=unit, integer=integer)


def _short(value: Any) -> Any:
    """Values quoted in messages stay on one readable line (a file may hold anything)."""
    text = repr(value)
    return value if len(text) <= 80 else _Elided(f"{text[:60]} ... ({len(text)} characters)")


class _Elided(str):
    def __repr__(self) -> str:
        return str(self)


def check_physics(cfg: RotorConfig) -> None:
    """Relations every real rigid disc obeys; catches values typed in the wrong unit."""
    for d in cfg.discs.values():
        where = f"discs.{d.name}"
        # Perpendicular-axis bound of any rigid body: I_polar <= I_y + I_z = 2 Jd.
        if d.polar_inertia > 2 * d.diametral_inertia * (1 + 1e-9):
            raise v.fail(f"{where}.polar_inertia.value", d.polar_inertia,
                         f"must be <= 2 x diametral_inertia ({2 * d.diametral_inertia:g} "
                         f"kg*m^2): no rigid body has more (a thin disc has exactly 2 x)")
        for key in ("diametral_inertia", "polar_inertia"):
            radius = math.sqrt(getattr(d, key) / d.mass)
            low, high = GYRATION_RADIUS
            if not low <= radius <= high:
                raise v.fail(f"{where}.{key}.value", getattr(d, key),
                             f"with mass {d.mass:g} kg the radius of gyration sqrt(J/m) is "
                             f"{radius:.3g} m; it must be {low:g}..{high:g} m")
    for i, u in enumerate(cfg.unbalance):
        check_eccentricity(f"unbalance[{i}].amount.value", u.amount, u.disc,
                           cfg.discs[u.disc].mass)


def check_eccentricity(where: str, amount: float, disc: str, mass: float) -> None:
    if amount > MAX_ECCENTRICITY * mass:
        raise v.fail(where, amount, f"is an eccentricity U/m = {amount / mass:.3g} m of the "
                     f"{mass:g} kg disc {disc}; must be <= {MAX_ECCENTRICITY:g} m, i.e. "
                     f"amount <= {MAX_ECCENTRICITY * mass:g} kg*m")


# ---------------------------------------------------------------- writing back

def write_with_values(src: str | Path, dst: str | Path, values: dict[tuple, float]) -> None:
    """Copy a config file, replacing the scalars at the given key paths.

    Comments and layout are kept: the YAML node tree gives each scalar's exact
    position in the text, and only those characters change.
    """
    text = Path(src).read_text()
    root = yaml.compose(text)
    spans: list[tuple[int, int, str]] = []
    for path, new in values.items():
        node = root
        for key in path:
            node = _child(node, key, path)
        spans.append((node.start_mark.index, node.end_mark.index, _fmt(new)))
    for start, end, replacement in sorted(spans, reverse=True):
        text = text[:start] + replacement + text[end:]
    Path(dst).write_text(text)


def _child(node, key, path):
    if isinstance(node, yaml.MappingNode):
        for k, val in node.value:
            if k.value == key:
                return val
    raise ConfigError(f"{'.'.join(path)}: not found in the config file")


def _fmt(x: float) -> str:
    if x == 0 or 1e-3 <= abs(x) < 1e6:
        return f"{x:.6g}"
    mant, exp = f"{x:.6e}".split("e")
    return f"{float(mant):.6g}e{int(exp)}"

