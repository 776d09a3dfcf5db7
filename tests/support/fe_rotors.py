"""Uniform shafts with closed-form answers, built from the production FE elements."""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as sl
from scipy.optimize import brentq

from rig_nodes.model.elements import Attachment, GroundSupport, RigidDisc
from rig_nodes.model.fe_beam import Material, ShaftElement, TubeSection
from rig_nodes.model.subsystems import transformed
from rig_nodes.model.system import DiscInfo, build_system

STEEL = Material("steel", 2.06e11, 2.06e11 / 2.6, 7850.0)


def node(i: int) -> tuple[int, int, int, int]:
    return tuple(range(4 * i, 4 * i + 4))


def uniform_shaft(length, section, n_el, *, shear=True, rotary_inertia=True, rotor="LP"):
    """Elements of a uniform shaft of n_el equal segments (nodes 0..n_el)."""
    h = length / n_el
    return [ShaftElement(f"{rotor}.shaft.{i}", rotor, node(i), node(i + 1), h, section,
                         shear=shear, rotary_inertia=rotary_inertia) for i in range(n_el)]


def constrained(system, fixed):
    """The system with the `fixed` DOFs held at zero (removed exactly, no penalty)."""
    keep = [i for i in range(system.n_dof) if i not in set(fixed)]
    t = np.zeros((system.n_dof, len(keep)))
    t[keep, np.arange(len(keep))] = 1.0
    return transformed(system, t, keep, system.name)


def pinned_pinned(length, section, n_el, **kw):
    """Translations held at both ends, rotations free."""
    els = uniform_shaft(length, section, n_el, **kw)
    system = build_system("pinned", els, 4 * (n_el + 1), {}, [])
    return constrained(system, [*node(0)[:2], *node(n_el)[:2]])


def pinned_on_stiff_springs(length, section, n_el, **kw):
    """Pinned-pinned with the ends on springs 1e7 x 48EI/L³ (keeps the 4-DOF node layout
    that the whirl analysis needs; error ~1e-7)."""
    els = uniform_shaft(length, section, n_el, **kw)
    k = 1e7 * 48 * section.EI / length**3
    els += [GroundSupport("A", Attachment(node(0)), k, k),
            GroundSupport("B", Attachment(node(n_el)), k, k)]
    return build_system("pinned", els, 4 * (n_el + 1), {}, [])


def frequencies(system, n):
    """Lowest n distinct natural frequencies (rad/s) of a non-spinning system whose two
    bending planes are alike (every eigenvalue of K, M comes twice)."""
    w2 = sl.eigh(system.K, system.M, eigvals_only=True, subset_by_index=[0, 2 * n - 1])
    pairs = np.sqrt(w2).reshape(n, 2)
    assert np.allclose(pairs[:, 0], pairs[:, 1], rtol=1e-6)
    return pairs.mean(axis=1)


def cantilever(length, section, n_el, **kw):
    """Node 0 clamped (all four DOFs held)."""
    els = uniform_shaft(length, section, n_el, **kw)
    return constrained(build_system("cantilever", els, 4 * (n_el + 1), {}, []), node(0))


def jeffcott_fe(length, section, n_el, m, jd, jp, **kw):
    """Disc at mid-span of an FE shaft (n_el even) and the DOFs that pin its ends;
    `massless_shafts(system, fixed=pins)` of it is the Jeffcott rotor."""
    mid = node(n_el // 2)
    els = uniform_shaft(length, section, n_el, **kw)
    els.append(RigidDisc("J", "LP", Attachment(mid), m, jd, jp))
    discs = {"J": DiscInfo("J", "LP", length / 2, mid, m, jd, jp)}
    system = build_system("jeffcott", els, 4 * (n_el + 1), discs, [("J", Attachment(mid))])
    return system, [*node(0)[:2], *node(n_el)[:2]]


def timoshenko_pinned_frequency(n, length, section, spin=0.0, whirl=+1) -> float:
    """Exact bending frequency (rad/s) of mode n of a uniform pinned-pinned Timoshenko
    shaft spinning at `spin` (whirl +1 forward, −1 backward).

    With w = W sin(kx), ψ = Ψ cos(kx), k = nπ/L in
      κGA(w'' − ψ') = ρA ẅ,   EIψ'' + κGA(w' − ψ) = ρI ψ̈ − (gyroscopic)
    and forward/backward circular whirl e^{±iωt}, the rotary inertia term
    ρI ω² becomes ρI ω² − whirl · ρI_p Ω ω (I_p = 2I), as Jd ω² − Jp Ω ω for a disc:
      (ρA ω² − κGA k²)(ρI ω² − whirl ρI_p Ω ω − EI k² − κGA) − (κGA k)² = 0.
    The lowest positive root is the bending branch.
    """
    s = section
    rho, E, G = s.material.density, s.material.E, s.material.G
    A, I = s.area, s.inertia  # noqa: E741  (area and second moment, as in the formulas)
    kga = s.shear_coefficient * G * A
    k = n * math.pi / length

    def f(w):
        return ((rho * A * w**2 - kga * k**2) * (rho * I * w**2 - whirl * 2 * rho * I * spin * w
                                                 - E * I * k**2 - kga) - (kga * k)**2)
    eb = k**2 * math.sqrt(E * I / (rho * A))          # an upper bound of the bending root
    grid = np.linspace(1e-6 * eb, 1.5 * eb, 3001)
    vals = [f(w) for w in grid]
    j = next(i for i in range(len(grid) - 1) if vals[i] * vals[i + 1] < 0)
    return brentq(f, grid[j], grid[j + 1], xtol=1e-14 * eb, rtol=1e-15)


def solid(d, material=STEEL) -> TubeSection:
    return TubeSection(d, 0.0, material)
