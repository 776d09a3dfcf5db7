"""The sweep-corrected critical speed against independent steady-state references.

* A single-DOF rotor (closed form): the envelope of z'' + 2 zeta w z' + w^2 z =
  Omega^2 e^{i Psi}, integrated as its *second-order* slow equation with
  solve_ivp (the fit uses a first-order one-pole model), peaks in steady state
  at w / sqrt(1 - 2 zeta^2); the estimate from the swept envelope must land
  there while the raw swept peak is well off.
* The default rotor, lumped and FE, at 100 and 200 r/min/s: simulated (time
  domain, modal stepper), tracked, critical speeds found; every estimate
  against the model's steady-state unbalance response peak at the same probe
  (frequency domain, `steady_state_peaks`), within the 0.2 % goal of issue 16
  where the raw run-up peaks are 0.3-1.5 % off.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rig_nodes.analysis import find_critical_speeds, track_orders
from rig_nodes.analysis.sweep_correction import (
    steady_state_estimates,
    steady_state_peak,
)
from rig_nodes.model import (
    RAD_S_PER_RPM,
    default_unbalances,
    load_rotor_config,
    unbalance_response,
)
from rig_nodes.model.registry import build_model
from rig_nodes.run.report import steady_state_peaks
from rig_nodes.sim import SimConfig, Simulator

GOAL_PCT = 0.2                # issue 16: steady-state estimate vs the model's steady-state peak
FS_HZ = 2000.0                # 2xHP at 7500 r/min is 250 Hz: well inside
LO_RPM, HI_RPM = 2000.0, 5300.0     # LP: both 1xLP criticals (FE: 4768 + its sweep edge), 1xHP
RATIO = 1.5


# -- one degree of freedom -------------------------------------------------------------------
def sdof_swept_envelope(wn, zeta, rpm0, rpm1, rate_rpm_s, out_hz=100.0):
    """(t, Omega r/min, envelope a) of a z'' + 2 zeta wn z' + wn^2 z = Omega^2 e^{i Psi} run-up,
    a = z e^{-i Psi}: a'' + (2 i W + 2 zeta wn) a' + (wn^2 - W^2 + 2 i zeta wn W + i W') a
    = W^2 - i W' (W = Omega rad/s), from the steady state at rpm0."""
    alpha = rate_rpm_s * RAD_S_PER_RPM
    w0 = rpm0 * RAD_S_PER_RPM
    t_end = (rpm1 - rpm0) / rate_rpm_s

    def rhs(t, y):
        a, da = y[0] + 1j * y[1], y[2] + 1j * y[3]
        w = w0 + alpha * t
        dda = (w * w - 1j * alpha - (2j * w + 2 * zeta * wn) * da
               - (wn * wn - w * w + 2j * zeta * wn * w + 1j * alpha) * a)
        return [da.real, da.imag, dda.real, dda.imag]

    a0 = w0 ** 2 / (wn ** 2 - w0 ** 2 + 2j * zeta * wn * w0)
    t = np.arange(0.0, t_end, 1.0 / out_hz)
    sol = solve_ivp(rhs, (0.0, t_end), [a0.real, a0.imag, 0.0, 0.0], t_eval=t, rtol=1e-10,
                    atol=1e-12, method="DOP853")
    return t, (w0 + alpha * t) / RAD_S_PER_RPM, sol.y[0] + 1j * sol.y[1]


def raw_peak(rpm, amp):
    k = int(np.argmax(np.abs(amp)))
    level = np.abs(amp[k]) / math.sqrt(2.0)
    above = np.nonzero(np.abs(amp) >= level)[0]
    return rpm[k], (rpm[above[0]], rpm[above[-1]])


@pytest.mark.parametrize("zeta,rate", [(0.03, 100.0), (0.03, 400.0), (0.015, 200.0),
                                       (0.06, 400.0)])
def test_single_dof_estimate_is_the_closed_form_steady_state_peak(zeta, rate):
    wn = 3500.0 * RAD_S_PER_RPM
    t, rpm, amp = sdof_swept_envelope(wn, zeta, 2800.0, 4400.0, rate)
    peak, band = raw_peak(rpm, amp)
    exact = wn / math.sqrt(1.0 - 2.0 * zeta ** 2) / RAD_S_PER_RPM
    est = steady_state_peak(t, rpm, amp, peak, band)
    assert est is not None
    raw_err, err = 100 * (peak / exact - 1), 100 * (est.rpm / exact - 1)
    assert raw_err > 0.15                                   # the sweep delays the peak
    assert abs(err) < 0.02, (raw_err, err)
    assert est.mode_rpm == pytest.approx(wn / RAD_S_PER_RPM, rel=2e-3)
    assert est.damping_ratio == pytest.approx(zeta, rel=0.05)
    assert est.shift_pct == pytest.approx(raw_err, abs=0.03)


def test_too_little_data_gives_no_estimate():
    t = np.arange(5) * 0.01
    assert steady_state_peak(t, 3000 + t, np.ones(5, complex), 3000.0, (2990.0, 3010.0)) is None
    assert steady_state_peak(t, 3000 + t, np.ones(5, complex), 3000.0, (3000.0, 3000.0)) is None


# -- the default rotor, lumped and FE ---------------------------------------------------------
@functools.lru_cache(maxsize=2)
def rotor(model: str):
    cfg = load_rotor_config()
    return build_model(model, cfg), tuple(default_unbalances(cfg))


@functools.lru_cache(maxsize=4)
def run_up(model: str, rate_rpm_s: float):
    """Tracked run-up LP LO -> HI at the rate (HP = 1.5 LP) from the steady state, and its
    critical speeds."""
    system, unb = rotor(model)
    w0 = LO_RPM * RAD_S_PER_RPM
    sim = Simulator(system, unb, SimConfig(sample_rate_hz=FS_HZ, initial_speed=(w0, RATIO * w0),
                                           probe_noise_um_rms=0.05, seed=5))
    ss = unbalance_response(system, unb, [w0], ratio=RATIO)
    sim.set_state(np.real(ss.dof["1xLP"][0] + ss.dof["1xHP"][0]),
                  np.real(1j * w0 * ss.dof["1xLP"][0] + 1j * RATIO * w0 * ss.dof["1xHP"][0]))
    n = round((HI_RPM - LO_RPM) / rate_rpm_s * FS_HZ)
    lp = LO_RPM + rate_rpm_s * np.arange(n) / FS_HZ
    block = sim.run(n, np.column_stack([lp, RATIO * lp]) * RAD_S_PER_RPM)
    result = track_orders(block.probes_um, {"lp": block.shaft[:, 0], "hp": block.shaft[:, 2]},
                          FS_HZ, ("1xLP", "1xHP", "2xLP", "2xHP"),
                          channel_names=tuple(sim.probe_names))
    criticals = find_critical_speeds(result)
    return criticals, steady_state_estimates(result, criticals)


@functools.lru_cache(maxsize=2)
def model_peaks(model: str):
    system, unb = rotor(model)
    return steady_state_peaks(system, unb, np.arange(0.8 * LO_RPM, 1.1 * HI_RPM, 1.0),
                              ratio=RATIO)


@pytest.mark.parametrize("model", ["lumped", "fe"])
@pytest.mark.parametrize("rate", [100.0, 200.0])
def test_sweep_corrected_criticals_within_0p2_percent_of_the_steady_state_peak(
        model, rate, record_property):
    criticals, estimates = run_up(model, rate)
    peaks = model_peaks(model)
    rows, worst, worst_raw = [], 0.0, 0.0
    # every 1x resonance at every probe: two per order, eight probes
    assert len(criticals) >= 28, [(c.order, c.probe, round(c.rpm)) for c in criticals]
    for cs in criticals:
        est = estimates[(cs.order, cs.probe, cs.time_s)]
        assert est is not None, (cs.order, cs.probe, cs.rpm)
        candidates = peaks[(cs.order, cs.probe)]
        ref = float(candidates[np.argmin(np.abs(candidates - est.rpm))])
        err, raw = 100 * (est.rpm / ref - 1), 100 * (cs.rpm / ref - 1)
        rows.append(f"{cs.order} {cs.probe} {ref:.1f}: raw {raw:+.3f} %, corrected {err:+.3f} % "
                    f"(1-sigma {100 * est.rpm_std / ref:.3f} %)")
        worst, worst_raw = max(worst, abs(err)), max(worst_raw, abs(raw))
        assert abs(err) < GOAL_PCT, rows[-1]
        assert raw > 0.0                                   # a run-up peaks late
        assert est.rpm < cs.rpm                            # and the correction goes down
    record_property("sweep_correction", f"{model} {rate:g} r/min/s: worst corrected "
                    f"{worst:.3f} %, worst raw {worst_raw:.3f} %\n" + "\n".join(rows))
    assert worst_raw > 2 * GOAL_PCT          # the raw peaks alone would not meet the goal


def test_a_counter_rotating_hp_is_corrected_on_its_signed_speed():
    """HP at -1.5 x LP (config/rotors/counter_rotating.yaml): the 1xHP criticals are the
    backward resonance at HP -3415 r/min, reported signed; the estimate keeps the sign and
    meets the same goal against the model's steady-state peak."""
    from rig_nodes.paths import CONFIG_DIR
    cfg = load_rotor_config(CONFIG_DIR / "rotors" / "counter_rotating.yaml")
    system, unb = build_model("lumped", cfg), default_unbalances(cfg)
    ratio, lo, hi, rate = -1.5, 1800.0, 2600.0, 100.0
    w0 = lo * RAD_S_PER_RPM
    sim = Simulator(system, unb, SimConfig(sample_rate_hz=FS_HZ, initial_speed=(w0, ratio * w0),
                                           probe_noise_um_rms=0.05, seed=2))
    ss = unbalance_response(system, unb, [w0], hp_speeds=[ratio * w0])
    sim.set_state(np.real(ss.dof["1xLP"][0] + ss.dof["1xHP"][0]),
                  np.real(1j * w0 * ss.dof["1xLP"][0] + 1j * ratio * w0 * ss.dof["1xHP"][0]))
    lp = lo + rate * np.arange(round((hi - lo) / rate * FS_HZ)) / FS_HZ
    block = sim.run(len(lp), np.column_stack([lp, ratio * lp]) * RAD_S_PER_RPM)
    result = track_orders(block.probes_um, {"lp": block.shaft[:, 0], "hp": block.shaft[:, 2]},
                          FS_HZ, ("1xLP", "1xHP"), channel_names=tuple(sim.probe_names))
    criticals = [c for c in find_critical_speeds(result) if c.order == "1xHP"]
    estimates = steady_state_estimates(result, criticals)
    peaks = steady_state_peaks(system, unb, np.arange(1500.0, 2900.0, 1.0),
                               hp_law=lambda w: ratio * w)
    assert len(criticals) == 8
    for cs in criticals:
        est = estimates[(cs.order, cs.probe, cs.time_s)]
        ref = peaks[(cs.order, cs.probe)]
        ref = float(ref[np.argmin(np.abs(ref - est.rpm))])
        assert ref < 0 and est.rpm < 0 and cs.rpm < est.rpm      # signed; the raw peak late
        assert abs(est.rpm / ref - 1) < GOAL_PCT / 100, (cs.probe, est.rpm, ref)
