"""Independent integration of a faulted rotor: the physical equations with solve_ivp.

    M q̈ + (C + Ω_LP G_LP + Ω_HP G_HP) q̇ + K q = Re Σ_r F̂_r Ω_r² e^{iΩ_r t} + Σ Rᵀ f(R q, R q̇, t)

at constant speeds (Ψ_r = Ω_r t), DOP853 with tight tolerances, from the linear
steady state at t = 0 -- no modes, no truncation, no exponential stepping: what
the fault integrator (rig_nodes/sim/faulted.py) must agree with.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from rig_nodes.faults.registry import KINDS
from rig_nodes.model.unbalance import force_pattern
from rig_nodes.sim import SimConfig, Simulator


def steady_state(system, unbalances, omega) -> tuple[np.ndarray, np.ndarray]:
    """q, q̇ of the linear unbalance response at t = 0 (exact, frequency domain)."""
    q = np.zeros(system.n_dof)
    qd = np.zeros(system.n_dof)
    g = omega[0] * system.G["LP"] + omega[1] * system.G["HP"]
    for r, w in enumerate(omega):
        f_hat = force_pattern(system, unbalances, ("LP", "HP")[r]) * w**2
        z = system.K - w**2 * system.M + 1j * w * (system.C + g)
        x = np.linalg.solve(z, f_hat)
        q += x.real
        qd += np.real(1j * w * x)
    return q, qd


def reference_probes(system, unbalances, specs, omega, t_end, fs, t_from,
                     rtol=1e-9, atol=1e-13):
    """Probe samples (m) at k/fs for t_from <= t < t_end."""
    n = system.n_dof
    forces = [KINDS[s.kind].build(system, s.params, "ref") for s in specs]
    funcs = [KINDS[s.kind].force for s in specs]
    states = [np.zeros(max(f.state_size, 1)) for f in forces]
    minv = np.linalg.inv(system.M)
    g = omega[0] * system.G["LP"] + omega[1] * system.G["HP"]
    a_q, a_v = -minv @ system.K, -minv @ (system.C + g)
    f_hat = [force_pattern(system, unbalances, r) * w**2 for r, w in zip(("LP", "HP"), omega)]
    om = np.array(omega, dtype=float)
    wdot = np.zeros(2)
    outs = [np.zeros(len(f.rows)) for f in forces]

    def rhs(t, x):
        q, qd = x[:n], x[n:]
        f = np.real(f_hat[0] * np.exp(1j * om[0] * t) + f_hat[1] * np.exp(1j * om[1] * t))
        psi = om * t
        for s, frc, fn, st, out in zip(specs, forces, funcs, states, outs):
            if s.active(t):
                fn(frc.values, st, t, frc.rows @ q, frc.rows @ qd, psi, om, wdot, out)
                f = f + frc.rows.T @ out
        return np.concatenate([qd, a_q @ q + a_v @ qd + minv @ f])

    q0, qd0 = steady_state(system, unbalances, omega)
    t_eval = np.arange(round(t_from * fs), round(t_end * fs)) / fs
    sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([q0, qd0]), method="DOP853",
                    t_eval=t_eval, rtol=rtol, atol=atol)
    assert sol.success, sol.message
    return (system.probe_matrix @ sol.y[:n]).T


def simulator_probes(system, unbalances, specs, omega, t_end, fs, t_from):
    """The rig's simulator (linear kernel + fault integrator) from the same state."""
    cfg = SimConfig(sample_rate_hz=fs, initial_speed=tuple(omega))
    sim = Simulator(system, unbalances, cfg, faults=specs)
    sim.set_setpoint(*omega)
    q0, qd0 = steady_state(system, unbalances, omega)
    sim.set_state(q0, qd0)
    block = sim.run(round(t_end * fs))
    return block.probes_um[round(t_from * fs):] * 1e-6


def lines(x: np.ndarray, fs: float, freqs) -> np.ndarray:
    """0-pk amplitude of each column at each frequency (an integer number of cycles
    in the record: exact DFT bins, rectangular window)."""
    t = np.arange(len(x)) / fs
    return np.array([[abs(2 * np.mean(col * np.exp(-2j * np.pi * f * t))) for col in x.T]
                     for f in freqs])
