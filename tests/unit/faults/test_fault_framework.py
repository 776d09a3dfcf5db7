"""The fault framework: specs checked like the rotor config, points found by name on
both models, and a run without an active fault bit-identical to the linear simulator."""

import math

import numpy as np
import pytest

from rig_nodes.errors import ConfigError, RigError
from rig_nodes.faults import KINDS, FaultSpec, check_spec, faults_from_data, parse_fault
from rig_nodes.faults.points import point_names, point_rows
from rig_nodes.model.config import load_rotor_config
from rig_nodes.model.registry import build_model
from rig_nodes.schedule import load_schedule, parse_schedule
from rig_nodes.sim import SimConfig, Simulator, drive


def run_blocks(system, unbalances, faults=None, seconds=1.0, cfg=None, after=None):
    cfg = cfg or SimConfig(probe_noise_um_rms=0.05, seed=5)
    sim = Simulator(system, unbalances, cfg, faults=faults)
    if after is not None:
        after(sim)
    schedule = load_schedule("runup")
    blocks = []
    while sim.time < seconds - 1e-9:
        blocks.append(sim.run(cfg.block_size, drive.block_setpoints(
            schedule, sim.time, cfg.block_size, cfg.dt)))
    return np.vstack([b.probes_um for b in blocks]), np.vstack([b.forces_n for b in blocks])


def test_no_active_fault_is_bit_identical(lumped_default):
    """A fault that starts after the run, one cleared before it starts, and faults=[]:
    the linear kernel alone runs, sample for sample (noise and rebases included)."""
    system, unbalances = lumped_default
    plain = run_blocks(system, unbalances)
    later = run_blocks(system, unbalances, [parse_fault("rub:clearance_um=5,offset_um=0@100")])
    cleared = run_blocks(system, unbalances, [parse_fault("coupling_misalignment@0.5")],
                         after=lambda sim: sim.set_faults([]))
    empty = run_blocks(system, unbalances, [])
    for other in (later, cleared, empty):
        assert np.array_equal(plain[0], other[0]) and np.array_equal(plain[1], other[1])


def test_samples_before_a_fault_starts_are_untouched(lumped_default):
    system, unbalances = lumped_default
    plain, _ = run_blocks(system, unbalances)
    faulted, _ = run_blocks(system, unbalances,
                            [parse_fault("unbalance_change:disc=D2,amount_g_mm=500@0.55")])
    start = round(0.55 * 20000)
    assert np.array_equal(plain[:start], faulted[:start])
    # 500 g mm at the run-up's 300 r/min: ~0.5 N, a response of tenths of a µm (the
    # noise is the same in both runs, so the difference is the fault's alone)
    assert np.abs(faulted[start + 2000:] - plain[start + 2000:]).max() > 0.05   # µm


def test_registry_lists_the_kinds_with_their_parameters():
    assert {"unbalance_change", "coupling_misalignment", "rub",
            "support_looseness"} <= set(KINDS)
    for kind in KINDS.values():
        d = kind.to_dict()
        assert d["source"] and d["signature"] and d["summary"]
        for p in d["params"]:
            assert {"name", "unit", "default", "meaning"} <= set(p)
            assert "range" in p or "choices" in p
            if "range" in p:
                low, high = p["range"]
                assert low <= p["default"] <= high
        assert check_spec(FaultSpec(kind.name)).params == {p.name: p.default
                                                           for p in kind.params}


@pytest.mark.parametrize("text, field, allowed", [
    ("rub:clearance_um=0", "rub.clearance_um = 0.0", ">= 1 and <= 10000 (um)"),
    ("rub:clearance_um=nan", "rub.clearance_um", ">= 1"),
    ("rub:friction=1e9", "rub.friction", "<= 1"),
    ("rub:frction=0.2", "rub.frction", "allowed: at, clearance_um"),
    ("rubb", "rubb.kind", "must be one of "),
    ("rub@3-2", "end_s", "> 3"),
    ("rub@-1", "time = '-1'", "START or START-END"),
    ("rub@1e9", "start_s", "<= 86400"),
    ("rub:clearance", "--fault", "not key=value"),
    ("", "--fault", "KIND[:key=value"),
    ("x" * 2000, "--fault", "KIND[:key=value"),
])
def test_bad_fault_text_names_field_value_and_range(text, field, allowed):
    with pytest.raises(RigError) as err:
        parse_fault(text)
    msg = str(err.value)
    assert field in msg and allowed in msg and "\n" not in msg


def test_schedule_faults_list():
    s = parse_schedule("""lp: {start: 1000, segments: [{kind: hold, duration: 2}]}
hp: {ratio: 1.5}
faults:
  - {kind: rub, start_s: 0.5, end_s: 1.5, at: D1, clearance_um: 30}
  - {kind: coupling_misalignment, start_s: 0}
""")
    assert [f.kind for f in s.faults] == ["rub", "coupling_misalignment"]
    assert s.faults[0].params["clearance_um"] == 30.0 and s.faults[0].end_s == 1.5
    assert s.faults[1].params["parallel_um"] == KINDS["coupling_misalignment"].params[0].default
    for bad, field in (([{"kind": "rub"}], "faults[0].start_s"),
                       ([{"kind": "rub", "start_s": 1, "clearance_um": -3}],
                        "faults[0].clearance_um"),
                       ("rub", "faults"), ([{"start_s": 0}] * 17, "faults")):
        with pytest.raises(ConfigError, match=field.replace("[", r"\[").replace("]", r"\]")):
            faults_from_data(bad)


def test_points_are_found_by_name_on_both_models(lumped_default):
    lumped, _ = lumped_default
    fe = build_model("fe", load_rotor_config())
    for system in (lumped, fe):
        names = point_names(system)
        assert {"D1", "D2", "D3", "D4", "B1", "B2", "B3", "B5", "B4.lp", "B4.hp", "C1", "C2",
                "probe:D1"} <= set(names)
        # A disc's rows pick its own (y, z, θy, θz); the coupling ends are on the LP rotor
        # a coupling length apart, so a rigid LP translation moves them alike.
        d2 = point_rows(system, "D2")
        assert np.allclose(d2 @ d2.T, np.eye(4))
        q = np.zeros(system.n_dof)           # the LP rotor translated rigidly
        lp = ("D1.", "D2.") if system.name == "lumped" else ("LP",)
        for i, label in enumerate(system.dof_labels):
            if label.startswith(lp) and label.endswith((".y", ".z")):
                q[i] = 1e-4 if label.endswith(".y") else 2e-4
        for end in ("C1", "C2"):
            assert np.allclose(point_rows(system, end) @ q, (1e-4, 2e-4, 0, 0))
        with pytest.raises(ConfigError, match="no such point.*allowed: D1"):
            point_rows(system, "D7", "rub.at")


def test_fe_model_takes_the_same_fault(lumped_default):
    """Misalignment by name on the FE model: a 2xLP line appears at 3000 r/min."""
    system = build_model("fe", load_rotor_config())
    cfg = load_rotor_config()
    from rig_nodes.model.unbalance import default_unbalances
    w = 3000 * 2 * math.pi / 60
    sim = Simulator(system, default_unbalances(cfg), SimConfig(initial_speed=(w, 1.5 * w)),
                    faults=[parse_fault("coupling_misalignment")])
    sim.set_setpoint(w, 1.5 * w)
    x = sim.run(20000).probes_um[10000:, 2]            # D2_x, the last 0.5 s
    t = np.arange(len(x)) / 20000.0
    two_x = abs(2 * np.mean(x * np.exp(-2j * np.pi * 100.0 * t)))
    one_x = abs(2 * np.mean(x * np.exp(-2j * np.pi * 50.0 * t)))
    assert two_x > 0.1 * one_x > 0


def test_own_basis_for_a_stiff_contact_agrees(lumped_default, monkeypatch):
    """The lagged static residual (the linear kernel's 8 kept modes) and the fallback a
    too stiff contact gets (every mode, its own eigen-solve) give the same rub."""
    import rig_nodes.sim.faulted as faulted
    system, unbalances = lumped_default
    w = 3000 * 2 * math.pi / 60

    def probes():
        sim = Simulator(system, unbalances, SimConfig(initial_speed=(w, 1.5 * w)),
                        faults=[parse_fault("rub:clearance_um=20,offset_um=0,friction=0.2")])
        sim.set_setpoint(w, 1.5 * w)
        return sim.run(10000).probes_um, len(sim.faults.lam)

    residual, k_residual = probes()
    monkeypatch.setattr(faulted, "MAX_RESIDUAL_GAIN", -1.0)
    full, k_full = probes()
    assert (k_residual, k_full) == (8, 16)
    assert np.abs(full - residual).max() < 2e-3 * np.abs(full).max()


def test_rub_on_the_fe_model_touches(lumped_default):
    """A contact (reads u) on the FE model: the probe at the rub never goes far beyond
    the clearance, while without the casing it swings wider."""
    cfg = load_rotor_config()
    system = build_model("fe", cfg)
    from rig_nodes.model.unbalance import default_unbalances
    w = 3500 * 2 * math.pi / 60
    out = {}
    for name, faults in (("free", None), ("rub", [parse_fault(
            "rub:at=probe:D2,clearance_um=10,offset_um=0,stiffness_n_per_m=1e7")])):
        sim = Simulator(system, default_unbalances(cfg), SimConfig(initial_speed=(w, 1.5 * w)),
                        faults=faults)
        sim.set_setpoint(w, 1.5 * w)
        p = sim.run(10000).probes_um[5000:, 2:4]
        out[name] = np.hypot(p[:, 0], p[:, 1]).max()
    assert out["free"] > 15.0
    assert out["rub"] < 0.8 * out["free"]
