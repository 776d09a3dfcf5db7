"""The Timoshenko shaft element: matrices by an independent route, symmetry, rigid-body
motion, and the thin-disc limit against `RigidDisc` (the gyroscopic sign)."""

import math

import numpy as np
import pytest

from rig_nodes.model.elements import Attachment, GroundSupport, RigidDisc, rigid_offset
from rig_nodes.model.fe_beam import (
    Material,
    ShaftElement,
    TubeSection,
    planar_rotary_mass,
    planar_stiffness,
    planar_translational_mass,
    shape_functions,
    shear_parameter,
)
from rig_nodes.model.modal import modal_analysis
from rig_nodes.model.system import DiscInfo, build_system

from fe_rotors import STEEL, node, solid
from simple_rotors import gyroscopic_pitch, nearest


def quadrature_matrices(EI, kga, rho_a, rho_i, L, phi, n=8):
    """K, M_t, M_r integrated from the shape functions (Gauss-Legendre, derivatives by
    central differences): K = ∫ EI φ'ᵀφ' + κGA (w' − φ)ᵀ(w' − φ), M = ∫ ρA NwᵀNw, ∫ ρI NφᵀNφ."""
    xs, ws = np.polynomial.legendre.leggauss(n)
    k, mt, mr = np.zeros((4, 4)), np.zeros((4, 4)), np.zeros((4, 4))
    h = 1e-6
    for x, wt in zip((xs + 1) / 2, ws * L / 2):
        nw, nf = shape_functions(x, L, phi)
        dnw = (shape_functions(x + h, L, phi)[0] - shape_functions(x - h, L, phi)[0]) / (2 * h * L)
        dnf = (shape_functions(x + h, L, phi)[1] - shape_functions(x - h, L, phi)[1]) / (2 * h * L)
        gamma = dnw - nf
        k += wt * (EI * np.outer(dnf, dnf) + kga * np.outer(gamma, gamma))
        mt += wt * rho_a * np.outer(nw, nw)
        mr += wt * rho_i * np.outer(nf, nf)
    return k, mt, mr


@pytest.mark.parametrize("d_o,d_i,L", [(0.03, 0.0, 0.05), (0.12, 0.108, 0.03), (0.08, 0.06, 0.2)])
def test_closed_form_matrices_equal_the_integrated_shape_functions(d_o, d_i, L):
    s = TubeSection(d_o, d_i, STEEL)
    phi = shear_parameter(s, L)
    kga = s.shear_coefficient * STEEL.G * s.area
    assert phi == pytest.approx(12 * s.EI / (kga * L**2))
    k, mt, mr = quadrature_matrices(s.EI, kga, STEEL.density * s.area, STEEL.density * s.inertia,
                                    L, phi)
    for closed, integrated in ((planar_stiffness(s.EI, L, phi), k),
                               (planar_translational_mass(STEEL.density * s.area, L, phi), mt),
                               (planar_rotary_mass(STEEL.density * s.inertia, L, phi), mr)):
        assert np.abs(closed - integrated).max() < 1e-8 * np.abs(closed).max()


def test_cowper_shear_coefficients():
    nu = STEEL.E / (2 * STEEL.G) - 1
    assert solid(0.05).shear_coefficient == pytest.approx(6 * (1 + nu) / (7 + 6 * nu))
    # Thin-walled limit of Cowper's formula: 2(1 + ν)/(4 + 3ν).
    thin = TubeSection(0.1, 0.0999, STEEL).shear_coefficient
    assert thin == pytest.approx(2 * (1 + nu) / (4 + 3 * nu), rel=1e-3)


def test_element_matrices_symmetric_skew_and_free_of_rigid_body_strain():
    el = ShaftElement("e", "LP", node(0), node(1), 0.07, TubeSection(0.06, 0.04, STEEL))
    k, m = el.local_stiffness(), el.local_mass()
    rotor, g = el.local_gyroscopic()
    assert rotor == "LP"
    assert np.array_equal(k, k.T) and np.allclose(m, m.T, rtol=0, atol=1e-15)
    assert np.array_equal(g, -g.T)
    assert np.linalg.eigvalsh(m).min() > 0
    # Rigid motions of the two nodes (translations and small rotations) store no energy.
    for q0 in np.eye(4):
        t = np.vstack([rigid_offset(-0.035), rigid_offset(0.035)])
        u = t @ q0
        assert np.abs(k @ u).max() < 1e-9 * np.abs(k).max()
    # Planes decouple in K and M; G couples them (its rotation field also depends on
    # the nodal translations, through the Timoshenko interpolation) and nothing else.
    y_plane, z_plane = [0, 3, 4, 7], [1, 2, 5, 6]
    for mat in (k, m):
        assert not mat[np.ix_(y_plane, z_plane)].any()
    assert not g[np.ix_(y_plane, y_plane)].any() and not g[np.ix_(z_plane, z_plane)].any()


def test_rigid_body_projection_is_a_thin_disc_with_the_disc_gyroscopic_sign():
    """A short fat element moved as one rigid body about its centre has the mass, the
    diametral inertia and the gyroscopic matrix of a RigidDisc with m = ρAL,
    Jd = ρIL + mL²/12, Jp = 2ρIL (exact: the interpolation is exact for rigid motion)."""
    L, s = 0.004, solid(0.3)
    el = ShaftElement("disc", "HP", node(0), node(1), L, s)
    t = np.vstack([rigid_offset(-L / 2), rigid_offset(L / 2)])
    m_disc = STEEL.density * s.area * L
    jd = STEEL.density * s.inertia * L + m_disc * L**2 / 12
    jp = 2 * STEEL.density * s.inertia * L
    disc = RigidDisc("D", "HP", Attachment(node(0)), m_disc, jd, jp)
    tol = 1e-14 * m_disc
    assert np.allclose(t.T @ el.local_mass() @ t, disc.local_mass(), rtol=1e-12, atol=tol)
    rotor, g = el.local_gyroscopic()
    assert (rotor, disc.local_gyroscopic()[0]) == ("HP", "HP")
    assert np.allclose(t.T @ g @ t, disc.local_gyroscopic()[1], rtol=1e-12, atol=tol)
    assert (t.T @ g @ t)[2, 3] > 0                   # G[θy, θz] = +Jp, as for a disc


def test_spinning_rigid_element_on_springs_has_the_disc_pitch_split():
    """One stiff element on two springs: Jd ω² ∓ Jp Ω ω − kθ = 0, forward the stiffened one."""
    L, d, k = 0.2, 0.25, 4e6
    stiff = Material("stiff", 2.06e16, 2.06e16 / 2.6, 7850.0)
    s = TubeSection(d, 0.0, stiff)
    el = ShaftElement("rotor", "LP", node(0), node(1), L, s)
    m = stiff.density * s.area * L
    jd = stiff.density * s.inertia * L + m * L**2 / 12
    jp = 2 * stiff.density * s.inertia * L
    els = [el, GroundSupport("S1", Attachment(node(0)), k, k),
           GroundSupport("S2", Attachment(node(1)), k, k)]
    system = build_system("rigid", els, 8, {"R": DiscInfo("R", "LP", 0.0, node(0), m, jd, jp)},
                          [])
    kt = 2 * k * (L / 2) ** 2
    for omega in (200.0, 1500.0):
        modes = modal_analysis(system, omega_lp=omega, omega_hp=0.0).modes
        wf, wb = gyroscopic_pitch(jd, jp, kt, omega)
        fwd = [md.frequency_hz * 2 * math.pi for md in modes if md.whirl == "forward"]
        bwd = [md.frequency_hz * 2 * math.pi for md in modes if md.whirl == "backward"]
        assert nearest(fwd, wf) == pytest.approx(wf, rel=1e-6)
        assert nearest(bwd, wb) == pytest.approx(wb, rel=1e-6)
        assert wf > math.sqrt(kt / jd) > wb
