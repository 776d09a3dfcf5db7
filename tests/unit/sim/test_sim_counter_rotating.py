"""The simulator with a counter-rotating HP spool (HP speed < 0) against independent
methods: the frequency-domain unbalance response at constant speeds, an adaptive
Runge-Kutta integration of the physical equations while HP speeds up backward
(Ω̇ term of the unbalance force, signed gyroscopics), and keyphasor events where the
falling HP angle passes each multiple of 2π."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rig_nodes.model import (
    RAD_S_PER_RPM,
    Unbalance,
    build_lumped,
    load_rotor_config,
    unbalance_response,
)
from rig_nodes.model.unbalance import force_pattern
from rig_nodes.paths import CONFIG_DIR
from rig_nodes.sim import SimConfig, Simulator
from rig_nodes.sim.basis import output_matrix

UNB = [Unbalance("D2", 1e-4, 0.0), Unbalance("D4", 5e-5, 90.0)]


@pytest.fixture(scope="module")
def system():
    return build_lumped(load_rotor_config(CONFIG_DIR / "rotors" / "counter_rotating.yaml"))


def harmonic_fit(signal, psi_lp, psi_hp):
    """Complex amplitudes (A e^{iφ} of A cos(Ψ + φ), Ψ signed) of the 1×LP and 1×HP parts."""
    basis = np.column_stack([np.cos(psi_lp), np.sin(psi_lp), np.cos(psi_hp), np.sin(psi_hp)])
    coef, *_ = np.linalg.lstsq(basis, signal, rcond=None)
    return coef[0] - 1j * coef[1], coef[2] - 1j * coef[3]


@pytest.mark.parametrize("lp_rpm", [2276.4, 3000.0])      # a backward 1xHP critical, and off it
def test_steady_state_with_hp_backward_matches_frequency_domain(system, lp_rpm):
    w = lp_rpm * RAD_S_PER_RPM
    assert system.hp_speed(w) == pytest.approx(-1.5 * w)
    sim = Simulator(system, UNB, SimConfig(initial_speed=(w, -1.5 * w)))
    sim.set_setpoint(w, -1.5 * w)
    sim.run(int(4.0 * 20000))                       # the start transient dies out
    block = sim.run(4000)
    assert np.all(np.diff(block.shaft[:, 2]) < 0)    # HP angle falls: it turns about −x
    ref = unbalance_response(system, UNB, [w])
    psi_lp, psi_hp = block.shaft[:, 0], block.shaft[:, 2]
    outputs = np.hstack([block.probes_um * 1e-6, block.forces_n])
    expected = {"1xLP": np.concatenate([ref.probes("1xLP")[0], ref.bearing_forces("1xLP")[0]]),
                "1xHP": np.concatenate([ref.probes("1xHP")[0], ref.bearing_forces("1xHP")[0]])}
    for ch in range(outputs.shape[1]):
        lp, hp = harmonic_fit(outputs[:, ch], psi_lp, psi_hp)
        for got, want in ((lp, expected["1xLP"][ch]), (hp, expected["1xHP"][ch])):
            assert abs(got - want) < 1e-4 * abs(want), (ch, got, want)


def test_hp_speeding_up_backward_matches_runge_kutta(system):
    omega0 = np.array([3000.0, -4500.0]) * RAD_S_PER_RPM
    cfg = SimConfig(initial_speed=tuple(omega0), modal_cutoff_hz=None,
                    rebase_speed_step=0.5 * RAD_S_PER_RPM)
    sim = Simulator(system, UNB, cfg)
    alpha = np.array(cfg.max_accel) * np.array([1.0, -1.0])   # HP faster backward
    sim.set_setpoint(8000 * RAD_S_PER_RPM, -12000 * RAD_S_PER_RPM)
    block = sim.run(6000)
    t = block.times
    assert np.allclose(block.shaft[:, 3], omega0[1] + alpha[1] * t, rtol=1e-12)
    n = system.n_dof
    minv = np.linalg.inv(system.M)
    f_hat = [force_pattern(system, UNB, r) for r in ("LP", "HP")]

    def rhs(time, x):
        om = omega0 + alpha * time
        psi = omega0 * time + 0.5 * alpha * time * time
        # F = Re(U e^{iβ} b (Ω² − iΩ̇) e^{iΨ}): docs/conventions.md, either sign of Ω
        f = sum(np.real(f_hat[r] * (om[r] ** 2 - 1j * alpha[r]) * np.exp(1j * psi[r]))
                for r in range(2))
        q, qd = x[:n], x[n:]
        g = system.gyroscopic(om[0], om[1])
        return np.concatenate([qd, minv @ (f - system.K @ q - (system.C + g) @ qd)])

    sol = solve_ivp(rhs, (0, t[-1]), np.zeros(2 * n), method="DOP853", t_eval=t, rtol=1e-10,
                    atol=1e-14)
    ref = (output_matrix(system) @ sol.y).T
    out = np.hstack([block.probes_um * 1e-6, block.forces_n])
    for ch in range(ref.shape[1]):
        scale = np.abs(ref[:, ch]).max()
        assert np.abs(out[:, ch] - ref[:, ch]).max() < 2e-3 * scale, ch


def test_keyphasors_fire_where_each_angle_passes_a_multiple_of_two_pi(system):
    w = 3000 * RAD_S_PER_RPM
    sim = Simulator(system, UNB, SimConfig(initial_speed=(w, -1.5 * w)))
    sim.set_setpoint(w, -1.5 * w)
    blocks = [sim.run(1950) for _ in range(5)]       # 0.4875 s: 24.4 LP and 36.6 HP turns
    for _r, name, speed in ((0, "lp", w), (1, "hp", -1.5 * w)):
        times = np.concatenate([b.keyphasor[name][1] for b in blocks])
        firsts = [b.keyphasor[name][0] for b in blocks]
        turns = int(abs(speed) * 5 * 1950 / 20000 / (2 * math.pi))
        assert len(times) == turns
        counts = np.cumsum([0] + [len(b.keyphasor[name][1]) for b in blocks])
        assert firsts == counts[:-1].tolist()                     # revolution numbering
        # at constant speed Ψ = Ω t: event k at |Ψ| = 2π (k + 1)
        assert np.allclose(times * abs(speed), 2 * math.pi * np.arange(1, turns + 1),
                           rtol=0, atol=1e-6)
