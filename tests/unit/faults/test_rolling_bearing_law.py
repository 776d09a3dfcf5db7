"""Inter-shaft rolling-element bearing: kinematics and Hertz contact against closed forms."""

import math

import numpy as np
import pytest

from rig_nodes.model.rolling_bearing import (
    BALL_EXPONENT,
    bearing_frequencies,
    cage_angle,
    cage_speed,
    contact_force,
    contact_force_reference,
    radial_stiffness,
    static_deflection,
)

D_BALL, D_PITCH = 7.94e-3, 54e-3          # a 6008-size deep-groove ball bearing
RHO = D_BALL / D_PITCH


def test_cage_speed_reduces_to_the_textbook_cases():
    w = 300.0
    # outer ring fixed: fundamental train frequency ω_i (1 − ρ)/2
    assert cage_speed(w, 0.0, D_BALL, D_PITCH) == pytest.approx(0.5 * w * (1 - RHO), rel=1e-15)
    # inner ring fixed, outer turning: ω_o (1 + ρ)/2
    assert cage_speed(0.0, w, D_BALL, D_PITCH) == pytest.approx(0.5 * w * (1 + RHO), rel=1e-15)
    # both rings at the same speed: the bearing turns as one body
    assert cage_speed(w, w, D_BALL, D_PITCH) == pytest.approx(w, rel=1e-15)
    # contact angle: ρ = d/D cos α
    a = math.radians(15)
    assert cage_speed(w, 0.0, D_BALL, D_PITCH, a) == pytest.approx(
        0.5 * w * (1 - RHO * math.cos(a)), rel=1e-15)
    # the angle is the same linear law on the ring angles
    assert cage_angle(2.0, 3.0, D_BALL, D_PITCH) == pytest.approx(
        0.5 * (2.0 * (1 - RHO) + 3.0 * (1 + RHO)))


def test_pass_frequencies_with_both_rings_turning():
    n, wi, wo = 12, 300.0, 450.0          # inner ring on LP, outer on HP at 1.5 x LP
    f = bearing_frequencies(wi, wo, n, D_BALL, D_PITCH)
    wc = 0.5 * (wi * (1 - RHO) + wo * (1 + RHO))
    assert f["cage"] == pytest.approx(wc, rel=1e-15)
    assert f["outer_pass"] == pytest.approx(n * (wo - wi) * (1 - RHO) / 2, rel=1e-12)
    assert f["inner_pass"] == pytest.approx(n * (wo - wi) * (1 + RHO) / 2, rel=1e-12)
    assert f["varying_compliance"] == pytest.approx(n * wc, rel=1e-15)
    # outer ring fixed: the classic BPFO = n/2 (1 − ρ) ω, BPFI = n/2 (1 + ρ) ω
    g = bearing_frequencies(wi, 0.0, n, D_BALL, D_PITCH)
    assert g["outer_pass"] == pytest.approx(n / 2 * (1 - RHO) * wi, rel=1e-12)
    assert g["inner_pass"] == pytest.approx(n / 2 * (1 + RHO) * wi, rel=1e-12)
    # ring passes depend only on the rings' relative speed: a common rotation of the
    # rings and the load changes none of the relative frequencies
    h = bearing_frequencies(wi + 77.0, wo + 77.0, n, D_BALL, D_PITCH, omega_load=77.0)
    for key in ("outer_pass", "inner_pass", "varying_compliance"):
        assert h[key] == pytest.approx(f[key], rel=1e-12)


def test_fast_law_equals_the_direct_sum():
    rng = np.random.default_rng(3)
    for _ in range(200):
        dy, dz = rng.normal(0, 20e-6, 2)
        phi = rng.uniform(-10, 10)
        n = int(rng.integers(3, 40))
        args = (phi, n, 3e-6, 1.3e8, BALL_EXPONENT)
        fast = contact_force(dy, dz, *args)
        ref = contact_force_reference(dy, dz, *args)
        assert fast == pytest.approx(ref, rel=1e-11, abs=1e-12)


def test_single_loaded_element_and_clearance():
    c_b, gap = 2.0e8, 5e-6
    # inside the clearance no element touches
    for ang in np.linspace(0, 2 * np.pi, 17):
        assert contact_force(0.99 * gap * math.cos(ang), 0.99 * gap * math.sin(ang), 0.3, 8,
                             gap, c_b, BALL_EXPONENT) == (0.0, 0.0)
    # four elements, displacement along element 0: only it is loaded -> F = C (Δ − γ)^1.5
    delta = 12e-6
    fy, fz = contact_force(delta, 0.0, 0.0, 4, gap, c_b, BALL_EXPONENT)
    assert fy == pytest.approx(-c_b * (delta - gap) ** 1.5, rel=1e-14)
    assert abs(fz) < 1e-12 * abs(fy)
    # roller exponent 10/9 on the same element
    fy, _ = contact_force(delta, 0.0, 0.0, 4, gap, c_b, 10 / 9)
    assert fy == pytest.approx(-c_b * (delta - gap) ** (10 / 9), rel=1e-14)


def test_isotropy_and_ball_pass_periodicity():
    n, gap, c_b = 11, 2e-6, 1.5e8
    dy, dz, phi = 17e-6, -6e-6, 0.4
    f0 = np.array(contact_force(dy, dz, phi, n, gap, c_b, BALL_EXPONENT))
    # rotating the displacement and the cage together rotates the force (any angle)
    a = 0.731
    r = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    d = r @ [dy, dz]
    f1 = np.array(contact_force(d[0], d[1], phi + a, n, gap, c_b, BALL_EXPONENT))
    assert f1 == pytest.approx(r @ f0, rel=1e-12)
    # the cage advancing one element spacing gives the same force: the varying
    # compliance repeats n times per cage turn relative to the load
    f2 = np.array(contact_force(dy, dz, phi + 2 * np.pi / n, n, gap, c_b, BALL_EXPONENT))
    assert f2 == pytest.approx(f0, rel=1e-12)
    # ... and between those instants it does vary
    f3 = np.array(contact_force(dy, dz, phi + np.pi / n, n, gap, c_b, BALL_EXPONENT))
    assert np.linalg.norm(f3 - f0) > 1e-3 * np.linalg.norm(f0)


def test_varying_compliance_line_of_a_fixed_displacement():
    """Force at a fixed eccentricity while the cage turns: lines at k n ω_cage only."""
    n, wc, fs, t_end = 9, 2 * np.pi * 7.0, 4096.0, 1.0
    t = np.arange(int(fs * t_end)) / fs
    fy = np.array([contact_force(20e-6, 0.0, wc * ti, n, 3e-6, 1e8, BALL_EXPONENT)[0]
                   for ti in t])
    spec = np.abs(np.fft.rfft(fy - fy.mean())) / len(t)
    freqs = np.fft.rfftfreq(len(t), 1 / fs)
    top = freqs[np.argsort(spec)[-3:]]
    assert sorted(np.round(top / (n * 7.0), 9)) == [1.0, 2.0, 3.0]


def test_static_deflection_and_stiffness_closed_forms():
    n, c_b, load = 12, 1.4e8, 53.0
    # zero clearance, one element on the load line: W = C δ0^1.5 Σ cos^2.5 θ_j (loaded)
    x = static_deflection(load, n, 0.0, c_b, BALL_EXPONENT, 0.0)
    th = 2 * np.pi * np.arange(n) / n
    cos = np.cos(th)
    s = np.sum(cos[cos > 0] ** 2.5)
    assert x == pytest.approx((load / (c_b * s)) ** (2 / 3), rel=1e-10)
    # homogeneous of degree 1.5: tangent stiffness = 1.5 W / δ0
    assert radial_stiffness(load, n, 0.0, c_b) == pytest.approx(1.5 * load / x, rel=1e-9)
    # with clearance: the analytic tangent equals a central difference of the law
    gap = 4e-6
    x = static_deflection(load, n, gap, c_b)
    h = 1e-9
    num = -(contact_force(x + h, 0, 0.0, n, gap, c_b, 1.5)[0]
            - contact_force(x - h, 0, 0.0, n, gap, c_b, 1.5)[0]) / (2 * h)
    assert radial_stiffness(load, n, gap, c_b) == pytest.approx(num, rel=1e-6)
    # clearance softens the bearing at the same load
    assert radial_stiffness(load, n, gap, c_b) < radial_stiffness(load, n, 0.0, c_b)
