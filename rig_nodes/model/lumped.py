"""The paper's 16-DOF rigid-flexible dual-rotor model, built from elements.

Four rigid discs (D1 fan/LPC and D2 LPT on the LP rotor, D3 HPC and D4 HPT on
the HP rotor), each with (y, z, θy, θz). Potential energy (Eqs. 4-8):
    B1, B2, B3, B5  ground supports acting on the disc bodies at their planes,
    B4              inter-shaft bearing between the D2 body and the D4 body,
    coupling        beam C1 (D1 body) -> C2 (D2 body), length x_C2 − x_C1,
    HP shaft        beam D3 -> D4 centres,
    LPT shaft       pinned-pinned between the B2 and B5 planes, carrying D2.
Distances of the paper (a1 = B1D1, c1 = C1D1, a41 = B4D2, a34, ...) follow from the
axial positions in the config, so lengths and offsets cannot disagree.
"""

from __future__ import annotations

from rig_nodes.model.config import DISC_NAMES, RotorConfig, load_rotor_config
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
    first = 4 * index
    return (first, first + 1, first + 2, first + 3)


def lumped_elements(cfg: RotorConfig) -> list:
    d = cfg.discs
    dofs = {name: disc_dofs(i) for i, name in enumerate(DISC_NAMES)}

    def at(disc: str, x: float) -> Attachment:
        return Attachment(dofs[disc], x - d[disc].x)

    elements: list[Element] = [RigidDisc(name, p.rotor, at(name, p.x), p.mass, p.diametral_inertia,
                          p.polar_inertia) for name, p in d.items()]
    for s in cfg.supports.values():
        elements.append(GroundSupport(s.name, at(s.disc, s.x), s.ky, s.kz, s.cy, s.cz))
    b4 = cfg.inter_shaft
    elements.append(InterShaftBearing(b4.name, at(b4.lp_disc, b4.x), at(b4.hp_disc, b4.x),
                                      b4.ky, b4.kz, b4.k_theta, b4.cy, b4.cz))
    c = cfg.coupling
    elements.append(BeamConnector("coupling", at("D1", c.x_c1), at("D2", c.x_c2), c.EI,
                                  c.x_c2 - c.x_c1))
    elements.append(BeamConnector("hp_shaft", at("D3", d["D3"].x), at("D4", d["D4"].x),
                                  cfg.hp_shaft_EI, d["D4"].x - d["D3"].x))
    b2, b5 = cfg.supports["B2"].x, cfg.supports["B5"].x
    elements.append(FlexibleShaftStation("lpt_shaft", at("D2", d["D2"].x), cfg.lpt_shaft_EI,
                                         span=b5 - b2, a=d["D2"].x - b2,
                                         start_support="B2", end_support="B5"))
    return elements


def build_lumped(cfg: RotorConfig | None = None) -> RotorSystem:
    cfg = cfg if cfg is not None else load_rotor_config()
    n = 4 * len(DISC_NAMES)
    discs = {name: DiscInfo(name, p.rotor, p.x, disc_dofs(i), p.mass, p.diametral_inertia,
                            p.polar_inertia)
             for i, (name, p) in enumerate(cfg.discs.items())}
    probes = [(st.name, Attachment(discs[st.disc].dofs, st.offset), discs[st.disc].rotor)
              for st in cfg.probes]
    return build_system("lumped", lumped_elements(cfg), n, discs, probes, cfg.speed_ratio,
                        dof_labels=[f"{dn}.{q}" for dn in DISC_NAMES for q in DOF_NAMES],
                        stations=mode_shape_stations(cfg, discs, n))


def mode_shape_stations(cfg: RotorConfig, discs: dict, n: int) -> dict[str, list]:
    """Points along each rotor for drawing mode shapes: discs and the points of
    their rigid bodies where connectors attach, so a body's pitch shows."""
    c, s, b4 = cfg.coupling, cfg.supports, cfg.inter_shaft
    points = {"LP": [("D1", s["B1"].x), ("D1", cfg.discs["D1"].x), ("D1", c.x_c1),
                     ("D2", c.x_c2), ("D2", s["B2"].x), ("D2", b4.x),
                     ("D2", cfg.discs["D2"].x), ("D2", s["B5"].x)],
              "HP": [("D3", s["B3"].x), ("D3", cfg.discs["D3"].x),
                     ("D4", cfg.discs["D4"].x), ("D4", b4.x)]}
    return {rotor: sorted(((x, Attachment(discs[d].dofs, x - discs[d].x).transform(n)[0])
                           for d, x in pts), key=lambda p: p[0])
            for rotor, pts in points.items()}
