"""Order tracking of simulated run-ups against the rotor model (no ROS).

The simulator (rig_nodes.sim) runs the default rotor with its default LP (D2)
and HP (D4) unbalance, LP 2000 -> 5100 r/min and back down at 100 r/min/s
(HP = 1.5 x LP), 5 kHz, 0.05 um RMS probe noise.  That crosses both Table 1
critical speeds on 1xLP (3528 / 4524 r/min LP) and two on 1xHP (HP near 3510
and 4290 r/min, LP 2340 / 2860).

What the model says the 1x response is:

* steady state (`unbalance_response` at the tracked shaft speeds): exact at
  constant speed.  Crossing a resonance at 100 r/min/s is not slow for this
  rotor (zeta ~ 2.7 %: the half-power band of the 3528 r/min mode is passed
  in ~2 s, about 20 of its time constants 1/(zeta omega)): the swept response
  peaks later and lower.  At 100 r/min/s it differs from the steady state by
  up to ~9 % / 6 deg on 1xLP and ~13 % / 8 deg on 1xHP, near the criticals;
* swept (tests/support/rotor_runs.py: the complex envelope equation of the full
  model integrated along the simulator's speed path): the response at this
  sweep rate, which tends to the steady state as the rate goes to zero.

So the tracker is held to 1 % in amplitude and 1 deg in phase against the
swept response everywhere it does not flag its estimate, and against the
steady state wherever the sweep effect itself stays below half of that
budget (0.5 % / 0.5 deg; the "sweep windows" around the criticals are
excluded there, and their size is asserted).  Accuracy is asserted where the
true amplitude is at least 2.5 um (50 noise sigmas; 1 % of it is ~6 sigma of
an estimate).

Critical speeds: the run-up and coast-down peaks of the tracked Bode data
match the swept-response peaks within 0.1 %, lie above / below the
steady-state peak by the sweep delay (0.2-0.8 %), and their mean matches the
steady-state amplitude peak at that probe within 0.5 % (the first-order
sweep shift is odd in the sweep rate and cancels; we get <= 0.12 %).  The
Campbell forward crossings (3528 / 4524 r/min LP, HP 3510 / 4250) are
reported and must lie inside each peak's half-power band.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from rig_nodes.analysis import StreamingOrderTracker, find_critical_speeds, track_orders
from rig_nodes.model import RAD_S_PER_RPM, campbell

from rotor_runs import rotor, steady_state, steady_state_peaks, sweep, swept_response

LO_RPM, HI_RPM, RATE = 2000.0, 5100.0, 100.0
ORDERS = ("1xLP", "1xHP", "2xLP", "2xHP")
ONE_X = ("1xLP", "1xHP")
ROI_UM = 2.5                  # accuracy asserted above this true amplitude (noise 0.05 um)
AMP_TOL, PHASE_TOL = 0.01, 1.0
SWEEP_WINDOW = (0.005, 0.5)   # swept vs steady beyond this (rel. amplitude, deg): not steady
BLOCK = 500                   # streaming block: 0.1 s at 5 kHz, like the node's


def tracked(run, result):
    """The result with the model's swept and steady-state 1x responses at its estimates."""
    lp, hp = result.shaft_speed_rad_s["lp"], result.shaft_speed_rad_s["hp"]
    swept = {o: swept_response(run, o, result.times) for o in ONE_X}
    steady = {o: steady_state(o, lp, hp) for o in ONE_X}
    return result, swept, steady


@pytest.fixture(scope="module")
def runs():
    return {"run-up": sweep(LO_RPM, HI_RPM, RATE), "coast-down": sweep(HI_RPM, LO_RPM, RATE)}


@pytest.fixture(scope="module")
def offline(runs):
    out = {}
    for name, run in runs.items():
        res = track_orders(run.probes_um, run.angles, run.fs_hz, ORDERS,
                           channel_names=run.probe_names)
        out[name] = tracked(run, res)
    return out


@pytest.fixture(scope="module")
def streaming(runs):
    """The run-up through the streaming tracker in node-sized blocks, with its default lag
    (one settling time); also checks, block by block, that no estimate comes out earlier
    than `lag_s` after the data it refers to."""
    run = runs["run-up"]
    tracker = StreamingOrderTracker(run.probe_names, run.fs_hz, ORDERS,
                                    sweep_rate_hz_per_s=2 * 1.5 * RATE / 60.0)
    parts, early = [], []
    for i in range(0, len(run.times), BLOCK):
        sl = slice(i, i + BLOCK)
        part = tracker.process(run.probes_um[sl], {k: v[sl] for k, v in run.angles.items()},
                               i / run.fs_hz)
        data_end = (i + len(run.times[sl]) - 1) / run.fs_hz
        if len(part):
            early.append(part.times.max() - (data_end - tracker.lag_s))
        parts.append(part)
    parts.append(tracker.flush())
    res = type(parts[0]).concatenate(parts)
    return tracked(run, res) + (tracker, max(early))


def errors(est, ref):
    return np.abs(est) / np.abs(ref) - 1.0, np.degrees(np.angle(est / ref))


def compare(result, swept, steady, order, against):
    """(amplitude errors, phase errors, mask of the compared estimates, mask of the
    estimates in the sweep windows, how many unflagged estimates the ROI has)."""
    k = result.order_index(order)
    est = result.amplitude[:, k, :]
    truth = swept[order]
    d_amp, d_ph = errors(truth, steady[order])
    window = (np.abs(d_amp) > SWEEP_WINDOW[0]) | (np.abs(d_ph) > SWEEP_WINDOW[1])
    roi = (result.quality[:, k, :] == 0) & (np.abs(truth) >= ROI_UM)
    ref = truth if against == "swept" else steady[order]
    mask = roi if against == "swept" else roi & ~window
    e_amp, e_ph = errors(est, ref)
    # Flags must not hide much: most estimates with a true amplitude in the ROI count.
    assert roi.sum() > 0.8 * (np.abs(truth) >= ROI_UM).sum()
    return e_amp, e_ph, mask, roi & window, roi.sum()


@pytest.mark.parametrize("direction", ["run-up", "coast-down"])
@pytest.mark.parametrize("order", ONE_X)
def test_offline_1x_matches_the_swept_response_through_the_criticals(offline, direction,
                                                                      order):
    result, swept, steady = offline[direction]
    e_amp, e_ph, mask, window, n_roi = compare(result, swept, steady, order, "swept")
    assert np.abs(e_amp[mask]).max() < AMP_TOL
    assert np.abs(e_ph[mask]).max() < PHASE_TOL
    # ... including through the resonances, where the sweep effect is large:
    d_amp, d_ph = errors(swept[order], steady[order])
    assert np.abs(d_amp[mask]).max() > 0.05 and np.abs(d_ph[mask]).max() > 4.0
    assert window.sum() > 0.1 * n_roi


@pytest.mark.parametrize("direction", ["run-up", "coast-down"])
@pytest.mark.parametrize("order", ONE_X)
def test_offline_1x_matches_the_steady_state_response_outside_the_sweep_windows(
        offline, direction, order):
    result, swept, steady = offline[direction]
    e_amp, e_ph, mask, window, n_roi = compare(result, swept, steady, order, "steady")
    assert mask.sum() > 0.3 * n_roi
    assert np.abs(e_amp[mask]).max() < AMP_TOL
    assert np.abs(e_ph[mask]).max() < PHASE_TOL
    # The windows are where the steady state is the wrong reference, not the tracker wrong:
    # there the tracker is far from the steady state and close to the swept response.
    s_amp = compare(result, swept, steady, order, "swept")[0]
    assert np.abs(e_amp[window]).max() > 5 * np.abs(s_amp[window]).max()


@pytest.mark.parametrize("order", ONE_X)
def test_streaming_1x_after_its_lag_matches_like_the_offline_smoother(streaming, order):
    result, swept, steady, tracker, early = streaming
    assert early <= 1e-9                       # nothing is published before its lag is up
    assert tracker.lag_s == pytest.approx(1.0 / tracker.bandwidth_hz, rel=0.02)
    for against in ("swept", "steady"):
        e_amp, e_ph, mask, _, n_roi = compare(result, swept, steady, order, against)
        assert mask.sum() > (0.99 if against == "swept" else 0.3) * n_roi
        assert np.abs(e_amp[mask]).max() < AMP_TOL
        assert np.abs(e_ph[mask]).max() < PHASE_TOL


def swept_criticals(result, swept):
    """Critical speeds of the swept model response, read off like the tracked ones."""
    amp = result.amplitude.copy()
    for o in ONE_X:
        amp[:, result.order_index(o), :] = swept[o]
    truth = replace(result, amplitude=amp, quality=np.zeros_like(result.quality))
    return find_critical_speeds(truth)


def match(criticals, order, probe, rpm, rel=0.03):
    found = [c for c in criticals if c.order == order and c.probe == probe
             and abs(c.rpm - rpm) < rel * rpm]
    assert len(found) == 1, f"{order} {probe}: no single critical near {rpm:.0f} r/min"
    return found[0]


def campbell_forward_criticals():
    system, _ = rotor()
    cb = campbell(system, np.linspace(0.0, 8000.0, 161) * RAD_S_PER_RPM)
    out = {"1xLP": [], "1xHP": []}
    for c in cb.critical_speeds:
        if c.whirl == "forward" and c.order == 1 and LO_RPM < c.lp_rpm < HI_RPM:
            out[f"1x{c.excitation}"].append(c.lp_rpm if c.excitation == "LP" else c.hp_rpm)
    return out


def test_critical_speeds_match_the_model(offline, record_property):
    tracked_cs = {d: find_critical_speeds(offline[d][0]) for d in offline}
    swept_cs = {d: swept_criticals(offline[d][0], offline[d][1]) for d in offline}
    names = offline["run-up"][0].channel_names
    crossings = campbell_forward_criticals()
    assert [round(x) for x in crossings["1xLP"]] == [3528, 4524]      # Table 1
    lines, matched = [], {d: set() for d in offline}
    for order in ONE_X:
        for c, probe in enumerate(names):
            for peak in steady_state_peaks(order, c, LO_RPM - 200, HI_RPM):
                got = {d: match(tracked_cs[d], order, probe, peak) for d in offline}
                for d, cs in got.items():
                    matched[d].add(id(cs))
                    model = match(swept_cs[d], order, probe, peak)
                    assert cs.rpm == pytest.approx(model.rpm, rel=1e-3)
                    assert cs.amplification_factor == pytest.approx(
                        model.amplification_factor, rel=0.03)
                    assert cs.peak_amplitude_0pk == pytest.approx(model.peak_amplitude_0pk,
                                                                  rel=AMP_TOL)
                up, down = got["run-up"].rpm, got["coast-down"].rpm
                assert down < peak < up              # the sweep delays the peak
                mean = 0.5 * (up + down)
                assert mean == pytest.approx(peak, rel=0.005)
                near = min(crossings[order], key=lambda x: abs(x - peak))
                for cs in got.values():
                    lo, hi = cs.half_power_rpm
                    assert lo < near < hi
                lines.append(f"{order} {probe}: steady-state peak {peak:.1f}, run-up "
                             f"{up:.1f} ({100 * (up / peak - 1):+.2f} %), coast-down {down:.1f} "
                             f"({100 * (down / peak - 1):+.2f} %), mean "
                             f"{100 * (mean / peak - 1):+.3f} %, Campbell {near:.1f} r/min")
    # every critical the tracker reports is one of the model's
    for d in offline:
        assert {id(cs) for cs in tracked_cs[d]} == matched[d]
    record_property("critical_speeds", "\n".join(lines))
    print("\n".join(lines))
