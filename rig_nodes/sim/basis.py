"""Modal basis of the first-order rotor equations at one operating point.

    ẋ = A(Ω) x + B f,   x = (q, q̇),   B = [0; M⁻¹],   f = Re(F̂_LP w_LP + F̂_HP w_HP)
    w = (Ω² − iΩ̇) e^{iΨ}   (the unbalance force with its angular-acceleration term)

A = V Λ V⁻¹. Modes below a cutoff are *kept*: they are integrated exactly
(`ModalBasis.recursion`). The others are so stiff that for the rotor
harmonics they respond quasi-statically; their exact steady-state response to
the current harmonic forcing is added as a residual (`ModalBasis.residual`),
so the simulation stays exact at constant speed while the time stepping only
carries the slow modes. Complex-conjugate pairs are carried once (the output
weight 2 accounts for the partner).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rig_nodes.model.system import ROTORS, RotorSystem
from rig_nodes.model.unbalance import force_pattern


def output_matrix(system: RotorSystem) -> np.ndarray:
    """(n_probe + n_bearing, 2 n_dof): probes (m) then bearing forces (N) from x."""
    n = system.n_dof
    probes = np.hstack([system.probe_matrix, np.zeros((len(system.probe_matrix), n))])
    forces = np.hstack([system.bearing_stiffness_map, system.bearing_damping_map])
    return np.vstack([probes, forces])


class Operators:
    """What every re-diagonalisation needs, computed once per system and unbalance set."""

    def __init__(self, system: RotorSystem, unbalances):
        n = self.n = system.n_dof
        minv = np.linalg.inv(system.M)
        self.a0 = np.zeros((2 * n, 2 * n))
        self.a0[:n, n:] = np.eye(n)
        self.a0[n:, :n] = -minv @ system.K
        self.a0[n:, n:] = -minv @ system.C
        self.minv_g = [minv @ system.G[r] for r in ROTORS]       # ∂A/∂Ω_r = −M⁻¹G_r on q̇
        f_hat = np.stack([force_pattern(system, unbalances, r) for r in ROTORS])
        self.bf = np.vstack([np.zeros((n, 2)), minv @ f_hat.T])    # B F̂, (2n, 2)
        self.out_map = output_matrix(system)

    def state_matrix(self, omega_lp: float, omega_hp: float) -> np.ndarray:
        a = self.a0.copy()
        a[self.n:, self.n:] -= omega_lp * self.minv_g[0] + omega_hp * self.minv_g[1]
        return a


# Longest residual series (basis.residual_series): the speed offset is at most 2 rebase
# tolerances, tiny next to the truncated modes' distance, so a few terms suffice.
MAX_SERIES_TERMS = 12


@dataclass
class ModalBasis:
    omega_lp: float
    omega_hp: float
    lam: np.ndarray          # (k,) kept eigenvalues (Im >= 0)
    dlam: np.ndarray         # (2, k) ∂λ/∂Ω_LP, ∂λ/∂Ω_HP (first-order perturbation)
    right: np.ndarray        # (2n, k) kept right eigenvectors
    left: np.ndarray         # (k, 2n) kept rows of V⁻¹
    weight: np.ndarray       # (k,) 2 for a complex pair carried once, 1 for a real mode
    g_plus: np.ndarray       # (2, k) modal participation of ½F̂ (LP, HP)
    g_minus: np.ndarray      # (2, k) of ½conj(F̂)
    c_out: np.ndarray        # (n_out, k) complex: outputs = Re(c_out η)
    trunc_lam: np.ndarray    # truncated eigenvalues (all, both of each pair)
    trunc_out: np.ndarray    # (n_out, t, 2) output × participation of F̂ per rotor

    def __post_init__(self):
        # One memory layout (C order) whether computed here or read from the cache, so
        # BLAS and the kernel take the same path and the samples are bit-identical.
        for name in ("lam", "dlam", "right", "left", "weight", "g_plus", "g_minus", "c_out",
                     "trunc_lam", "trunc_out"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)))
        # (2k, n_out) real: outputs = [Re η, Im η] @ output_gain = Re(c_out η)
        self.output_gain = np.ascontiguousarray(np.vstack([self.c_out.real.T,
                                                           -self.c_out.imag.T]))
        self.speeds = np.array([self.omega_lp, self.omega_hp])

    def residual(self, omega_lp: float, omega_hp: float) -> np.ndarray:
        """(2, n_out) complex R: truncated modes' output = Re(R_LP w_LP + R_HP w_HP)."""
        out = np.zeros((2, self.c_out.shape[0]), dtype=complex)
        if len(self.trunc_lam):
            for r, omega in enumerate((omega_lp, omega_hp)):
                out[r] = self.trunc_out[:, :, r] @ (1.0 / (1j * omega - self.trunc_lam))
        return out

    def residual_series(self, reach: float) -> tuple[np.ndarray, int]:
        """The residual as a power series in δ = Ω − Ω_basis for |δ| <= reach, per rotor:

            R_r(Ω_r,b + δ) = Σ_m c_{r,m} δ^m,  c_{r,m} = (−i)^m Σ_t T_t / z_t^{m+1},
            z_t = iΩ_r,b − λ_t,

        (1/(z + iδ) expanded in iδ/z). With ρ = reach / min|z_t| the terms after the
        first M are bounded by ρ^M / (1 − ρ) times Σ_t |T_t| / |z_t|, the residual's own
        scale; M is the smallest with that below 1e-13, at most MAX_SERIES_TERMS
        (else M = 0: the kernel sums over the truncated modes exactly, as it always does
        beyond reach). Returns (coefficients (2, M, n_out) complex, M).
        """
        key = float(reach)
        series: dict = self.__dict__.setdefault("_series", {})
        if key in series:
            return series[key]
        n_out = self.c_out.shape[0]
        terms = 0
        if len(self.trunc_lam):
            z = 1j * self.speeds[:, None] - self.trunc_lam[None, :]          # (2, t)
            rho = reach / float(np.abs(z).min())
            if rho < 0.5:
                terms = 1
                while rho ** terms / (1 - rho) > 1e-13 and terms <= MAX_SERIES_TERMS:
                    terms += 1
                if terms > MAX_SERIES_TERMS:
                    terms = 0
        coef = np.zeros((2, max(terms, 1), n_out), dtype=complex)
        for r in range(2 if terms else 0):
            inv = 1.0 / z[r]
            power = inv.copy()
            for m in range(terms):
                coef[r, m] = (-1j) ** m * (self.trunc_out[:, :, r] @ power)
                power = power * inv
        series[key] = (coef, terms)
        return coef, terms

    def modal_state(self, x: np.ndarray) -> np.ndarray:
        """Kept modal coordinates of a physical state."""
        return self.left @ x

    def physical_state(self, eta: np.ndarray) -> np.ndarray:
        """x carried by the kept modes (the quasi-static rest is not a state)."""
        return np.real(self.right @ (self.weight * eta))


def modal_basis(ops: Operators, omega_lp: float, omega_hp: float,
                cutoff_hz: float | None) -> ModalBasis:
    n = ops.n
    lam, vec = np.linalg.eig(ops.state_matrix(omega_lp, omega_hp))
    inv = np.linalg.inv(vec)
    limit = math.inf if cutoff_hz is None else 2 * math.pi * cutoff_hz
    keep_mask = np.abs(lam) <= limit
    # Carry each conjugate pair once (Im > 0); real eigenvalues stand alone.
    tol = 1e-9 * np.abs(lam).max()
    pair = np.abs(lam.imag) > tol
    kept = np.nonzero(keep_mask & (lam.imag >= -tol))[0]
    kept = kept[np.argsort(np.abs(lam[kept]))]
    trunc = np.nonzero(~keep_mask)[0]
    left, right = inv[kept], vec[:, kept]
    weight = np.where(pair[kept], 2.0, 1.0)
    # ∂λ_j/∂Ω_r = ψ_j (∂A/∂Ω_r) φ_j with ∂A/∂Ω_r = −M⁻¹G_r acting on q̇.
    dlam = np.stack([-np.sum((left[:, n:] @ g) * right[n:].T, axis=1) for g in ops.minv_g])
    modal_force = left @ ops.bf                                              # (k, 2)
    return ModalBasis(
        omega_lp=omega_lp, omega_hp=omega_hp, lam=lam[kept], dlam=dlam, right=right,
        left=left, weight=weight, g_plus=modal_force.T / 2, g_minus=(left @ ops.bf.conj()).T / 2,
        c_out=(ops.out_map @ right) * weight, trunc_lam=lam[trunc],
        trunc_out=(ops.out_map @ vec[:, trunc])[:, :, None] * (inv[trunc] @ ops.bf)[None])


