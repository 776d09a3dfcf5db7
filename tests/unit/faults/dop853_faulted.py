"""Independent integration of the faulted rotor for the tests: scipy DOP853 on the
physical equations (all DOFs, no modal basis), at constant shaft speeds,

    M q̈ + (C + Ω_LP G_LP + Ω_HP G_HP) q̇ + K q = Re(F̂_LP w_LP + F̂_HP w_HP) + f(q, Ψ),

w = Ω² e^{iΨ}, Ψ = Ω t. The fault forces f are written here again from the
physics (direct sums and the reference stiffness construction of the crack), not
from the fault modules' packed numbers or numba kernels.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

from rig_nodes.model.breathing_crack import (
    crack_compliance,
    cracked_element_stiffness,
    solid_radius,
)
from rig_nodes.model.elements import BeamConnector, InterShaftBearing
from rig_nodes.model.unbalance import force_pattern


def disc_weight(system, g: float) -> np.ndarray:
    """Weight on the disc z DOFs (the lumped model's whole mass is in its discs)."""
    f = np.zeros(system.n_dof)
    for d in system.discs.values():
        f[d.dofs[1]] = -d.mass * g
    return f


@njit(cache=True)
def _ball_set(dy, dz, cage, n, gap, c_b, e):
    """Direct sum over the elements, one cos/sin each (the fault kernel advances them by
    rotation instead): force on the inner ring."""
    fy = 0.0
    fz = 0.0
    for j in range(n):
        th = cage + 2.0 * math.pi * j / n
        d = dy * math.cos(th) + dz * math.sin(th) - gap
        if d > 0.0:
            f = c_b * d ** e
            fy -= f * math.cos(th)
            fz -= f * math.sin(th)
    return fy, fz


@njit(cache=True)
def _rhs(t, x, a_k, a_c, f_lp, f_hp, w_lp, w_hp, kind, fp, rows, q_s, mats):
    """ẋ of the faulted rotor; kind 0 none, 1 bearing (fp: sign, ρ, n, γ, C_b, e, k_y,
    k_z; rows: B4's LP − HP rows; mats[0]: M⁻¹ rowsᵀ padded), 2 crack (fp: rotor, β,
    φ_t, breathing; mats: M⁻¹ A, M⁻¹ B, M⁻¹ C)."""
    n = a_k.shape[0]
    q = x[:n]
    qd = x[n:]
    psi_lp = w_lp * t
    psi_hp = w_hp * t
    out = np.empty(2 * n)
    out[:n] = qd
    acc = -(a_k @ q) - (a_c @ qd)
    acc += w_lp * w_lp * (f_lp.real * math.cos(psi_lp) - f_lp.imag * math.sin(psi_lp))
    acc += w_hp * w_hp * (f_hp.real * math.cos(psi_hp) - f_hp.imag * math.sin(psi_hp))
    if kind == 1:
        qa = q + q_s
        dy = rows[0] @ qa
        dz = rows[1] @ qa
        sgn = fp[0]
        if sgn > 0:
            psi_in, psi_out = psi_lp, psi_hp
        else:
            psi_in, psi_out = psi_hp, psi_lp
        cage = 0.5 * ((1 - fp[1]) * psi_in + (1 + fp[1]) * psi_out)
        fy, fz = _ball_set(sgn * dy, sgn * dz, cage, int(fp[2]), fp[3], fp[4], fp[5])
        # force on LP: the ball set's on the inner ring (LP) or its reaction (HP inner),
        # plus the healthy linear spring's force taken back
        gy = sgn * fy + fp[6] * dy
        gz = sgn * fz + fp[7] * dz
        acc += mats[0][:, 0] * gy + mats[0][:, 1] * gz
    elif kind == 2:
        theta = (psi_lp if fp[0] == 0 else psi_hp) + fp[1]
        c = math.cos(theta - fp[2])
        if fp[3] == 0:
            f_open = 0.5 * (1.0 + c)
        else:                       # Gasch's switch, spread over |cos ψ| < 0.05
            f_open = min(1.0, max(0.0, 0.5 + c / 0.1))
        qa = q + q_s
        acc += f_open * (mats[0] @ qa + math.cos(2 * theta) * (mats[1] @ qa)
                         + math.sin(2 * theta) * (mats[2] @ qa))
    out[n:] = acc
    return out


@njit(cache=True)
def _ball_set(dy, dz, cage, n, gap, c_b, e):
    """Direct sum over the elements, one cos/sin each (the fault kernel advances them by
    rotation instead): force on the inner ring."""
    fy = 0.0
    fz = 0.0
    for j in range(n):
        th = cage + 2.0 * math.pi * j / n
        d = dy * math.cos(th) + dz * math.sin(th) - gap
        if d > 0.0:
            f = c_b * d ** e
            fy -= f * math.cos(th)
            fz -= f * math.sin(th)
    return fy, fz


def bearing_fault(system, p: dict):
    """The rolling-element B4 replacing the linear spring (params as checked)."""
    el = next(e for e in system.elements if isinstance(e, InterShaftBearing))
    rows = el.transform(system.n_dof)[:2]
    q_s = np.linalg.solve(system.K, disc_weight(system, p["gravity_m_s2"]))
    rho = p["element_diameter_mm"] / p["pitch_diameter_mm"] * math.cos(
        math.radians(p["contact_angle_deg"]))
    exponent = {"ball": 1.5, "roller": 10 / 9}[p["contact"]]
    fp = np.array([1.0 if p["inner_ring"] == "LP" else -1.0, rho, p["elements"],
                   p["clearance_um"] * 1e-6, p["contact_stiffness"], exponent, el.ky, el.kz])
    m_rows = np.linalg.solve(system.M, rows.T)
    return 1, fp, rows, q_s, np.stack([np.pad(m_rows, ((0, 0), (0, system.n_dof - 2)))])


def crack_fault(system, p: dict):
    """The breathing crack: the stiffness it takes from its beam, from the rotated
    cracked-element stiffness (rig_nodes.model.breathing_crack.cracked_element_stiffness)."""
    el = next(e for e in system.elements
              if isinstance(e, BeamConnector) and e.name == p["shaft"])
    t = el.transform(system.n_dof)
    q_s = np.linalg.solve(system.K, disc_weight(system, p["gravity_m_s2"]))
    radius = p["diameter_mm"] * 0.5e-3 if p["diameter_mm"] else solid_radius(el.EI)
    c_eta, c_xi = crack_compliance(p["depth_ratio"], radius)
    a = p["position"] * el.length
    k0 = cracked_element_stiffness(el.EI, el.length, a, c_eta, c_xi, 0.0, 0.0)
    # tension side of the section under the sag: curvature of the healthy beam there
    u = t @ np.linalg.solve(system.K, disc_weight(system, 9.80665))
    xi, L = a / el.length, el.length
    d2 = np.array([(-6 + 12 * xi) / L**2, (-4 + 6 * xi) / L, (6 - 12 * xi) / L**2,
                   (-2 + 6 * xi) / L])
    curv_y = d2 @ u[[0, 3, 4, 7]]
    curv_z = d2 @ (u[[1, 2, 5, 6]] * [1, -1, 1, -1])
    phi_t = math.atan2(-curv_z, -curv_y)
    # For a fixed open fraction the rotated stiffness loss is quadratic in (cos θ, sin θ):
    # ΔK(θ) = A + B cos 2θ + C sin 2θ; three evaluations of the reference construction
    # give A, B, C (the law test checks the construction at random angles).
    loss = [k0 - cracked_element_stiffness(el.EI, el.length, a, c_eta, c_xi, th, 1.0)
            for th in (0.0, math.pi / 4, math.pi / 2)]
    parts = (0.5 * (loss[0] + loss[2]), 0.5 * (loss[0] - loss[2]),
             loss[1] - 0.5 * (loss[0] + loss[2]))
    mats = np.stack([np.linalg.solve(system.M, t.T @ m @ t) for m in parts])
    fp = np.array([0.0 if p["shaft"] == "coupling" else 1.0, math.radians(p["angle_deg"]),
                   phi_t, 0.0 if p["breathing"] == "mayes" else 1.0])
    return 2, fp, np.zeros((2, system.n_dof)), q_s, mats


def integrate(system, unbalances, omega_lp: float, omega_hp: float, fault, t_end: float,
              times: np.ndarray, rtol: float = 1e-10, atol: float = 1e-14) -> np.ndarray:
    """q(t) at `times` (n_t, n_dof) from rest; fault: bearing_fault(...)/crack_fault(...)
    or None."""
    n = system.n_dof
    m_inv = np.linalg.inv(system.M)
    c = system.C + omega_lp * system.G["LP"] + omega_hp * system.G["HP"]
    a_k, a_c = m_inv @ system.K, m_inv @ c
    f_lp = m_inv @ force_pattern(system, unbalances, "LP")
    f_hp = m_inv @ force_pattern(system, unbalances, "HP")
    if fault is None:
        fault = (0, np.zeros(8), np.zeros((2, n)), np.zeros(n), np.zeros((1, n, n)))
    kind, fp, rows, q_s, mats = fault
    args = (a_k, a_c, f_lp, f_hp, float(omega_lp), float(omega_hp), kind, fp, rows, q_s,
            np.ascontiguousarray(mats))
    sol = solve_ivp(lambda t, x: _rhs(t, x, *args), (0.0, t_end), np.zeros(2 * n),
                    method="DOP853", t_eval=times, rtol=rtol, atol=atol)
    assert sol.success, sol.message
    return sol.y[:n].T


def line_amplitude(signal: np.ndarray, times: np.ndarray, freq_hz: float) -> complex:
    """Complex 0-pk amplitude of the line at freq_hz (Hann window, its coherent gain)."""
    w = np.hanning(len(times))
    ph = np.exp(-2j * np.pi * freq_hz * times)
    return 2 * np.sum(w * signal * ph) / np.sum(w)
