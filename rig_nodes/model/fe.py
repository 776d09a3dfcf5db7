"""Beam finite-element model of the dual rotor (paper Section 4.2), `MODEL_BUILDERS["fe"]`.

Each rotor is a line of FE nodes (4 DOF each, (y, z, θy, θz)) joined by
Timoshenko shaft elements (`fe_beam.ShaftElement`) whose tube sections come
from the `fe:` section of config/rotor.yaml. Nodes sit at every disc, support,
coupling, inter-shaft-bearing, probe and section plane; the remaining nodes of
the configured count (LP 30, HP 12 by default, as in the paper) split the
longest intervals. Discs, supports, B4 and probes are the lumped model's, so
probe and bearing channels carry the same names.

How the lumped model maps onto beams (the numbers are in config/rotor.yaml):

- rigid in the lumped model (fan shaft B1-C1, LPT rotor C2-B5, HP hubs) ->
  stiff, nearly massless tubes ("rigid_link"); their mass and inertia are the
  discs'.
- massless Euler-Bernoulli beams (coupling C1-C2, HP shaft D3-D4) -> steel
  tubes, outer diameters fitted (`fe_fit.fit_sections`) so that the FE
  stiffness statically condensed to the disc DOFs matches the lumped K.
- mass: with ``shaft_mass: from_discs`` each section's mass is taken out of the
  discs named in its ``mass_from``, so every rotor keeps the lumped total mass
  (the lumped discs carry the whole rotor, Eq. 1); ``added`` puts it on top.
- the flexible LPT shaft, pinned at the B2 and B5 planes with its chord on
  the bearing line, acting on D2 *in parallel* with B2 and B5 (Eqs. 8-9).
  Its strain energy is that of two cantilevers from the disc to the pins,
  R2² a³/(6EI) + R5² b³/(6EI) (the bending moment left of D2 depends only on
  the B2 reaction, right of it only on the B5 one), i.e. exactly two springs
  3EI/a³ at B2 and 3EI/b³ at B5 on the rigid D2 body. With
  ``lpt_shaft: equivalent_bearings`` the FE bearings B2 and B5 carry
  k + 3EI/a³ and the LPT rotor is rigid: the lumped model's statics at the
  disc DOFs, reproduced exactly. ``series_shaft`` keeps the config's B2/B5 and
  expects a flexible LPT section, i.e. the physical reading (shaft and
  bearings in series), which cannot reach the lumped stiffness: the
  validation report computes by how much.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rig_nodes import validation as v
from rig_nodes.errors import ConfigError
from rig_nodes.model.config import RotorConfig
from rig_nodes.model.elements import (
    Attachment,
    Element,
    GroundSupport,
    InterShaftBearing,
    RigidDisc,
)
from rig_nodes.model.fe_beam import ShaftElement
from rig_nodes.model.fe_config import ROTOR_SECTIONS, FEConfig
from rig_nodes.model.reduction import with_basis
from rig_nodes.model.registry import MODEL_BUILDERS
from rig_nodes.model.system import ROTORS, DiscInfo, RotorSystem, build_system, dofs4

DOF_NAMES = ("y", "z", "theta_y", "theta_z")
# Planes closer than this (m) are one node.
PLANE_TOL = 1e-9


def fe_config_of(cfg: RotorConfig) -> FEConfig:
    fe = cfg.extra.get("fe")
    if fe is None:
        raise ConfigError(f"{cfg.source}: fe: missing section; the FE model needs the shaft "
                          f"geometry (see the fe: section of config/rotor.yaml)")
    return fe


def rotor_planes(cfg: RotorConfig, rotor: str) -> list[tuple[str, float]]:
    """(name, x) of every plane where the FE needs a node on one rotor: its discs, the
    supports acting on its bodies, every inter-shaft bearing, its connectors' ends
    and its probes."""
    d = cfg.discs
    planes = [(n, p.x) for n, p in d.items() if p.rotor == rotor]
    planes += [(s.name, s.x) for s in cfg.supports.values() if d[s.disc].rotor == rotor]
    planes += [(b.name, b.x) for b in cfg.inter_shaft_bearings.values()]
    for c in cfg.connectors.values():
        if d[c.disc1].rotor == rotor:
            planes += [(f"{c.name} end1", c.x1), (f"{c.name} end2", c.x2)]
    planes += [(f"probe {p.name}", d[p.disc].x + p.offset) for p in cfg.probes
               if d[p.disc].rotor == rotor]
    return planes


def unique_planes(planes: list[float]) -> list[float]:
    xs = sorted(planes)
    return [xs[0]] + [x for a, x in zip(xs[:-1], xs[1:]) if x - a > PLANE_TOL]


def mesh_nodes(planes: list[float], n_nodes: int) -> np.ndarray:
    """Node positions: every plane, plus interior nodes splitting the intervals so
    that the longest element is as short as possible (ties: the front one)."""
    unique = unique_planes(planes)
    if n_nodes < len(unique):
        raise ValueError(f"{n_nodes} nodes cannot hold the {len(unique)} required planes")
    lengths = np.diff(unique)
    parts = np.ones(len(lengths), dtype=int)
    for _ in range(n_nodes - len(unique)):
        parts[int(np.argmax(lengths / parts))] += 1
    nodes = [unique[0]]
    for a, b, k in zip(unique[:-1], unique[1:], parts):
        nodes += list(a + (b - a) * np.arange(1, k + 1) / k)
    nodes[-1] = unique[-1]
    return np.array(nodes)


def equivalent_bearings(cfg: RotorConfig) -> dict[str, float]:
    """Added stiffness (N/m) of each pinned flexible shaft (Eq. 8), seen as springs at
    its pins, summed per support.

    Exact for Eq. 8: a load (P, M) on the disc leaves pin reactions R_s, R_e and the
    bending moment is R_s·s on the start side, R_e·s on the end side, so the strain
    energy is R_s² a³/(6EI) + R_e² b³/(6EI): two springs 3EI/a³, 3EI/b³ at the
    pins, on the rigid body of the disc, in parallel with the supports there.
    """
    out: dict[str, float] = {}
    for f in cfg.flexible_shafts.values():
        x = cfg.discs[f.disc].x
        a = x - cfg.supports[f.start_support].x
        b = cfg.supports[f.end_support].x - x
        out[f.start_support] = out.get(f.start_support, 0.0) + 3 * f.EI / a**3
        out[f.end_support] = out.get(f.end_support, 0.0) + 3 * f.EI / b**3
    return out


def build_fe(cfg: RotorConfig, fe: FEConfig | None = None, name: str = "fe") -> RotorSystem:
    """The FE model of `cfg` (its `fe:` section unless `fe` is given)."""
    fe = fe if fe is not None else fe_config_of(cfg)
    nodes, dof = {}, 0
    for rotor in ROTORS:
        x = _rotor_mesh(cfg, fe, rotor)
        nodes[rotor] = (x, [dofs4(range(dof + 4 * i, dof + 4 * i + 4)) for i in range(len(x))])
        dof += 4 * len(x)
    n_dof = dof

    def node_at(rotor: str, x: float) -> Attachment:
        """The node at plane x, or (outside the rotor) a rigid offset from its end node."""
        xs, ids = nodes[rotor]
        i = int(np.argmin(np.abs(xs - x)))
        return Attachment(ids[i], 0.0 if abs(xs[i] - x) <= PLANE_TOL else x - xs[i])

    elements: list[Element] = []
    for rotor in ROTORS:
        xs, ids = nodes[rotor]
        for i in range(len(xs) - 1):
            section = _section_at(fe, rotor, 0.5 * (xs[i] + xs[i + 1]))
            elements.append(ShaftElement(f"{rotor}.{section.name}.{i}", rotor, ids[i], ids[i + 1],
                                         xs[i + 1] - xs[i], section.tube, shear=fe.shear,
                                         rotary_inertia=fe.rotary_inertia))
    shafts = [e for e in elements if isinstance(e, ShaftElement)]   # all of them, so far
    masses = disc_masses(cfg, fe, shafts) if fe.shaft_mass == "from_discs" else {
        n: p.mass for n, p in cfg.discs.items()}
    discs = {}
    for dname, p in cfg.discs.items():
        at = node_at(p.rotor, p.x)
        elements.append(RigidDisc(dname, p.rotor, at, masses[dname], p.diametral_inertia,
                                  p.polar_inertia))
        discs[dname] = DiscInfo(dname, p.rotor, p.x, at.dofs, masses[dname],
                                p.diametral_inertia, p.polar_inertia)
    extra = equivalent_bearings(cfg) if fe.lpt_shaft == "equivalent_bearings" else {}
    for s in cfg.supports.values():
        k = extra.get(s.name, 0.0)
        elements.append(GroundSupport(s.name, node_at(cfg.discs[s.disc].rotor, s.x), s.ky + k,
                                      s.kz + k, s.cy, s.cz))
    for b in cfg.inter_shaft_bearings.values():
        elements.append(InterShaftBearing(b.name, node_at("LP", b.x), node_at("HP", b.x),
                                          b.ky, b.kz, b.k_theta, b.cy, b.cz))
    probes = [(p.name, node_at(cfg.discs[p.disc].rotor, cfg.discs[p.disc].x + p.offset),
               cfg.discs[p.disc].rotor) for p in cfg.probes]
    stations = {}
    for rotor in ROTORS:
        xs, ids = nodes[rotor]
        stations[rotor] = [(float(x), _unit_row(n_dof, i[0])) for x, i in zip(xs, ids)]
    labels = [f"{rotor}{i:02d}.{q}" for rotor in ROTORS
              for i in range(len(nodes[rotor][0])) for q in DOF_NAMES]
    system = build_system(name, elements, n_dof, discs, probes, cfg.speed_ratio,
                          dof_labels=labels, stations=stations, hp_law=cfg.hp_law)
    return with_basis(system, fe.reduction_modes)


def disc_masses(cfg: RotorConfig, fe: FEConfig, shafts: list[ShaftElement]
                ) -> dict[str, float]:
    """Disc masses with the shafts' mass taken out of them (``shaft_mass: from_discs``).

    The lumped model puts each rotor's whole mass into its discs (Eq. 1 has disc
    terms only): the rigid bodies' and half of each massless beam at either end,
    as a lumped-mass model does. The FE spreads that mass along the shafts, so
    each section's mass leaves the discs named in its ``mass_from``, equally:
    every rotor keeps the lumped total mass.
    """
    out = {n: p.mass for n, p in cfg.discs.items()}
    owner = {s.name: s.mass_from for secs in fe.sections.values() for s in secs}
    for el in shafts:
        discs = owner[el.name.split(".")[1]]
        for d in discs:
            out[d] -= el.mass / len(discs)
    for n, m in out.items():
        if m <= 0:
            raise ConfigError(f"fe.shaft_mass = 'from_discs': the shaft sections whose mass_from "
                              f"names {n} weigh more than its {cfg.discs[n].mass:g} kg; use "
                              f"lighter sections or shaft_mass: added")
    return out


def _rotor_mesh(cfg: RotorConfig, fe: FEConfig, rotor: str) -> np.ndarray:
    secs = fe.sections[rotor]
    key = f"fe.{ROTOR_SECTIONS[rotor]}"
    x0, x1 = secs[0].x_start, secs[-1].x_end
    planes = rotor_planes(cfg, rotor)
    for pname, x in planes:
        if pname.startswith("probe"):
            continue                     # a probe outside the shaft sees its end node
        if not x0 - PLANE_TOL <= x <= x1 + PLANE_TOL:
            raise v.fail(key, f"{x0:g}..{x1:g} m",
                         f"the sections must cover every plane of the {rotor} rotor; "
                         f"{pname} is at {x:g} m")
    xs = [x for _, x in planes if x0 <= x <= x1] + [s.x_start for s in secs] + [x1]
    required = len(unique_planes(xs))
    n = fe.nodes(rotor)
    if n < required:
        raise v.fail(f"fe.mesh.{rotor.lower()}_nodes.value", n,
                     f"must be at least {required}: one node per disc, support, coupling, "
                     f"bearing, probe and section plane of the {rotor} rotor")
    return mesh_nodes(xs, n)


def _section_at(fe: FEConfig, rotor: str, x: float):
    for s in fe.sections[rotor]:
        if s.x_start - PLANE_TOL <= x <= s.x_end + PLANE_TOL:
            return s
    raise AssertionError(f"no {rotor} section at x = {x}")   # mesh lies inside the sections


def _unit_row(n_dof: int, i: int) -> np.ndarray:
    row = np.zeros(n_dof)
    row[i] = 1.0
    return row


def refined(fe: FEConfig, factor: int = 2) -> FEConfig:
    """The same model with `factor` times as many elements per rotor."""
    return replace(fe, lp_nodes=factor * (fe.lp_nodes - 1) + 1,
                   hp_nodes=factor * (fe.hp_nodes - 1) + 1)


MODEL_BUILDERS["fe"] = build_fe
