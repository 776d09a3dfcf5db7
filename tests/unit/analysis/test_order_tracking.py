"""Order tracker against closed-form synthetic run-ups (no ROS).

Truth: dual-rotor probe signals built from exact shaft angles of linear speed
ramps and the exact steady-state unbalance response of single-DOF
oscillators along the ramp, plus constant-amplitude orders and white noise.
Accuracy is asserted where the estimate is not flagged and the true amplitude
is at least 2.5 um = 25 noise standard deviations: with a ~4.5 Hz envelope
bandwidth the 1-sigma noise of an estimate is ~0.004 um, so 1 % of 2.5 um is
6 sigma and the assertion tests the tracker, not the noise.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from rig_nodes.analysis import (
    OrderTrackResult,
    Quality,
    StreamingOrderTracker,
    angle_from_keyphasor,
    track_orders,
)
from rig_nodes.analysis.bandwidth import envelope_response
from rig_nodes.errors import RigError
from rig_nodes.testing import synthetic as sy

FS = 10_000.0
NOISE = 0.1                     # um, probe noise standard deviation (~0.8 mV at 7.87 mV/um)
ROI = 25.0 * NOISE              # um: accuracy is asserted above this true amplitude
ORDERS = ("1xLP", "1xHP", "2xLP", "2xHP")
FORWARD_ORBIT = np.exp(-0.5j * math.pi)   # probe y lags probe x by 90 deg (forward whirl)


def _record(lp_angle, lp_speed, hp_angle, hp_speed, t, *, lp_res, hp_res, seed):
    """Signals of probes x, y and the true complex amplitudes {order: (n, 2)}."""
    a_1lp = sy.sdof_unbalance_response(lp_speed, *lp_res)
    a_1hp = sy.sdof_unbalance_response(hp_speed, *hp_res) + 1.0
    const = np.ones_like(t)
    truth = {"1xLP": a_1lp, "1xHP": a_1hp,
             "2xLP": 4.0 * np.exp(0.7j) * const, "2xHP": 3.0 * np.exp(-2.0j) * const}
    truth = {k: np.column_stack([v, v * FORWARD_ORBIT]) for k, v in truth.items()}
    ang = {"lp": lp_angle, "hp": hp_angle}
    rng = np.random.default_rng(seed)
    sig = NOISE * rng.standard_normal((len(t), 2))
    for name, a in truth.items():
        n, shaft = int(name[0]), name[2:].lower()
        sig += np.real(a * np.exp(1j * n * ang[shaft])[:, None])
    return sig, ang, truth


def crossing_1x_record(duration=8.0, seed=1, lp_res_hz=50.0, hp_res_hz=64.0, zeta=0.05):
    """LP 10 -> 90 Hz, HP 60 -> 70 Hz (independent schedule): 1xLP crosses 1xHP at
    5.71 s (67.14 Hz), 2xLP crosses 1xHP at 2.11 s and 2xHP at 5.71 s."""
    t = np.arange(int(duration * FS)) / FS
    lp, w_lp = sy.ramp_angle(t, 10, 90, 8.0), sy.ramp_speed(t, 10, 90, 8.0)
    hp, w_hp = sy.ramp_angle(t, 60, 70, 8.0), sy.ramp_speed(t, 60, 70, 8.0)
    sig, ang, truth = _record(lp, w_lp, hp, w_hp, t, seed=seed,
                              lp_res=(2 * math.pi * lp_res_hz, zeta, 5.0, 0.3),
                              hp_res=(2 * math.pi * hp_res_hz, zeta, 3.0, -1.0))
    return t, sig, ang, truth


def crossing_2x_record(seed=2):
    """LP 20 -> 60 Hz; HP = LP x ratio, ratio 2.6 -> 1.5: 2xLP crosses 1xHP when the
    ratio passes 2 (t = 4.36 s, 83.6 Hz), right on the 1xHP resonance."""
    duration = 8.0
    t = np.arange(int(duration * FS)) / FS
    a, b = 20.0, 40.0 / duration            # f_lp = a + b t
    c, d = 2.6, -1.1 / duration             # ratio = c + d t
    lp, w_lp = sy.ramp_angle(t, 20, 60, duration), sy.ramp_speed(t, 20, 60, duration)
    w_hp = 2 * math.pi * (a + b * t) * (c + d * t)
    hp = 2 * math.pi * (a * c * t + (a * d + b * c) * t ** 2 / 2 + b * d * t ** 3 / 3)
    sig, ang, truth = _record(lp, w_lp, hp, w_hp, t, seed=seed,
                              lp_res=(2 * math.pi * 40, 0.05, 5.0, 0.3),
                              hp_res=(2 * math.pi * 83.6, 0.06, 3.0, -1.0))
    return t, sig, ang, truth


def stream(tracker, sig, ang, t, blocks):
    parts, i = [], 0
    for n in blocks:
        if i >= len(t):
            break
        parts.append(tracker.process(sig[i:i + n], {k: v[i:i + n] for k, v in ang.items()},
                                     t[i]))
        i += n
    parts.append(tracker.flush())
    return OrderTrackResult.concatenate(parts)


def errors(res, truth):
    """Per order: (relative amplitude error, phase error deg, assessed mask) at res.times."""
    idx = np.round((res.times - 0.0) * FS).astype(int)
    out = {}
    for k, o in enumerate(res.orders):
        tru, est = truth[o.name][idx], res.amplitude[:, k, :]
        rel = np.abs(np.abs(est) - np.abs(tru)) / np.abs(tru)
        dphi = np.degrees(np.abs(np.angle(est / tru)))
        mask = (res.quality[:, k, :] == 0) & (np.abs(tru) >= ROI)
        out[o.name] = (rel, dphi, mask)
    return out


def assert_accurate(res, truth, min_fraction=0.4):
    for name, (rel, dphi, mask) in errors(res, truth).items():
        assert mask.mean() >= min_fraction, f"{name}: only {mask.mean():.0%} assessed"
        assert rel[mask].max() <= 0.01, f"{name}: amplitude error {rel[mask].max():.4f}"
        assert dphi[mask].max() <= 1.0, f"{name}: phase error {dphi[mask].max():.3f} deg"


def flagged_close_at(res, order, time_s):
    i = int(np.argmin(np.abs(res.times - time_s)))
    return bool(res.quality[i, res.order_index(order), 0] & Quality.ORDERS_TOO_CLOSE)


# -- accuracy on crossing run-ups --------------------------------------------------------------
@pytest.mark.parametrize("make", [crossing_1x_record, crossing_2x_record])
def test_offline_and_streaming_accuracy_through_crossings(make):
    t, sig, ang, truth = make()
    off = track_orders(sig, ang, FS, ORDERS, channel_names=["x", "y"])
    assert_accurate(off, truth)
    tracker = StreamingOrderTracker(["x", "y"], FS, ORDERS, bandwidth_hz=off.bandwidth_hz)
    st = stream(tracker, sig, ang, t, [500] * 1000)
    assert st.lag_s == pytest.approx(1.0 / off.bandwidth_hz, rel=0.01)
    assert_accurate(st, truth)


def test_crossings_are_flagged_where_they_happen():
    _, sig, ang, _ = crossing_1x_record()
    res = track_orders(sig, ang, FS, ORDERS)
    assert flagged_close_at(res, "1xLP", 5.714) and flagged_close_at(res, "1xHP", 5.714)
    assert flagged_close_at(res, "2xLP", 2.105) and flagged_close_at(res, "2xHP", 5.714)
    # 1.3 s after the 1x crossing the lines are 11 Hz > 2B + rate/B apart: not flagged
    assert not flagged_close_at(res, "1xLP", 4.2)
    _, sig, ang, _ = crossing_2x_record()
    res = track_orders(sig, ang, FS, ORDERS)
    assert flagged_close_at(res, "2xLP", 4.36) and flagged_close_at(res, "1xHP", 4.36)
    assert not flagged_close_at(res, "1xLP", 4.36)
    assert not flagged_close_at(res, "1xHP", 1.5) and not flagged_close_at(res, "1xHP", 7.0)


def test_error_concentrates_where_the_flag_says():
    """Both 1x resonances (zeta 0.03) sit on the 1x crossing: there the lines share
    their curvature and the joint estimate is visibly wrong (that is why the flag
    exists); outside the flagged window it is within 1 %."""
    _, sig, ang, truth = crossing_1x_record(lp_res_hz=67.14, hp_res_hz=67.14, zeta=0.03)
    res = track_orders(sig, ang, FS, ORDERS)
    for name in ("1xLP", "1xHP"):
        rel, _, mask = errors(res, truth)[name]
        close = (res.quality[:, res.order_index(name), :] & Quality.ORDERS_TOO_CLOSE) > 0
        assert rel[close].max() > 0.05 and rel[mask].max() < 0.01


# -- bandwidth ---------------------------------------------------------------------------------
@pytest.mark.parametrize("ratio", [0.5, 1.0, 2.0])
def test_bandwidth_is_the_minus_3db_point_of_the_envelope_response(ratio):
    """Sinusoidal AM at f_m: the estimated modulation depth / true depth must equal
    H(f_m) = 1/(1 + (sqrt2-1)(sin(pi f/fs)/sin(pi B/fs))^4) -- 1/sqrt(2) at B -- with
    zero delay, also with the other three orders tracked jointly."""
    fs, duration, bw, depth = 5000.0, 12.0, 2.0, 0.2
    t = np.arange(int(duration * fs)) / fs
    lp, hp = 2 * math.pi * 50 * t, 2 * math.pi * 83 * t
    fm = ratio * bw
    a = 3.0 * (1 + depth * np.cos(2 * math.pi * fm * t)) * np.exp(0.4j)
    sig = sy.harmonic(lp, 1, a) + sy.harmonic(hp, 1, 1.0)
    for orders in (["1xLP"], ORDERS):
        res = track_orders(sig, {"lp": lp, "hp": hp}, fs, orders, bandwidth_hz=bw)
        m = (res.times > 2.0) & (res.times < duration - 2.0)
        tt, amp = res.times[m], np.abs(res.amplitude[m, 0, 0])
        basis = np.column_stack([np.ones_like(tt), np.cos(2 * math.pi * fm * tt),
                                 np.sin(2 * math.pi * fm * tt)])
        c0, cc, cs = np.linalg.lstsq(basis, amp, rcond=None)[0]
        measured = math.hypot(cc, cs) / (depth * 3.0)
        expected = float(envelope_response(fm, bw, res.fs_estimation_hz))
        assert measured == pytest.approx(expected, rel=0.01)
        assert abs(math.degrees(math.atan2(cs, cc))) < 0.5          # zero-phase smoother
        assert c0 == pytest.approx(3.0, rel=1e-3)
    if ratio == 1.0:
        assert expected == pytest.approx(1 / math.sqrt(2), rel=1e-9)


def test_automatic_bandwidth_follows_the_sweep_rate_rule():
    _, sig, ang, _ = crossing_1x_record()
    res = track_orders(sig, ang, FS, ORDERS)
    # fastest line: 2xLP, 2 x (90 - 10) Hz / 8 s = 20 Hz/s -> B = sqrt(20)
    assert res.bandwidth_hz == pytest.approx(math.sqrt(20.0), rel=0.01)
    # constant speed: the 0.5 Hz floor on a long record, 4 / length on a short one (so
    # that half of it lies more than one settling time 1/B from its ends)
    for seconds, want in ((10.0, 0.5), (4.0, 1.0), (1.0, 4.0)):
        t = np.arange(int(seconds * FS)) / FS
        steady = {"lp": 2 * math.pi * 40 * t, "hp": 2 * math.pi * 65 * t}
        res = track_orders(sy.harmonic(steady["lp"], 1, 1.0), steady, FS, ORDERS)
        assert res.bandwidth_hz == pytest.approx(want)
        settled = (res.quality[:, 0, 0] & Quality.SETTLING) == 0
        assert settled.mean() == pytest.approx(max(0.0, 1.0 - 2.0 / (want * seconds)),
                                               abs=0.05)


# -- independent methods -----------------------------------------------------------------------
def test_kalman_smoother_equals_global_vold_kalman_least_squares():
    fs, duration = 5000.0, 3.0
    t = np.arange(int(duration * fs)) / fs
    lp, hp = sy.ramp_angle(t, 20, 40, duration), sy.ramp_angle(t, 35, 45, duration)
    rng = np.random.default_rng(3)
    sig = np.column_stack([sy.harmonic(lp, 1, 2 + 1j) + sy.harmonic(hp, 1, 1.0),
                           sy.harmonic(hp, 2, 0.5j)]) + 0.3 * rng.standard_normal((len(t), 2))
    kw = dict(orders=ORDERS, bandwidth_hz=2.0, output_rate_hz=None)
    kal = track_orders(sig, {"lp": lp, "hp": hp}, fs, **kw)
    ls = track_orders(sig, {"lp": lp, "hp": hp}, fs, method="ls", **kw)
    np.testing.assert_array_equal(kal.times, ls.times)
    scale = np.abs(ls.amplitude).max()
    assert np.abs(kal.amplitude - ls.amplitude).max() <= 1e-5 * scale


def test_amplitude_sigma_matches_the_scatter_of_the_estimates():
    fs, duration = 5000.0, 24.0
    t = np.arange(int(duration * fs)) / fs
    lp, hp = 2 * math.pi * 45 * t, 2 * math.pi * 70 * t
    a = 2.0 * np.exp(1j)
    rng = np.random.default_rng(4)
    sig = sy.harmonic(lp, 1, a) + 0.5 * rng.standard_normal(len(t))
    res = track_orders(sig, {"lp": lp, "hp": hp}, fs, ["1xLP", "1xHP"], bandwidth_hz=2.0)
    m = res.quality[:, 0, 0] == 0
    err = res.amplitude[m, 0, 0] - a
    scatter = np.sqrt(0.5 * np.mean(np.abs(err) ** 2))      # per real component
    assert np.median(res.amplitude_sigma[m, 0, 0]) == pytest.approx(scatter, rel=0.25)


# -- streaming ---------------------------------------------------------------------------------
def test_streaming_output_does_not_depend_on_blocking_even_with_a_gap():
    t, sig, ang, _ = crossing_1x_record(duration=4.0)
    keep = np.ones(len(t), bool)
    keep[20_000:20_700] = False                  # 70 ms lost in transit
    tt, ss = t[keep], sig[keep]
    aa = {k: v[keep] for k, v in ang.items()}

    def run(blocks):
        tracker = StreamingOrderTracker(["x", "y"], FS, ORDERS, bandwidth_hz=3.0)
        parts, i = [], 0
        for n in blocks:
            if i >= len(tt):
                break
            n = min(n, len(tt) - i)
            if i < 20_000 < i + n:               # blocks never straddle the gap
                n = 20_000 - i
            parts.append(tracker.process(ss[i:i + n], {k: v[i:i + n] for k, v in aa.items()},
                                         tt[i]))
            i += n
        parts.append(tracker.flush())
        return OrderTrackResult.concatenate(parts)

    one = run([20_000, len(tt)])
    rng = np.random.default_rng(9)
    many = run(list(rng.integers(1, 3000, size=5000)))
    tiny = run([7] * 100_000)
    for other in (many, tiny):
        np.testing.assert_array_equal(one.times, other.times)
        np.testing.assert_array_equal(one.amplitude, other.amplitude)
        np.testing.assert_array_equal(one.quality, other.quality)
        np.testing.assert_array_equal(one.shaft_speed_rad_s["hp"], other.shaft_speed_rad_s["hp"])
    gap_lo, gap_hi = t[20_000], t[20_700]
    assert not np.any((one.times > gap_lo) & (one.times < gap_hi))
    near = (np.abs(one.times - gap_lo) < 0.2) | (np.abs(one.times - gap_hi) < 0.2)
    dropped = (one.quality[:, 0, 0] & Quality.DROPPED_INPUT).astype(bool)
    assert np.all(dropped[near]) and not np.any(dropped[np.abs(one.times - 2.0) > 0.7])


@pytest.mark.parametrize("lag_s", [None, 0.0, 0.1])
def test_stated_lag_and_latency_are_honest(lag_s):
    """Data after t_cut may change an estimate only if the estimate refers to a time
    within max_latency_s before t_cut, and must change those within lag_s (they use it)."""
    t, sig, ang, _ = crossing_1x_record(duration=4.0)
    t_cut = 2.5
    changed = sig.copy()
    changed[t >= t_cut] += 50.0 * np.sin(2 * math.pi * 31.0 * t[t >= t_cut])[:, None]
    runs = []
    for s in (sig, changed):
        tracker = StreamingOrderTracker(["x", "y"], FS, ORDERS, bandwidth_hz=3.0, lag_s=lag_s)
        runs.append(stream(tracker, s, ang, t, [1000] * 100))
    a, b = runs
    np.testing.assert_array_equal(a.times, b.times)
    before = a.times < t_cut - tracker.max_latency_s
    np.testing.assert_array_equal(a.amplitude[before], b.amplitude[before])
    if tracker.lag_s > 0:
        within = (a.times > t_cut - 0.9 * tracker.lag_s) & (a.times < t_cut)
        assert within.any()
        assert np.all(np.any(a.amplitude[within] != b.amplitude[within], axis=(1, 2)))
    assert tracker.max_latency_s >= tracker.lag_s


def test_streaming_converges_to_the_offline_smoother_with_lag():
    t, sig, ang, _ = crossing_1x_record(duration=6.0)
    off = track_orders(sig, ang, FS, ORDERS, bandwidth_hz=3.0, max_order_hz=400.0)
    tracker = StreamingOrderTracker(["x", "y"], FS, ORDERS, bandwidth_hz=3.0, lag_s=1.0)
    st = stream(tracker, sig, ang, t, [2000] * 100)
    np.testing.assert_allclose(st.times, off.times)
    ok = (off.quality == 0) & (st.quality == 0)
    rel = np.abs(st.amplitude - off.amplitude) / np.abs(off.amplitude)
    # missing future weight after 3/B is exp(-5.54 * 3) ~ 6e-8
    assert rel[ok].max() < 1e-4


def test_low_snr_flag_marks_noise_only_channels():
    fs, duration = 5000.0, 6.0
    t = np.arange(int(duration * fs)) / fs
    lp, hp = 2 * math.pi * 45 * t, 2 * math.pi * 70 * t
    rng = np.random.default_rng(5)
    sig = np.column_stack([sy.harmonic(lp, 1, 5.0), np.zeros_like(t)]) \
        + 0.5 * rng.standard_normal((len(t), 2))
    res = track_orders(sig, {"lp": lp, "hp": hp}, fs, ["1xLP", "1xHP"], bandwidth_hz=2.0)
    steady = (res.quality[:, 0, 0] & Quality.SETTLING) == 0
    low = (res.quality[:, 0, :] & Quality.LOW_SNR).astype(bool)
    assert not low[steady, 0].any()
    assert low[steady, 1].mean() > 0.9


# -- conventions and plumbing ------------------------------------------------------------------
def test_phase_and_amplitude_conventions():
    """u = 2 cos(Psi - 30 deg): complex 2 e^{-i 30deg}, 0-pk 2, pk-pk 4, math phase -30,
    Bently lag +30; u = 2 cos(Psi + 100 deg): lag 260."""
    fs = 5000.0
    t = np.arange(int(4 * fs)) / fs
    ang = {"lp": 2 * math.pi * 40 * t, "hp": 2 * math.pi * 61 * t}
    sig = np.column_stack([2 * np.cos(ang["lp"] - math.radians(30)),
                           2 * np.cos(ang["lp"] + math.radians(100))])
    res = track_orders(sig, ang, fs, ["1xLP", "1xHP"], bandwidth_hz=1.0,
                       channel_names=["p_x", "p_y"])
    i = len(res) // 2
    k = res.order_index("1xLP")
    assert res.amplitude_0pk[i, k, 0] == pytest.approx(2.0, rel=1e-3)
    assert res.amplitude_pkpk[i, k, 0] == pytest.approx(4.0, rel=1e-3)
    assert res.math_phase_deg[i, k, 0] == pytest.approx(-30.0, abs=0.05)
    assert res.phase_lag_deg[i, k, 0] == pytest.approx(30.0, abs=0.05)
    assert res.phase_lag_deg[i, k, 1] == pytest.approx(260.0, abs=0.05)
    assert res.speed_rpm[i, k] == pytest.approx(2400.0, rel=1e-9)
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))   # strict JSON
    assert d["orders"][0]["name"] == "1xLP"
    assert d["orders"][0]["channels"]["p_x"]["amplitude_pkpk_um"][i] == pytest.approx(4.0, rel=1e-3)


def test_keyphasor_angle_reconstruction_is_exact_for_constant_acceleration():
    f0, rate = 20.0, 6.0                       # rev/s and rev/s^2
    n = np.arange(1, 400)
    events = (-f0 + np.sqrt(f0 ** 2 + 2 * rate * n)) / rate        # Psi(t_n) = 2 pi n
    t = np.linspace(events[0], events[-1], 5000)
    psi = angle_from_keyphasor(events, t, first_revolution=1)
    truth = 2 * math.pi * (f0 * t + 0.5 * rate * t ** 2)
    assert np.abs(psi - truth).max() < 1e-6
    outside = angle_from_keyphasor(events, [events[-1] + 0.01], first_revolution=1)
    speed_end = 2 * math.pi * (f0 + rate * events[-1])
    assert outside[0] == pytest.approx(2 * math.pi * 399 + speed_end * 0.01, rel=1e-9)


# -- bad input ---------------------------------------------------------------------------------
def _small():
    t = np.arange(2000) / FS
    return np.zeros((2000, 2)), {"lp": 2 * math.pi * 30 * t, "hp": 2 * math.pi * 50 * t}


@pytest.mark.parametrize("mutate, words", [
    (lambda s, a, kw: (s[:1500], a, kw), ["angles['lp']", "1500 samples"]),
    (lambda s, a, kw: (np.where(np.arange(2000)[:, None] == 7, np.nan, s), a, kw),
     ["signals[7, 'ch0']", "nan", "finite"]),
    (lambda s, a, kw: (s, {"lp": np.where(np.arange(2000) == 3, np.inf, a["lp"]),
                           "hp": a["hp"]}, kw), ["angles['lp'][3]", "inf", "finite"]),
    (lambda s, a, kw: (s, {"lp": np.mod(a["lp"], 2 * math.pi), "hp": a["hp"]}, kw),
     ["angles['lp']", "unwrapped"]),
    (lambda s, a, kw: (s, {"lp": a["lp"]}, kw), ["missing shaft 'hp'"]),
    (lambda s, a, kw: (s, a, dict(kw, fs=0.0)), ["fs = 0.0", "> 0"]),
    (lambda s, a, kw: (s, a, dict(kw, fs=-5)), ["fs = -5", "> 0"]),
    (lambda s, a, kw: (s, a, dict(kw, bandwidth_hz=0)), ["bandwidth_hz = 0", "> 0"]),
    (lambda s, a, kw: (s, a, dict(kw, bandwidth_hz=float("nan"))), ["bandwidth_hz = nan"]),
    (lambda s, a, kw: (s, a, dict(kw, bandwidth_hz=500.0)), ["bandwidth_hz = 500.0", "< "]),
    (lambda s, a, kw: (s, a, dict(kw, orders=["1xLP", "3xIP"])), ["orders[1] = '3xIP'",
                                                                   "1xLP"]),
    (lambda s, a, kw: (s, a, dict(kw, orders=["1xLP", "1xlp"])), ["listed twice"]),
    (lambda s, a, kw: (s, a, dict(kw, orders=[])), ["orders = []"]),
    (lambda s, a, kw: (s, a, dict(kw, channel_names=["a"])), ["2 channels", "['a']"]),
    (lambda s, a, kw: (s, a, dict(kw, method="fft")), ["method = 'fft'", "kalman"]),
])
def test_bad_offline_input_is_named(mutate, words):
    sig, ang = _small()
    sig, ang, kw = mutate(sig, ang, {"fs": FS})
    with pytest.raises(RigError) as err:
        track_orders(sig, ang, **kw)
    for w in words:
        assert w in str(err.value)


def test_bad_streaming_input_is_named_and_the_tracker_keeps_running():
    sig, ang = _small()
    tracker = StreamingOrderTracker(["x", "y"], FS, ORDERS, bandwidth_hz=3.0)
    tracker.process(sig[:1000], {k: v[:1000] for k, v in ang.items()}, 0.0)
    with pytest.raises(RigError, match=r"t0 = 0.05.*overlaps"):
        tracker.process(sig[1000:], {k: v[1000:] for k, v in ang.items()}, 0.05)
    bad = sig[1000:].copy()
    bad[3, 1] = np.nan
    with pytest.raises(RigError, match=r"samples\[3, 'y'\] = nan"):
        tracker.process(bad, {k: v[1000:] for k, v in ang.items()}, 0.1)
    with pytest.raises(RigError, match=r"angles\['lp'\]\[0\].*jumps"):
        tracker.process(sig[1000:], {"lp": ang["lp"][1000:] + 4.0, "hp": ang["hp"][1000:]}, 0.1)
    tracker.process(sig[1000:], {k: v[1000:] for k, v in ang.items()}, 0.1)   # still fine
    for kwargs, words in [({"fs": 0}, "fs = 0"), ({"bandwidth_hz": -1.0}, "bandwidth_hz = -1.0"),
                          ({"lag_s": -0.1}, "lag_s = -0.1"), ({"orders": ["2yLP"]}, "2yLP")]:
        args = {"fs": FS, **kwargs}
        with pytest.raises(RigError, match=words.replace("[", r"\[")):
            StreamingOrderTracker(["x"], **args)
    with pytest.raises(RigError, match="channel_names"):
        StreamingOrderTracker([], FS)


def test_kaiser_design_equals_scipy():
    """The analyzer's own Kaiser FIR design (no scipy.signal at start-up) against scipy's."""
    from scipy import signal as sps

    from rig_nodes.analysis.decimation import kaiser_lowpass, kaiser_order
    for atten, width in ((70.0, 0.02), (40.0, 0.1), (15.0, 0.3)):
        n, beta = kaiser_order(atten, width)
        assert (n, beta) == pytest.approx(sps.kaiserord(atten, width))
        n += 1 - n % 2
        ref = sps.firwin(n, 0.2 * 10000, window=("kaiser", beta), fs=20000)
        assert np.allclose(kaiser_lowpass(n, 0.2 * 10000, beta, 20000), ref / ref.sum(),
                           rtol=0, atol=1e-15)
