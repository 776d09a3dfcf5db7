"""The compiled time-stepping loop (numba).

Per sample k (time t_k):
  outputs   y_k = Re(C η_k) + Re(R_LP w_LP + R_HP w_HP)
  modes     η_{k+1} = e^{λΔt} η_k + Σ_rotor (c⁺ g⁺ w + c⁻ g⁻ w̄)
  drive     Ω̇ = clip((Ω_set − Ω)/τ, ±α_max),  Ω_{k+1} = Ω_k + Ω̇ Δt,  Ψ += ½(Ω_k + Ω_{k+1}) Δt
with w = (Ω² − iΩ̇) e^{iΨ}. Over one step the forcing is a phasor turning at
Ω, and c± = ∫₀^Δt e^{λ(Δt−τ)} e^{±iΩτ} dτ = (e^{±iΩΔt} − e^{λΔt}) / (±iΩ − λ)
integrates it exactly, so the discretisation adds no amplitude or phase error
at constant speed. c± and the residual R depend on Ω only smoothly; they are
refreshed every `refresh` samples counted from t = 0 (so results do not depend
on how a run is cut into blocks). At a refresh, if a shaft speed has moved
more than the tolerance from the basis speed, the loop stops and the caller
re-diagonalises at the current speeds.

Speed: the loop only carries the modal recursion (real arithmetic, split
real/imaginary arrays) and the small residual; the kept modes' share of the
outputs, Re(C η), is one matrix product over the whole block done by the
caller (`modal_history` rows). e^{iΨ} is advanced by a rotation whose angle
increment is evaluated by its Taylor series (error < 1e-10 rad per step for
Ω Δt < 0.1) and re-synchronised with cos/sin at every refresh.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _coeff(lam, omega, dt, sign):
    z = sign * 1j * omega - lam
    e_l = np.exp(lam * dt)
    if abs(z) * dt < 1e-9:
        return dt * e_l
    return (np.exp(sign * 1j * omega * dt) - e_l) / z


@njit(cache=True)
def advance(n, dt, step0, refresh, tol, eta, lam0, dlam, g_plus, g_minus, trunc_lam,
            trunc_out, basis_omega, coef_omega, omega, psi, setpoint, tau, amax, out, shaft,
            modal_history, next_turn, events, n_events, res_coef, n_terms, res_reach):
    """Run up to n samples; returns how many were done (< n when a rebase is due).

    eta (k,) complex, omega, psi, coef_omega (2,) are modified in place
    (coef_omega: the speeds of the last refresh, so a call that starts between
    refreshes uses the same coefficients a continuous run would); setpoint
    (n, 2). Written row by row: out (n, n_out) the truncated modes' residual,
    shaft (n, 4), modal_history (n, 2k) = (Re η, Im η) at t_k. Keyphasor
    events: the time (from the global step, linear within it) at which Ψ crosses a
    multiple of 2π (next_turn[r], advanced in place) is appended to
    events[r, n_events[r]] (the caller gives room for every possible crossing).
    res_coef (2, >= n_terms, n_out): the residual's series in the speed offset from the
    basis, used when that offset is within res_reach (else the exact sum over the
    truncated modes, as with n_terms = 0).
    """
    k_modes = lam0.shape[0]
    n_out = out.shape[1]
    n_trunc = trunc_lam.shape[0]
    lam = lam0.copy()
    mr = np.empty(k_modes)
    mi = np.empty(k_modes)
    el = np.empty(k_modes, np.complex128)
    # input gains per rotor: Re/Im parts of c⁺g⁺ w + c⁻g⁻ w̄ as real MACs on (Re w, Im w)
    a_re = np.zeros((2, k_modes))
    b_re = np.zeros((2, k_modes))
    a_im = np.zeros((2, k_modes))
    b_im = np.zeros((2, k_modes))
    inv_t = np.empty(n_trunc, np.complex128)
    res_re = np.zeros((2, n_out))
    res_im = np.zeros((2, n_out))
    er = np.empty(k_modes)
    ei = np.empty(k_modes)
    for j in range(k_modes):
        er[j] = eta[j].real
        ei[j] = eta[j].imag
    ph_re = np.zeros(2)
    ph_im = np.zeros(2)
    w_re = np.zeros(2)
    w_im = np.zeros(2)
    wdot = np.zeros(2)
    done = n
    # samples until the next refresh (a countdown: no integer division per sample)
    until = (refresh - step0 % refresh) % refresh
    for k in range(n):
        step = step0 + k
        at_refresh = until == 0
        until = refresh - 1 if at_refresh else until - 1
        if at_refresh:
            stop = False
            for r in range(2):
                if abs(omega[r] - basis_omega[r]) > tol[r]:
                    stop = True
            if stop:
                done = k
                break
            for r in range(2):
                coef_omega[r] = omega[r]
        if at_refresh or k == 0:
            # Eigenvalues follow the speeds to first order between rebases:
            # λ(Ω) = λ(Ω_b) + Σ_r ∂λ/∂Ω_r (Ω_r − Ω_b,r), shapes stay those of Ω_b.
            for j in range(k_modes):
                lam[j] = lam0[j] + dlam[0, j] * (coef_omega[0] - basis_omega[0]) \
                    + dlam[1, j] * (coef_omega[1] - basis_omega[1])
                m = np.exp(lam[j] * dt)
                el[j] = m
                mr[j] = m.real
                mi[j] = m.imag
            for r in range(2):
                wr = coef_omega[r]
                # e^{±iΩΔt} once per rotor, e^{λΔt} once per mode (see _coeff)
                ep = complex(math.cos(wr * dt), math.sin(wr * dt))
                em = ep.conjugate()
                for j in range(k_modes):
                    zp = 1j * wr - lam[j]
                    zm = -1j * wr - lam[j]
                    cp = dt * el[j] if abs(zp) * dt < 1e-9 else (ep - el[j]) / zp
                    cm = dt * el[j] if abs(zm) * dt < 1e-9 else (em - el[j]) / zm
                    dp = cp * g_plus[r, j]
                    dm = cm * g_minus[r, j]
                    a_re[r, j] = dp.real + dm.real
                    b_re[r, j] = dm.imag - dp.imag
                    a_im[r, j] = dp.imag + dm.imag
                    b_im[r, j] = dp.real - dm.real
                delta = wr - basis_omega[r]
                if n_terms > 0 and abs(delta) <= res_reach:
                    # the truncated modes' residual as its Taylor series about the basis
                    # speed (coefficients and truncation bound: ModalBasis.residual_series)
                    for o in range(n_out):
                        acc = res_coef[r, n_terms - 1, o]
                        for mm in range(n_terms - 2, -1, -1):
                            acc = acc * delta + res_coef[r, mm, o]
                        res_re[r, o] = acc.real
                        res_im[r, o] = acc.imag
                else:
                    for t in range(n_trunc):
                        inv_t[t] = 1.0 / (1j * wr - trunc_lam[t])
                    for o in range(n_out):
                        acc = 0j
                        for t in range(n_trunc):
                            acc += trunc_out[o, t, r] * inv_t[t]
                        res_re[r, o] = acc.real
                        res_im[r, o] = acc.imag
                ph_re[r] = math.cos(psi[r])
                ph_im[r] = math.sin(psi[r])
        # drive law and forcing phasor at the current state
        for r in range(2):
            if tau[r] > 0:
                rate = (setpoint[k, r] - omega[r]) / tau[r]
            else:
                rate = (setpoint[k, r] - omega[r]) / dt
            if rate > amax[r]:
                rate = amax[r]
            elif rate < -amax[r]:
                rate = -amax[r]
            wdot[r] = rate
            # w = (Ω² − iΩ̇) e^{iΨ}
            a = omega[r] * omega[r]
            w_re[r] = a * ph_re[r] + rate * ph_im[r]
            w_im[r] = a * ph_im[r] - rate * ph_re[r]
        w0r, w0i, w1r, w1i = w_re[0], w_im[0], w_re[1], w_im[1]
        # outputs of the truncated modes, modal history for the kept ones
        for o in range(n_out):
            out[k, o] = (res_re[0, o] * w0r - res_im[0, o] * w0i
                         + res_re[1, o] * w1r - res_im[1, o] * w1i)
        for j in range(k_modes):
            modal_history[k, j] = er[j]
            modal_history[k, k_modes + j] = ei[j]
        shaft[k, 0] = psi[0]
        shaft[k, 1] = omega[0]
        shaft[k, 2] = psi[1]
        shaft[k, 3] = omega[1]
        # advance the modes to t_{k+1}
        for j in range(k_modes):
            in_re = (a_re[0, j] * w0r + b_re[0, j] * w0i + a_re[1, j] * w1r + b_re[1, j] * w1i)
            in_im = (a_im[0, j] * w0r + b_im[0, j] * w0i + a_im[1, j] * w1r + b_im[1, j] * w1i)
            new_re = mr[j] * er[j] - mi[j] * ei[j] + in_re
            ei[j] = mr[j] * ei[j] + mi[j] * er[j] + in_im
            er[j] = new_re
        # advance the drives and rotate the phasors by the angle increment
        for r in range(2):
            new = omega[r] + wdot[r] * dt
            d = 0.5 * (omega[r] + new) * dt
            before = psi[r]
            psi[r] += d
            omega[r] = new
            while next_turn[r] <= psi[r]:
                events[r, n_events[r]] = (step + (next_turn[r] - before) / d) * dt
                n_events[r] += 1
                next_turn[r] += TWO_PI
            d2 = d * d
            c = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 / 720.0))
            s = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 / 5040.0)))
            pr = ph_re[r] * c - ph_im[r] * s
            ph_im[r] = ph_re[r] * s + ph_im[r] * c
            ph_re[r] = pr
    for j in range(k_modes):
        eta[j] = er[j] + 1j * ei[j]
    return done
