"""Calibrate open stiffnesses so the model's critical speeds hit targets.

The paper publishes critical speeds (Table 1) but no stiffness table. We scale
chosen stiffness groups by factors (searched in log space, so they stay
positive) until the first forward crossings of the 1×LP line, with HP at the
configured ratio, equal the targets: scipy.optimize.least_squares on the
relative errors. A group scales y and z stiffness together, so an isotropic
support stays isotropic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from rig_nodes.errors import RigError
from rig_nodes.model.campbell import campbell
from rig_nodes.model.config import RotorConfig, write_with_values
from rig_nodes.model.lumped import build_lumped
from rig_nodes.model.plausibility import MAX_RPM, check_modes
from rig_nodes.units import RAD_S_PER_RPM

TABLE1_RPM = (3528.0, 4524.0)
DEFAULT_PARAMS = ("B3", "B4")


def groups(cfg: RotorConfig) -> dict[str, list[tuple]]:
    """Calibration group -> config value paths it scales: each support and inter-shaft
    bearing (ky and kz together), each bearing's angular stiffness (<name>_theta), each
    connector's and flexible shaft's EI. For the paper's rotor: B1, B2, B3, B5, B4,
    B4_theta, coupling, hp_shaft, lpt_shaft."""
    out: dict[str, list[tuple]] = {}
    for n in cfg.supports:
        out[n] = [("supports", n, "ky"), ("supports", n, "kz")]
    for n in cfg.inter_shaft_bearings:
        out[n] = [("inter_shaft_bearing", n, "ky"), ("inter_shaft_bearing", n, "kz")]
        out[f"{n}_theta"] = [("inter_shaft_bearing", n, "k_theta")]
    for n in cfg.connectors:
        out[n] = [("connectors", n, "EI")]
    for n in cfg.flexible_shafts:
        out[n] = [("flexible_shafts", n, "EI")]
    return out


@dataclass
class CalibrationResult:
    config: RotorConfig
    params: tuple[str, ...]
    factors: dict[str, float]
    targets_rpm: tuple[float, ...]
    achieved_rpm: tuple[float, ...]
    values: dict[tuple, float]          # config value path -> new value

    @property
    def relative_errors(self) -> list[float]:
        return [a / t - 1 for a, t in zip(self.achieved_rpm, self.targets_rpm)]

    def to_dict(self) -> dict:
        return {"params": list(self.params), "factors": self.factors,
                "targets_rpm": list(self.targets_rpm), "achieved_rpm": list(self.achieved_rpm),
                "relative_errors": self.relative_errors,
                "values": {".".join(p[:-1]): v for p, v in self.values.items()}}

    def table(self) -> str:
        lines = ["Calibration of the first forward 1xLP critical speeds"]
        lines += [f"  {p:>10}: x{self.factors[p]:.6f}" for p in self.params]
        lines += [f"  {'.'.join(p[:-1]):>34} = {v:.6g}" for p, v in self.values.items()]
        lines += [f"  critical {i + 1}: target {t:.1f} r/min, model {a:.2f} r/min "
                  f"({(a / t - 1) * 100:+.4f} %)"
                  for i, (t, a) in enumerate(zip(self.targets_rpm, self.achieved_rpm))]
        return "\n".join(lines)

    def write(self, src: str | Path, dst: str | Path) -> None:
        write_with_values(src, dst, self.values)


def current_value(cfg: RotorConfig, path: tuple) -> float:
    section, name, key = path[0], path[1], path[2]
    tables: dict[str, Any] = {"supports": cfg.supports,
                              "inter_shaft_bearing": cfg.inter_shaft_bearings,
                              "connectors": cfg.connectors,
                              "flexible_shafts": cfg.flexible_shafts}
    return getattr(tables[section][name], key)


def scaled(cfg: RotorConfig, factors: dict[str, float]) -> RotorConfig:
    sections: dict[str, dict[str, Any]] = {"supports": dict(cfg.supports), "inter_shaft_bearing":
                dict(cfg.inter_shaft_bearings), "connectors": dict(cfg.connectors),
                "flexible_shafts": dict(cfg.flexible_shafts)}
    paths = groups(cfg)
    for group, f in factors.items():
        for section, name, key in paths[group]:
            part = sections[section][name]
            sections[section][name] = replace(part, **{key: getattr(part, key) * f})
    return cfg.with_changes(supports=sections["supports"],
                            inter_shaft_bearings=sections["inter_shaft_bearing"],
                            connectors=sections["connectors"],
                            flexible_shafts=sections["flexible_shafts"])


def forward_lp_criticals(cfg: RotorConfig, max_rpm: float, n_speeds: int = 60,
                         ratio: float | None = None) -> list[float]:
    """First forward 1×LP critical speeds (r/min) below max_rpm."""
    system = build_lumped(cfg)
    lp = np.linspace(0.0, max_rpm, n_speeds) * RAD_S_PER_RPM
    result = campbell(system, lp, ratio=ratio, excitations=(("LP", 1),))
    return [c.lp_rpm for c in result.critical("LP", "forward")]


def calibrate(cfg: RotorConfig, targets_rpm=TABLE1_RPM, params=DEFAULT_PARAMS,
              ratio: float | None = None) -> CalibrationResult:
    targets = tuple(float(t) for t in targets_rpm)
    params = tuple(params)
    _check(targets, params, groups(cfg))
    check_modes(build_lumped(cfg), cfg.source)    # an absurd rotor is not calibrated
    max_rpm = 1.6 * max(targets)

    def residuals(log_f):
        crit = forward_lp_criticals(scaled(cfg, dict(zip(params, np.exp(log_f)))), max_rpm,
                                    ratio=ratio)
        # Missing crossings count as far away, steering the search back.
        crit = (crit + [2 * max_rpm] * len(targets))[:len(targets)]
        return np.array(crit) / np.array(targets) - 1

    sol = least_squares(residuals, np.zeros(len(params)), xtol=1e-12, ftol=1e-12, gtol=1e-12,
                        diff_step=1e-6, max_nfev=200, bounds=_log_bounds(cfg, params))
    factors = {p: float(math.exp(x)) for p, x in zip(params, sol.x)}
    new = scaled(cfg, factors)
    achieved = forward_lp_criticals(new, max_rpm, n_speeds=120, ratio=ratio)[:len(targets)]
    worst = max((abs(a / t - 1) for a, t in zip(achieved, targets)), default=math.inf)
    if len(achieved) < len(targets) or worst > 1e-3:
        raise RigError(f"calibration of {', '.join(params)} did not reach the targets "
                       f"{list(targets)} r/min (model gives "
                       f"{[round(float(a), 1) for a in achieved]}); "
                       f"choose other parameters (allowed: {', '.join(groups(cfg))})")
    values = {(*path, "value"): _clip(path, current_value(new, path))
              for p in params for path in groups(cfg)[p]}
    return CalibrationResult(new, params, factors, targets, tuple(achieved), values)


def value_bounds(path: tuple) -> tuple[float, float]:
    """The config's plausible range of a calibrated value (config.py)."""
    from rig_nodes.model import config as c
    spec: Any = {"supports": c.SUPPORT_PARAMS, "inter_shaft_bearing": c.INTER_SHAFT_PARAMS,
                 "connectors": c.CONNECTOR_PARAMS,
                 "flexible_shafts": c.FLEXIBLE_SHAFT_PARAMS}[path[0]]
    return {key: bounds for key, _, bounds in spec}[path[-1]]


def _log_bounds(cfg: RotorConfig, params) -> tuple[np.ndarray, np.ndarray]:
    """Search bounds on the log factors: every scaled value stays in its config range,
    so the result can be loaded again (a start outside its range is not bounded)."""
    lo, hi = [], []
    for p in params:
        values = [(current_value(cfg, path), value_bounds(path)) for path in groups(cfg)[p]]
        a = max(math.log(low / val) for val, (low, _) in values)
        b = min(math.log(high / val) for val, (_, high) in values)
        lo.append(a if a < 0 else -np.inf)
        hi.append(b if b > 0 else np.inf)
    return np.array(lo), np.array(hi)


def _clip(path: tuple, value: float) -> float:
    low, high = value_bounds(path)     # exp(log(high / v)) * v may miss high by an ulp
    return min(max(value, low), high) if low * 0.999 <= value <= high * 1.001 else value


def _check(targets, params, allowed: dict):
    if not targets or any(not math.isfinite(t) or not 0 < t <= MAX_RPM for t in targets):
        raise RigError(f"targets = {list(targets)}: must be positive finite speeds in r/min, "
                       f"at most {MAX_RPM:g}")
    if list(targets) != sorted(set(targets)):
        raise RigError(f"targets = {list(targets)}: must be ascending (1st, 2nd, ... critical)")
    for p in params:
        if p not in allowed:
            raise RigError(f"param = {p!r}: allowed: {', '.join(allowed)}")
    if len(set(params)) != len(params) or len(params) < len(targets):
        raise RigError(f"params = {list(params)}: need at least one distinct parameter per "
                       f"target ({len(targets)} targets)")
