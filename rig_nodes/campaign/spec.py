"""Campaign files (`config/campaigns/*.yaml`): schema, validation, the expanded list of cases.

    campaign = load_campaign("config/campaigns/b4_sensitivity.yaml")
    campaign.cases            # list[Case], each with its parameters, overrides and seed

A campaign is a base (rotor config, model, the case kind's settings) and a
design that makes the cases: a grid over parameter paths, random draws, a
Latin hypercube, or an explicit list. Parameters are paths into the rotor
config (rig_nodes/campaign/params.py); every case's config is validated when
the file is loaded, so a campaign never starts with a case that cannot be
built. Errors are one line naming the field, the value and what is allowed.

Seeds: random draws use the parameter's `seed` (default: derived from the
campaign seed and the parameter's index); each case's simulation seed derives
from the campaign seed and the case index (`case_seed`), so results do not
depend on the number of workers or the order in which cases finish.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rig_nodes import validation as v
from rig_nodes.campaign import params as P
from rig_nodes.errors import ConfigError, RigError
from rig_nodes.paths import CONFIG_DIR, DEFAULT_ROTOR_CONFIG

CAMPAIGNS_DIR = CONFIG_DIR / "campaigns"
KINDS = ("model", "run")
MODELS = ("lumped", "fe")
DESIGNS = ("grid", "random", "latin_hypercube", "cases")
DISTRIBUTIONS = ("normal", "uniform", "lognormal")
# Bounds: a campaign is at most this many cases (model cases take milliseconds, run
# cases about a second each: 10 000 is an afternoon on a few machines), each design
# names a handful of parameters.
MAX_CASES = 10_000
MAX_AXES = 8
MAX_PARAMETERS = 16
MAX_GRID_POINTS = 1000
MAX_PATHS_PER_PARAMETER = 8
MAX_FAULTS_PER_CASE = 8
MAX_LABELS = 16
MAX_NAME_CHARS = 80
MAX_SEED = 2**32 - 1
MAX_SWEEP_SPEEDS = 2000          # the Campbell/unbalance sweep of a model case (rig campbell's)
MAX_DURATION_S = 3600.0          # one run case: an hour of sim time
DEFAULT_ORDERS = ("1xLP", "1xHP", "2xLP", "2xHP")

TOP_KEYS = ("name", "kind", "base", "design")
TOP_OPTIONAL = ("description", "seed", "max_cases")
BASE_KEYS = ("rotor", "model", "unbalance", "sweep", "schedule", "duration_s", "faults",
             "keep_bags", "orders", "operating_range_rpm")
RUN_ONLY = ("schedule", "duration_s", "faults", "keep_bags", "orders", "operating_range_rpm")
MODEL_ONLY = ("sweep",)


@dataclass(frozen=True)
class Parameter:
    """One varied quantity: a column of the dataset, set at one or more config paths."""
    name: str
    paths: tuple[str, ...]
    unit: str
    scale: str = "linear"            # how plots show it: linear or log
    keys: tuple[tuple, ...] = field(default=(), repr=False)


@dataclass(frozen=True)
class Case:
    index: int
    name: str
    values: dict[str, float]                 # parameter name -> value (SI, the config's unit)
    seed: int
    schedule: str | None = None              # run cases: overrides of the base
    duration_s: float | None = None
    faults: tuple[dict, ...] | None = None
    labels: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"index": self.index, "name": self.name, "values": dict(self.values),
                "seed": self.seed, "schedule": self.schedule, "duration_s": self.duration_s,
                "faults": None if self.faults is None else [dict(f) for f in self.faults],
                "labels": dict(self.labels)}


@dataclass(frozen=True)
class Base:
    rotor: str                               # path of the rotor config file
    rotor_raw: dict = field(repr=False)      # its mapping (with the base unbalance applied)
    model: str = "lumped"
    lp_max_rpm: float = 8000.0               # model cases: sweep of Campbell and unbalance
    sweep_speeds: int = 200
    schedule: str = "runup"                  # run cases
    duration_s: float | None = None
    faults: tuple[dict, ...] = ()
    keep_bags: bool = False
    orders: tuple[str, ...] = DEFAULT_ORDERS
    # separation margins: {lp: (min, mcs), hp: ...} r/min; None: the schedule's dwell speeds
    operating_range_rpm: dict | None = None


@dataclass(frozen=True)
class Campaign:
    name: str
    kind: str
    seed: int
    source: str
    base: Base
    design: str
    parameters: tuple[Parameter, ...]
    cases: tuple[Case, ...]
    description: str = ""

    @property
    def fingerprint(self) -> str:
        """What the results depend on: same fingerprint, same cases and settings."""
        data = {"name": self.name, "kind": self.kind, "seed": self.seed,
                "base": {k: getattr(self.base, k) for k in Base.__dataclass_fields__},
                "parameters": [(p.name, p.paths) for p in self.parameters],
                "cases": [c.to_dict() for c in self.cases]}
        text = json.dumps(data, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def case_fingerprint(self, case: Case) -> str:
        text = json.dumps([self.fingerprint, case.to_dict()], sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def case_values(self, case: Case) -> dict[tuple, float]:
        """Config keys -> value of one case (every path of every parameter)."""
        out = {}
        for p in self.parameters:
            if p.name in case.values:
                for keys in p.keys:
                    out[keys] = case.values[p.name]
        return out

    def to_dict(self) -> dict:
        return {"name": self.name, "kind": self.kind, "seed": self.seed, "source": self.source,
                "description": self.description, "design": self.design,
                "model": self.base.model, "rotor": self.base.rotor,
                "schedule": self.base.schedule if self.kind == "run" else None,
                "parameters": [{"name": p.name, "paths": list(p.paths), "unit": p.unit,
                                "scale": p.scale} for p in self.parameters],
                "cases": len(self.cases), "fingerprint": self.fingerprint}


def case_seed(campaign_seed: int, index: int) -> int:
    """A seed of each case from the campaign seed and the case index (independent streams)."""
    seq = np.random.SeedSequence(entropy=campaign_seed, spawn_key=(index,))
    # 31 bits: the simulator's seed range (rig simulate --seed: 0..2**31-1)
    return int(seq.generate_state(1, dtype=np.uint32)[0] >> 1)


def _parameter_seed(campaign_seed: int, index: int) -> int:
    seq = np.random.SeedSequence(entropy=campaign_seed, spawn_key=(1 << 20, index))
    return int(seq.generate_state(1, dtype=np.uint32)[0])


# ------------------------------------------------------------------------------ loading

def resolve_campaign_path(name_or_path: str) -> Path:
    """A file path, or the name of a shipped campaign (config/campaigns/<name>.yaml)."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or "/" in str(name_or_path):
        return p
    shipped = CAMPAIGNS_DIR / f"{name_or_path}.yaml"
    if shipped.is_file():
        return shipped
    known = ", ".join(sorted(q.stem for q in CAMPAIGNS_DIR.glob("*.yaml"))) or "none"
    raise v.fail("campaign", name_or_path, f"no such file or shipped campaign (shipped: {known})")


def load_campaign(name_or_path: str | Path) -> Campaign:
    path = resolve_campaign_path(str(name_or_path))
    data = v.load_yaml(path, "campaign")
    try:
        return campaign_from_dict(data, source=str(path), folder=path.parent)
    except RigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def campaign_from_dict(data: Any, source: str = "<memory>",
                       folder: Path | None = None) -> Campaign:
    v.check_keys("", data, TOP_KEYS, TOP_OPTIONAL)
    name = _name("name", data["name"])
    kind = v.choice("kind", data["kind"], KINDS)
    seed = v.number("seed", data.get("seed", 0), low=0, high=MAX_SEED, integer=True)
    max_cases = v.number("max_cases", data.get("max_cases", MAX_CASES), low=1, high=MAX_CASES,
                         integer=True)
    description = data.get("description", "")
    if not isinstance(description, str) or len(description) > 2000:
        raise v.fail("description", str(description)[:60], "must be text of at most 2000 "
                                                            "characters")
    base = _base(data["base"], kind, folder or Path.cwd())
    parameters, cases_raw, design = _design(data["design"], base, kind, seed, max_cases,
                                            folder or Path.cwd())
    cases = tuple(Case(index=i, seed=case_seed(seed, i), **c) for i, c in enumerate(cases_raw))
    campaign = Campaign(name=name, kind=kind, seed=seed, source=source, base=base,
                        design=design, parameters=parameters, cases=cases,
                        description=description)
    _check_cases(campaign)
    return campaign


def _name(where: str, value: Any) -> str:
    if (not isinstance(value, str) or not value or len(value) > MAX_NAME_CHARS
            or not all(ch.isalnum() or ch in "_-. " for ch in value)):
        raise v.fail(where, value, f"must be a name of 1..{MAX_NAME_CHARS} letters, digits, "
                                   "spaces and _ - .")
    return value


def _text(where: str, value: Any) -> str:
    """A case's name: one line of printable text."""
    if not isinstance(value, str) or not value or len(value) > MAX_NAME_CHARS \
            or not value.isprintable():
        raise v.fail(where, value, f"must be one line of 1..{MAX_NAME_CHARS} printable "
                                   "characters")
    return value


def _base(raw: Any, kind: str, folder: Path) -> Base:
    v.check_keys("base", raw, (), BASE_KEYS)
    wrong = RUN_ONLY if kind == "model" else MODEL_ONLY
    for key in wrong:
        if key in raw:
            raise ConfigError(f"base.{key}: not used by {kind} cases; allowed keys for kind "
                              f"{kind}: "
                              f"{', '.join(k for k in BASE_KEYS if k not in wrong)}")
    rotor = raw.get("rotor", "default")
    if rotor == "default":
        rotor_path = DEFAULT_ROTOR_CONFIG
    else:
        v.string("base.rotor", rotor)
        rotor_path = Path(rotor) if Path(rotor).is_absolute() else folder / rotor
    from rig_nodes.model.config import load_rotor_config
    try:
        cfg = load_rotor_config(rotor_path)
    except ConfigError as exc:
        raise ConfigError(f"base.rotor: {exc}") from None
    rotor_raw = cfg.raw
    if "unbalance" in raw:
        rotor_raw = dict(rotor_raw)
        rotor_raw["unbalance"] = _unbalance_list(raw["unbalance"])
        P.rotor_config(rotor_raw, "base.unbalance")
    model = v.choice("base.model", raw.get("model", "lumped"), MODELS)
    sweep = v.check_keys("base.sweep", raw.get("sweep", {}), (), ("lp_max_rpm", "speeds"))
    from rig_nodes.model.plausibility import MAX_RPM
    lp_max = v.number("base.sweep.lp_max_rpm", sweep.get("lp_max_rpm", 8000.0), low=100.0,
                      high=MAX_RPM, unit="r/min")
    speeds = v.number("base.sweep.speeds", sweep.get("speeds", 200), low=10,
                      high=MAX_SWEEP_SPEEDS, integer=True)
    schedule = _schedule("base.schedule", raw.get("schedule", "runup"), folder) \
        if kind == "run" else "runup"
    duration = _duration("base.duration_s", raw.get("duration_s"))
    faults = _faults("base.faults", raw.get("faults", []))
    keep = raw.get("keep_bags", False)
    if not isinstance(keep, bool):
        raise v.fail("base.keep_bags", keep, "must be true or false")
    orders = _orders(raw.get("orders", list(DEFAULT_ORDERS)))
    ranges = None
    if raw.get("operating_range_rpm") is not None:
        from rig_nodes.analysis.operating_ranges import explicit_ranges
        r = raw["operating_range_rpm"]
        if not isinstance(r, dict):
            raise v.fail("base.operating_range_rpm", r, "must be {lp: [MIN, MCS], hp: [MIN, "
                                                        "MCS]} in r/min")
        ranges = {k: list(x) for k, x in explicit_ranges(r).items()}
    return Base(rotor=str(rotor_path), rotor_raw=rotor_raw, model=model, lp_max_rpm=lp_max,
                sweep_speeds=speeds, schedule=schedule, duration_s=duration, faults=faults,
                keep_bags=keep, orders=orders, operating_range_rpm=ranges)


def _unbalance_list(raw: Any) -> list:
    from rig_nodes.model.config import DISC_NAMES
    if not isinstance(raw, list) or len(raw) > 16:
        raise v.fail("base.unbalance", raw, "must be a list of at most 16 {disc, amount, phase}")
    out = []
    for i, u in enumerate(raw):
        where = f"base.unbalance[{i}]"
        v.check_keys(where, u, ("disc", "amount"), ("phase",))
        disc = v.choice(f"{where}.disc", u["disc"], DISC_NAMES)
        amount = v.number(f"{where}.amount", u["amount"], low=0.0, unit="kg*m")
        phase = v.number(f"{where}.phase", u.get("phase", 0.0), unit="deg")
        out.append({"disc": disc, "amount": {"value": amount, "unit": "kg*m"},
                    "phase": {"value": phase, "unit": "deg"}})
    return out


def _schedule(where: str, value: Any, folder: Path) -> str:
    """A shipped schedule name, or a file (relative to the campaign file's folder)."""
    from rig_nodes.schedule.loader import load_schedule
    v.string(where, value)
    text = value
    if value.endswith((".yaml", ".yml")) or "/" in value:
        p = Path(value)
        text = str(p if p.is_absolute() else folder / p)
    try:
        sched = load_schedule(text)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    if sched.duration > MAX_DURATION_S:
        raise v.fail(where, value, f"lasts {sched.duration:g} s; a run case is at most "
                                   f"{MAX_DURATION_S:g} s of sim time")
    return text


def _duration(where: str, value: Any) -> float | None:
    if value is None:
        return None
    return v.number(where, value, low=0.0, low_open=True, high=MAX_DURATION_S, unit="s")


def _faults(where: str, raw: Any) -> tuple[dict, ...]:
    """Fault specifications: kind and parameters, checked by the fault registry."""
    if not isinstance(raw, list) or len(raw) > MAX_FAULTS_PER_CASE:
        raise v.fail(where, raw if not isinstance(raw, list) else f"{len(raw)} faults",
                     f"must be a list of at most {MAX_FAULTS_PER_CASE} faults")
    if not raw:
        return ()
    from rig_nodes.campaign import faults as F
    return tuple(F.check_fault(f"{where}[{i}]", f) for i, f in enumerate(raw))


def _orders(raw: Any) -> tuple[str, ...]:
    from rig_nodes.analysis.orders import parse_orders
    if not isinstance(raw, list) or not raw or len(raw) > 16:
        raise v.fail("base.orders", raw, "must be a list of 1..16 orders such as 1xLP")
    parse_orders(raw, "base.orders")
    return tuple(str(o) for o in raw)


# ------------------------------------------------------------------------------ designs

def _design(raw: Any, base: Base, kind: str, seed: int, max_cases: int, folder: Path):
    if not isinstance(raw, dict) or len(raw) != 1 or next(iter(raw)) not in DESIGNS:
        shown = list(raw) if isinstance(raw, dict) else raw
        raise v.fail("design", shown, f"must be a mapping with exactly one of "
                                      f"{', '.join(DESIGNS)}")
    design, body = next(iter(raw.items()))
    if design == "grid":
        params, cases = _grid(body, base, max_cases)
    elif design == "random":
        params, cases = _random(body, base, seed, max_cases)
    elif design == "latin_hypercube":
        params, cases = _lhs(body, base, seed, max_cases)
    else:
        params, cases = _explicit(body, base, kind, max_cases, folder)
    return params, cases, design


def _paths(where: str, spec: dict, base: Base) -> tuple[tuple[str, ...], tuple, str]:
    if ("path" in spec) == ("paths" in spec):
        raise ConfigError(f"{where}: give exactly one of path, paths")
    paths = [spec["path"]] if "path" in spec else spec["paths"]
    if not isinstance(paths, list) or not 1 <= len(paths) <= MAX_PATHS_PER_PARAMETER:
        raise v.fail(f"{where}.paths", paths, f"must be a list of 1..{MAX_PATHS_PER_PARAMETER} "
                                              "parameter paths")
    keys, units = [], []
    for i, p in enumerate(paths):
        k, unit = P.resolve(f"{where}.path" if "path" in spec else f"{where}.paths[{i}]",
                            base.rotor_raw, p)
        keys.append(k)
        units.append(unit)
    if len(set(units)) > 1:
        raise v.fail(f"{where}.paths", paths, f"must share one unit (they have "
                                              f"{', '.join(units)})")
    return tuple(paths), tuple(keys), units[0]


def _param_name(where: str, spec: dict, paths: tuple[str, ...], taken: set) -> str:
    name = _name(f"{where}.name", spec["name"]) if "name" in spec else paths[0]
    if name in taken:
        raise v.fail(f"{where}.name", name, "each parameter name once")
    taken.add(name)
    return name


def _list_of(where: str, raw: Any, high: int) -> list:
    if not isinstance(raw, list) or not 1 <= len(raw) <= high:
        raise v.fail(where, raw if not isinstance(raw, list) else f"{len(raw)} entries",
                     f"must be a list of 1..{high} entries")
    return raw


def _count_check(where: str, n: int, max_cases: int) -> None:
    if n > max_cases:
        raise v.fail(where, f"{n} cases", f"at most max_cases = {max_cases} (limit "
                                          f"{MAX_CASES})")


def _grid(raw: Any, base: Base, max_cases: int):
    axes_raw = _list_of("design.grid", raw, MAX_AXES)
    params, axes, taken = [], [], set()
    total = 1
    for i, spec in enumerate(axes_raw):
        where = f"design.grid[{i}]"
        v.check_keys(where, spec, (), ("name", "path", "paths", "values", "linear", "log"))
        paths, keys, unit = _paths(where, spec, base)
        kinds = [k for k in ("values", "linear", "log") if k in spec]
        if len(kinds) != 1:
            raise ConfigError(f"{where}: give exactly one of values, linear, log")
        if kinds[0] == "values":
            vals = _list_of(f"{where}.values", spec["values"], MAX_GRID_POINTS)
            values = [v.number(f"{where}.values[{j}]", x, unit=unit) for j, x in enumerate(vals)]
            scale = "linear"
        else:
            values, scale = _spacing(f"{where}.{kinds[0]}", spec[kinds[0]], kinds[0], unit), \
                kinds[0]
        params.append(Parameter(_param_name(where, spec, paths, taken), paths, unit, scale, keys))
        axes.append(values)
        total *= len(values)
        _count_check("design.grid", total, max_cases)
    cases = []
    for combo in np.ndindex(*[len(a) for a in axes]):
        vals = {p.name: axes[k][j] for k, (p, j) in enumerate(zip(params, combo))}
        cases.append({"name": _case_name(vals), "values": vals})
    return tuple(params), cases


def _spacing(where: str, raw: Any, kind: str, unit: str) -> list[float]:
    v.check_keys(where, raw, ("from", "to", "points"))
    lo = v.number(f"{where}.from", raw["from"], unit=unit)
    hi = v.number(f"{where}.to", raw["to"], unit=unit)
    n = v.number(f"{where}.points", raw["points"], low=2, high=MAX_GRID_POINTS, integer=True)
    if hi <= lo:
        raise v.fail(f"{where}.to", hi, f"must be greater than from ({lo:g} {unit})")
    if kind == "log":
        if lo <= 0:
            raise v.fail(f"{where}.from", lo, "must be > 0 for a log spacing")
        return [float(x) for x in np.geomspace(lo, hi, n)]
    return [float(x) for x in np.linspace(lo, hi, n)]


def _case_name(values: dict[str, float]) -> str:
    return ", ".join(f"{k} = {x:.4g}" for k, x in values.items())[:200]


def _random(raw: Any, base: Base, seed: int, max_cases: int):
    v.check_keys("design.random", raw, ("cases", "parameters"))
    n = v.number("design.random.cases", raw["cases"], low=1, high=MAX_CASES, integer=True)
    _count_check("design.random.cases", n, max_cases)
    specs = _list_of("design.random.parameters", raw["parameters"], MAX_PARAMETERS)
    params, columns, taken = [], [], set()
    for i, spec in enumerate(specs):
        where = f"design.random.parameters[{i}]"
        v.check_keys(where, spec, (), ("name", "path", "paths", "seed") + DISTRIBUTIONS)
        paths, keys, unit = _paths(where, spec, base)
        dists = [d for d in DISTRIBUTIONS if d in spec]
        if len(dists) != 1:
            raise ConfigError(f"{where}: give exactly one distribution of "
                              f"{', '.join(DISTRIBUTIONS)}")
        pseed = v.number(f"{where}.seed", spec["seed"], low=0, high=MAX_SEED, integer=True) \
            if "seed" in spec else _parameter_seed(seed, i)
        rng = np.random.default_rng(pseed)
        columns.append(_draw(f"{where}.{dists[0]}", dists[0], spec[dists[0]], unit, rng, n))
        scale = "log" if dists[0] == "lognormal" else "linear"
        params.append(Parameter(_param_name(where, spec, paths, taken), paths, unit, scale, keys))
    cases = []
    for j in range(n):
        vals = {p.name: float(col[j]) for p, col in zip(params, columns)}
        cases.append({"name": f"draw {j}", "values": vals})
    return tuple(params), cases


def _draw(where: str, dist: str, raw: Any, unit: str, rng, n: int) -> np.ndarray:
    if dist == "normal":
        v.check_keys(where, raw, ("mean", "std"))
        mean = v.number(f"{where}.mean", raw["mean"], unit=unit)
        std = v.number(f"{where}.std", raw["std"], low=0.0, low_open=True, unit=unit)
        return rng.normal(mean, std, n)
    if dist == "uniform":
        v.check_keys(where, raw, ("low", "high"))
        lo = v.number(f"{where}.low", raw["low"], unit=unit)
        hi = v.number(f"{where}.high", raw["high"], unit=unit)
        if hi <= lo:
            raise v.fail(f"{where}.high", hi, f"must be greater than low ({lo:g} {unit})")
        return rng.uniform(lo, hi, n)
    v.check_keys(where, raw, ("median", "sigma"))
    median = v.number(f"{where}.median", raw["median"], low=0.0, low_open=True, unit=unit)
    sigma = v.number(f"{where}.sigma", raw["sigma"], low=0.0, low_open=True, high=5.0,
                     unit="of ln(value)")
    return rng.lognormal(math.log(median), sigma, n)


def _lhs(raw: Any, base: Base, seed: int, max_cases: int):
    from scipy.stats import qmc
    v.check_keys("design.latin_hypercube", raw, ("cases", "parameters"), ("seed",))
    n = v.number("design.latin_hypercube.cases", raw["cases"], low=1, high=MAX_CASES,
                 integer=True)
    _count_check("design.latin_hypercube.cases", n, max_cases)
    lseed = v.number("design.latin_hypercube.seed", raw["seed"], low=0, high=MAX_SEED,
                     integer=True) if "seed" in raw else _parameter_seed(seed, 0)
    specs = _list_of("design.latin_hypercube.parameters", raw["parameters"], MAX_PARAMETERS)
    params, bounds, taken = [], [], set()
    for i, spec in enumerate(specs):
        where = f"design.latin_hypercube.parameters[{i}]"
        v.check_keys(where, spec, ("low", "high"), ("name", "path", "paths", "scale"))
        paths, keys, unit = _paths(where, spec, base)
        lo = v.number(f"{where}.low", spec["low"], unit=unit)
        hi = v.number(f"{where}.high", spec["high"], unit=unit)
        if hi <= lo:
            raise v.fail(f"{where}.high", hi, f"must be greater than low ({lo:g} {unit})")
        scale = v.choice(f"{where}.scale", spec.get("scale", "linear"), ("linear", "log"))
        if scale == "log" and lo <= 0:
            raise v.fail(f"{where}.low", lo, "must be > 0 for scale log")
        params.append(Parameter(_param_name(where, spec, paths, taken), paths, unit, scale, keys))
        bounds.append((lo, hi, scale))
    unit_cube = qmc.LatinHypercube(d=len(params), rng=np.random.default_rng(lseed)).random(n)
    cases = []
    for j in range(n):
        vals = {}
        for k, (p, (lo, hi, scale)) in enumerate(zip(params, bounds)):
            u = unit_cube[j, k]
            vals[p.name] = float(math.exp(math.log(lo) + u * math.log(hi / lo))
                                 if scale == "log" else lo + u * (hi - lo))
        cases.append({"name": f"sample {j}", "values": vals})
    return tuple(params), cases


def _explicit(raw: Any, base: Base, kind: str, max_cases: int, folder: Path):
    entries = _list_of("design.cases", raw, MAX_CASES)
    _count_check("design.cases", len(entries), max_cases)
    run_keys = ("schedule", "duration_s", "faults")
    params: dict[str, Parameter] = {}
    cases = []
    names = set()
    for i, entry in enumerate(entries):
        where = f"design.cases[{i}]"
        v.check_keys(where, entry, (), ("name", "set", "labels") + run_keys)
        if kind == "model":
            for key in run_keys:
                if key in entry:
                    raise ConfigError(f"{where}.{key}: not used by model cases; allowed keys: "
                                      "name, set, labels")
        name = _text(f"{where}.name", entry.get("name", f"case {i}"))
        if name in names:
            raise v.fail(f"{where}.name", name, "each case name once")
        names.add(name)
        values = {}
        sets = entry.get("set", {})
        if not isinstance(sets, dict) or len(sets) > MAX_PARAMETERS:
            raise v.fail(f"{where}.set", sets, f"must be a mapping of at most {MAX_PARAMETERS} "
                                               "parameter paths to values")
        for path, value in sets.items():
            keys, unit = P.resolve(f"{where}.set", base.rotor_raw, path)
            values[path] = v.number(f"{where}.set.{path}", value, unit=unit)
            if path not in params:
                params[path] = Parameter(path, (path,), unit, "linear", (keys,))
        labels = entry.get("labels", {})
        if not isinstance(labels, dict) or len(labels) > MAX_LABELS:
            raise v.fail(f"{where}.labels", labels, f"must be a mapping of at most {MAX_LABELS} "
                                                    "names to values")
        for key, val in labels.items():
            _name(f"{where}.labels", key)
            if not isinstance(val, (str, int, float)) or isinstance(val, bool) \
                    or len(str(val)) > MAX_NAME_CHARS:
                raise v.fail(f"{where}.labels.{key}", val, "must be a short text or number")
        case: dict[str, Any] = {"name": name, "values": values,
                                "labels": {str(k): str(x) for k, x in labels.items()}}
        if "schedule" in entry:
            case["schedule"] = _schedule(f"{where}.schedule", entry["schedule"], folder)
        if "duration_s" in entry:
            case["duration_s"] = _duration(f"{where}.duration_s", entry["duration_s"])
        if "faults" in entry:
            case["faults"] = _faults(f"{where}.faults", entry["faults"])
        cases.append(case)
    return tuple(params.values()), cases


def _check_cases(campaign: Campaign) -> None:
    """Every case's rotor config passes the config's validation (ranges, relations), and
    every fault can be built on the base model (point names, relations between its
    parameters such as a rub's offset below its clearance)."""
    raw = campaign.base.rotor_raw
    faults = {json.dumps(f, sort_keys=True): (c.index, f) for c in campaign.cases
              for f in (c.faults if c.faults is not None else campaign.base.faults)}
    if faults:
        from rig_nodes.campaign.faults import fault_specs
        from rig_nodes.faults.registry import KINDS
        from rig_nodes.model.registry import build_model
        system = build_model(campaign.base.model, P.rotor_config(raw, "base"))
        for index, f in faults.values():
            (spec,) = fault_specs([f])
            where = f"design: case {index} ({campaign.cases[index].name}): fault {spec.kind}"
            KINDS[spec.kind].build(system, spec.params, where)
    for case in campaign.cases:
        values = campaign.case_values(case)
        if not values:
            continue
        try:
            P.rotor_config(P.with_values(raw, values), f"case {case.index} ({case.name})")
        except ConfigError as exc:
            raise ConfigError(f"design: {exc}") from None
