"""intershaft_bearing: the rolling-element B4 in the simulator, against DOP853 and its
signature (varying-compliance line at n x cage speed, LP/HP combination lines)."""

import math

import numpy as np
import pytest
from dop853_faulted import bearing_fault, integrate
from fault_runs import FS, dwell, line_amplitudes, lumped, split_lines
from scipy.optimize import fsolve

from rig_nodes.errors import ConfigError
from rig_nodes.faults import FaultSpec, check_spec
from rig_nodes.faults.intershaft_bearing import PARAMS, build, force
from rig_nodes.faults.registry import KINDS

F_LP, F_HP = 50.0, 68.5            # Hz: HP/LP = 1.37, so no two lines below coincide
SECONDS, SETTLE = 1.0, 0.4         # the run and the start-up transient left out
RHO = 7.94 / 54.0


def cage_hz(inner: float, outer: float) -> float:
    return 0.5 * (inner * (1 - RHO) + outer * (1 + RHO))


LINES = {"1xLP": F_LP, "1xHP": F_HP, "1xHP-1xLP": F_HP - F_LP, "1xLP+1xHP": F_LP + F_HP,
         "2xLP": 2 * F_LP, "2xHP": 2 * F_HP, "VC": 12 * cage_hz(F_LP, F_HP)}


@pytest.fixture(scope="module")
def runs():
    faulted, spec = dwell("intershaft_bearing", {}, F_LP, F_HP, SECONDS)
    healthy, _ = dwell(None, {}, F_LP, F_HP, SECONDS)
    times = np.arange(len(faulted)) / FS
    return faulted, healthy, times, spec


def test_kind_parameters_and_refusals():
    kind = KINDS["intershaft_bearing"]
    names = [p.name for p in kind.params]
    assert names == [p.name for p in PARAMS]
    assert {"clearance_um", "elements", "contact_stiffness", "inner_ring"} <= set(names)
    with pytest.raises(ConfigError, match="element_diameter_mm.*pitch_diameter_mm"):
        check_spec(FaultSpec("intershaft_bearing", {"element_diameter_mm": 60.0}))
    with pytest.raises(ConfigError, match="elements"):
        check_spec(FaultSpec("intershaft_bearing", {"elements": 40}))
    with pytest.raises(ConfigError, match="clearance_um"):
        check_spec(FaultSpec("intershaft_bearing", {"clearance_um": -1.0}))
    with pytest.raises(ConfigError, match="inner_ring"):
        check_spec(FaultSpec("intershaft_bearing", {"inner_ring": "IP"}))


def test_default_contact_keeps_the_healthy_stiffness_at_the_weight():
    """The documented calibration: at the rotor's static equilibrium on the ball set, the
    tangent stiffness along the load line is the healthy k_z of B4 (so the critical
    speeds stay near Table 1's), the load through B4 is the rotor's share of ~50 N."""
    system, _ = lumped()
    spec = check_spec(FaultSpec("intershaft_bearing", {}))
    ff = build(system, spec.params, "test")
    rows, p = ff.rows, ff.values
    out = np.empty(2)

    def fault(q, psi):
        u = rows @ q
        force(p, np.zeros(1), 0.0, u, np.zeros(2), psi, np.zeros(2), np.zeros(2), out)
        return out.copy()

    b4 = next(e for e in system.elements if e.name == "B4")
    stiffness, loads = [], []
    # an element on / between the load line; both rings at one angle: the cage's too
    for cage in (math.pi / 2, math.pi / 2 + math.pi / 12):
        psi = np.array([cage, cage])
        q = fsolve(lambda q, psi=psi: system.K @ q - rows.T @ fault(q, psi),
                   np.zeros(system.n_dof), xtol=1e-13)
        h = 1e-9
        dq = np.linalg.pinv(rows) @ np.array([0.0, h])
        k = b4.kz - (fault(q + dq, psi)[1] - fault(q - dq, psi)[1]) / (2 * h)
        stiffness.append(k)
        loads.append(-(fault(q, psi)[1] - b4.kz * (rows @ q + p[8:10])[1]))
    assert np.mean(stiffness) == pytest.approx(b4.kz, rel=0.03)
    assert np.mean(loads) == pytest.approx(50.6, rel=0.03)


def test_matches_dop853_of_the_physical_equations(runs):
    """Main spectral lines (>= 1 % of a probe's largest) within 0.5 % of DOP853 (rtol
    1e-8, atol 1e-12: tightening to 1e-10 / 1e-14 moves every line below by < 3e-5); the
    weak ones, such as the VC line at 727 Hz (27 samples a period, 1e-4 of 1x), within
    3 %: the scheme's force interpolation (AB2)."""
    faulted, _, times, spec = runs
    system, unbalances = lumped()
    q = integrate(system, unbalances, 2 * np.pi * F_LP, 2 * np.pi * F_HP,
                  bearing_fault(system, spec.params), times[-1] + 1e-9, times,
                  rtol=1e-8, atol=1e-12)
    reference = (system.probe_matrix @ q.T).T * 1e6
    sel = times >= SETTLE
    a = line_amplitudes(faulted[sel], times[sel], list(LINES.values()))
    b = line_amplitudes(reference[sel], times[sel], list(LINES.values()))
    err = a / b - 1
    main, weak = split_lines(b)
    for i, name in enumerate(LINES):
        assert np.abs(err[i][main[i]]).max(initial=0.0) < 0.005, (name, err[i], b[i])
        assert np.abs(err[i][weak[i]]).max(initial=0.0) < 0.03, (name, err[i], b[i])
    # the combination lines are main lines of some probe, compared at 0.5 %
    assert all(main[i].any() for i, name in enumerate(LINES) if name != "VC")
    print({name: float(np.abs(err[i]).max()) for i, name in enumerate(LINES)})


def test_signature_varying_compliance_and_combination_lines(runs):
    faulted, healthy, times, _ = runs
    sel = times >= SETTLE
    t = times[sel]
    a = line_amplitudes(faulted[sel], t, list(LINES.values()))
    h = line_amplitudes(healthy[sel], t, list(LINES.values()))
    # the fault's lines: present on every probe, absent from the linear rotor
    for i, name in enumerate(LINES):
        if i > 1:
            assert a[i].max() > 1e-4, name                            # µm 0-pk
            assert a[i].max() > 100 * h[i].max(), name
            assert np.all(a[i] > 10 * h[i]), name     # healthy: start-up transient only
    # the VC line sits at n x cage speed: between 680 and 740 Hz the spectrum peaks there
    assert peak_hz(faulted[sel, 6], t) == pytest.approx(LINES["VC"], abs=0.5)


def peak_hz(y, t, band=(680.0, 740.0)):
    freqs = np.arange(band[0], band[1], 0.25)
    return float(freqs[np.argmax(line_amplitudes(y[:, None], t, freqs)[:, 0])])


def test_cage_speed_follows_both_rings():
    """Inner ring on HP instead: the cage and so the VC line move to 12 ω_cage with the
    rings' roles swapped, 694.7 Hz instead of 727.3 Hz."""
    y, _ = dwell("intershaft_bearing", {"inner_ring": "HP"}, F_LP, F_HP, SECONDS)
    t = np.arange(len(y)) / FS
    sel = t >= SETTLE
    swapped = 12 * cage_hz(F_HP, F_LP)
    assert abs(swapped - LINES["VC"]) > 30
    assert peak_hz(y[sel, 6], t[sel]) == pytest.approx(swapped, abs=0.5)


def test_acts_on_the_fe_model_too():
    """B4 is an element of the FE model as well: the same fault runs there (named points,
    the FE DOF labels give the weight) and changes the response."""
    from rig_nodes.model import default_unbalances, load_rotor_config
    from rig_nodes.model.fe import build_fe
    from rig_nodes.sim import SimConfig, Simulator
    cfg = load_rotor_config()
    system = build_fe(cfg)
    w = (2 * np.pi * F_LP, 2 * np.pi * F_HP)
    out = []
    for faults in (None, [check_spec(FaultSpec("intershaft_bearing", {}))]):
        sim = Simulator(system, default_unbalances(cfg), SimConfig(initial_speed=w),
                        faults=faults)
        sim.set_setpoint(*w)
        out.append(sim.run(1000).probes_um)
    healthy, faulted = out
    assert np.all(np.isfinite(faulted))
    assert np.abs(faulted - healthy).max() > 0.01 * np.abs(healthy).max()
