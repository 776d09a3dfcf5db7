"""crack: the breathing crack in the simulator, against DOP853, and its run-up signature
(2x and 3x resonances at 1/2 and 1/3 of a critical speed)."""

import numpy as np
import pytest
from dop853_faulted import crack_fault, integrate
from fault_runs import FS, dwell, line_amplitudes, lumped, split_lines

from rig_nodes.errors import ConfigError
from rig_nodes.faults import FaultSpec, check_spec
from rig_nodes.model import campbell
from rig_nodes.model.modal import RAD_S_PER_RPM
from rig_nodes.sim import SimConfig, Simulator

F_LP, F_HP = 30.0, 41.1        # Hz: 2xLP near the first modes (58-63 Hz), HP/LP = 1.37
SECONDS, SETTLE = 1.0, 0.4


def test_kind_parameters_and_refusals():
    spec = check_spec(FaultSpec("crack", {}))
    assert spec.params["shaft"] == "coupling" and spec.params["breathing"] == "mayes"
    with pytest.raises(ConfigError, match="depth_ratio"):
        check_spec(FaultSpec("crack", {"depth_ratio": 0.7}))
    with pytest.raises(ConfigError, match="breathing"):
        check_spec(FaultSpec("crack", {"breathing": "open"}))
    with pytest.raises(ConfigError, match="shaft"):
        check_spec(FaultSpec("crack", {"shaft": "lpt_shaft"}))


@pytest.mark.parametrize("params", [{}, {"breathing": "gasch", "angle_deg": 60.0},
                                    {"shaft": "hp_shaft", "depth_ratio": 0.4,
                                     "position": 0.3}])
def test_matches_dop853_of_the_physical_equations(params):
    """1x, 2x, 3x lines within 0.5 % of DOP853 (rtol 1e-8, atol 1e-12) of the physical
    equations with the rotated cracked-element stiffness (a construction independent of
    the fault kernel's)."""
    y, spec = dwell("crack", params, F_LP, F_HP, SECONDS)
    system, unbalances = lumped()
    times = np.arange(len(y)) / FS
    q = integrate(system, unbalances, 2 * np.pi * F_LP, 2 * np.pi * F_HP,
                  crack_fault(system, spec.params), times[-1] + 1e-9, times,
                  rtol=1e-8, atol=1e-12)
    reference = (system.probe_matrix @ q.T).T * 1e6
    f = F_LP if spec.params["shaft"] == "coupling" else F_HP
    lines = {"1xLP": F_LP, "1xHP": F_HP, "2x": 2 * f, "3x": 3 * f}
    sel = times >= SETTLE
    a = line_amplitudes(y[sel], times[sel], list(lines.values()))
    b = line_amplitudes(reference[sel], times[sel], list(lines.values()))
    main, weak = split_lines(b)
    err = a / b - 1
    assert np.abs(err[main]).max() < 0.005, dict(zip(lines, np.abs(err).max(axis=1)))
    assert np.abs(err[weak]).max(initial=0.0) < 0.03
    # the crack's own lines were compared (3x of the stiff HP shaft is a weak line)
    assert main[2].any() and (main[3] | weak[3]).any()
    print(params, {k: float(v) for k, v in zip(lines, np.abs(np.where(main, err, 0)).max(axis=1))},
          "2x/1x", float(b[2].max() / b[0].max()))


def test_no_crack_no_change():
    """depth 0: the fault is active but takes no stiffness (to round-off): the samples of
    no fault; a shallow crack already changes them."""
    y, _ = dwell("crack", {"depth_ratio": 0.0}, F_LP, F_HP, 0.2)
    h, _ = dwell(None, {}, F_LP, F_HP, 0.2)
    assert np.abs(y - h).max() < 1e-9 * np.abs(h).max()
    s, _ = dwell("crack", {"depth_ratio": 0.05}, F_LP, F_HP, 0.2)
    assert np.abs(s - h).max() > 1e-4 * np.abs(h).max()


def runup(faults, lp0=950.0, lp1=1950.0, rate=50.0):
    """LP lp0 -> lp1 r/min at rate r/min/s, HP = 1.5 LP (the rig's law)."""
    system, unbalances = lumped()
    w0 = lp0 * RAD_S_PER_RPM
    sim = Simulator(system, unbalances, SimConfig(initial_speed=(w0, 1.5 * w0)),
                    faults=faults)
    n, ys, shafts = 2000, [], []
    for _ in range(int((lp1 - lp0) / rate * FS / n)):
        t = sim.time + np.arange(n) / FS
        lp = (lp0 + rate * t) * RAD_S_PER_RPM
        block = sim.run(n, np.stack([lp, 1.5 * lp], axis=1))
        ys.append(block.probes_um)
        shafts.append(block.shaft)
    return np.vstack(ys), np.vstack(shafts)


def order_track(y, shaft, order, window=10000, hop=500):
    """0-pk amplitude of order x LP by demodulation with LP's own angle, Hann-weighted
    over `window` samples (0.5 s): (LP r/min, (n_points, n_channels))."""
    w = np.hanning(window)
    w /= w.sum()
    centres = np.arange(window // 2, len(y) - window // 2, hop)
    amp = np.array([2 * np.abs((np.exp(-1j * order * shaft[c - window // 2:c + window // 2, 0])
                                * w) @ y[c - window // 2:c + window // 2]) for c in centres])
    return shaft[centres, 1] / RAD_S_PER_RPM, amp


def test_runup_resonances_at_half_and_third_of_the_critical_speed():
    spec = check_spec(FaultSpec("crack", {}))
    y, shaft = runup([spec])
    healthy, _ = runup(None)
    system, _ = lumped()
    speeds = np.linspace(300, 4000, 160) * RAD_S_PER_RPM
    cc = campbell(system, speeds, excitations=(("LP", 1), ("LP", 2), ("LP", 3)))
    critical = cc.critical("LP", "forward", 1)[0].lp_rpm          # Table 1: 3528 r/min
    assert critical == pytest.approx(3528, abs=2)
    for order in (2, 3):
        rpm, amp = order_track(y, shaft, order)
        _, amp_h = order_track(healthy, shaft, order)
        crossings = [c.lp_rpm for c in cc.critical_speeds if c.order == order]
        # the probes that see the crack's line (D1 sits beyond the stiff B1 support)
        seen = [ch for ch in range(amp.shape[1]) if amp[:, ch].max() > 0.2 * amp.max()]
        assert len(seen) >= 4
        for ch in seen:
            i = int(np.argmax(amp[:, ch]))
            # a resonance: the peak stands above the start of the sweep and its end (which
            # nears the next crossing, 2xLP on the second mode at 2062 r/min)
            assert amp[i, ch] > 3 * amp[0, ch] and amp[i, ch] > 1.5 * amp[-1, ch], (order, ch)
            # at 1/n of the critical speed, where n x LP meets the first modes
            assert rpm[i] == pytest.approx(critical / order, rel=0.025), (order, ch, rpm[i])
            assert min(abs(rpm[i] - c) for c in crossings) < 0.02 * rpm[i], (order, ch)
        # the healthy rotor has no such line
        assert amp.max() > 100 * amp_h.max()


def test_fe_model_refused_with_one_line():
    from rig_nodes.model import load_rotor_config
    from rig_nodes.model.fe import build_fe
    cfg = load_rotor_config()
    system = build_fe(cfg)
    with pytest.raises(ConfigError, match=r"crack\.shaft = 'coupling'.*lumped") as err:
        Simulator(system, [], SimConfig(), faults=[check_spec(FaultSpec("crack", {}))])
    assert "\n" not in str(err.value)


def test_with_the_rolling_bearing_too():
    """Both laws at once, each at the healthy static deflection plus the common motion:
    the run stays bounded and differs from either fault alone."""
    system, unbalances = lumped()
    w = (2 * np.pi * F_LP, 2 * np.pi * F_HP)
    runs = {}
    for name, specs in (("crack", [FaultSpec("crack", {})]),
                        ("both", [FaultSpec("crack", {}), FaultSpec("intershaft_bearing", {})])):
        sim = Simulator(system, unbalances, SimConfig(initial_speed=w),
                        faults=[check_spec(s) for s in specs])
        sim.set_setpoint(*w)
        runs[name] = sim.run(4000).probes_um
    assert np.all(np.isfinite(runs["both"]))
    assert np.abs(runs["both"] - runs["crack"]).max() > 0.01 * np.abs(runs["crack"]).max()
