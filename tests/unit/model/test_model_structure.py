"""Structure of the assembled 16-DOF matrices: symmetry, definiteness, Eq. 9 terms.

Eq. 9 of the paper went through OCR. We derive K from the energies (Eqs. 4-8)
and check here the legible terms of Eq. 9 that we reproduce, entry by entry:
  D1: k_b1y y1 − k_b1y a1 θz1, k_b1y a1² θz1 − k_b1y a1 y1, the coupling shear
      12EcIc/Lc³[(θz1 + θz2)Lc/2 + c1 θz1 + c2 θz2 + y1 − y2], the gyroscopic terms
      +Jp1 Ω1 θ̇z1 (θy1 row) and −Jp1 Ω1 θ̇y1 (θz1 row), and the z-plane mirror
      k_b1z z1 + k_b1z a1 θy1;
  D2: (k_b2y + k_b5y) y2 and (−k_b2y a2 − k_b4y a41 + k_b5y a5) θz2,
      (a2² k_b2y + a5² k_b5y + a41² k_b4y + k_b4θ) θz2 and −k_b4θ θz4,
      the B4 coupling (y2 − a41 θz2 − y4 − a34 θz4) k_b4y,
      the LPT shaft 3EsIsLl(3a2² − 3a2Ll + Ll²)/(a2³ b³) y2 (b = Ll − a2) and
      3EsIsLl/(a2 b) θz2 with the y2-θz2 term 3EsIsLl(2a2 − Ll)/(a2² b²);
  D3/D4: k_b3y y3 − a3 k_b3y θz3, a3² k_b3y θz3 − a3 k_b3y y3, the HP shaft beam
      6EgIg[(θz3 + θz4)Lh + 2y3 − 2y4]/Lh³ and 4EgIg[(θz3 + θz4/2)Lh + 3/2(y3 − y4)]/Lh²,
      2EgIg[(θz3 + 2θz4)Lh + 3y3 − 3y4]/Lh², and Jp3,4 Ω_HP gyroscopic terms.
Not reproduced: the OCR-damaged terms ("1/(2θ_y2 c2)", "I_yc", the doubled
"3IEsLl y2/(2a2²(...))" term), and the z-plane LPT-shaft coupling sign, which
Eq. 9 prints like the y-plane one although θy = −dz/dx makes it opposite.
"""

import numpy as np
import pytest

from rig_nodes.model import build_lumped, load_rotor_config

Y, Z, TY, TZ = 0, 1, 2, 3


@pytest.fixture(scope="module")
def cfg():
    return load_rotor_config()


@pytest.fixture(scope="module")
def system(cfg):
    return build_lumped(cfg)


def idx(disc, q):
    return 4 * (int(disc[1]) - 1) + q


def test_mass_and_stiffness_symmetric_positive_definite(system):
    for name in ("M", "K", "C"):
        mat = getattr(system, name)
        assert np.allclose(mat, mat.T, rtol=0, atol=1e-12 * np.abs(mat).max())
    assert np.linalg.eigvalsh(system.M).min() > 0
    assert np.linalg.eigvalsh(system.K).min() > 0
    assert np.linalg.eigvalsh(system.C).min() >= -1e-9 * np.abs(system.C).max()


def test_gyroscopic_skew_symmetric_per_rotor(system, cfg):
    for rotor, discs in (("LP", ("D1", "D2")), ("HP", ("D3", "D4"))):
        g = system.G[rotor]
        assert np.array_equal(g, -g.T)
        for d in discs:
            assert g[idx(d, TY), idx(d, TZ)] == cfg.discs[d].polar_inertia
        other = [d for d in ("D1", "D2", "D3", "D4") if d not in discs]
        assert not g[[idx(d, q) for d in other for q in range(4)]].any()


def test_eq9_legible_terms(system, cfg):
    K, d, s = system.K, cfg.discs, cfg.supports
    b4, c = cfg.inter_shaft_bearings["B4"], cfg.connectors["coupling"]
    a1 = d["D1"].x - s["B1"].x
    c1, c2 = c.x1 - d["D1"].x, d["D2"].x - c.x2
    Lc = c.x2 - c.x1
    a2, a5 = d["D2"].x - s["B2"].x, s["B5"].x - d["D2"].x
    a41, a34 = d["D2"].x - b4.x, b4.x - d["D4"].x
    a3, Lh = d["D3"].x - s["B3"].x, d["D4"].x - d["D3"].x
    Ll, b = s["B5"].x - s["B2"].x, s["B5"].x - d["D2"].x
    kc = 12 * c.EI / Lc**3
    k1, k2, k3, k5 = s["B1"].ky, s["B2"].ky, s["B3"].ky, s["B5"].ky
    EsIs, EgIg = cfg.flexible_shafts["lpt_shaft"].EI, cfg.connectors["hp_shaft"].EI
    expect = {
        # D1, y row
        ("D1", Y, "D1", Y): k1 + kc,
        ("D1", Y, "D1", TZ): -k1 * a1 + kc * (Lc / 2 + c1),
        ("D1", Y, "D2", Y): -kc,
        ("D1", Y, "D2", TZ): kc * (Lc / 2 + c2),
        # D1, z row: the mirror with θy = −slope
        ("D1", Z, "D1", Z): s["B1"].kz + kc,
        ("D1", Z, "D1", TY): s["B1"].kz * a1 - kc * (Lc / 2 + c1),
        # D2, y row: supports, B4 and the LPT shaft
        ("D2", Y, "D2", Y): k2 + k5 + b4.ky + kc
        + 3 * EsIs * Ll * (3 * a2**2 - 3 * a2 * Ll + Ll**2) / (a2**3 * b**3),
        ("D2", Y, "D4", Y): -b4.ky,
        ("D2", Y, "D4", TZ): -b4.ky * a34,
        # D2, θz row
        ("D2", TZ, "D4", TZ): -b4.k_theta + b4.ky * a41 * a34,
        # D3, y and θz rows: B3 and the HP shaft beam
        ("D3", Y, "D3", Y): k3 + 12 * EgIg / Lh**3,
        ("D3", Y, "D3", TZ): -a3 * k3 + 6 * EgIg / Lh**2,
        ("D3", Y, "D4", Y): -12 * EgIg / Lh**3,
        ("D3", Y, "D4", TZ): 6 * EgIg / Lh**2,
        ("D3", TZ, "D3", TZ): a3**2 * k3 + 4 * EgIg / Lh,
        ("D3", TZ, "D4", TZ): 2 * EgIg / Lh,
        ("D3", TZ, "D4", Y): -6 * EgIg / Lh**2,
        ("D4", TZ, "D4", TZ): 4 * EgIg / Lh + a34**2 * b4.ky + b4.k_theta,
        ("D4", Y, "D4", TZ): a34 * b4.ky - 6 * EgIg / Lh**2,
    }
    # The θz2 row of D2 without the coupling's moment terms:
    coupling_ttz2 = c.EI / Lc**3 * (12 * c2**2 + 12 * c2 * Lc + 4 * Lc**2)
    expect[("D2", TZ, "D2", TZ)] = (a2**2 * k2 + a5**2 * k5 + a41**2 * b4.ky + b4.k_theta
                                    + 3 * EsIs * Ll / (a2 * b) + coupling_ttz2)
    coupling_ytz2 = -c.EI / Lc**3 * (6 * Lc + 12 * c2)
    expect[("D2", Y, "D2", TZ)] = (-k2 * a2 - b4.ky * a41 + k5 * a5
                                   + 3 * EsIs * Ll * (2 * a2 - Ll) / (a2**2 * b**2)
                                   + coupling_ytz2)
    for (d1, q1, d2, q2), value in expect.items():
        got = K[idx(d1, q1), idx(d2, q2)]
        assert got == pytest.approx(value, rel=1e-12), (d1, q1, d2, q2)


def test_lpt_shaft_flexibility_has_the_structure_of_eq8(system):
    shaft = next(e for e in system.elements if e.name == "lpt_shaft")
    delta = shaft.flexibility()
    zero = [(0, 1), (0, 2), (1, 0), (1, 3), (2, 0), (2, 3), (3, 1), (3, 2)]
    assert all(delta[i, j] == 0 for i, j in zero)
    assert np.allclose(delta, delta.T)
    assert delta[0, 0] == delta[1, 1] and delta[2, 2] == delta[3, 3]
    assert delta[1, 2] == -delta[0, 3]          # θy = −dz/dx


def test_rigid_body_motion_of_a_free_rotor_stores_no_energy_in_the_beams(system, cfg):
    """Connector kinematics: moving D1 and D2 as one rigid LP body, or D3-D4 as one
    HP body, strains neither the coupling nor the HP shaft."""
    for name, (da, db) in (("coupling", ("D1", "D2")), ("hp_shaft", ("D3", "D4"))):
        beam = next(e for e in system.elements if e.name == name)
        q = np.zeros(16)
        y0, slope = 1e-4, 2e-4           # body line y(x) = y0 + slope x
        for dname in (da, db):
            x = cfg.discs[dname].x
            q[idx(dname, Y)] = y0 + slope * x
            q[idx(dname, TZ)] = slope
            q[idx(dname, Z)] = -(y0 + slope * x)
            q[idx(dname, TY)] = slope     # z(x) = −y0 − slope x -> θy = −dz/dx
        u = beam.transform(16) @ q
        k = beam.local_stiffness()
        # Zero up to round-off of the terms that cancel.
        assert abs(u @ k @ u) < 1e-12 * (np.abs(u) @ np.abs(k) @ np.abs(u))
