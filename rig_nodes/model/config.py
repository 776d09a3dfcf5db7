"""The rotor configuration (`config/rotor.yaml`): schema, validation, typed result.

Every physical parameter is written as ``{value: ..., unit: ..., meaning: ...}``.
The loader checks the keys, the unit string (so a value typed in mm where m is
expected is caught), a plausible physical range per parameter, relations every
real disc obeys (J_polar <= 2 J_diametral, radius of gyration, eccentricity), and
the geometry the paper's model needs (for example D2 strictly between the B2 and
B5 bearing planes). Whether the parameters together make a plausible rotor is
checked on its modes when a model is built (plausibility.py). It is the only place
the file is interpreted; every model builder takes the `RotorConfig` it returns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from rig_nodes import validation as v
from rig_nodes.errors import ConfigError
from rig_nodes.model.config_file import read_yaml_document
from rig_nodes.paths import DEFAULT_ROTOR_CONFIG

DISC_ROTOR = {"D1": "LP", "D2": "LP", "D3": "HP", "D4": "HP"}
DISC_NAMES = tuple(DISC_ROTOR)
# The paper's topology: which disc body each ground support acts on.
GROUND_SUPPORT_DISC = {"B1": "D1", "B2": "D2", "B3": "D3", "B5": "D2"}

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
SPEED_RATIO = (0.1, 10.0)     # HP/LP: two-spool engines run 1.2..3; a rig may run HP slower
UNBALANCE = (0.0, 10.0)       # kg*m: balanced .. fan-blade-off (a 5 kg blade at 0.8 m = 4 kg*m)
PHASE = (-360.0, 360.0)       # deg: one turn either way
PROBE_OFFSET = (-2.0, 2.0)    # m: probe plane within the length of a disc's rigid body
# Relations a real rigid disc obeys (checked by `check_physics`):
GYRATION_RADIUS = (1e-3, 3.0)   # m, sqrt(J/m): a 2 mm pin .. the largest fan (r ~ 1.7 m)
MAX_ECCENTRICITY = 0.01         # m, U/m of a disc: a fan blade-off is ~8 mm; balancing grade
                                # G40 at 100 r/min is 4 mm

# (key, unit, (low, high)) for the parameters of each section.
DISC_PARAMS = (("x", "m", POSITION), ("mass", "kg", MASS),
               ("diametral_inertia", "kg*m^2", INERTIA),
               ("polar_inertia", "kg*m^2", INERTIA))
SUPPORT_PARAMS = (("x", "m", POSITION), ("ky", "N/m", STIFFNESS), ("kz", "N/m", STIFFNESS),
                  ("cy", "N*s/m", DAMPING), ("cz", "N*s/m", DAMPING))
INTER_SHAFT_PARAMS = (("x", "m", POSITION), ("ky", "N/m", STIFFNESS),
                      ("kz", "N/m", STIFFNESS), ("k_theta", "N*m/rad", ANGULAR_STIFFNESS),
                      ("cy", "N*s/m", DAMPING), ("cz", "N*s/m", DAMPING))
COUPLING_PARAMS = (("x_c1", "m", POSITION), ("x_c2", "m", POSITION),
                   ("EI", "N*m^2", BENDING_STIFFNESS))
HP_SHAFT_PARAMS = (("EI", "N*m^2", BENDING_STIFFNESS),)
LPT_SHAFT_PARAMS = (("EI", "N*m^2", BENDING_STIFFNESS),)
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
    lp_disc: str
    hp_disc: str
    x: float
    ky: float
    kz: float
    k_theta: float
    cy: float
    cz: float


@dataclass(frozen=True)
class CouplingParams:
    x_c1: float                # m, coupling end C1 (on the D1 body)
    x_c2: float                # m, coupling end C2 (on the D2 body)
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
    speed_ratio: float
    discs: dict[str, DiscParams]
    supports: dict[str, SupportParams]
    inter_shaft: InterShaftParams
    coupling: CouplingParams
    hp_shaft_EI: float
    lpt_shaft_EI: float
    unbalance: tuple[UnbalanceParams, ...]
    probes: tuple[ProbeStation, ...]
    source: str = "<memory>"
    raw: dict = field(default_factory=dict, repr=False, compare=False)
    extra: dict = field(default_factory=dict, repr=False, compare=False)

    def with_changes(self, **changes) -> RotorConfig:
        return replace(self, **changes)


# Optional top-level sections other parts of the rig add to the same file
# (e.g. the FE shaft geometry). Each maps a key to a validator
# ``(section_value, where) -> object`` whose result lands in RotorConfig.extra.
EXTRA_SECTIONS: dict[str, Any] = {"fe": lambda raw, where: __import__("rig_nodes.model.fe_config", fromlist=["parse_fe_section"]).parse_fe_section(raw, where)}  # noqa: E501

TOP_LEVEL = ("speed_ratio", "discs", "supports", "inter_shaft_bearing", "coupling",
             "hp_shaft", "lpt_shaft", "unbalance", "probes")


def load_rotor_config(path: str | Path | None = None) -> RotorConfig:
    """Read and validate a rotor config file (the shipped default if no path)."""
    path = Path(path) if path is not None else DEFAULT_ROTOR_CONFIG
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
    v.check_keys("", data, TOP_LEVEL, tuple(EXTRA_SECTIONS))
    ratio = _param("speed_ratio", data["speed_ratio"], "1", SPEED_RATIO)

    discs_raw = v.check_keys("discs", data["discs"], DISC_NAMES)
    discs = {}
    for name in DISC_NAMES:
        p = _params(f"discs.{name}", discs_raw[name], DISC_PARAMS)
        discs[name] = DiscParams(name=name, rotor=DISC_ROTOR[name], **p)

    sup_raw = v.check_keys("supports", data["supports"], tuple(GROUND_SUPPORT_DISC))
    supports = {}
    for name, disc in GROUND_SUPPORT_DISC.items():
        p = _params(f"supports.{name}", sup_raw[name], SUPPORT_PARAMS)
        supports[name] = SupportParams(name=name, disc=disc, **p)

    b4_raw = v.check_keys("inter_shaft_bearing", data["inter_shaft_bearing"], ("B4",))
    p = _params("inter_shaft_bearing.B4", b4_raw["B4"], INTER_SHAFT_PARAMS)
    inter_shaft = InterShaftParams(name="B4", lp_disc="D2", hp_disc="D4", **p)

    coupling = CouplingParams(**_params("coupling", data["coupling"], COUPLING_PARAMS))
    hp_ei = _params("hp_shaft", data["hp_shaft"], HP_SHAFT_PARAMS)["EI"]
    lpt_ei = _params("lpt_shaft", data["lpt_shaft"], LPT_SHAFT_PARAMS)["EI"]

    unbalance = tuple(_unbalance(i, u) for i, u in enumerate(_list("unbalance", data["unbalance"])))
    probes = tuple(_probe(i, p) for i, p in enumerate(_list("probes", data["probes"], min_len=1)))
    names = [p.name for p in probes]
    for i, n in enumerate(names):
        if names.index(n) != i:
            raise v.fail(f"probes[{i}].name", n, "probe station names must be unique")

    extra = {k: EXTRA_SECTIONS[k](data[k], k) for k in EXTRA_SECTIONS if k in data}
    cfg = RotorConfig(speed_ratio=ratio, discs=discs, supports=supports,
                      inter_shaft=inter_shaft, coupling=coupling, hp_shaft_EI=hp_ei,
                      lpt_shaft_EI=lpt_ei, unbalance=unbalance, probes=probes,
                      source=source, raw=data, extra=extra)
    check_geometry(cfg)
    check_physics(cfg)
    return cfg


def check_geometry(cfg: RotorConfig) -> None:
    """The axial layout the rigid-flexible model assumes (paper Fig. 1)."""
    d, s, c = cfg.discs, cfg.supports, cfg.coupling
    b2, b5 = s["B2"].x, s["B5"].x
    if not b2 < d["D2"].x < b5:
        raise v.fail("discs.D2.x.value", d["D2"].x,
                     f"the LPT disc must lie strictly between the B2 plane ({b2:g} m) and "
                     f"the B5 plane ({b5:g} m), the ends of the flexible LPT shaft")
    if not c.x_c1 < c.x_c2:
        raise v.fail("coupling.x_c2.value", c.x_c2,
                     f"must be greater than coupling.x_c1 ({c.x_c1:g} m): the coupling has "
                     f"positive length")
    if not d["D3"].x < d["D4"].x:
        raise v.fail("discs.D4.x.value", d["D4"].x,
                     f"must be greater than discs.D3.x ({d['D3'].x:g} m): the HP shaft runs "
                     f"from D3 to D4")


def _list(where: str, value: Any, min_len: int = 0) -> list:
    if not isinstance(value, list) or len(value) < min_len:
        raise v.fail(where, value, f"must be a list with at least {min_len} entries")
    return value


def _unbalance(i: int, raw: Any) -> UnbalanceParams:
    where = f"unbalance[{i}]"
    v.check_keys(where, raw, ("disc", "amount", "phase"))
    disc = v.choice(f"{where}.disc", raw["disc"], DISC_NAMES)
    p = _params(where, {k: raw[k] for k in ("amount", "phase")}, UNBALANCE_PARAMS)
    return UnbalanceParams(disc=disc, amount=p["amount"], phase_deg=p["phase"])


def _probe(i: int, raw: Any) -> ProbeStation:
    where = f"probes[{i}]"
    v.check_keys(where, raw, ("name", "disc", "offset"))
    name = v.string(f"{where}.name", raw["name"])
    if not name.replace("_", "").isalnum():
        raise v.fail(f"{where}.name", name, "must contain only letters, digits and _")
    disc = v.choice(f"{where}.disc", raw["disc"], DISC_NAMES)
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

