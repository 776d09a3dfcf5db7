"""Full spectrum and waterfall (spectrum.py) against closed forms and the order tracker.

Closed forms: a circle turning forward (+y to +z: probe y lags probe x by 90 deg) is one
line at +f of its radius, a backward one one line at -f; an ellipse of semi-axes a, b is
(a + b)/2 forward and (a - b)/2 backward; a line on one probe is half forward, half
backward.  Independent method: at a constant speed the simulated rotor's 1xLP and 1xHP
orbits from the order tracker (complex amplitudes A_x, A_y of each probe) give the
forward radius |A_x + i A_y| / 2 and the backward one |A_x - i A_y| / 2; the FFT lines at
+f and -f must agree.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rig_nodes.analysis import track_orders
from rig_nodes.analysis.spectrum import full_spectrum, stations, waterfalls
from rig_nodes.errors import RigError
from rig_nodes.model import (
    RAD_S_PER_RPM,
    build_lumped,
    default_unbalances,
    load_rotor_config,
    unbalance_response,
)
from rig_nodes.sim import SimConfig, Simulator

FS = 5000.0


def orbit(f_hz, forward_radius, backward_radius, seconds=1.0, phase=0.3, f_off=0.0):
    t = np.arange(int(seconds * FS)) / FS
    w = 2 * math.pi * (f_hz + f_off)
    z = forward_radius * np.exp(1j * (w * t + phase)) \
        + backward_radius * np.exp(-1j * (w * t + 2 * phase))
    return t, z.real, z.imag


@pytest.mark.parametrize("f_off", [0.0, 0.37])       # on a bin, and between two bins
def test_forward_and_backward_circles_are_lines_at_plus_and_minus_f(f_off):
    for fwd, bwd in ((5.0, 0.0), (0.0, 5.0), (4.0, 1.5)):
        _, x, y = orbit(48.0, fwd, bwd, f_off=f_off)
        sp = full_spectrum(x, y, FS, max_hz=500.0)
        f_plus, r_plus = sp.line(48.0 + f_off)
        f_minus, r_minus = sp.line(-48.0 - f_off)
        if fwd:
            assert r_plus == pytest.approx(fwd, rel=2e-3)
            assert f_plus == pytest.approx(48.0 + f_off, abs=0.01)
        if bwd:
            assert r_minus == pytest.approx(bwd, rel=2e-3)
            assert f_minus == pytest.approx(-48.0 - f_off, abs=0.01)
        # only the given direction(s): the other side holds leakage, below 1e-4
        neg, pos = sp.freqs_hz < -5.0, sp.freqs_hz > 5.0
        if not bwd:
            assert sp.amplitude_0pk[neg].max() < 1e-4 * fwd
        if not fwd:
            assert sp.amplitude_0pk[pos].max() < 1e-4 * bwd


def test_an_ellipse_and_a_straight_line_split_into_forward_and_backward():
    t = np.arange(int(FS)) / FS
    a, b, w = 6.0, 2.0, 2 * math.pi * 30.0
    sp = full_spectrum(a * np.cos(w * t), b * np.sin(w * t), FS)   # forward ellipse
    assert sp.line(30.0)[1] == pytest.approx((a + b) / 2, rel=1e-3)
    assert sp.line(-30.0)[1] == pytest.approx((a - b) / 2, rel=1e-3)
    sp = full_spectrum(a * np.cos(w * t), np.zeros_like(t), FS)    # one probe only
    assert sp.line(30.0)[1] == pytest.approx(a / 2, rel=1e-3)
    assert sp.line(-30.0)[1] == pytest.approx(a / 2, rel=1e-3)


def test_waterfall_main_lines_name_orders_and_directions():
    """LP at 40 Hz, HP = 1.5 LP: forward 1xLP (3 um), backward 0.5xLP (1 um) and nothing
    else above the floor.  Under this speed law 0.5xLP is also 1xHP-1xLP and 2xLP-1xHP,
    and 1xLP is also 2xHP-2xLP: each line carries every name (tracked ones first)."""
    t = np.arange(int(4 * FS)) / FS
    lp = 2 * math.pi * 40.0 * t
    z = 3.0 * np.exp(1j * lp) + 1.0 * np.exp(-0.5j * lp)
    probes = np.column_stack([z.real, z.imag, z.real])             # S1_x, S1_y, lone
    (wf,) = waterfalls(probes, ["S1_x", "S1_y", "S2_x"], FS, {"lp": lp, "hp": 1.5 * lp},
                       orders=["1xLP", "1xHP-1xLP"], max_hz=200.0)
    assert wf.station == "S1" and len(wf.times_s) == 7
    assert np.allclose(wf.lp_rpm, 2400.0) and np.allclose(wf.hp_rpm, 3600.0)
    lines = {(tuple(d["orders"]), d["direction"]): d for d in wf.lines}
    one_x, half_x = ("1xLP", "2xHP-2xLP"), ("1xHP-1xLP", "0.5xLP", "2xLP-1xHP")
    assert set(lines) == {(one_x, "forward"), (half_x, "backward")}
    assert lines[(one_x, "forward")]["amplitude_0pk_um"] == pytest.approx(3.0, rel=1e-3)
    assert lines[(half_x, "backward")]["amplitude_0pk_um"] == pytest.approx(1.0, rel=1e-3)
    assert lines[(half_x, "backward")]["frequency_hz"] == pytest.approx(-20.0, abs=1e-3)


def test_bad_input_is_refused():
    with pytest.raises(RigError, match="same length"):
        full_spectrum(np.zeros(10), np.zeros(11), FS)
    with pytest.raises(RigError, match="non-finite"):
        full_spectrum(np.array([np.nan] * 10), np.zeros(10), FS)
    with pytest.raises(RigError, match="window_s"):
        waterfalls(np.zeros((100, 2)), ["a_x", "a_y"], FS, {}, window_s=0.0)
    assert stations(["S1_x", "S1_y", "S2_y", "S3_x"]) == [("S1", 0, 1)]


def test_tracker_and_fft_agree_on_the_simulated_rotor_at_constant_speed():
    """Default rotor at LP 3000 / HP 4500 r/min from its steady state, 2 s, 0.05 um
    noise: each station's 1xLP and 1xHP forward and backward radii from the tracker's
    probe amplitudes equal the FFT's lines at +/-f (0.3 % of the forward radius)."""
    cfg = load_rotor_config()
    system, unb = build_lumped(cfg), list(default_unbalances(cfg))
    w0 = 3000.0 * RAD_S_PER_RPM
    sim = Simulator(system, unb, SimConfig(sample_rate_hz=FS, initial_speed=(w0, 1.5 * w0),
                                           probe_noise_um_rms=0.05, seed=7))
    ss = unbalance_response(system, unb, [w0], ratio=1.5)
    q = ss.dof["1xLP"][0] + ss.dof["1xHP"][0]
    v = 1j * w0 * ss.dof["1xLP"][0] + 1.5j * w0 * ss.dof["1xHP"][0]
    sim.set_state(np.real(q), np.real(v))
    n = int(2 * FS)
    block = sim.run(n, np.tile([w0, 1.5 * w0], (n, 1)))
    names = list(sim.probe_names)
    ang = {"lp": block.shaft[:, 0], "hp": block.shaft[:, 2]}
    res = track_orders(block.probes_um, ang, FS, ["1xLP", "1xHP"], channel_names=names)
    mid = len(res.times) // 2
    checked = 0
    for station, ix, iy in stations(names):
        sp = full_spectrum(block.probes_um[:, ix], block.probes_um[:, iy], FS, max_hz=300.0)
        for order, f in (("1xLP", 50.0), ("1xHP", 75.0)):
            k = res.order_index(order)
            ax, ay = res.amplitude[mid, k, ix], res.amplitude[mid, k, iy]
            fwd, bwd = abs(ax + 1j * ay) / 2, abs(ax - 1j * ay) / 2
            r_f, r_b = sp.line(f)[1], sp.line(-f)[1]
            print(f"{station} {order}: forward {fwd:.4f} (tracker) {r_f:.4f} (FFT) um, "
                  f"backward {bwd:.4f} / {r_b:.4f} um")
            assert abs(r_f - fwd) <= 3e-3 * fwd and abs(r_b - bwd) <= 3e-3 * fwd
            checked += 1
    assert checked == 2 * len(stations(names)) >= 4
