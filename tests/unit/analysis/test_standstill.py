"""Order tracking through standstill and on lines that never separate (no ROS).

At 0 r/min an order has no frequency: its carrier does not turn and the data
cannot tell its envelope from a static offset.  Before the fix the streaming
tracker's covariance grew without bound there, its estimates drifted to
1e114 um and after ~15 s of standstill the Kalman step divided by zero.  Now
an order below the minimum order frequency (bandwidth.min_order_frequency,
= B) is held at the prior: it is reported as 0 with LOW_SNR, and when the
shafts turn again it starts exactly like a fresh run.

Truth: constant complex amplitudes on exact shaft angles (LP at rest, then a
ramp 0 -> 3000 r/min at 300 r/min/s, HP = 1.5 x LP), 0.05 um RMS noise, 5 kHz
in 0.1 s blocks like the rig's.  The tracker is set up as the analyzer node
sets it up (config/analyzer.yaml: bandwidth from a 150 r/min/s sweep of
2xHP, 10 estimates/s), with lag_s = 0.4 so that 64 s of standstill is a
whole number of smoother segments and output intervals: the estimates after
the run-up must then equal those of the run without the standstill.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rig_nodes.analysis import (
    OrderTrackResult,
    Quality,
    StreamingOrderTracker,
    kalman,
    track_orders,
)

FS, BLOCK = 5000.0, 500
NOISE = 0.05
RAMP_RPM_S, TOP_RPM, HOLD_S = 300.0, 3000.0, 2.0
IDLE_S = 64.0                     # 80 000 estimation steps: 160 segments of 500, 640 outputs
FORWARD = np.exp(-0.5j * math.pi)  # probe y lags probe x by 90 deg
TRUTH = {"1xLP": 10.0 * np.exp(0.5j), "1xHP": 4.0 * np.exp(-1.0j),
         "2xLP": 3.0 * np.exp(2.0j), "2xHP": 2.5 * np.exp(-2.5j)}
ROI_UM = 2.5                      # accuracy asserted on orders at least this large
NODE_SWEEP_HZ_PER_S = 2 * 1.5 * 100.0 / 60.0   # 2xHP at the node's 150 r/min/s HP sweep


def record(idle_s: float, seed: int):
    """Probe x, y and angles: `idle_s` at rest (angles held at 1.3 / 0.4 rad), then the
    ramp and a hold.  The noise of the run-up part does not depend on `idle_s`."""
    n_idle = int(round(idle_s * FS))
    ramp_s = TOP_RPM / RAMP_RPM_S
    t = np.arange(int(round((ramp_s + HOLD_S) * FS))) / FS
    rate = RAMP_RPM_S / 60.0 * 2 * math.pi                 # rad/s^2
    lp = np.where(t < ramp_s, 0.5 * rate * t * t,
                  0.5 * rate * ramp_s ** 2 + rate * ramp_s * (t - ramp_s)) + 1.3
    hp = 1.5 * (lp - 1.3) + 0.4
    lp = np.concatenate([np.full(n_idle, 1.3), lp])
    hp = np.concatenate([np.full(n_idle, 0.4), hp])
    turning = np.concatenate([np.zeros(n_idle, bool), np.ones(len(t), bool)])
    sig = np.zeros((len(lp), 2))
    for name, a in TRUTH.items():
        n, ang = int(name[0]), (lp if name.endswith("LP") else hp)
        # at rest there is no unbalance force: the probes see noise only
        sig += np.where(turning[:, None],
                        np.real(np.array([a, a * FORWARD])[None, :]
                                * np.exp(1j * n * ang)[:, None]), 0.0)
    rng = np.random.default_rng(seed)
    sig[n_idle:] += NOISE * rng.standard_normal((len(t), 2))
    sig[:n_idle] += NOISE * np.random.default_rng(seed + 1).standard_normal((n_idle, 2))
    return sig, {"lp": lp, "hp": hp}


def node_like_tracker() -> StreamingOrderTracker:
    return StreamingOrderTracker(["P_x", "P_y"], FS, sweep_rate_hz_per_s=NODE_SWEEP_HZ_PER_S,
                                 lag_s=0.4, output_rate_hz=10.0)


def stream(tracker, sig, ang, watch=None) -> OrderTrackResult:
    parts = []
    for i in range(0, len(sig), BLOCK):
        parts.append(tracker.process(sig[i:i + BLOCK], {k: v[i:i + BLOCK] for k, v in ang.items()},
                                     i / FS))
        if watch is not None:
            watch(tracker)
    parts.append(tracker.flush())
    return OrderTrackResult.concatenate(parts)


@pytest.fixture(scope="module")
def runs():
    """The run-up straight from rest, and the same after 64 s of standstill; the largest
    covariance entry the second run's estimator held after any block."""
    short = stream(node_like_tracker(), *record(0.0, seed=7))
    p_max = [0.0]

    def watch(tracker):
        p_max[0] = max(p_max[0], float(np.abs(tracker._core.est.P).max()))
    long = stream(node_like_tracker(), *record(IDLE_S, seed=7), watch=watch)
    return short, long, p_max[0]


def test_standstill_is_reported_as_no_estimate_and_the_state_stays_bounded(runs):
    _, long, p_max = runs
    assert long.bandwidth_hz == pytest.approx(math.sqrt(NODE_SWEEP_HZ_PER_S))
    idle = long.times < IDLE_S
    assert idle.sum() == pytest.approx(10 * IDLE_S, abs=2)        # 10 estimates/s went on
    assert np.isfinite(long.amplitude).all() and np.isfinite(long.amplitude_sigma).all()
    # every order at rest: exactly 0, flagged LOW_SNR (and its mirror line too close:
    # no close-order bound at rest, NaN, so the fixed rule decides; error_bound.py)
    assert np.array_equal(long.amplitude[idle], np.zeros_like(long.amplitude[idle]))
    assert (long.quality[idle] & Quality.LOW_SNR).all()
    assert (long.quality[idle] & Quality.ORDERS_TOO_CLOSE).all()
    assert np.isnan(long.error_bound_pct[idle]).all()
    # nothing absurd anywhere: no estimate above twice the largest true amplitude
    assert np.abs(long.amplitude).max() < 2 * max(abs(a) for a in TRUTH.values())
    # the covariance (units of the noise variance) never exceeded the reset bound
    assert p_max <= 2.0 * kalman.MAX_VARIANCE


def test_after_the_standstill_the_run_up_is_tracked_as_if_it_had_never_stopped(runs):
    short, long, _ = runs
    after = long.times >= IDLE_S
    np.testing.assert_allclose(long.times[after] - IDLE_S, short.times, atol=1e-9)
    scale = np.abs(short.amplitude).max()
    diff = np.abs(long.amplitude[after] - short.amplitude).max()
    print(f"largest difference after 64 s of standstill: {diff / scale:.2e} of {scale:.3g} um")
    assert diff <= 1e-9 * scale
    # flags other than LOW_SNR (its noise estimate remembers the standstill) agree too
    other = ~np.uint8(Quality.LOW_SNR)
    assert np.array_equal(long.quality[after] & other, short.quality & other)


@pytest.mark.parametrize("which", ["streaming", "offline"])
def test_the_run_up_after_a_standstill_matches_the_truth(runs, which):
    if which == "streaming":
        res = runs[1]
    else:
        res = track_orders(*record(IDLE_S, seed=11), FS, channel_names=["P_x", "P_y"])
    after = res.times > IDLE_S
    assessed = 0
    for k, order in enumerate(res.orders):
        want = np.array([TRUTH[order.name], TRUTH[order.name] * FORWARD])
        ok = after[:, None] & (res.quality[:, k, :] == 0) & (np.abs(want) >= ROI_UM)[None, :]
        assessed += ok.sum()
        rel = np.abs(res.amplitude[:, k, :] / want[None, :] - 1.0)[ok]
        dphi = np.degrees(np.abs(np.angle(res.amplitude[:, k, :] / want[None, :])))[ok]
        print(f"{which} {order}: {ok.sum()} estimates, amplitude error {100 * rel.max():.3f} %, "
              f"phase {dphi.max():.3f} deg")
        assert rel.max() < 0.01 and dphi.max() < 1.0
        # an order is estimated from when its frequency reaches B (1xLP: 134 r/min)
        first = res.times[ok.any(axis=1)].min() - IDLE_S
        f_first = order.harmonic * (RAMP_RPM_S * first / 60.0) * (1.5 if order.shaft == "hp"
                                                                  else 1.0)
        assert f_first >= res.bandwidth_hz
    assert assessed > 0.5 * after.sum() * 8


def test_two_orders_held_on_one_line_stay_bounded_and_are_tracked_once():
    """HP at exactly 2 x LP for 60 s: 1xHP and 2xLP are one line.  Before the fix the
    split between them ran away (a 5 um signal gave 15 um estimates after 3 s and the
    covariance lost positive definiteness); now the coincidence is detected after one
    settling time (coincidence.py) and the line is tracked once, as 1xHP (listed first),
    2xLP reporting the same line, never a split of it."""
    t = np.arange(int(60 * FS)) / FS
    lp = 2 * math.pi * 40.0 * t
    ang = {"lp": lp, "hp": 2.0 * lp}
    a_sum = 5.0 * np.exp(0.3j)
    rng = np.random.default_rng(3)
    sig = np.column_stack([np.real(a_sum * np.exp(2j * lp)), np.real(2.0 * np.exp(1j * lp))])
    sig += NOISE * rng.standard_normal(sig.shape)
    tracker = StreamingOrderTracker(["a", "b"], FS, sweep_rate_hz_per_s=NODE_SWEEP_HZ_PER_S)
    p_max = [0.0]

    def watch(tr):
        p = tr._core.est.P
        p_max[0] = max(p_max[0], float(np.abs(p).max()))
        assert np.linalg.eigvalsh(p).min() > 0.0        # still a covariance
    res = stream(tracker, sig, ang, watch)
    assert np.isfinite(res.amplitude).all() and p_max[0] <= 2.0 * kalman.MAX_VARIANCE
    k_hp, k_2lp = res.order_index("1xHP"), res.order_index("2xLP")
    assert (res.quality[:, [k_hp, k_2lp], :] & Quality.ORDERS_TOO_CLOSE).all()
    # a reset of one of the two (its variance reached the bound) restarts it: SETTLING
    settled = (res.times > 2.0) & ~(res.quality[:, k_hp, 0] & Quality.SETTLING).astype(bool) \
        & ~(res.quality[:, k_2lp, 0] & Quality.SETTLING).astype(bool)
    assert settled.mean() > 0.8
    line = res.amplitude[settled, k_hp, 0]
    err = np.abs(line / a_sum - 1.0)
    print(f"1xHP (the line, tracked once) against its amplitude: max error "
          f"{100 * err.max():.3f} %")
    assert err.max() < 0.01
    # 2xLP is that line against its own carrier (here the same phase: HP = 2 LP exactly)
    assert np.abs(res.amplitude[settled, k_2lp, :] - res.amplitude[settled, k_hp, :]).max() \
        < 1e-12 * abs(a_sum)
    merged = res.coincident_with[:, k_2lp] == k_hp
    assert merged[res.times > 2.0].all() and (res.coincident_with[:, [0, 1, 3]] == -1).all()
    assert np.abs(res.amplitude).max() < 2 * abs(a_sum)
