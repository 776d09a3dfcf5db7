"""Simulated speed sweeps of the default rotor and an independent model of their 1x response.

Shared by tests/unit/analysis/test_analyzer_on_simulator.py and test_bag_analysis.py
(imported by module name: pytest puts this directory on sys.path).  Runs are
cached per session, so both files pay for each simulation once.

`swept_response` is the truth for a finite sweep rate.  The response to the
unbalance of one shaft is q = Re(z) with z the complex solution of
    M z'' + (C + G(Omega_LP, Omega_HP)) z' + K z = F (Omega^2 - i Omega') e^{i Psi}
(the force of docs/conventions.md; real coefficients, so Re(z) solves the real
equation).  Its complex envelope a = z e^{-i Psi} obeys the slow equation
    M a'' + D a' + (Z(Omega) + i Omega' M) a = F (Omega^2 - i Omega'),
    D = 2 i Omega M + C + G,  Z = K - Omega^2 M + i Omega (C + G),
which is integrated here with Crank-Nicolson on the full 16-DOF model along
the simulator's speed path.  For Omega' -> 0 it gives the steady-state
response Z^{-1} F Omega^2 (`unbalance_response`); at a finite rate it carries
the sweep effects (resonance peaks delayed and lowered).  It shares nothing
with the simulator (modal stepping, quasi-static high modes) or the tracker.
Step: 5 ms; refining it to 1 ms changes the result by < 1e-4 relative.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.signal import find_peaks

from rig_nodes.model import (
    RAD_S_PER_RPM,
    build_lumped,
    default_unbalances,
    load_rotor_config,
    unbalance_response,
)
from rig_nodes.model.unbalance import force_pattern
from rig_nodes.sim import SimConfig, Simulator

ENVELOPE_STEP_S = 0.005
HOLD_S = 0.5                 # at the start speed before the ramp, and at the end speed after


@functools.lru_cache(maxsize=1)
def rotor():
    cfg = load_rotor_config()
    return build_lumped(cfg), tuple(default_unbalances(cfg))


@dataclass(frozen=True)
class SweepRun:
    start_rpm: float
    end_rpm: float
    rate_rpm_per_s: float
    fs_hz: float
    probes_um: np.ndarray         # (n, 8)
    shaft: np.ndarray             # (n, 4): lp_angle, lp_speed, hp_angle, hp_speed
    probe_names: tuple[str, ...]
    keyphasor: dict               # shaft -> (first_revolution, event times)

    @property
    def times(self) -> np.ndarray:
        return np.arange(len(self.shaft)) / self.fs_hz

    @property
    def angles(self) -> dict[str, np.ndarray]:
        return {"lp": self.shaft[:, 0], "hp": self.shaft[:, 2]}


@functools.lru_cache(maxsize=8)
def sweep(start_rpm: float, end_rpm: float, rate_rpm_per_s: float = 100.0, fs_hz: float = 5000.0,
          noise_um: float = 0.05, seed: int = 3, ratio: float = 1.5) -> SweepRun:
    """LP start -> end at the given rate (HP = ratio x LP), from the steady state at the
    start speed, with `HOLD_S` holds at both ends; probe noise `noise_um` RMS."""
    system, unb = rotor()
    w0 = start_rpm * RAD_S_PER_RPM
    sim = Simulator(system, unb, SimConfig(sample_rate_hz=fs_hz, initial_speed=(w0, ratio * w0),
                                           probe_noise_um_rms=noise_um, seed=seed))
    ss = unbalance_response(system, unb, [w0], ratio=ratio)
    q = ss.dof["1xLP"][0] + ss.dof["1xHP"][0]
    v = 1j * w0 * ss.dof["1xLP"][0] + 1j * ratio * w0 * ss.dof["1xHP"][0]
    sim.set_state(np.real(q), np.real(v))        # no start transient
    span = abs(end_rpm - start_rpm)
    n = int(round((2 * HOLD_S + span / rate_rpm_per_s) * fs_hz))
    t = np.arange(n) / fs_hz
    lp = start_rpm + math.copysign(1.0, end_rpm - start_rpm) \
        * np.clip(rate_rpm_per_s * (t - HOLD_S), 0.0, span)
    sp = np.column_stack([lp, ratio * lp]) * RAD_S_PER_RPM
    block = sim.run(n, sp)
    return SweepRun(start_rpm, end_rpm, rate_rpm_per_s, fs_hz, block.probes_um, block.shaft,
                    tuple(sim.probe_names), block.keyphasor)


def swept_response(run: SweepRun, order: str, times: np.ndarray) -> np.ndarray:
    """(len(times), 8) complex 0-pk probe response (um) of `order` along the run's speed
    path at the given times, from the envelope equation (module doc)."""
    key = (id(run), order)
    if key not in _ENVELOPES:
        _ENVELOPES[key] = (run, _envelope(run, order))
    tg, probes = _ENVELOPES[key][1]
    return np.column_stack([np.interp(times, tg, probes[:, c].real)
                            + 1j * np.interp(times, tg, probes[:, c].imag)
                            for c in range(probes.shape[1])])


_ENVELOPES: dict = {}     # (id(run), order) -> (run (keeps the id valid), (t, probes))


def _envelope(run: SweepRun, order: str) -> tuple[np.ndarray, np.ndarray]:
    """Crank-Nicolson solution of the envelope equation on a 5 ms grid: (t, probes um)."""
    system, unb = rotor()
    r = 0 if order == "1xLP" else 1
    stride = max(1, int(round(ENVELOPE_STEP_S * run.fs_hz)))
    tg = run.times[::stride]
    speeds = run.shaft[::stride][:, [1, 3]]
    accel = np.gradient(speeds, tg, axis=0)
    h = tg[1] - tg[0]
    nd = system.n_dof
    M, K, C = system.M, system.K, system.C
    minv = np.linalg.inv(M)
    force = force_pattern(system, unb, order[2:])
    start = speeds[0]
    ss = unbalance_response(system, unb, [start[0]], hp_speeds=[start[1]])
    y = np.concatenate([ss.dof[order][0], np.zeros(nd, complex)])
    out = np.empty((len(tg), nd), complex)
    out[0] = y[:nd]
    eye, a = np.eye(2 * nd), np.zeros((2 * nd, 2 * nd), complex)
    a[:nd, nd:] = np.eye(nd)
    b = np.zeros(2 * nd, complex)
    for k in range(len(tg) - 1):
        wl, wh = 0.5 * (speeds[k] + speeds[k + 1])
        wdot = 0.5 * (accel[k, r] + accel[k + 1, r])
        w = (wl, wh)[r]
        cg = C + wl * system.G["LP"] + wh * system.G["HP"]
        a[nd:, :nd] = -minv @ (K - w * w * M + 1j * w * cg + 1j * wdot * M)
        a[nd:, nd:] = -minv @ (2j * w * M + cg)
        b[nd:] = minv @ (force * (w * w - 1j * wdot))
        y = np.linalg.solve(eye - 0.5 * h * a, (eye + 0.5 * h * a) @ y + h * b)
        out[k + 1] = y[:nd]
    return tg, out @ system.probe_matrix.T * 1e6


def steady_state(order: str, lp_rad_s: np.ndarray, hp_rad_s: np.ndarray) -> np.ndarray:
    """(n, 8) complex 0-pk steady-state probe response (um) at the given shaft speeds."""
    system, unb = rotor()
    return unbalance_response(system, unb, lp_rad_s, hp_speeds=hp_rad_s).probes(order) * 1e6


def steady_state_peaks(order: str, channel: int, lp_lo: float, lp_hi: float,
                       ratio: float = 1.5) -> list[float]:
    """Amplitude peaks of the steady-state response at one probe, in the order's shaft
    r/min, HP = ratio x LP: local maxima that fall to the half-power level on both
    sides before rising higher (the criterion of rig_nodes.analysis.bode), refined to
    1e-3 r/min by a bounded scalar search."""
    system, unb = rotor()
    lp = np.arange(lp_lo, lp_hi, 2.0)

    def amp(lp_rpm):
        w = np.atleast_1d(lp_rpm) * RAD_S_PER_RPM
        return np.abs(unbalance_response(system, unb, w, ratio=ratio).probes(order)[:, channel])

    a = amp(lp)
    peaks, props = find_peaks(a, prominence=0.0)
    out = []
    for p, prom in zip(peaks, props["prominences"]):
        if prom < (1.0 - 1.0 / math.sqrt(2.0)) * a[p]:
            continue
        best = minimize_scalar(lambda x: -amp(x)[0], bounds=(lp[p - 1], lp[p + 1]),
                               method="bounded", options={"xatol": 1e-3}).x
        out.append(float(best) * (ratio if order == "1xHP" else 1.0))
    return out
