"""The modal-basis cache (rig_nodes.sim.basis_cache) and the lattice of basis speeds.

- a cached basis is the eigen-decomposition at its speeds, bit for bit, and a run
  gives the same samples with a cold cache, a warm one (no eigen-solve at all) and
  no disk cache;
- a moving rig rebases onto lattice nodes, a held setpoint onto its exact speeds;
- the truncated modes' residual as a series agrees with the exact sum over the
  truncated modes within its stated bound;
- unreadable tables are ignored and rewritten, the folder is bounded, concurrent
  writers leave a readable table.
"""

import multiprocessing
import os

import numpy as np
import pytest

from rig_nodes.model import RAD_S_PER_RPM, build_lumped, load_rotor_config
from rig_nodes.model.registry import build_model
from rig_nodes.model.unbalance import default_unbalances
from rig_nodes.sim import SimConfig, Simulator
from rig_nodes.sim import basis_cache as bc
from rig_nodes.sim.basis import Operators, modal_basis

RUNUP = (3000 * RAD_S_PER_RPM, 4500 * RAD_S_PER_RPM)


@pytest.fixture(scope="module")
def cfg():
    return load_rotor_config()


@pytest.fixture(scope="module")
def lumped(cfg):
    return build_lumped(cfg)


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    """A private cache folder and a process with no table in memory."""
    monkeypatch.setenv("RIG_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("RIG_CACHE_MAX_MB", raising=False)
    monkeypatch.setattr(bc, "_TABLES", {})
    return tmp_path / "cache" / bc.SUBDIR


def ramp(system, cfg, config=None, n=16000):
    sim = Simulator(system, default_unbalances(cfg), config or SimConfig(initial_speed=RUNUP))
    sim.set_setpoint(6000 * RAD_S_PER_RPM, 9000 * RAD_S_PER_RPM)
    return sim, sim.run(n)


def test_cached_basis_is_the_eigen_decomposition_at_its_speeds(lumped, cfg, cache_dir):
    ops = Operators(lumped, default_unbalances(cfg))
    table = bc.basis_table(ops, 600.0, 0.75)
    speeds = (312.75, 469.5)
    got = table.get(speeds)
    table.flush()
    bc._TABLES.clear()
    from_disk = bc.basis_table(ops, 600.0, 0.75).get(speeds)
    want = modal_basis(ops, *speeds, 600.0)
    for field in bc.ARRAY_FIELDS:
        assert np.array_equal(getattr(got, field), getattr(want, field)), field
        assert np.array_equal(getattr(from_disk, field), getattr(want, field)), field


def test_a_run_is_the_same_with_a_cold_a_warm_and_no_disk_cache(lumped, cfg, cache_dir,
                                                                 monkeypatch):
    cold_sim, cold = ramp(lumped, cfg)
    assert cold_sim.bases.solves == cold.rebases + 1 > 5      # every node new, + the initial
    bc._flush_all()
    bc._TABLES.clear()                                        # a new process: disk only
    warm_sim, warm = ramp(lumped, cfg)
    assert warm_sim.bases.solves == 0
    monkeypatch.setenv("RIG_CACHE_DIR", "")
    bc._TABLES.clear()
    none_sim, none = ramp(lumped, cfg)
    assert none_sim.bases.path is None
    for other in (warm, none):
        assert np.array_equal(other.probes_um, cold.probes_um)
        assert np.array_equal(other.forces_n, cold.forces_n)


def test_a_moving_rig_rebases_onto_the_lattice_and_a_held_one_onto_its_speeds(lumped, cfg,
                                                                              cache_dir):
    sim = Simulator(lumped, default_unbalances(cfg), SimConfig(initial_speed=RUNUP))
    target = np.array([3217.3, 4825.95]) * RAD_S_PER_RPM    # off the lattice
    sim.set_setpoint(*target)
    seen = []
    for _ in range(30):                                      # 3 s: ramp, then the lag settles
        sim.run(2000)
        seen.append(sim.basis.speeds.copy())
    spacing = sim.lattice
    moving = [s for s in seen[:5]]
    assert all(np.allclose(s / spacing, np.round(s / spacing), atol=1e-9) for s in moving)
    assert np.array_equal(seen[-1], target)                  # exact at the hold
    # the lattice node is within the tolerance of the speeds: the rebase took
    assert np.all(np.abs(sim.omega - sim.basis.speeds) <= sim.tol)


@pytest.mark.parametrize("model", ["lumped", "fe"])
def test_residual_series_agrees_with_the_exact_sum_within_its_bound(cfg, model):
    system = build_model(model, cfg)
    ops = Operators(system, default_unbalances(cfg))
    basis = modal_basis(ops, 4000 * RAD_S_PER_RPM, 6000 * RAD_S_PER_RPM, 600.0)
    reach = 2 * 15 * RAD_S_PER_RPM
    coef, terms = basis.residual_series(reach)
    assert 1 <= terms <= 6                       # truncated modes >= 600 Hz, reach 3 rad/s
    for r in range(2):
        # the residual's scale: sum of |T_t| / |z_t| (the bound's reference)
        z = 1j * basis.speeds[r] - basis.trunc_lam
        scale = np.abs(basis.trunc_out[:, :, r]) @ (1 / np.abs(z))
        for delta in (-reach, -0.3 * reach, 0.0, 0.7 * reach, reach):
            exact = basis.trunc_out[:, :, r] @ (1 / (1j * (basis.speeds[r] + delta)
                                                      - basis.trunc_lam))
            series = np.polynomial.polynomial.polyval(delta, coef[r, :terms])
            assert np.all(np.abs(series - exact) <= 1e-12 * scale + 1e-15 * np.abs(exact))
    # a reach as large as the truncated modes' distance: no series, exact sums
    assert basis.residual_series(1e5)[1] == 0


def test_unreadable_tables_are_ignored_and_rewritten(lumped, cfg, cache_dir):
    sim, first = ramp(lumped, cfg, n=4000)
    sim.bases.flush()
    path = sim.bases.path
    good = path.read_bytes()
    damages = {"truncated": good[:len(good) // 2], "garbage": b"\x00not a zip" * 100,
               "empty": b""}
    for what, data in damages.items():
        path.write_bytes(data)
        bc._TABLES.clear()
        again, block = ramp(lumped, cfg, n=4000)
        assert again.bases.solves == block.rebases + 1, what     # recomputed
        assert np.array_equal(block.probes_um, first.probes_um), what
        again.bases.flush()
        bc._TABLES.clear()
        assert ramp(lumped, cfg, n=4000)[0].bases.solves == 0, what   # rewritten whole


def test_a_table_with_inconsistent_fields_is_refused(lumped, cfg, cache_dir):
    sim, _ = ramp(lumped, cfg, n=4000)
    sim.bases.flush()
    with np.load(sim.bases.path) as data:
        fields = dict(data)
    fields["lam__data"] = fields["lam__data"][:-1]              # one value short
    with open(sim.bases.path, "wb") as f:
        np.savez(f, **fields)
    assert sim.bases._read() == {}
    fields["lam__data"] = np.full(fields["lam__data"].size + 1, np.nan, complex)
    with open(sim.bases.path, "wb") as f:
        np.savez(f, **fields)
    assert sim.bases._read() == {}


def test_the_folder_is_bounded_least_recently_used_first(lumped, cfg, cache_dir, monkeypatch):
    cache_dir.mkdir(parents=True)
    old = [cache_dir / f"old{i}.npz" for i in range(3)]
    for i, p in enumerate(old):
        p.write_bytes(b"x" * 400_000)
        os.utime(p, (1000.0 + i, 1000.0 + i))
    monkeypatch.setenv("RIG_CACHE_MAX_MB", "1.0")
    sim, _ = ramp(lumped, cfg, n=4000)
    sim.bases.flush()
    mine = sim.bases.path.stat().st_size
    assert mine < 1e6
    left = sorted(p.name for p in cache_dir.glob("*.npz"))
    total = sum(p.stat().st_size for p in cache_dir.glob("*.npz"))
    assert total <= 1e6
    assert sim.bases.path.name in left and "old0.npz" not in left     # oldest went first
    # a table over its share of the bound keeps its newest entries, none if one is too big
    monkeypatch.setenv("RIG_CACHE_MAX_MB", str(4 * mine / 2e6))
    sim.bases.new = 1
    sim.bases.flush()
    with np.load(sim.bases.path) as data:
        assert 0 < len(data["keys"]) < len(sim.bases.bases)
    assert sim.bases.path.stat().st_size <= mine / 2 + 10_000
    monkeypatch.setenv("RIG_CACHE_MAX_MB", "1e-6")
    sim.bases.path.unlink()
    sim.bases.new = 1
    sim.bases.flush()
    assert not sim.bases.path.exists()


def _writer(cache: str, speeds: list[tuple[float, float]]) -> None:
    os.environ["RIG_CACHE_DIR"] = cache
    cfg = load_rotor_config()
    table = bc.basis_table(Operators(build_lumped(cfg), default_unbalances(cfg)), 600.0, 0.75)
    for s in speeds:
        table.get(s)
        table.new = max(table.new, 1)
        table.flush()                                  # one replace per basis: many races


def test_concurrent_writers_leave_a_readable_table(lumped, cfg, cache_dir):
    ctx = multiprocessing.get_context("spawn")
    procs = [ctx.Process(target=_writer, args=(str(cache_dir.parent),
                                               [(0.75 * (10 * w + i), 0.75 * i)
                                                for i in range(10)]))
             for w in range(3)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
        assert p.exitcode == 0
    table = bc.basis_table(Operators(lumped, default_unbalances(cfg)), 600.0, 0.75)
    stored = table._read()
    assert len(stored) >= 10                          # at least the last writer's, whole
    for basis in stored.values():
        want = modal_basis(table.ops, basis.omega_lp, basis.omega_hp, 600.0)
        assert np.array_equal(basis.lam, want.lam)
    assert not list(cache_dir.glob(".tmp-*"))
