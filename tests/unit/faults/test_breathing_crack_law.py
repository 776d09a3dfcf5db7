"""Breathing crack: local flexibility, hinged beam, breathing and the rotating stiffness."""

import math

import numpy as np
import pytest

from rig_nodes.model.breathing_crack import (
    GASCH,
    MAYES,
    breathing,
    crack_force,
    crack_stiffness_loss,
    cracked_element_stiffness,
    dimensionless_compliance,
    hinge_loss_factor,
    hinged_beam_stiffness,
    moment_rows,
    section_moment_row,
    tension_direction,
)
from rig_nodes.model.elements import euler_bernoulli_stiffness

EI, L = 1.5e4, 0.2          # the rig's coupling


def test_compliance_matches_the_published_values():
    """c̄ = c E R³/(1 − ν²) against the values of Papadopoulos & Dimarogonas's integrals as
    tabulated against a/R (distributed with ROSS, ross/faults/data/PAPADOPOULOS.csv:
    c55 is the moment about the axis parallel to the crack front, c44 the other)."""
    published = {0.05: (0.0277722, 0.000425851), 0.10: (0.144614, 0.00474954),
                 0.15: (0.372215, 0.019617), 0.25: (1.22153, 0.12323),
                 0.40: (3.97355, 0.827564)}
    for depth, (c55, c44) in published.items():
        c_eta, c_xi = dimensionless_compliance(depth)
        assert c_eta == pytest.approx(c55, rel=2e-5)
        # The integral written in the source gives twice the table's c44 at every depth
        # (same shape to 1e-5): the table normalises it with 2 E R³ / (1 − ν²).
        assert c_xi == pytest.approx(2 * c44, rel=2e-5)
    # no crack, no compliance; deeper is more compliant; the front-parallel axis dominates
    assert dimensionless_compliance(0.0) == (0.0, 0.0)
    depths = np.linspace(0.02, 0.5, 25)
    ce, cx = np.array([dimensionless_compliance(d) for d in depths]).T
    assert np.all(np.diff(ce) > 0) and np.all(np.diff(cx) > 0) and np.all(cx < ce)
    with pytest.raises(ValueError, match="depth_ratio"):
        dimensionless_compliance(0.6)


def test_hinged_beam_closed_forms():
    k0 = euler_bernoulli_stiffness(EI, L)
    assert hinged_beam_stiffness(EI, L, 0.07, 0.0) == pytest.approx(k0, rel=1e-12)
    c, a = 2e-6, 0.05
    k = hinged_beam_stiffness(EI, L, a, c)
    assert k == pytest.approx(k.T, rel=1e-12)
    # rigid-body translation and rotation carry no force
    for rb in ([1, 0, 1, 0], [0, 1, L, 1]):
        assert np.abs(k @ rb).max() < 1e-9 * np.abs(k).max()
    # cantilever clamped at end 1, tip force: δ = L³/3EI + c (L − a)²
    tip = np.linalg.inv(k[2:, 2:])
    assert tip[0, 0] == pytest.approx(L ** 3 / (3 * EI) + c * (L - a) ** 2, rel=1e-12)
    # tip moment: φ = L/EI + c
    assert tip[1, 1] == pytest.approx(L / EI + c, rel=1e-12)
    # mirror symmetry: a hinge at a seen from end 2 is a hinge at L − a seen from end 1
    flip = np.diag([1.0, -1.0, 1.0, -1.0])[[2, 3, 0, 1]]
    assert flip @ hinged_beam_stiffness(EI, L, L - a, c) @ flip.T == pytest.approx(k, rel=1e-12)


def test_breathing_functions():
    psi = np.linspace(-3 * np.pi, 3 * np.pi, 1201) + 1e-3   # off the switching points
    for model in (MAYES, GASCH):
        f = breathing(psi, model)
        assert breathing(0.0, model) == 1.0 and breathing(np.pi, model) == pytest.approx(0.0)
        assert breathing(-psi, model) == pytest.approx(f)           # even in ψ
        assert breathing(psi + 2 * np.pi, model) == pytest.approx(f, abs=1e-12)
        assert np.all((f >= 0) & (f <= 1))
    # Fourier content over a turn: Mayes only 0x and 1x; Gasch 1/2 + (2/π) Σ odd harmonics
    n = 4096
    th = 2 * np.pi * np.arange(n) / n
    m = np.fft.rfft(breathing(th, MAYES)) / n
    assert abs(m[0]) == pytest.approx(0.5) and 2 * abs(m[1]) == pytest.approx(0.5)
    assert np.abs(m[2:]).max() < 1e-12
    # (the switch spread over |cos ψ| < 0.05 changes the low harmonics by < 0.1 %)
    g = np.fft.rfft(breathing(th + 1e-9, GASCH)) / n
    assert 2 * abs(g[1]) == pytest.approx(2 / np.pi, rel=1e-3)
    assert 2 * abs(g[3]) == pytest.approx(2 / (3 * np.pi), rel=1e-2)
    assert abs(g[2]) < 1e-3
    # outside the spread it is the switch
    far = psi[np.abs(np.cos(psi)) > 0.05]
    assert np.array_equal(breathing(far, GASCH), (np.cos(far) > 0).astype(float))


def test_rotating_stiffness_symmetry_and_fast_force():
    c_eta, c_xi, a = 1.0e-6, 2.0e-7, 0.08
    k_closed = cracked_element_stiffness(EI, L, a, c_eta, c_xi, 0.3, 0.0)
    from rig_nodes.model.elements import planar_to_local
    assert k_closed == pytest.approx(planar_to_local(euler_bernoulli_stiffness(EI, L), 2),
                                     rel=1e-12, abs=1e-9)
    rng = np.random.default_rng(5)
    dk_eta, dk_xi = crack_stiffness_loss(EI, L, a, c_eta, c_xi)
    for m in (dk_eta, dk_xi):
        assert np.linalg.eigvalsh(0.5 * (m + m.T)).min() > -1e-9 * np.abs(m).max()
    # a hinge takes away a rank-one stiffness: κ m mᵀ, m the moment at its section
    m = section_moment_row(EI, L, a)
    k_eta, k_xi = hinge_loss_factor(EI, L, a, c_eta), hinge_loss_factor(EI, L, a, c_xi)
    assert dk_eta == pytest.approx(k_eta * np.outer(m, m), rel=1e-9, abs=1e-9)
    assert dk_xi == pytest.approx(k_xi * np.outer(m, m), rel=1e-9, abs=1e-9)
    rows = moment_rows(EI, L, a)
    for _ in range(50):
        th, f = rng.uniform(-7, 7), rng.uniform(0, 1)
        k = cracked_element_stiffness(EI, L, a, c_eta, c_xi, th, f)
        # a crack pointing the other way has the same stiffness (f fixed): period π in θ,
        # the parametric 2x of an open crack
        assert cracked_element_stiffness(EI, L, a, c_eta, c_xi, th + np.pi, f) == \
            pytest.approx(k, rel=1e-10, abs=1e-6)
        # the kernel's two-coordinate form (moments in, hinge rotations out) is the
        # full element's stiffness loss
        u = rng.normal(0, 1e-5, 8)
        r = crack_force(*(rows @ u), th, f, k_eta, k_xi)
        assert rows.T @ np.array(r) == pytest.approx((k_closed - k) @ u, rel=1e-9, abs=1e-12)
    # crack along +y: bending in y loses c_η's stiffness, bending in z c_ξ's
    k = cracked_element_stiffness(EI, L, a, c_eta, c_xi, 0.0, 1.0)
    u_y = np.array([0, 0, 0, 0, 1e-5, 0, 0, 0.0])      # end 2 moves along y
    u_z = np.array([0, 0, 0, 0, 0, 1e-5, 0, 0.0])
    assert (k_closed - k)[4, 4] == pytest.approx(dk_eta[2, 2], rel=1e-12)
    assert (k_closed - k)[5, 5] == pytest.approx(dk_xi[2, 2], rel=1e-12)
    assert u_y @ k @ u_y < u_z @ k @ u_z < u_z @ k_closed @ u_z


def test_tension_side_of_a_sagging_beam():
    # pinned-pinned beam sagging along −z: its curvature z'' > 0, the −z fibre stretches
    x = 0.3 * L
    def w(s):
        return -1e-4 * math.sin(math.pi * s / L)

    def dw(s):
        return -1e-4 * math.pi / L * math.cos(math.pi * s / L)
    # local (y, z, θy, θz) at the ends: z-plane slope is −θy
    u = np.array([0, w(0), -dw(0), 0, 0, w(L), -dw(L), 0])
    my, mz = moment_rows(EI, L, x) @ u          # EI × curvature at x
    assert my == 0.0 and mz > 0
    assert tension_direction(my, mz) == pytest.approx(-math.pi / 2)
    # cubic Hermite interpolation is exact for a cubic
    def p(s):
        return 1e-3 * (s ** 3 - 0.5 * s ** 2)

    def dp(s):
        return 1e-3 * (3 * s ** 2 - s)
    u = np.array([p(0), 0, 0, dp(0), p(L), 0, 0, dp(L)])
    assert (moment_rows(EI, L, x) @ u)[0] == pytest.approx(EI * 1e-3 * (6 * x - 1), rel=1e-10)
