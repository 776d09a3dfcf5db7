"""Steady-state critical speed from a swept Bode peak: a modal fit with the known sweep.

A resonance crossed at a finite rate peaks late (on a run-up above, on a
coast-down below the steady-state peak) and lower: at 100 r/min/s the default
rotor's run-up peaks lie 0.3-0.8 % above the steady-state ones, at 200 r/min/s
up to 1.5 %.  This module takes that shift out of one run.

Model (one mode plus a background, near one peak).  A forward mode with pole
``-sigma + i omega_c`` driven by unbalance ``Omega^2 e^{i Psi}`` has a modal
coordinate ``q`` with ``q' = (-sigma + i omega_c) q + Omega^2 e^{i Psi}``; its 1x
complex envelope ``Q = q e^{-i Psi}`` (the tracker's ``A`` of
``A cos(Psi + phi)``, docs/conventions.md) obeys the slow equation

    Q' = (-sigma + i (omega_c - Omega)) Q + Omega^2,

integrated exactly over each output step along the *measured* speed path
``Omega(t)`` (the known acceleration), from the steady state at the start of
the fit window.  At a probe the tracked envelope is

    A(t) = c Q(t) + b0 + b1 x(t),   x = Omega / Omega_peak - 1,

with complex c (the mode's participation at the probe), b0 and b1 (the other
modes and the conjugate pole, slowly varying over one resonance).  The fit
is variable projection: for (omega_c, sigma) the complex c, b0, b1 follow by
linear least squares; (omega_c, sigma) by Levenberg-Marquardt, started at the
raw peak and the half-power damping.  The window holds the estimates whose
speed is within `FIT_BANDS` half-power bands of the raw peak.  The mode's
frequency is held constant over the window: letting it move with speed (a
Campbell slope as a third parameter) makes the fit ill-conditioned -- the
slope trades off against the background b1 -- and took the estimate 0.1-0.5 %
off on the default run-up where the constant mode stays within 0.06 %.

The steady-state estimate is the peak of the fitted model with the sweep
taken out, ``|c Omega^2 / (sigma + i (Omega - omega_c)) + b0 + b1 x|``, found on
a grid of `PEAK_GRID_STEP` relative steps and refined by a parabola.

Error bound.  ``rpm_std`` is the 1-sigma of the estimate from the fit's
covariance (residual variance x (J^T J)^-1 over all eight real parameters,
propagated to the peak by its numerical gradient): noise and misfit of the
model.  The model error of a one-mode fit is checked against the 16-DOF
model's steady-state peak at the same probe: within 0.1 % on the default
lumped rotor and the FE model at 100 and 200 r/min/s, where the raw peaks are
0.3-1.5 % off (tests/unit/analysis/test_sweep_correction.py, docs/analysis.md).
A fit that fails (too few points, not converged, a steady-state peak at the
edge of the window) gives None and the raw peak stands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

RAD_S_PER_RPM = 2.0 * math.pi / 60.0
FIT_BANDS = 1.5             # fit window: peak +- this many half-power bands
MIN_FIT_POINTS = 12
N_NONLINEAR = 2             # omega_c, sigma
MAX_ITERATIONS = 60
MAX_EXPONENT = 600.0        # e^600 ~ 1e260: inside float64
PEAK_GRID_STEP = 1e-5       # relative speed step of the steady-state peak search
METHOD = "one-mode fit of the swept response (rig_nodes/analysis/sweep_correction.py)"


@dataclass(frozen=True)
class SteadyStateEstimate:
    rpm: float                  # steady-state amplitude peak of the fitted model
    rpm_std: float              # 1-sigma from the fit covariance, r/min
    runup_peak_rpm: float       # the swept (raw) peak it corrects
    mode_rpm: float             # omega_c of the fitted mode, r/min of the order's shaft
    damping_ratio: float        # sigma / omega_c
    residual_rms: float         # fit residual, probe unit (0-pk)
    n_points: int

    @property
    def shift_pct(self) -> float:
        """How far the swept peak lies from the steady-state estimate, percent."""
        return 100.0 * (self.runup_peak_rpm / self.rpm - 1.0)

    def to_dict(self) -> dict:
        return {"steady_state_rpm": self.rpm, "steady_state_rpm_std": self.rpm_std,
                "sweep_shift_pct": self.shift_pct, "fit_mode_rpm": self.mode_rpm,
                "fit_damping_ratio": self.damping_ratio,
                "fit_residual_rms": self.residual_rms, "fit_points": self.n_points,
                "steady_state_method": METHOD}


def _envelope(t: np.ndarray, omega: np.ndarray, wc: float, sigma: float) -> np.ndarray:
    """Q(t) of the slow equation (module doc), exact for piecewise-constant coefficients."""
    w_mid = 0.5 * (omega[1:] + omega[:-1])
    mu = -sigma + 1j * (wc - w_mid)
    h = np.diff(t)
    decay = np.exp(mu * h)
    gain = (decay - 1.0) / mu * w_mid ** 2
    q0 = complex(-omega[0] ** 2 / (-sigma + 1j * (wc - omega[0])))    # steady state at start
    # Q_k = e^{M_k} (Q_0 + sum_j g_j e^{-M_{j+1}}), M_k = sum of mu h: vectorised; e^{sigma t}
    # stays in range for sigma * window < MAX_EXPONENT, else the plain recurrence
    m = np.concatenate([[0.0], np.cumsum(mu * h)])
    if sigma * (t[-1] - t[0]) < MAX_EXPONENT:
        return np.exp(m) * (q0 + np.concatenate([[0.0], np.cumsum(gain * np.exp(-m[1:]))]))
    qk, out = q0, [q0]
    for d, g in zip(decay.tolist(), gain.tolist()):
        qk = d * qk + g
        out.append(qk)
    return np.array(out)


def _steady(omega: np.ndarray, wc: float, sigma: float) -> np.ndarray:
    return omega ** 2 / (sigma + 1j * (omega - wc))


class _Fit:
    """The fit of one window; parameters p = (omega_c / Omega_peak - 1, sigma / Omega_peak),
    theta = p + (Re, Im) of c, b0, b1 (amplitudes scaled by the window's maximum)."""

    def __init__(self, t, omega, amp, w_ref):
        self.t, self.omega, self.amp, self.w_ref = t, omega, amp, w_ref
        self.x = omega / w_ref - 1.0
        self.scale = float(np.max(np.abs(amp)))

    def _pole(self, p) -> tuple[float, float]:
        return self.w_ref * (1.0 + p[0]), self.w_ref * abs(p[1])

    def _q(self, p) -> tuple[np.ndarray, float]:
        q = _envelope(self.t, self.omega, *self._pole(p))
        qmax = max(float(np.max(np.abs(q))), 1e-300)
        return q / qmax, qmax

    def basis(self, p) -> np.ndarray:
        q = self._q(p)[0]
        return np.column_stack([q, np.ones_like(q), self.x])

    def linear(self, p, basis=None) -> np.ndarray:
        b = self.basis(p) if basis is None else basis
        coef, *_ = np.linalg.lstsq(b, self.amp / self.scale, rcond=None)
        return coef

    def residual(self, p) -> np.ndarray:
        b = self.basis(p)
        r = b @ self.linear(p, b) - self.amp / self.scale
        return np.concatenate([r.real, r.imag])

    def full_residual(self, theta) -> np.ndarray:
        coef = theta[N_NONLINEAR::2] + 1j * theta[N_NONLINEAR + 1::2]
        r = self.basis(theta[:N_NONLINEAR]) @ coef - self.amp / self.scale
        return np.concatenate([r.real, r.imag])

    def steady_peak(self, theta, lo: float, hi: float) -> float:
        """Speed (rad/s) of the steady-state amplitude peak of the model, NaN at an edge."""
        p = theta[:N_NONLINEAR]
        coef = theta[N_NONLINEAR::2] + 1j * theta[N_NONLINEAR + 1::2]
        wc, sigma = self._pole(p)
        qmax = self._q(p)[1]          # the basis scaled Q by it: the same for the steady state
        n = math.ceil((hi - lo) / (PEAK_GRID_STEP * self.w_ref)) + 1
        w = np.linspace(lo, hi, max(n, 3))
        a = np.abs(coef[0] * _steady(w, wc, sigma) / qmax + coef[1]
                   + coef[2] * (w / self.w_ref - 1.0))
        k = int(np.argmax(a))
        if k in (0, len(w) - 1):
            return math.nan
        den = a[k - 1] - 2 * a[k] + a[k + 1]
        shift = 0.5 * (a[k - 1] - a[k + 1]) / den if den != 0 else 0.0
        return float(w[k] + shift * (w[1] - w[0]))


def _levenberg_marquardt(fun, p0: np.ndarray) -> tuple[np.ndarray, bool]:
    """Minimise |fun(p)|^2 (few parameters, forward-difference Jacobian)."""
    p = np.array(p0, float)
    n = len(p)
    r = fun(p)
    cost = float(r @ r)
    lam = 1e-3
    step = 1e-7
    for _ in range(MAX_ITERATIONS):
        jac = np.column_stack([(fun(p + step * np.eye(n)[i]) - r) / step for i in range(n)])
        jtj, jtr = jac.T @ jac, jac.T @ r
        while True:
            if lam > 1e10:
                return p, True             # no descent left: at the minimum
            try:
                dp = -np.linalg.solve(jtj + lam * np.diag(np.diag(jtj) + 1e-30), jtr)
            except np.linalg.LinAlgError:
                lam *= 10.0
                continue
            rt = fun(p + dp)
            ct = float(rt @ rt)
            if ct < cost:
                break
            lam *= 10.0
        p, r = p + dp, rt
        done = cost - ct < 1e-12 * cost or bool(np.all(np.abs(dp) < 1e-10))
        cost, lam = ct, max(lam / 10.0, 1e-12)
        if done:
            return p, True
    return p, False


def steady_state_peak(times, speed_rpm, amplitude, peak_rpm: float,
                      half_power_rpm: tuple[float, float],
                      usable=None) -> SteadyStateEstimate | None:
    """The steady-state peak (module doc) of the swept Bode data of one 1x order at one
    probe (times s, the order's shaft r/min, complex 0-pk amplitude) near its raw peak
    `peak_rpm` with half-power band `half_power_rpm`; the window stops at rows that are
    not `usable` (bool per row, default all); None if the data do not allow it."""
    t = np.asarray(times, float)
    rpm = np.asarray(speed_rpm, float)
    amp = np.asarray(amplitude, complex)
    n1, n2 = sorted(half_power_rpm)
    band = n2 - n1
    if not (band > 0 and math.isfinite(band) and math.isfinite(peak_rpm) and peak_rpm > 0
            and len(t) >= MIN_FIT_POINTS):
        return None
    # the contiguous rows around the peak within the window
    k_peak = int(np.argmin(np.where(np.isfinite(rpm), np.abs(rpm - peak_rpm), np.inf)))
    inside = np.abs(rpm - peak_rpm) <= FIT_BANDS * band
    if usable is not None:
        inside &= np.asarray(usable, bool)
    lo = hi = k_peak
    while lo > 0 and inside[lo - 1]:
        lo -= 1
    while hi + 1 < len(t) and inside[hi + 1]:
        hi += 1
    sel = slice(lo, hi + 1)
    if hi - lo + 1 < MIN_FIT_POINTS or not np.all(np.isfinite(amp[sel])):
        return None
    w_ref = peak_rpm * RAD_S_PER_RPM
    fit = _Fit(t[sel], rpm[sel] * RAD_S_PER_RPM, amp[sel], w_ref)
    p, converged = _levenberg_marquardt(fit.residual, np.array([0.0, 0.5 * band / peak_rpm]))
    if not converged or not np.all(np.isfinite(p)):
        return None
    coef = fit.linear(p)
    theta = np.concatenate([p, np.column_stack([coef.real, coef.imag]).ravel()])
    w_lo = (peak_rpm - FIT_BANDS * band) * RAD_S_PER_RPM
    w_hi = (peak_rpm + FIT_BANDS * band) * RAD_S_PER_RPM
    w_peak = fit.steady_peak(theta, w_lo, w_hi)
    if not math.isfinite(w_peak):
        return None
    # covariance of all parameters, propagated to the peak
    r = fit.full_residual(theta)
    s2 = float(r @ r) / max(len(r) - len(theta), 1)
    eye = np.eye(len(theta))
    steps = np.where(np.arange(len(theta)) < N_NONLINEAR, 1e-7, 1e-6)
    jac = np.column_stack([(fit.full_residual(theta + steps[i] * eye[i]) - r) / steps[i]
                           for i in range(len(theta))])
    cov = s2 * np.linalg.pinv(jac.T @ jac)
    grad = np.array([(fit.steady_peak(theta + 10 * steps[i] * eye[i], w_lo, w_hi) - w_peak)
                     / (10 * steps[i]) for i in range(len(theta))])
    var = float(grad @ cov @ grad) if np.all(np.isfinite(grad)) else math.nan
    return SteadyStateEstimate(
        rpm=float(w_peak / RAD_S_PER_RPM),
        rpm_std=float(math.sqrt(var) / RAD_S_PER_RPM) if var >= 0 else math.nan,
        runup_peak_rpm=float(peak_rpm), mode_rpm=float(peak_rpm * (1.0 + p[0])),
        damping_ratio=float(abs(p[1]) / (1.0 + p[0])),
        residual_rms=float(math.sqrt(float(r @ r) / len(r)) * fit.scale),
        n_points=hi - lo + 1)


def steady_state_estimates(result, criticals) -> dict:
    """(order, probe, time_s) -> SteadyStateEstimate (or None) of each critical speed
    found on `result` (an OrderTrackResult), fitted on its Bode curve; the window ends
    where the estimates settle or miss input (SETTLING, DROPPED_INPUT)."""
    from rig_nodes.analysis.bode import bode_curve
    from rig_nodes.analysis.quality import Quality
    out = {}
    for cs in criticals:
        curve = bode_curve(result, cs.order, cs.probe)
        usable = (curve.quality & (Quality.SETTLING | Quality.DROPPED_INPUT)) == 0
        # a backward-turning shaft (counter-rotating HP) has signed speeds: fit on |speed|,
        # report signed as the critical speed is
        sign = -1.0 if cs.rpm < 0 else 1.0
        est = steady_state_peak(curve.times, sign * curve.speed_rpm, curve.amplitude,
                                sign * cs.rpm, tuple(sign * h for h in cs.half_power_rpm),
                                usable)
        if est is not None and sign < 0:
            est = replace(est, rpm=-est.rpm, runup_peak_rpm=-est.runup_peak_rpm,
                          mode_rpm=-est.mode_rpm)
        out[(cs.order, cs.probe, cs.time_s)] = est
    return out
