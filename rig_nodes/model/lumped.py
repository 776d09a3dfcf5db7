"""The rigid-flexible dual-rotor model of the paper, for any topology, built from elements.

Each disc of the description is a rigid body with (y, z, θy, θz), in the file's
order (the paper's rotor: D1 fan/LPC and D2 LPT on the LP rotor, D3 HPC and D4
HPT on the HP rotor: 16 DOF). Kinetic energy (Eqs. 1-3): each disc's mass,
diametral inertia and the gyroscopic term Jp Ω θ̇y θz of its rotor's speed.
Potential energy (Eqs. 4-8), one element per part of the description:
    supports              springs to ground at a plane of a disc's body (Eq. 5),
    inter_shaft_bearing   springs between an LP body and an HP body (Eq. 6),
    connectors            massless beams between points of two bodies (Eq. 7:
                          the paper's coupling C1-C2 and HP shaft D3-D4),
    flexible_shafts       a shaft pinned at two support planes carrying a disc (Eq. 8).
Distances of the paper (a1 = B1D1, c1 = C1D1, a41 = B4D2, a34, ...) follow from the
axial positions in the description, so lengths and offsets cannot disagree.
"""

from __future__ import annotations

from rig_nodes.model.config import RotorConfig, load_rotor_config
from rig_nodes.model.elements import (
    Attachment,
    BeamConnector,
    Element,
    FlexibleShaftStation,
    GroundSupport,
    InterShaftBearing,
    RigidDisc,
)
from rig_nodes.model.system import DiscInfo, RotorSystem, build_system

DOF_NAMES = ("y", "z", "theta_y", "theta_z")


def disc_dofs(index: int) -> tuple[int, int, int, int]:
    return (4 * index, 4 * index + 1, 4 * index + 2, 4 * index + 3)


def lumped_elements(cfg: RotorConfig) -> list:
    d = cfg.discs
    dofs = {name: disc_dofs(i) for i, name in enumerate(d)}

    def at(disc: str, x: float) -> Attachment:
        return Attachment(dofs[disc], x - d[disc].x)

    elements: list[Element] = [RigidDisc(name, p.rotor, at(name, p.x), p.mass,
                                         p.diametral_inertia, p.polar_inertia)
                               for name, p in d.items()]
    for s in cfg.supports.values():
        elements.append(GroundSupport(s.name, at(s.disc, s.x), s.ky, s.kz, s.cy, s.cz))
    for b in cfg.inter_shaft_bearings.values():
        elements.append(InterShaftBearing(b.name, at(b.lp_disc, b.x), at(b.hp_disc, b.x),
                                          b.ky, b.kz, b.k_theta, b.cy, b.cz))
    for c in cfg.connectors.values():
        elements.append(BeamConnector(c.name, at(c.disc1, c.x1), at(c.disc2, c.x2), c.EI,
                                      c.length))
    for f in cfg.flexible_shafts.values():
        x0, x1 = cfg.supports[f.start_support].x, cfg.supports[f.end_support].x
        elements.append(FlexibleShaftStation(f.name, at(f.disc, d[f.disc].x), f.EI,
                                             span=x1 - x0, a=d[f.disc].x - x0,
                                             start_support=f.start_support,
                                             end_support=f.end_support))
    return elements


def build_lumped(cfg: RotorConfig | None = None) -> RotorSystem:
    cfg = cfg if cfg is not None else load_rotor_config()
    n = 4 * len(cfg.discs)
    discs = {name: DiscInfo(name, p.rotor, p.x, disc_dofs(i), p.mass, p.diametral_inertia,
                            p.polar_inertia)
             for i, (name, p) in enumerate(cfg.discs.items())}
    probes = [(st.name, Attachment(discs[st.disc].dofs, st.offset), discs[st.disc].rotor)
              for st in cfg.probes]
    return build_system("lumped", lumped_elements(cfg), n, discs, probes, cfg.speed_ratio,
                        dof_labels=[f"{dn}.{q}" for dn in cfg.discs for q in DOF_NAMES],
                        stations=mode_shape_stations(cfg, discs, n), hp_law=cfg.hp_law)


def body_points(cfg: RotorConfig) -> list[tuple[str, float]]:
    """(body, x) of every disc centre and every point where a part attaches to a body."""
    pts = [(n, p.x) for n, p in cfg.discs.items()]
    pts += [(s.disc, s.x) for s in cfg.supports.values()]
    for b in cfg.inter_shaft_bearings.values():
        pts += [(b.lp_disc, b.x), (b.hp_disc, b.x)]
    for c in cfg.connectors.values():
        pts += [(c.disc1, c.x1), (c.disc2, c.x2)]
    for f in cfg.flexible_shafts.values():
        pts += [(f.disc, cfg.supports[f.start_support].x), (f.disc, cfg.supports[f.end_support].x)]
    return list(dict.fromkeys(pts))


def mode_shape_stations(cfg: RotorConfig, discs: dict, n: int) -> dict[str, list]:
    """Points along each rotor for drawing mode shapes: discs and the points of
    their rigid bodies where connectors attach, so a body's pitch shows."""
    out: dict[str, list] = {"LP": [], "HP": []}
    for body, x in body_points(cfg):
        row = Attachment(discs[body].dofs, x - discs[body].x).transform(n)[0]
        out[discs[body].rotor].append((x, row))
    return {rotor: sorted(pts, key=lambda p: p[0]) for rotor, pts in out.items()}
