"""The compiled loop of the fault forces (numba); the scheme is in rig_nodes/sim/faulted.py.

Per sample k, per sub-step s (h = Δt / substeps, τ = s h):
  u, v   = u_lin(t_k) + τ v_lin(t_k) + Re(Φu η) + R_res f_prev,   v_lin(t_k) + Re(Φv η)
  f      = Σ active faults: force_kind(p, state, t, u, v, Ψ, Ω, Ω̇)     (local coordinates)
  g      = Bm f                                                     (modal input)
  η     <- e^{λh} η + (φ1 + φ2)(λh) h g − φ2(λh) h g_prev           (exponential Adams-Bashforth 2)
η (complex, one per kept mode of the fault basis) is written to hist[k] at t_k
before the step, like the linear kernel's modal history; the last force to fhist[k].
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rig_nodes.faults import (
    crack,
    intershaft_bearing,
    looseness,
    misalignment,
    rub,
    unbalance_change,
)


@njit(cache=True)
def _dispatch(code, p, st, t, u, v, psi, omega, wdot, out):
    # One branch per fault kind (its CODE and its module's force); 13c: add yours here.
    if code == unbalance_change.CODE:
        unbalance_change.force(p, st, t, u, v, psi, omega, wdot, out)
    elif code == misalignment.CODE:
        misalignment.force(p, st, t, u, v, psi, omega, wdot, out)
    elif code == rub.CODE:
        rub.force(p, st, t, u, v, psi, omega, wdot, out)
    elif code == looseness.CODE:
        looseness.force(p, st, t, u, v, psi, omega, wdot, out)
    elif code == intershaft_bearing.CODE:
        intershaft_bearing.force(p, st, t, u, v, psi, omega, wdot, out)
    elif code == crack.CODE:
        crack.force(p, st, t, u, v, psi, omega, wdot, out)


@njit(cache=True)
def advance_faults(n, step0, dt, nsub, need_u, need_v, e_lam, p1, p2, eta, f_prev, phi_u,
                   phi_v, bm, res, uv_lin, shaft, wdot, codes, offs, sizes, t_on, t_off,
                   params, states, hist, fhist):
    """n samples; eta (k,) complex and f_prev (m,), states (n_faults, s) modified in place.
    need_u / need_v: some fault reads u / v (else they are left at zero)."""
    k = eta.shape[0]
    m = f_prev.shape[0]
    nf = codes.shape[0]
    h = dt / nsub
    u = np.zeros(m)
    v = np.zeros(m)
    f = np.zeros(m)
    psi = np.empty(2)
    om = np.empty(2)
    wd = np.empty(2)
    g_prev = np.zeros(k, dtype=np.complex128)
    for j in range(k):
        acc = 0j
        for col in range(m):
            acc += bm[j, col] * f_prev[col]
        g_prev[j] = acc
    p12 = p1 + p2
    for i in range(n):
        for j in range(k):
            hist[i, j] = eta[j]
        for s in range(nsub):
            tau = s * h
            t = (step0 + i) * dt + tau
            for r in range(2):
                om[r] = shaft[i, 2 * r + 1] + wdot[i, r] * tau
                psi[r] = shaft[i, 2 * r] + (shaft[i, 2 * r + 1] + 0.5 * wdot[i, r] * tau) * tau
                wd[r] = wdot[i, r]
            for row in range(m):
                if need_u:
                    acc_u = uv_lin[i, row] + tau * uv_lin[i, m + row]
                    for j in range(k):
                        a, e = phi_u[row, j], eta[j]
                        acc_u += a.real * e.real - a.imag * e.imag
                    for col in range(m):
                        acc_u += res[row, col] * f_prev[col]
                    u[row] = acc_u
                if need_v:
                    acc_v = uv_lin[i, m + row]
                    for j in range(k):
                        b, e = phi_v[row, j], eta[j]
                        acc_v += b.real * e.real - b.imag * e.imag
                    v[row] = acc_v
            f[:] = 0.0
            for q in range(nf):
                if t_on[q] <= t < t_off[q]:
                    o, sz = offs[q], sizes[q]
                    _dispatch(codes[q], params[q], states[q], t, u[o:o + sz], v[o:o + sz],
                              psi, om, wd, f[o:o + sz])
            for j in range(k):
                g = 0j
                for col in range(m):
                    g += bm[j, col] * f[col]
                eta[j] = e_lam[j] * eta[j] + p12[j] * g - p2[j] * g_prev[j]
                g_prev[j] = g
            for col in range(m):
                f_prev[col] = f[col]
            if s == 0:                       # the force at t_k, for the static outputs
                for col in range(m):
                    fhist[i, col] = f[col]


@njit(cache=True)
def add_outputs(hist, gain, out):
    """out[i, :] += [Re η_i, Im η_i] @ gain, gain (2k, n_out) = [Re C; −Im C]ᵀ: the
    outputs Re(C η), without BLAS (one core, no thread start-up); the inner loop runs
    along the contiguous output row."""
    n, k = hist.shape
    n_out = out.shape[1]
    for i in range(n):
        for j in range(k):
            h = hist[i, j]
            a, b = h.real, h.imag
            for o in range(n_out):
                out[i, o] += a * gain[j, o] + b * gain[k + j, o]


@njit(cache=True)
def linear_inputs(history, gain, out):
    """out = history @ gain (the linear response at the fault points), without BLAS."""
    n, a = history.shape
    b = gain.shape[1]
    for i in range(n):
        for col in range(b):
            acc = 0.0
            for j in range(a):
                acc += history[i, j] * gain[j, col]
            out[i, col] = acc


@njit(cache=True)
def add_static(force, gain_t, out):
    """out += force @ gain_t: the static residual's share of the outputs (no BLAS)."""
    n, m = force.shape
    n_out = out.shape[1]
    for i in range(n):
        for c in range(m):
            f = force[i, c]
            if f != 0.0:
                for o in range(n_out):
                    out[i, o] += f * gain_t[c, o]
