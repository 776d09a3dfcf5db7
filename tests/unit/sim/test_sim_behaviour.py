"""Simulator bookkeeping: determinism, block invariance, drive, keyphasor, sensors, config."""

import math

import numpy as np
import pytest

from rig_nodes.errors import ConfigError
from rig_nodes.model import RAD_S_PER_RPM, build_lumped, default_unbalances, load_rotor_config
from rig_nodes.sim import SimConfig, Simulator, sim_config


@pytest.fixture(scope="module")
def setup():
    cfg = load_rotor_config()
    return build_lumped(cfg), default_unbalances(cfg)


def runup(setup, blocks, **cfg):
    system, unb = setup
    sim = Simulator(system, unb, sim_config({"lp_initial_rpm": 2000, "hp_initial_rpm": 3000,
                                              "probe_noise_um_rms": 0.5,
                                              "probe_runout_um_0pk": 2.0, "seed": 7, **cfg}))
    sim.set_setpoint(4000 * RAD_S_PER_RPM, 6000 * RAD_S_PER_RPM)
    parts = [sim.run(n) for n in blocks]
    return sim, parts


def cat(parts, attr):
    return np.concatenate([getattr(p, attr) for p in parts])


def test_same_config_and_seed_give_bit_identical_output(setup):
    cut = [137] * 87 + [81]
    _, first = runup(setup, cut)
    _, again = runup(setup, cut)
    for attr in ("probes_um", "forces_n", "shaft"):
        assert np.array_equal(cat(first, attr), cat(again, attr))


def test_cutting_a_run_into_blocks_changes_nothing_but_rounding(setup):
    """Refreshes, rebases, noise and keyphasors are tied to the global sample
    index; only the BLAS summation order of the output product depends on the
    block length (last-bit differences)."""
    _, whole = runup(setup, [12000])
    sim, pieces = runup(setup, [137] * 87 + [81])
    assert sum(p.rebases for p in pieces) == whole[0].rebases > 3
    assert np.array_equal(cat(whole, "shaft"), cat(pieces, "shaft"))
    for attr in ("probes_um", "forces_n"):
        a, b = cat(whole, attr), cat(pieces, attr)
        assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max()
    for shaft in ("lp", "hp"):
        times = np.concatenate([p.keyphasor[shaft][1] for p in pieces])
        assert np.array_equal(times, whole[0].keyphasor[shaft][1])
        firsts = [p.keyphasor[shaft][0] for p in pieces]
        counts = [len(p.keyphasor[shaft][1]) for p in pieces]
        assert firsts == list(np.cumsum([0] + counts[:-1]))


def test_another_seed_changes_only_the_sensor_noise(setup):
    _, a = runup(setup, [4000], probe_runout_um_0pk=0.0)
    _, b = runup(setup, [4000], probe_runout_um_0pk=0.0, seed=8)
    assert np.array_equal(a[0].forces_n, b[0].forces_n)
    diff = a[0].probes_um - b[0].probes_um          # two independent N(0, 0.5²) draws
    assert diff.std() == pytest.approx(0.5 * math.sqrt(2), rel=0.05)


def test_drive_follows_acceleration_limit_then_time_constant(setup):
    system, unb = setup
    cfg = SimConfig(initial_speed=(0.0, 0.0), time_constant=(0.2, 0.2),
                    max_accel=(200 * RAD_S_PER_RPM, 300 * RAD_S_PER_RPM))
    sim = Simulator(system, unb, cfg)
    target = 1000 * RAD_S_PER_RPM
    sim.set_setpoint(target, 1.5 * target)
    b = sim.run(int(10 * cfg.sample_rate_hz))
    t, lp = b.times, b.shaft[:, 1]
    # Rate-limited while (target − Ω)/τ exceeds the limit ...
    limited = (target - lp) / 0.2 > 200 * RAD_S_PER_RPM
    assert np.allclose(np.diff(lp[limited])[:-1], 200 * RAD_S_PER_RPM * cfg.dt, rtol=1e-9)
    # ... then exponential approach with τ = 0.2 s.
    k0 = np.argmin(limited)
    gap = target - lp[k0:]
    tail = gap[:int(1.0 * cfg.sample_rate_hz)]
    rate = -np.polyfit(t[k0:k0 + len(tail)], np.log(tail), 1)[0]
    assert rate == pytest.approx(1 / 0.2, rel=1e-3)
    assert lp[-1] == pytest.approx(target, rel=1e-9)


def test_keyphasor_events_fall_on_whole_turns(setup):
    system, unb = setup
    w = 3000 * RAD_S_PER_RPM
    sim = Simulator(system, unb, SimConfig(initial_speed=(w, 1.5 * w)))
    sim.set_setpoint(w, 1.5 * w)
    b = sim.run(20000)
    for shaft, speed in (("lp", w), ("hp", 1.5 * w)):
        first, times = b.keyphasor[shaft]
        assert first == 0
        expected = 2 * math.pi * np.arange(1, len(times) + 1) / speed
        assert np.allclose(times, expected, rtol=0, atol=1e-12)
        assert len(times) == int(speed * b.n * b.dt / (2 * math.pi))


def test_runout_is_a_once_and_twice_per_turn_pattern(setup):
    system, unb = setup
    w = 1200 * RAD_S_PER_RPM
    base = dict(initial_speed=(w, 1.5 * w))
    clean = Simulator(system, [], SimConfig(**base))
    dirty = Simulator(system, [], SimConfig(**base, probe_runout_um_0pk=3.0, probe_gain=1.2))
    for s in (clean, dirty):
        s.set_setpoint(w, 1.5 * w)
    a, b = clean.run(4000), dirty.run(4000)
    assert not a.probes_um.any()
    r = b.probes_um[:, 0]                                   # D1_x, on the LP rotor
    psi = b.shaft[:, 0]
    basis = np.column_stack([np.cos(psi), np.sin(psi), np.cos(2 * psi), np.sin(2 * psi)])
    coef, res, *_ = np.linalg.lstsq(basis, r, rcond=None)
    assert np.hypot(*coef[:2]) == pytest.approx(3.0) and np.hypot(*coef[2:]) == pytest.approx(3.0)
    assert np.abs(basis @ coef - r).max() < 1e-9


def test_bad_parameters_are_named():
    with pytest.raises(ConfigError, match=r"simulator\.sample_rate_hz = -1: must be"):
        sim_config({"sample_rate_hz": -1})
    with pytest.raises(ConfigError, match=r"simulator\.block_size = 1\.5: must be an integer"):
        sim_config({"block_size": 1.5})
    with pytest.raises(ConfigError, match=r"simulator\.sample_rate: unknown key"):
        sim_config({"sample_rate": 10000})
    with pytest.raises(ConfigError, match=r"probe_noise_um_rms = nan"):
        sim_config({"probe_noise_um_rms": float("nan")})


def test_setpoints_must_be_finite(setup):
    system, unb = setup
    sim = Simulator(system, unb)
    with pytest.raises(ValueError, match="finite"):
        sim.set_setpoint(float("nan"), 0.0)
    with pytest.raises(ValueError, match="non-negative"):
        sim.run(10, np.full((10, 2), -1.0))
