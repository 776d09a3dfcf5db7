"""Rolling-element inter-shaft bearing: kinematics and Hertzian contact force (no ROS).

The bearing B4 joins the LP rotor (one ring) and the HP rotor (the other ring). Its
rolling elements (n of diameter d on the pitch diameter D, contact angle α) roll
without slip on both rings, so the cage turns at the mean of the ring surface speeds
at the ball centres (Harris & Kotzalas, *Rolling Bearing Analysis*, 5th ed., ch. 8):

    ω_cage = ½ [ω_inner (1 − ρ) + ω_outer (1 + ρ)],     ρ = (d/D) cos α

Both rings may turn (an inter-shaft bearing: inner ring on one shaft, outer on the
other). A rolling element passes a point of the outer ring at n |ω_cage − ω_outer|, of
the inner ring at n |ω_inner − ω_cage|, and a load whose direction turns at ω_load
(0 for gravity) at n |ω_cage − ω_load|: the stiffness of the ball set seen by that
load varies at this *varying-compliance* (VC) frequency (Sunnersjö 1978; Fukata et
al. 1985).

Contact (Hertz, point contact of a ball: load ∝ δ^{3/2}; line contact of a roller:
10/9): with the relative displacement Δ = (Δy, Δz) of the inner ring's centre from the
outer ring's, and θ_j = φ_cage + 2π j/n the angle of element j, its deflection is

    δ_j = Δy cos θ_j + Δz sin θ_j − γ          (γ: radial clearance per element)

and the rings push the inner ring back with

    F = −C_b Σ_j max(δ_j, 0)^e (cos θ_j, sin θ_j)          (Harsha 2004; Fukata 1985)

where C_b (N/m^e) is the contact stiffness constant of one element on both races.

References: T. A. Harris, M. N. Kotzalas, Rolling Bearing Analysis (2006);
S. Fukata, E. H. Gad, T. Kondou, T. Ayabe, H. Tamura, "On the radial vibration of
ball bearings (computer simulation)", Bull. JSME 28 (1985) 899-904; C. S. Sunnersjö,
"Varying compliance vibrations of rolling bearings", J. Sound Vib. 58 (1978) 363-373;
S. P. Harsha, "Non-linear dynamic response of a balanced rotor supported on rolling
element bearings", Mech. Syst. Signal Process. 19 (2005) 551-578.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

BALL_EXPONENT = 1.5       # Hertz point contact
ROLLER_EXPONENT = 10.0 / 9.0   # line contact (Palmgren)


def pitch_ratio(ball_diameter: float, pitch_diameter: float, contact_angle: float = 0.0) -> float:
    """ρ = (d/D) cos α."""
    return ball_diameter / pitch_diameter * math.cos(contact_angle)


def cage_speed(omega_inner, omega_outer, ball_diameter: float, pitch_diameter: float,
               contact_angle: float = 0.0):
    """Cage speed (rad/s) when both rings turn, pure rolling on both races."""
    rho = pitch_ratio(ball_diameter, pitch_diameter, contact_angle)
    return 0.5 * (np.asarray(omega_inner) * (1 - rho) + np.asarray(omega_outer) * (1 + rho))


def cage_angle(psi_inner, psi_outer, ball_diameter: float, pitch_diameter: float,
               contact_angle: float = 0.0):
    """Cage angle from the two ring angles (the integral of `cage_speed`), rad."""
    return cage_speed(psi_inner, psi_outer, ball_diameter, pitch_diameter, contact_angle)


def bearing_frequencies(omega_inner: float, omega_outer: float, n: int, ball_diameter: float,
                        pitch_diameter: float, contact_angle: float = 0.0,
                        omega_load: float = 0.0) -> dict[str, float]:
    """Characteristic angular frequencies (rad/s) of a bearing whose two rings both turn.

    cage: cage speed (fixed frame); outer_pass / inner_pass: rolling elements passing a
    point of the outer / inner ring; varying_compliance: elements passing a load whose
    direction turns at omega_load (0: a fixed load such as gravity).
    """
    wc = float(cage_speed(omega_inner, omega_outer, ball_diameter, pitch_diameter,
                          contact_angle))
    return {"cage": wc,
            "outer_pass": n * abs(wc - omega_outer),
            "inner_pass": n * abs(omega_inner - wc),
            "varying_compliance": n * abs(wc - omega_load)}


@njit(cache=True)
def contact_force(dy, dz, phi_cage, n, clearance, c_contact, exponent):
    """(Fy, Fz) the outer ring puts on the inner ring, N, for a relative displacement
    (dy, dz) of the inner ring's centre from the outer ring's, m, and cage angle rad.

    The element angles are advanced by one rotation per element (two multiplications)
    instead of n cos/sin pairs: at n <= 64 the round-off stays below 1e-14 rad; a ball's
    δ^{3/2} is δ √δ (a square root is several times cheaper than a power).
    """
    ball = exponent == 1.5
    step_c = math.cos(2.0 * math.pi / n)
    step_s = math.sin(2.0 * math.pi / n)
    c = math.cos(phi_cage)
    s = math.sin(phi_cage)
    fy = 0.0
    fz = 0.0
    for _ in range(n):
        d = dy * c + dz * s - clearance
        if d > 0.0:
            f = c_contact * d * math.sqrt(d) if ball else c_contact * d ** exponent
            fy -= f * c
            fz -= f * s
        c, s = c * step_c - s * step_s, s * step_c + c * step_s
    return fy, fz


def contact_force_reference(dy: float, dz: float, phi_cage: float, n: int, clearance: float,
                            c_contact: float, exponent: float) -> tuple[float, float]:
    """The same law written directly (one cos/sin per element): the independent check."""
    theta = phi_cage + 2 * np.pi * np.arange(n) / n
    d = dy * np.cos(theta) + dz * np.sin(theta) - clearance
    f = c_contact * np.where(d > 0, np.maximum(d, 0.0) ** exponent, 0.0)
    return float(-np.sum(f * np.cos(theta))), float(-np.sum(f * np.sin(theta)))


def static_deflection(load: float, n: int, clearance: float, c_contact: float,
                      exponent: float = BALL_EXPONENT, phi_cage: float = 0.0) -> float:
    """Inner-ring displacement (m) along a radial load `load` (N) that the ball set
    carries, with one element at angle phi_cage from the load direction (the load acts
    along +y here; the set is symmetric about the load line for phi_cage = 0 or π/n)."""
    from scipy.optimize import brentq

    def residual(x):
        return -contact_force(x, 0.0, phi_cage, n, clearance, c_contact, exponent)[0] - load

    hi = clearance + 1e-6
    while residual(hi) < 0:
        hi = 2 * hi
    return brentq(residual, clearance, hi, xtol=1e-15, rtol=1e-13)


def radial_stiffness(load: float, n: int, clearance: float, c_contact: float,
                     exponent: float = BALL_EXPONENT, phi_cage: float = 0.0) -> float:
    """Tangent stiffness dF/dΔ (N/m) along the load at its static deflection (analytic:
    Σ e C δ_j^{e−1} cos² θ_j over the loaded elements)."""
    x = static_deflection(load, n, clearance, c_contact, exponent, phi_cage)
    theta = phi_cage + 2 * np.pi * np.arange(n) / n
    d = x * np.cos(theta) - clearance
    loaded = d > 0
    return float(np.sum(exponent * c_contact * d[loaded] ** (exponent - 1)
                        * np.cos(theta[loaded]) ** 2))
