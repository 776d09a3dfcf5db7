"""The time-domain simulator against independent methods.

- steady state at constant speed vs the frequency-domain unbalance response
  (0.1 % amplitude, 0.1° phase: we get ~1e-9);
- a run-up at constant angular acceleration vs an adaptive Runge-Kutta
  (DOP853) integration of the physical equations, including the Ω̇ term of
  the unbalance force and the speed-following gyroscopic matrix;
- free decay vs the modal frequencies and damping ratios.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares

from rig_nodes.model import (
    RAD_S_PER_RPM,
    Unbalance,
    build_lumped,
    load_rotor_config,
    modal_analysis,
    unbalance_response,
)
from rig_nodes.model.unbalance import force_pattern
from rig_nodes.sim import SimConfig, Simulator
from rig_nodes.sim.basis import output_matrix

UNB = [Unbalance("D2", 1e-4, 0.0), Unbalance("D1", 5e-5, 60.0), Unbalance("D4", 5e-5, 90.0)]


@pytest.fixture(scope="module")
def system():
    return build_lumped(load_rotor_config())


def harmonic_fit(signal, psi_lp, psi_hp):
    """Complex amplitudes (A e^{iφ} of A cos(Ψ + φ)) of the 1×LP and 1×HP parts."""
    basis = np.column_stack([np.cos(psi_lp), np.sin(psi_lp), np.cos(psi_hp), np.sin(psi_hp)])
    coef, *_ = np.linalg.lstsq(basis, signal, rcond=None)
    return coef[0] - 1j * coef[1], coef[2] - 1j * coef[3]


@pytest.mark.parametrize("lp_rpm", [1500.0, 3528.0, 4524.0, 6000.0])
@pytest.mark.parametrize("cutoff", [600.0, None])
def test_steady_state_matches_frequency_domain(system, lp_rpm, cutoff):
    w = lp_rpm * RAD_S_PER_RPM
    sim = Simulator(system, UNB, SimConfig(initial_speed=(w, 1.5 * w), modal_cutoff_hz=cutoff))
    sim.set_setpoint(w, 1.5 * w)
    sim.run(int(4.0 * 20000))                       # let the start transient die out (ζω ≈ 10/s)
    block = sim.run(4000)
    ref = unbalance_response(system, UNB, [w])
    psi_lp, psi_hp = block.shaft[:, 0], block.shaft[:, 2]
    outputs = np.hstack([block.probes_um * 1e-6, block.forces_n])
    expected = {"1xLP": np.concatenate([ref.probes("1xLP")[0], ref.bearing_forces("1xLP")[0]]),
                "1xHP": np.concatenate([ref.probes("1xHP")[0], ref.bearing_forces("1xHP")[0]])}
    for ch in range(outputs.shape[1]):
        lp, hp = harmonic_fit(outputs[:, ch], psi_lp, psi_hp)
        for got, want in ((lp, expected["1xLP"][ch]), (hp, expected["1xHP"][ch])):
            assert abs(got) == pytest.approx(abs(want), rel=1e-3)
            assert abs(np.degrees(np.angle(got / want))) < 0.1
            assert abs(got - want) < 1e-6 * abs(want)      # what it really achieves


def physical_rhs(system, alpha, omega0):
    """ẋ of the physical equations with Ω(t) = Ω0 + α t on both shafts."""
    n = system.n_dof
    minv = np.linalg.inv(system.M)
    f_hat = [force_pattern(system, UNB, r) for r in ("LP", "HP")]

    def rhs(t, x):
        om = omega0 + alpha * t
        psi = omega0 * t + 0.5 * alpha * t * t
        f = np.zeros(n)
        for r in range(2):
            w = (om[r] ** 2 - 1j * alpha[r]) * np.exp(1j * psi[r])
            f += np.real(f_hat[r] * w)
        q, qd = x[:n], x[n:]
        g = system.gyroscopic(om[0], om[1])
        return np.concatenate([qd, minv @ (f - system.K @ q - (system.C + g) @ qd)])
    return rhs


def test_runup_matches_an_adaptive_runge_kutta_integration(system):
    """Both shafts accelerate at their drive limit from 3000/4500 r/min for 0.4 s."""
    omega0 = np.array([3000.0, 4500.0]) * RAD_S_PER_RPM
    cfg = SimConfig(initial_speed=tuple(omega0), modal_cutoff_hz=None,
                    rebase_speed_step=0.5 * RAD_S_PER_RPM)
    sim = Simulator(system, UNB, cfg)
    alpha = np.array(cfg.max_accel)
    sim.set_setpoint(8000 * RAD_S_PER_RPM, 12000 * RAD_S_PER_RPM)   # far above: rate-limited
    n = 8000
    block = sim.run(n)
    assert block.rebases > 5
    t = block.times
    assert np.allclose(block.shaft[:, 1], omega0[0] + alpha[0] * t, rtol=1e-12)
    assert np.allclose(block.shaft[:, 2], omega0[1] * t + 0.5 * alpha[1] * t**2, rtol=1e-9)
    sol = solve_ivp(physical_rhs(system, alpha, omega0), (0, t[-1]), np.zeros(32),
                    method="DOP853", t_eval=t, rtol=1e-10, atol=1e-14)
    ref = (output_matrix(system) @ sol.y).T
    sim_out = np.hstack([block.probes_um * 1e-6, block.forces_n])
    for ch in range(ref.shape[1]):
        scale = np.abs(ref[:, ch]).max()
        # Remaining difference: the gyroscopic matrix frozen between rebases.
        assert np.abs(sim_out[:, ch] - ref[:, ch]).max() < 2e-3 * scale, ch


def test_quasi_static_high_modes_change_a_runup_little(system):
    """Modal cutoff 600 Hz vs every mode integrated, same run-up."""
    omega0 = (3000 * RAD_S_PER_RPM, 4500 * RAD_S_PER_RPM)
    runs = []
    for cutoff in (600.0, None):
        sim = Simulator(system, UNB, SimConfig(initial_speed=omega0, modal_cutoff_hz=cutoff))
        sim.set_setpoint(6000 * RAD_S_PER_RPM, 9000 * RAD_S_PER_RPM)
        sim.run(20000)
        runs.append(sim.run(20000))
    a, b = runs
    assert np.abs(a.probes_um - b.probes_um).max() < 1e-3 * np.abs(b.probes_um).max()
    assert np.abs(a.forces_n - b.forces_n).max() < 5e-3 * np.abs(b.forces_n).max()


def decay_fit(t, y, f0, z0):
    def resid(p):
        a, b, f, z = p
        wd = 2 * math.pi * f
        sigma = z * wd / math.sqrt(1 - z * z)
        return np.exp(-sigma * t) * (a * np.cos(wd * t) + b * np.sin(wd * t)) - y
    sol = least_squares(resid, [y[0], 0.0, f0, z0], x_scale=[abs(y[0]), abs(y[0]), 1, 0.01])
    return sol.x[2], sol.x[3]


@pytest.mark.parametrize("mode_index", [1, 3, 5])
def test_free_decay_reproduces_modal_frequency_and_damping(system, mode_index):
    w = 2000 * RAD_S_PER_RPM
    modes = modal_analysis(system, w, 1.5 * w).modes
    m = modes[mode_index]
    sim = Simulator(system, [], SimConfig(initial_speed=(w, 1.5 * w)))
    sim.set_setpoint(w, 1.5 * w)
    shape = m.shape
    lam = m.eigenvalue
    # A pure mode: x(0) = 2 Re(φ), ẋ(0) = 2 Re(λ φ).
    sim.set_state(2 * np.real(shape) * 1e-5, 2 * np.real(lam * shape) * 1e-5)
    block = sim.run(int(0.5 * 20000))
    probe = np.argmax(np.abs(system.probe_matrix @ shape))
    f, z = decay_fit(block.times, block.probes_um[:, probe], m.frequency_hz, m.damping_ratio)
    assert f == pytest.approx(m.frequency_hz, rel=1e-4)
    assert z == pytest.approx(m.damping_ratio, rel=1e-3)
