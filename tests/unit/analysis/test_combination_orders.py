"""Fractional and combination orders (order_spec.py) against closed-form synthetic signals.

Truth: exact shaft angles of two independent linear speed ramps (LP 20 -> 40 Hz, HP
60 -> 100 Hz over 8 s: the HP/LP ratio falls 3 -> 2.5; the lines 0.5xLP 10-20 Hz, 1/3xHP
20-33 Hz, 1xHP-1xLP 40-60 Hz, 1.5xHP 90-150 Hz and 2xLP+1xHP 100-180 Hz stay more than
twice the 3.2 Hz bandwidth apart) and the steady-state response of a single-DOF resonance
(140 Hz) along the ramp on the combination line 2xLP+1xHP, constant complex amplitudes on
the others, white noise.
Accuracy is asserted as in test_order_tracking.py: unflagged estimates whose true
amplitude is at least 25 noise standard deviations, 1 % in amplitude and 1 deg in phase.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rig_nodes.analysis import StreamingOrderTracker, track_orders
from rig_nodes.analysis.order_spec import parse_order, parse_orders
from rig_nodes.analysis.result import OrderTrackResult
from rig_nodes.testing import synthetic as sy

FS = 10_000.0
NOISE = 0.1
ROI = 25.0 * NOISE
DURATION = 8.0
ORDERS = ("0.5xLP", "1xHP-1xLP", "2xLP+1xHP", "1.5xHP", "1/3xHP")


def record(seed=4):
    t = np.arange(int(DURATION * FS)) / FS
    lp, w_lp = sy.ramp_angle(t, 20, 40, DURATION), sy.ramp_speed(t, 20, 40, DURATION)
    hp, w_hp = sy.ramp_angle(t, 60, 100, DURATION) + 0.9, sy.ramp_speed(t, 60, 100, DURATION)
    w_comb = 2 * w_lp + w_hp                       # 2xLP+1xHP: 100 -> 180 Hz
    truth = {"0.5xLP": 4.0 * np.exp(0.4j) * np.ones_like(t),
             "1xHP-1xLP": 3.0 * np.exp(-1.1j) * np.ones_like(t),
             "2xLP+1xHP": sy.sdof_unbalance_response(w_comb, 2 * math.pi * 140.0, 0.05, 2.0, 0.3),
             "1.5xHP": 5.0 * np.exp(2.0j) * np.ones_like(t),
             "1/3xHP": 2.5 * np.exp(-2.5j) * np.ones_like(t)}
    ang = {"lp": lp, "hp": hp}
    rng = np.random.default_rng(seed)
    sig = NOISE * rng.standard_normal((len(t), 2))
    forward = np.exp(-0.5j * math.pi)             # y lags x by 90 deg
    for name, a in truth.items():
        o = parse_order(name)
        theta = float(o.lp) * lp + float(o.hp) * hp
        sig[:, 0] += np.real(a * np.exp(1j * theta))
        sig[:, 1] += np.real(a * forward * np.exp(1j * theta))
    truth = {k: np.column_stack([v, v * forward]) for k, v in truth.items()}
    return t, sig, ang, truth


def assert_accurate(res, truth, label):
    idx = np.round(res.times * FS).astype(int)
    for k, o in enumerate(res.orders):
        want, est = truth[o.name][idx], res.amplitude[:, k, :]
        ok = (res.quality[:, k, :] == 0) & (np.abs(want) >= ROI)
        rel = np.abs(np.abs(est[ok]) / np.abs(want[ok]) - 1.0)
        dphi = np.degrees(np.abs(np.angle(est[ok] / want[ok])))
        print(f"{label} {o.name}: {ok.sum()} estimates, amplitude error "
              f"{100 * rel.max():.3f} %, phase {dphi.max():.3f} deg")
        assert ok.mean() > 0.5, o.name
        assert rel.max() <= 0.01 and dphi.max() <= 1.0, o.name


def test_fractional_and_combination_orders_are_recovered_offline_and_streaming():
    t, sig, ang, truth = record()
    off = track_orders(sig, ang, FS, ORDERS, channel_names=["x", "y"])
    assert off.coincidences() == [] and (off.coincident_with == -1).all()
    assert_accurate(off, truth, "offline")
    # the line frequencies are the combinations of the shaft speeds
    w_lp, w_hp = off.shaft_speed_rad_s["lp"], off.shaft_speed_rad_s["hp"]
    k = off.order_index("1xHP-1xLP")
    assert np.allclose(off.order_frequency_hz[:, k], (w_hp - w_lp) / (2 * math.pi), rtol=1e-9)
    k = off.order_index("1/3xHP")
    assert np.allclose(off.order_frequency_hz[:, k], w_hp / (6 * math.pi), rtol=1e-9)
    tracker = StreamingOrderTracker(["x", "y"], FS, ORDERS, bandwidth_hz=off.bandwidth_hz)
    parts = [tracker.process(sig[i:i + 1000], {s: a[i:i + 1000] for s, a in ang.items()},
                             t[i]) for i in range(0, len(t), 1000)]
    stream = OrderTrackResult.concatenate(parts + [tracker.flush()])
    assert_accurate(stream, truth, "streaming")


def test_a_backward_turning_combination_is_the_conjugate_line_at_abs_f():
    """1xLP-1xHP turns backward (HP faster): the tracker follows the forward carrier
    Psi_HP - Psi_LP, reports |f|, and gives exactly what 1xHP-1xLP gives."""
    t, sig, ang, truth = record()
    fwd = track_orders(sig, ang, FS, ["1xHP-1xLP", "0.5xLP", "1.5xHP"], channel_names=["x", "y"])
    bwd = track_orders(sig, ang, FS, ["1xLP-1xHP", "0.5xLP", "1.5xHP"], channel_names=["x", "y"])
    assert bwd.orders[0].name == "1xLP-1xHP"
    assert (bwd.signed_frequency_hz[:, 0] < 0).all() and (bwd.order_frequency_hz[:, 0] > 0).all()
    assert np.array_equal(bwd.amplitude, fwd.amplitude)
    assert np.array_equal(bwd.quality, fwd.quality)


def test_one_shaft_orders_give_bit_identical_estimates_through_the_combination_path():
    """0.5xLP and 1.5xHP written as (shaft, n) pairs and as text are the same orders and
    give the same estimates."""
    from fractions import Fraction
    t, sig, ang, _ = record()
    a = track_orders(sig, ang, FS, ["0.5xLP", "1.5xHP"], channel_names=["x", "y"])
    b = track_orders(sig, ang, FS, [("lp", Fraction(1, 2)), ("HP", Fraction(3, 2))],
                     channel_names=["x", "y"])
    assert a.orders == b.orders and np.array_equal(a.amplitude, b.amplitude)


@pytest.mark.parametrize("orders, message", [
    (["1xHP-1xLP", "1xLP-1xHP"], "is the line of 1xHP-1xLP"),
    (["0.5xLP", "1/2xLP"], "is listed twice"),
    ([f"{n}xLP" for n in range(1, 18)], "17 orders; at most 16"),
])
def test_bad_order_lists_are_refused(orders, message):
    from rig_nodes.errors import RigError
    with pytest.raises(RigError, match=message):
        parse_orders(orders)


def test_a_combination_whose_frequency_changes_sign():
    """LP 20 -> 60 Hz, HP/LP 2.6 -> 1.5: 2xLP-1xHP runs from -12 Hz through 0 (t = 4.36 s)
    to +30 Hz.  Its line Re(A e^{i(2 Psi_LP - Psi_HP)}) is conj(A) against the forward
    carrier while f < 0 and A once f > 0; around f = 0 it is not estimated (0, LOW_SNR)."""
    duration = 8.0
    t = np.arange(int(duration * FS)) / FS
    a, b = 20.0, 40.0 / duration
    c, d = 2.6, -1.1 / duration
    lp = sy.ramp_angle(t, 20, 60, duration)
    hp = 2 * math.pi * (a * c * t + (a * d + b * c) * t ** 2 / 2 + b * d * t ** 3 / 3)
    amp, a_lp = 4.0 * np.exp(0.8j), 5.0 * np.exp(-0.4j)
    rng = np.random.default_rng(9)
    sig = (np.real(amp * np.exp(1j * (2 * lp - hp))) + np.real(a_lp * np.exp(1j * lp))
           + NOISE * rng.standard_normal(len(t)))
    res = track_orders(sig, {"lp": lp, "hp": hp}, FS, ["2xLP-1xHP", "1xLP"])
    f = res.signed_frequency_hz[:, 0]
    assert f[0] < -10.0 and f[-1] > 25.0 and (res.order_frequency_hz[:, 0] >= 0).all()
    ok = res.quality[:, 0, 0] == 0
    for side, want in ((f < 0, np.conj(amp)), (f > 0, amp)):
        sel = ok & side
        err = np.abs(res.amplitude[sel, 0, 0] / want - 1.0)
        print(f"2xLP-1xHP {'backward' if want != amp else 'forward'} side: {sel.sum()} "
              f"estimates, max error {100 * err.max():.3f} %")
        assert sel.sum() > 100 and err.max() < 0.01
    still = np.abs(f) < 0.5 * res.bandwidth_hz
    assert still.any() and (res.amplitude[still, 0, 0] == 0).all()
    assert (res.quality[still, 0, 0] & 2).all()                  # LOW_SNR
