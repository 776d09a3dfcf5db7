"""Fit FE tube sections so that the FE's static stiffness at the discs matches the lumped K.

The lumped K (16 × 16) *is* a static stiffness at the disc DOFs; the FE's
counterpart is its stiffness statically condensed (Guyan) to the same DOFs.
Their mismatch is measured without units by the generalised eigenvalues
λ of (K_FE,c, K_lumped): for a load pattern along eigenvector i the FE is
λ_i times as stiff, and λ = 1 for all i means identical statics. The fit moves
the outer diameters of chosen sections (wall ratio d_i/d_o kept, so a tube
stays a tube of the same proportions) to minimise Σ (ln λ_i)².

What a fit cannot remove is reported by `static_mismatch` after it: e.g. the
shear flexibility of a short, fat Timoshenko shaft lowers its S-bending
stiffness relative to its translation stiffness, which no Euler-Bernoulli
beam of the lumped model has; one diameter cannot match both.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sl
from scipy.optimize import least_squares

from rig_nodes.errors import RigError
from rig_nodes.model.config import RotorConfig
from rig_nodes.model.fe_config import FEConfig
from rig_nodes.model.lumped import build_lumped
from rig_nodes.model.subsystems import condensed_stiffness
from rig_nodes.model.system import RotorSystem

DEFAULT_FIT_SECTIONS = ("coupling", "hp_shaft")


def static_mismatch(fe_system: RotorSystem, lumped: RotorSystem) -> np.ndarray:
    """Ascending λ of (K_FE condensed to the disc DOFs, K_lumped); 1 = same statics."""
    kc = condensed_stiffness(fe_system, fe_system.disc_dofs())
    k_l = lumped.K[np.ix_(lumped.disc_dofs(), lumped.disc_dofs())]
    return sl.eigh(kc, k_l, eigvals_only=True)


@dataclass
class SectionFit:
    fe: FEConfig                           # with the fitted diameters
    diameters: dict[str, tuple[float, float]]   # section -> (outer, inner), m
    before: np.ndarray                     # λ before the fit
    after: np.ndarray                      # λ after the fit

    def to_dict(self) -> dict:
        return {"diameters_m": {k: {"outer": o, "inner": i}
                                for k, (o, i) in self.diameters.items()},
                "stiffness_ratio_before": [float(x) for x in self.before[::2]],
                "stiffness_ratio_after": [float(x) for x in self.after[::2]]}


def _with_outer(fe: FEConfig, names, outer) -> FEConfig:
    sections = {}
    for rotor, secs in fe.sections.items():
        new = []
        for s in secs:
            if s.name in names:
                d = outer[names.index(s.name)]
                ratio = s.tube.inner_diameter / s.tube.outer_diameter
                s = replace(s, tube=replace(s.tube, outer_diameter=d, inner_diameter=ratio * d))
            new.append(s)
        sections[rotor] = tuple(new)
    return replace(fe, sections=sections, reduction_modes=0)


def fit_sections(cfg: RotorConfig, fe: FEConfig | None = None,
                 names=DEFAULT_FIT_SECTIONS) -> SectionFit:
    """Outer diameters of the named sections (wall ratio kept) minimising Σ (ln λ)²."""
    from rig_nodes.model.fe import build_fe, fe_config_of
    fe = fe if fe is not None else fe_config_of(cfg)
    names = list(names)
    have = [s.name for ss in fe.sections.values() for s in ss]
    for n in names:
        if n not in have:
            raise RigError(f"section = {n!r}: not in the fe: section (have {', '.join(have)})")
    lumped = build_lumped(cfg)
    start = np.log([fe.section(n).tube.outer_diameter for n in names])

    def residuals(log_d):
        return np.log(static_mismatch(build_fe(cfg, _with_outer(fe, names, np.exp(log_d))),
                                      lumped))

    sol = least_squares(residuals, start, x_scale=1.0, xtol=1e-10, ftol=1e-12, gtol=1e-12)
    fitted = _with_outer(fe, names, np.exp(sol.x))
    fitted = replace(fitted, reduction_modes=fe.reduction_modes)
    diameters = {n: (fitted.section(n).tube.outer_diameter, fitted.section(n).tube.inner_diameter)
                 for n in names}
    return SectionFit(fitted, diameters, np.exp(residuals(start)), np.exp(sol.fun))


def log_spread(lam: np.ndarray) -> float:
    """max |ln λ|: 0 for identical statics, ln 2 = 0.69 for a factor 2 somewhere."""
    return float(np.max(np.abs(np.log(lam))))

