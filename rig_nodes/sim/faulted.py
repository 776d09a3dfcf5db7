"""Fault forces on top of the linear simulator: the scheme (docs/faults.md, "Integration").

The rotor with faults is M q̈ + (C + Ω G) q̇ + K q = f_unb(t) + Rᵀ f(R q, R q̇, t, Ψ, Ω):
linear but for the fault forces f on the coordinates u = R q of named points.
By superposition q = q_lin + q_f:

* q_lin, the response to the unbalance, is the linear simulator's, unchanged
  (rig_nodes/sim/kernel.py: the same samples as a run without faults);
* q_f, the response to the fault forces, is carried here on the linear kernel's
  kept modes plus the static residual flexibility of its truncated ones (applied
  with the previous step's force; a fault whose contact is too stiff for that
  lag gets a basis with more modes, see `_prepare`):

      η̇ = λ η + Bm f,   Bm = V⁻¹[0; M⁻¹ Rᵀ],   u_f = Re(Φu η) + R_res f,  v_f = Re(Φv η)

  integrated by the exponential Adams-Bashforth scheme of order 2 (Cox &
  Matthews 2002, "Exponential time differencing for stiff systems", J. Comput.
  Phys. 176): the linear part exactly, the force as a line through its last two
  values; sub-steps (h = Δt/s) when a contact is stiff (stiff_rate · h <= 0.02).
  The forces see u = u_lin + u_f: u_lin at the fault points from the linear
  kernel's modal history plus the quasi-static residual of its truncated modes.

With no fault active and no fault response left, nothing here runs: the
samples are bit-identical to a simulator without faults. The fault basis
follows the linear one: when the simulator re-diagonalises, the fault state is
carried over through its physical state.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rig_nodes.faults.model import FaultForce
from rig_nodes.faults.registry import KINDS
from rig_nodes.faults.spec import FaultSpec, check_faults
from rig_nodes.sim.fault_kernel import (
    add_outputs,
    add_static,
    advance_faults,
    linear_inputs,
)

#: With its own basis (a stiff contact): modes above this stay static on models too
#: large to keep them all.
FAULT_MODES_HZ = 5000.0
#: Keep every mode up to this many DOFs (the lumped model has 16).
ALL_MODES_UP_TO_DOF = 64
MAX_SUBSTEPS = 64
STIFF_STEP = 0.02         # largest stiff_rate × sub-step (the kink of a contact: first order)
#: Largest loop gain k · r_res of the lagged static residual before a fault gets more modes.
MAX_RESIDUAL_GAIN = 0.2
#: Below this (m, RMS over the fault coordinates) a fault response has died away.
QUIET_M = 1e-15


def _phi(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """φ1(z) = (e^z − 1)/z, φ2(z) = (e^z − 1 − z)/z², with their series near 0."""
    small = np.abs(z) < 1e-3
    zs = np.where(small, 1.0, z)
    e = np.exp(zs)
    p1 = np.where(small, 1 + z / 2 + z**2 / 6 + z**3 / 24, (e - 1) / zs)
    p2 = np.where(small, 0.5 + z / 6 + z**2 / 24 + z**3 / 120, (e - 1 - zs) / zs**2)
    return p1, p2


class FaultIntegrator:
    """The faults of one Simulator and the rotor's response to them."""

    def __init__(self, sim, specs: list[FaultSpec], ids: list[str] | None = None):
        self.sim = sim
        self.n = sim.system.n_dof
        self.minv = np.linalg.inv(sim.system.M)
        self.kinv = np.linalg.inv(sim.system.K)
        self.eta = np.zeros(0, dtype=complex)
        self.x = np.zeros(2 * self.n)        # physical fault state while no basis is set
        self._basis: Any = None            # the linear ModalBasis the coefficients are for
        self.specs: list[FaultSpec] = []
        self.ids: list[str] = []
        self.set(specs, ids)

    # ------------------------------------------------------------ the faults
    def set(self, specs: list[FaultSpec], ids: list[str] | None = None) -> None:
        """Replace the fault set (checked); the fault response so far carries on."""
        specs = check_faults(list(specs))
        ids = list(ids) if ids is not None else _default_ids(specs)
        system = self.sim.system
        forces: list[FaultForce] = [KINDS[s.kind].build(system, s.params, f"faults[{i}] {s.kind}")
                                    for i, s in enumerate(specs)]
        x = self.physical_state()
        self.specs, self.ids, self.forces = specs, ids, forces
        self.rows = np.vstack([f.rows for f in forces]) if forces else np.zeros((0, self.n))
        self.sizes = np.array([len(f.rows) for f in forces], dtype=np.int64)
        self.offs = np.concatenate([[0], np.cumsum(self.sizes)[:-1]]).astype(np.int64)
        self.codes = np.array([KINDS[s.kind].code for s in specs], dtype=np.int64)
        width = max([len(f.values) for f in forces] + [1])
        self.params = np.zeros((len(forces), width))
        for i, f in enumerate(forces):
            self.params[i, :len(f.values)] = f.values
        self.states = np.zeros((len(forces), max([f.state_size for f in forces] + [1])))
        self.t_on = np.array([s.start_s for s in specs], dtype=float)
        self.t_off = np.array([math.inf if s.end_s is None else s.end_s for s in specs])
        rate = max([f.stiff_rate for f in forces] + [0.0])
        self.substeps = int(min(MAX_SUBSTEPS, max(1, math.ceil(rate * self.sim.dt / STIFF_STEP))))
        self.f_prev = np.zeros(len(self.rows))
        self.need_u = any(f.uses_displacement for f in forces)
        self.need_v = any(f.uses_velocity for f in forces)
        self.x = x
        self._basis = None                 # coefficients for the new rows at the next call

    def labels(self, t: float) -> list[dict]:
        return [{"id": i, **s.to_dict(), "active": s.active(t)}
                for i, s in zip(self.ids, self.specs)]

    def physical_state(self) -> np.ndarray:
        if self._basis is None:
            return self.x.copy()
        return np.real(self.right @ (self.weight * self.eta))

    def quiet(self, t0: float, t1: float) -> bool:
        """No fault acts in [t0, t1) and the fault response has died away."""
        acting = np.any((self.t_on < t1) & (self.t_off > t0)) if len(self.specs) else False
        if acting:
            return False
        x = self.physical_state()
        return float(np.sqrt(np.mean(x * x))) < QUIET_M if x.size else True

    # ------------------------------------------------------------ coefficients
    def _prepare(self, b) -> None:
        """Fault basis at the linear basis' speeds, and the maps of the fault points.

        The fault basis is the linear kernel's own (its kept modes, no eigen-solve here)
        with the static residual flexibility of the truncated ones, applied with the
        previous step's force. That lag is stable while k · r_res (contact stiffness
        times residual flexibility at the point) stays small; a stiffer contact gets a
        basis of its own with more modes (`MAX_RESIDUAL_GAIN`)."""
        x = self.physical_state()
        ops, n, dt = self.sim.operators, self.n, self.sim.dt
        r = self.rows
        lam, right, left, weight = b.lam, b.right, b.left, b.weight
        static = self._static_residual(lam, right, left, weight)
        if (self._residual_gain(static) > MAX_RESIDUAL_GAIN
                or any(f.all_modes for f in self.forces)):
            lam, vec = np.linalg.eig(ops.state_matrix(b.omega_lp, b.omega_hp))
            inv = np.linalg.inv(vec)
            tol = 1e-9 * np.abs(lam).max()
            limit = math.inf if n <= ALL_MODES_UP_TO_DOF else 2 * math.pi * FAULT_MODES_HZ
            keep = np.nonzero((np.abs(lam) <= limit) & (lam.imag >= -tol))[0]
            lam, right, left = lam[keep], vec[:, keep], inv[keep]
            weight = np.where(np.abs(lam.imag) > tol, 2.0, 1.0)
            static = (self._static_residual(lam, right, left, weight)
                      if math.isfinite(limit) else np.zeros((n, len(r))))
        self.lam, self.right, self.left, self.weight = lam, right, left, weight
        self.phi_u = np.ascontiguousarray((r @ right[:n]) * weight)
        self.phi_v = np.ascontiguousarray((r @ right[n:]) * weight)
        self.bm = np.ascontiguousarray(left[:, n:] @ (self.minv @ r.T))
        h = dt / self.substeps
        z = lam * h
        self.e_lam = np.exp(z)
        p1, p2 = _phi(z)
        self.p1, self.p2 = p1 * h, p2 * h
        self.res = np.ascontiguousarray(r @ static)
        self.res_out_t = np.ascontiguousarray((ops.out_map[:, :n] @ static).T)   # (m, n_out)
        c_out = (ops.out_map @ right) * weight                              # (n_out, k)
        self.out_gain = np.ascontiguousarray(np.vstack([c_out.real.T, -c_out.imag.T]))
        # The linear response at the fault points: the kept modes' share from the linear
        # kernel's modal history, the truncated modes' from their harmonic residual.
        rx = np.zeros((2 * len(r), 2 * n))
        rx[:len(r), :n] = r
        rx[len(r):, n:] = r
        c = (rx @ b.right) * b.weight
        self.lin_gain = np.ascontiguousarray(np.vstack([c.real.T, -c.imag.T]))
        self.rx = rx
        self.a_mat = ops.state_matrix(b.omega_lp, b.omega_hp)
        self.eta = (left @ x).astype(complex)
        self._basis = b

    def _static_residual(self, lam, right, left, weight) -> np.ndarray:
        """(n, m): static displacement of the modes outside (lam, right, left) per unit
        fault force, K⁻¹Rᵀ minus the kept modes' static share (no truncated eigenvectors
        needed)."""
        n, r = self.n, self.rows
        bm = left[:, n:] @ (self.minv @ r.T)
        return self.kinv @ r.T - np.real((right[:n] * (weight / -lam)) @ bm)

    def _residual_gain(self, static: np.ndarray) -> float:
        """Largest k · |r_res| over the stiff faults (the lag's loop gain)."""
        gain = 0.0
        for f, o, size in zip(self.forces, self.offs, self.sizes):
            if f.stiff_rate > 0:
                m_eff = 1.0 / float((f.rows[:1] @ self.minv @ f.rows[:1].T)[0, 0])
                block = (f.rows @ static)[:, o:o + size]       # its own coordinates
                gain = max(gain, f.stiff_rate**2 * m_eff * float(np.linalg.norm(block, 2)))
        return gain

    def _linear_residual(self, rotor: int, omega: float) -> np.ndarray:
        """(2m,) complex: the truncated modes' harmonic response (u, v at the fault
        points) per unit w of this rotor's unbalance, at speed omega: the full
        (iΩ − A)⁻¹ B F̂ minus the linear kernel's kept modes (and their conjugates)."""
        b, bf = self._basis, self.sim.operators.bf[:, rotor]
        assert b is not None                      # set by _prepare before any stepping
        full = np.linalg.solve(1j * omega * np.eye(2 * self.n) - self.a_mat, bf)
        kept = b.right @ ((b.left @ bf) / (1j * omega - b.lam))
        pair = b.weight > 1
        kept = kept + np.conj(b.right[:, pair]) @ ((np.conj(b.left[pair]) @ bf)
                                                   / (1j * omega - np.conj(b.lam[pair])))
        return self.rx @ (full - kept)

    # ------------------------------------------------------------ stepping
    def advance(self, n: int, step0: int, history: np.ndarray, shaft: np.ndarray,
                out: np.ndarray, b) -> None:
        """Add the fault response over n samples to `out` (the linear outputs)."""
        if self._basis is not b:
            self._prepare(b)
        m = len(self.rows)
        uv_lin = np.zeros((n, 2 * m))
        if self.need_u or self.need_v:
            linear_inputs(history[:n], self.lin_gain, uv_lin)
        omega_next = np.vstack([shaft[1:n, [1, 3]], self.sim.omega[None, :]])
        wdot = (omega_next - shaft[:n, [1, 3]]) / self.sim.dt
        if b.trunc_lam.size and m and (self.need_u or self.need_v):
            for rotor in range(2):
                om, psi = shaft[:n, 2 * rotor + 1], shaft[:n, 2 * rotor]
                w = (om**2 - 1j * wdot[:, rotor]) * np.exp(1j * psi)
                coef = self._linear_residual(rotor, float(om[0]))
                uv_lin += np.real(w[:, None] * coef[None, :])
        hist = np.empty((n, len(self.eta)), dtype=complex)
        fhist = np.empty((n, m))
        advance_faults(n, step0, self.sim.dt, self.substeps, self.need_u, self.need_v,
                       self.e_lam, self.p1, self.p2,
                       self.eta, self.f_prev, self.phi_u, self.phi_v, self.bm, self.res,
                       uv_lin, np.ascontiguousarray(shaft[:n]),
                       np.ascontiguousarray(wdot), self.codes, self.offs, self.sizes, self.t_on,
                       self.t_off, self.params, self.states, hist, fhist)
        add_outputs(hist, self.out_gain, out[:n])
        add_static(fhist, self.res_out_t, out[:n])


def _default_ids(specs: list[FaultSpec]) -> list[str]:
    ids: list[str] = []
    seen: dict[str, int] = {}
    for s in specs:
        seen[s.kind] = seen.get(s.kind, 0) + 1
        ids.append(s.kind if seen[s.kind] == 1 else f"{s.kind}_{seen[s.kind]}")
    return ids
