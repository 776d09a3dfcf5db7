"""Breathing transverse crack in a shaft element: local flexibility and breathing (no ROS).

Local flexibility (Dimarogonas & Papadopoulos): an open straight-fronted crack of depth
a in a solid circular shaft of radius R adds a rotational compliance at its section,
from the strain energy of the crack, U = (1 − ν²)/E ∫_A K_I² dA (plane strain, mode I:
bending only opens the crack). Each strip of the crack at a distance x from the
crack's symmetry line is an edge-cracked strip of height h = 2√(R² − x²) with its
crack depth α running to ā(x) = √(R² − x²) − (R − a):

  moment M_η about the axis parallel to the crack front (stress gradient across the
  depth, the crack faces tension at its edge):   K_I = σ_η √(πα) F_b(α/h),
                                                  σ_η = 4 M √(R² − x²) / (π R⁴)
  moment M_ξ about the axis normal to the front (stress gradient along the front):
                                                  K_I = σ_ξ √(πα) F_t(α/h),
                                                  σ_ξ = 4 M x / (π R⁴)

with Tada's edge-crack factors for a strip in bending F_b and in tension F_t
(H. Tada, P. C. Paris, G. R. Irwin, The Stress Analysis of Cracks Handbook, 1973):

  F_b(s) = √(tan λ / λ) [0.923 + 0.199 (1 − sin λ)⁴] / cos λ,      λ = π s / 2
  F_t(s) = √(tan λ / λ) [0.752 + 2.02 s + 0.37 (1 − sin λ)³] / cos λ

and c = ∂²U/∂M² = 2 (1 − ν²)/E ∫_A (K_I/M)² dA for each moment (no coupling term: the
crack is symmetric about its ξ axis). Source: C. A. Papadopoulos, A. D. Dimarogonas,
"Coupled longitudinal and bending vibrations of a rotating shaft with an open crack",
J. Sound Vib. 117 (1987) 81-93; A. D. Dimarogonas, "Vibration of cracked structures: a
state of the art review", Eng. Fract. Mech. 55 (1996) 831-857. The linear fracture
mechanics model holds up to a ≈ D/2 (Papadopoulos 2004).

Breathing (weight dominance: the static deflection is much larger than the vibration,
so whether the crack is open depends only on where it points). With ψ the angle
between the crack's direction and the direction of the fibre the static load puts in
tension at the crack section, the open fraction f(ψ) multiplies the loss of stiffness
in the crack's rotating frame, K(ψ) = K_closed − f(ψ) (K_closed − K_open):

  Mayes & Davies (cosine):   f = (1 + cos ψ) / 2
  Gasch (hinge, switching):  f = 1 if cos ψ > 0 else 0, here with the switch spread over
                             |cos ψ| < ε = 0.05 (±2.9° of shaft angle, a linear ramp
                             f = ½ + cos ψ / 2ε): an instant switch is a force jump
                             that no fixed-step scheme integrates to better than O(Δt)
                             (ROSS smooths it too, by an 18-term Fourier series).

I. W. Mayes, W. G. R. Davies, "Analysis of the response of a multi-rotor-bearing system
containing a transverse crack in a rotor", J. Vib. Acoust. Stress Reliab. Des. 106
(1984) 139-145; R. Gasch, "A survey of the dynamic behaviour of a simple rotating shaft
with a transverse crack", J. Sound Vib. 160 (1993) 313-332.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rig_nodes.model.elements import PLANE_Y, PLANE_Z, euler_bernoulli_stiffness

STEEL_E = 2.06e11     # Pa: the shafts of config/rotor.yaml are steel
STEEL_NU = 0.3
MAX_DEPTH_RATIO = 0.5  # a/D: beyond, the open-crack LEFM integrals are not valid
MAYES, GASCH = 0, 1
SWITCH_WIDTH = 0.05    # ε of the Gasch switch, in cos ψ (see the module docstring)
BREATHING_MODELS = {"mayes": MAYES, "gasch": GASCH}


def tada_bending(s):
    lam = np.pi * np.asarray(s) / 2
    return np.sqrt(np.tan(lam) / lam) * (0.923 + 0.199 * (1 - np.sin(lam)) ** 4) / np.cos(lam)


def tada_tension(s):
    s = np.asarray(s)
    lam = np.pi * s / 2
    return (np.sqrt(np.tan(lam) / lam) * (0.752 + 2.02 * s + 0.37 * (1 - np.sin(lam)) ** 3)
            / np.cos(lam))


def dimensionless_compliance(depth_ratio: float, points: int = 64) -> tuple[float, float]:
    """(c̄_η, c̄_ξ) = c E R³/(1 − ν²) of an open crack of depth a = depth_ratio × D.

    c̄_η: about the axis parallel to the crack front (the large one, the crack opens);
    c̄_ξ: about the axis normal to it. Gauss-Legendre in x over the crack width and in
    α over each strip's depth (smooth integrands: 64 × 64 points give 1e-10).
    """
    if not 0.0 <= depth_ratio <= MAX_DEPTH_RATIO:
        raise ValueError(f"depth_ratio {depth_ratio!r}: must be in 0..{MAX_DEPTH_RATIO}")
    if depth_ratio == 0.0:
        return 0.0, 0.0
    a = 2.0 * depth_ratio                      # depth / R
    half_width = math.sqrt(1.0 - (1.0 - a) ** 2)
    nodes, weights = np.polynomial.legendre.leggauss(points)
    u = half_width * nodes                     # x / R
    wu = half_width * weights
    chord = np.sqrt(1.0 - u * u)               # √(R² − x²) / R
    top = chord - (1.0 - a)                    # strip crack depth / R
    v = 0.5 * top[:, None] * (nodes[None, :] + 1.0)
    wv = 0.5 * top[:, None] * weights[None, :]
    s = v / (2.0 * chord[:, None])
    # (K/M)² dA = 16/(π R³) × {(1 − u²), u²} × v F² dv du  ->  c E R³/(1−ν²) = 32/π ∫∫
    eta = np.sum(wu * np.sum(wv * v * tada_bending(s) ** 2, axis=1) * chord ** 2)
    xi = np.sum(wu * np.sum(wv * v * tada_tension(s) ** 2, axis=1) * u ** 2)
    return 32.0 / math.pi * float(eta), 32.0 / math.pi * float(xi)


def crack_compliance(depth_ratio: float, radius: float, E: float = STEEL_E,
                     nu: float = STEEL_NU) -> tuple[float, float]:
    """(c_η, c_ξ) rad/(N·m) of the open crack."""
    ce, cx = dimensionless_compliance(depth_ratio)
    scale = (1.0 - nu * nu) / (E * radius ** 3)
    return ce * scale, cx * scale


def solid_radius(EI: float, E: float = STEEL_E) -> float:
    """Radius of the solid circular steel section of bending stiffness EI."""
    return (4.0 * EI / (math.pi * E)) ** 0.25


def hinged_beam_stiffness(EI: float, length: float, position: float, compliance: float):
    """Planar (w1, φ1, w2, φ2) stiffness of a massless Euler-Bernoulli beam with a
    rotational spring of `compliance` rad/(N·m) at `position` (m from end 1).

    Flexibility of the beam clamped at end 1 and loaded (F, M) at end 2: the beam's
    own plus the hinge's, which turns by c (M + F (L − a)) and carries end 2 with it.
    The 4×4 stiffness follows by equilibrium (end-1 loads from end-2 loads).
    """
    L, r = length, length - position
    flex = np.array([[L ** 3 / (3 * EI) + compliance * r * r, L ** 2 / (2 * EI) + compliance * r],
                     [L ** 2 / (2 * EI) + compliance * r, L / EI + compliance]])
    k22 = np.linalg.inv(flex)
    # (F1, M1) = E (F2, M2): F1 = −F2, M1 = −M2 − F2 L (moment balance about end 1)
    eq = np.array([[-1.0, 0.0], [-L, -1.0]])
    k = np.empty((4, 4))
    k[2:, 2:] = k22
    k[:2, 2:] = eq @ k22
    k[2:, :2] = k22 @ eq.T
    k[:2, :2] = eq @ k22 @ eq.T
    return k


def crack_stiffness_loss(EI: float, length: float, position: float, c_eta: float,
                         c_xi: float) -> tuple[np.ndarray, np.ndarray]:
    """Planar K_closed − K_open in the crack's two planes: (bending towards the crack,
    which loads it with M_η: c_η), (bending along its front: c_ξ). Both positive
    semi-definite; rigid-body motions give zero."""
    k0 = euler_bernoulli_stiffness(EI, length)
    return (k0 - hinged_beam_stiffness(EI, length, position, c_eta),
            k0 - hinged_beam_stiffness(EI, length, position, c_xi))


def breathing(psi, model: int):
    """Open fraction of the crack at angle psi (rad) from the static tension side."""
    c = np.cos(psi)
    if model == MAYES:
        return 0.5 * (1.0 + c)
    return np.clip(0.5 + c / (2.0 * SWITCH_WIDTH), 0.0, 1.0)


def cracked_element_stiffness(EI: float, length: float, position: float, c_eta: float,
                              c_xi: float, theta: float, open_fraction: float) -> np.ndarray:
    """8×8 stiffness of the cracked beam in the element's local (y, z, θy, θz) × 2 ends,
    with the crack pointing at angle theta (rad, from +y towards +z) in the fixed frame.

    The reference construction (used by tests and the independent integration): planar
    matrices in the crack's frame mapped with the rotated plane selectors.
    """
    k0 = euler_bernoulli_stiffness(EI, length)
    k_eta = k0 - open_fraction * (k0 - hinged_beam_stiffness(EI, length, position, c_eta))
    k_xi = k0 - open_fraction * (k0 - hinged_beam_stiffness(EI, length, position, c_xi))
    c, s = math.cos(theta), math.sin(theta)
    out = np.zeros((8, 8))
    for k, plane in ((k_eta, c * PLANE_Y + s * PLANE_Z), (k_xi, -s * PLANE_Y + c * PLANE_Z)):
        sel = np.zeros((4, 8))
        sel[0:2, 0:4] = plane
        sel[2:4, 4:8] = plane
        out += sel.T @ k @ sel
    return out


def section_moment_row(EI: float, length: float, position: float) -> np.ndarray:
    """m (4,): the bending moment EI w'' at `position` of the healthy beam per unit
    (w1, φ1, w2, φ2), by the cubic Hermite shape functions."""
    xi, L = position / length, length
    return EI * np.array([(-6 + 12 * xi) / L ** 2, (-4 + 6 * xi) / L, (6 - 12 * xi) / L ** 2,
                          (-2 + 6 * xi) / L])


def hinge_loss_factor(EI: float, length: float, position: float, compliance: float) -> float:
    """κ with K_0 − K_hinge(c) = κ m mᵀ (m = `section_moment_row`), N⁻¹m⁻¹.

    A hinge in series changes the flexibility by one dyad (the end loads act on it only
    through the moment at its section), so the stiffness it takes away is rank one
    (Sherman-Morrison): a crack acts through the bending moment at its section alone.
    """
    # Sherman-Morrison on the end-2 flexibility: κ = c / (1 + c g), g = rᵀ K22 r the
    # stiffness the healthy beam offers the hinge's rotation, r = (L − a, 1):
    # g = EI (4 L² − 12 a (L − a)) / L³ (between EI/L at mid-span and 4 EI/L at an end)
    L, a = length, position
    g = EI * (4 * L * L - 12 * a * (L - a)) / L ** 3
    return compliance / (1.0 + compliance * g)


@njit(cache=True)
def crack_force(m_y, m_z, theta, f_open, kappa_eta, kappa_xi):
    """The open crack's action in the coordinates of the bending moment at its section,
    (M_y, M_z) = absolute moments in the y- and z-bending planes, N·m: returns the
    conjugate generalised forces, i.e. the hinge rotations (rad) the open crack adds,
    R(θ)ᵀ diag(f κ_η, f κ_ξ) R(θ) (M_y, M_z). θ: the crack's direction, rad."""
    c = math.cos(theta)
    s = math.sin(theta)
    m_eta = c * m_y + s * m_z
    m_xi = -s * m_y + c * m_z
    r_eta = f_open * kappa_eta * m_eta
    r_xi = f_open * kappa_xi * m_xi
    return c * r_eta - s * r_xi, s * r_eta + c * r_xi


def moment_rows(EI: float, length: float, position: float) -> np.ndarray:
    """(2, 8): (M_y, M_z) at the crack section from the element's local DOFs (both ends'
    y, z, θy, θz); the y-plane's (w, φ) is (y, θz), the z-plane's (z, −θy)."""
    m = section_moment_row(EI, length, position)
    rows = np.zeros((2, 8))
    rows[0, [0, 3, 4, 7]] = m
    rows[1, [1, 2, 5, 6]] = m * np.array([1.0, -1.0, 1.0, -1.0])
    return rows


def tension_direction(curvature_y: float, curvature_z: float) -> float:
    """Angle (rad, from +y towards +z) of the fibre in tension for a section whose
    centre line bends with curvatures (y'', z''): a beam curving towards +y
    (y'' > 0) stretches its −y side."""
    return math.atan2(-curvature_z, -curvature_y)
