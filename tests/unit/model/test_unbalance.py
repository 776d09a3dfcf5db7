"""Unbalance response of the default dual rotor: batched sweep vs independent methods."""

import numpy as np
import pytest

from rig_nodes.model import (
    RAD_S_PER_RPM,
    Unbalance,
    build_lumped,
    load_rotor_config,
    unbalance_response,
)
from rig_nodes.model.modal import state_matrix

UNB = [Unbalance("D1", 2e-4, 40.0), Unbalance("D2", 1e-4, 0.0), Unbalance("D4", 5e-5, 90.0)]


@pytest.fixture(scope="module")
def system():
    return build_lumped(load_rotor_config())


@pytest.fixture(scope="module")
def speeds():
    return np.sort(np.random.default_rng(7).uniform(200, 8000, 25)) * RAD_S_PER_RPM


def direct(system, w, omega_lp, omega_hp, discs):
    """One-speed complex solve written out from the equation of motion."""
    f = np.zeros(16, complex)
    for u in UNB:
        if u.disc in discs:
            i = 4 * (int(u.disc[1]) - 1)
            f[i] = u.amount * w**2 * np.exp(1j * np.radians(u.phase_deg))
            f[i + 1] = -1j * f[i]
    g = omega_lp * system.G["LP"] + omega_hp * system.G["HP"]
    z = system.K - w**2 * system.M + 1j * w * (system.C + g)
    return np.linalg.solve(z, f)


def modal_superposition(system, w, omega_lp, omega_hp, f):
    """Independent route: expansion over the first-order (state-space) modes,
    x̂ = Σ_r φ_r (ψ_rᵀ b) / (iω − λ_r) with left/right eigenvectors of A."""
    a = state_matrix(system, omega_lp, omega_hp)
    lam, right = np.linalg.eig(a)
    left = np.linalg.inv(right)                         # rows: ψ_rᵀ, ψ_rᵀ φ_s = δ_rs
    b = np.concatenate([np.zeros(16), np.linalg.solve(system.M, f)])
    return (right @ ((left @ b) / (1j * w - lam)))[:16]


def test_sweep_equals_direct_solve_at_random_speeds(system, speeds):
    res = unbalance_response(system, UNB, speeds)
    for k, w in enumerate(speeds):
        assert np.allclose(res.dof["1xLP"][k], direct(system, w, w, 1.5 * w, ("D1", "D2")),
                           rtol=1e-10, atol=0)
        assert np.allclose(res.dof["1xHP"][k],
                           direct(system, 1.5 * w, w, 1.5 * w, ("D3", "D4")), rtol=1e-10, atol=0)


def test_sweep_agrees_with_modal_superposition(system, speeds):
    res = unbalance_response(system, UNB, speeds)
    for k, w in enumerate(speeds[::5]):
        f = np.zeros(16, complex)
        f[0] = 2e-4 * w**2 * np.exp(1j * np.radians(40.0))
        f[1] = -1j * f[0]
        f[4] = 1e-4 * w**2
        f[5] = -1j * f[4]
        q = modal_superposition(system, w, w, 1.5 * w, f)
        assert np.allclose(res.dof["1xLP"][5 * k], q, rtol=1e-7,
                           atol=1e-9 * np.abs(q).max())


def test_bearing_forces_balance_the_unbalance_and_inertia(system, speeds):
    """Linear momentum of both rotors: Σ ground support forces = F_unb + ω² Σ m Q
    (B4 is internal and cancels)."""
    res = unbalance_response(system, UNB, speeds)
    names = res.bearing_names()
    ground = [i for i, n in enumerate(names) if not n.startswith("B4")]
    masses = np.array([d.mass for d in system.discs.values()])
    for order, discs in (("1xLP", ("D1", "D2")), ("1xHP", ("D3", "D4"))):
        w = res.excitation_speed(order)
        fb = res.bearing_forces(order)
        q = res.dof[order]
        for axis, col in (("y", 0), ("z", 1)):
            sum_b = sum(fb[:, i] for i in ground if names[i].endswith(axis))
            f_unb = sum(u.amount * np.exp(1j * np.radians(u.phase_deg)) * (1 if col == 0 else -1j)
                        for u in UNB if u.disc in discs) * w**2
            inertia = w**2 * (q[:, col::4] @ masses)
            assert np.allclose(sum_b, f_unb + inertia, rtol=1e-8, atol=1e-9 * np.abs(sum_b).max())


def test_lp_and_hp_parts_are_separate(system, speeds):
    only_lp = unbalance_response(system, UNB[:2], speeds)
    only_hp = unbalance_response(system, UNB[2:], speeds)
    both = unbalance_response(system, UNB, speeds)
    assert np.array_equal(both.dof["1xLP"], only_lp.dof["1xLP"])
    assert np.array_equal(both.dof["1xHP"], only_hp.dof["1xHP"])
    assert not only_lp.dof["1xHP"].any() and not only_hp.dof["1xLP"].any()


def test_probe_channels_and_units(system, speeds):
    res = unbalance_response(system, UNB, speeds)
    assert res.probe_names() == ["D1_x", "D1_y", "D2_x", "D2_y", "D3_x", "D3_y", "D4_x", "D4_y"]
    b = res.bode("D3_x", "1xHP")
    z = res.probes("1xHP")[:, 4]
    assert np.allclose(b["amplitude_0pk"], np.abs(z) * 1e6)           # µm
    assert np.allclose(b["phase_lag_deg"], np.mod(-np.degrees(np.angle(z)), 360))
    # Isotropic rotor, forward response: the y probe lags the x probe by 90°.
    zy = res.probes("1xHP")[:, 5]
    assert np.allclose(zy, -1j * z, rtol=1e-6, atol=1e-6 * np.abs(z).max())
