"""The live analyzer's close-order error bound (causal) against the offline one and the truth.

The streaming tracker flags ORDERS_TOO_CLOSE from `CausalCloseOrderBound`: the
bound of each estimate from the estimates up to it (error_bound.py).  On the
noise-free cases of test_close_order_bound.py, tracked block by block as the
analyzer does, the live flag must cover every live estimate whose true error
exceeds 1 % / 1 deg and stay within 2x of it (issue 16), and agree with the
offline flag of the same record (`rig analyze`) to within a stated tolerance.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from test_close_order_bound import CASES, FS, ORDERS, tracked

from rig_nodes.analysis import Quality, StreamingOrderTracker
from rig_nodes.analysis.error_bound import bound_of_arrays
from rig_nodes.analysis.result import OrderTrackResult

BLOCK = 200                     # samples per block, as the simulator publishes them (0.1 s)


@functools.lru_cache(maxsize=3)
def live(case):
    sig, angles, truth = CASES[case]()
    offline = tracked(case)[0]
    trk = StreamingOrderTracker(["x"], FS, ORDERS, bandwidth_hz=offline.bandwidth_hz)
    parts = [trk.process(sig[a:a + BLOCK], {s: v[a:a + BLOCK] for s, v in angles.items()},
                         a / FS) for a in range(0, len(sig), BLOCK)]
    res = OrderTrackResult.concatenate([p for p in [*parts, trk.flush()] if len(p)])
    idx = np.round(res.times * FS).astype(int)
    return res, {k: v[idx] for k, v in truth.items()}


def live_durations(case, order):
    res, truth = live(case)
    k = res.order_index(order)
    est, true = res.amplitude[:, k, 0], truth[order]
    judged = (res.quality[:, k, 0] & Quality.SETTLING) == 0
    bad = ((np.abs(est - true) > 0.01 * np.abs(true))
           | (np.degrees(np.abs(np.angle(est / true))) > 1.0)) & judged
    flagged = ((res.quality[:, k, 0] & Quality.ORDERS_TOO_CLOSE) > 0) & judged
    dt = float(np.median(np.diff(res.times)))
    return bad.sum() * dt, flagged.sum() * dt, (bad & flagged).sum() * dt


def test_every_live_estimate_carries_its_bound():
    res, _ = live("resonant crossing")
    assert res.error_bound_pct is not None and res.error_bound_pct.shape == res.amplitude.shape
    low = (res.quality & Quality.LOW_SNR) > 0
    assert np.isnan(res.error_bound_pct[low]).all()
    known = np.isfinite(res.error_bound_pct)
    # no bound only where the record is too young for the pair (the first 8 estimates, or
    # shorter than the memory time 0.77 / separation where the lines meet): a few estimates
    assert (~known & ~low).mean() < 0.01
    assert (res.error_bound_pct[known] >= 0).all()
    # the flag is the bound > 1 % where there is one (no coinciding copies here)
    close = (res.quality & Quality.ORDERS_TOO_CLOSE) > 0
    np.testing.assert_array_equal(close[known], res.error_bound_pct[known] > 1.0)


@pytest.mark.parametrize("case,orders", [("dwell", ("1xHP", "2xLP")),
                                         ("resonant crossing", ("1xLP", "1xHP"))])
def test_the_live_flag_covers_the_error_and_is_within_2x_of_it(case, orders, record_property):
    for order in orders:
        bad, flagged, both = live_durations(case, order)
        assert bad > 0.5
        assert both >= 0.98 * bad
        assert flagged <= 2.0 * bad, (order, bad, flagged)
        record_property(f"live flag {order}", f"{case} {order}: live error > 1 % for "
                                              f"{bad:.2f} s, live flag {flagged:.2f} s")


def test_a_crossing_without_error_is_hardly_flagged_live():
    """2xLP x 1xHP at 0.5 Hz/s: no error; the fixed rule flagged > 10 s.  The causal bound
    has a free end where the lines meet and flags 2xLP for 1.4 s there."""
    for order in ("1xHP", "2xLP"):
        bad, flagged, _ = live_durations("crossing", order)
        assert bad == 0.0
        assert flagged <= 2.0


def test_the_live_bound_is_the_offline_bound_of_the_record_so_far():
    """Exact: the causal recursion against `bound_of_arrays` of the estimates up to m."""
    res, _ = live("resonant crossing")
    for m in (40, 300, 480, 520, 700, len(res) - 1):
        part = slice(0, m + 1)
        off = 100.0 * bound_of_arrays(res.times[part], res.amplitude[part],
                                      res.signed_frequency_hz[part], res.quality[part],
                                      res.coincident_with[part], res.bandwidth_hz)[-1]
        np.testing.assert_allclose(res.error_bound_pct[m], off, rtol=1e-7, atol=1e-9)


def test_live_and_offline_bound_agree_on_the_resonant_crossing(record_property):
    """Tolerance: the causal bound is conservative (>= the offline bound of the whole
    record wherever that exceeds 0.5 %: it has no curvature to come to share the error
    with), so the live flag holds the offline one and adds at most 0.6 s to it (1.5
    smoother lags 1/B = 0.41 s) on a flag of 1.1-1.3 s."""
    res, _ = live("resonant crossing")
    _, off, off_pct, _ = tracked("resonant crossing")
    near = np.clip(np.searchsorted(off.times, res.times), 0, len(off.times) - 1)
    assert np.abs(off.times[near] - res.times).max() <= 0.011      # the grids line up
    dt = float(np.median(np.diff(res.times)))
    for order in ("1xLP", "1xHP"):
        k = res.order_index(order)
        judged = (res.quality[:, k, 0] & Quality.SETTLING) == 0
        lf = ((res.quality[:, k, 0] & Quality.ORDERS_TOO_CLOSE) > 0) & judged
        of = ((off.quality[near, k, 0] & Quality.ORDERS_TOO_CLOSE) > 0) & judged
        assert (of & ~lf).sum() * dt <= 0.02                         # one estimate at most
        extra = (lf & ~of).sum() * dt
        assert extra <= 0.6, (order, extra)
        big = (off_pct[near, k, 0] > 0.5) & np.isfinite(res.error_bound_pct[:, k, 0])
        assert big.sum() > 50
        assert (res.error_bound_pct[big, k, 0] >= off_pct[near[big], k, 0]).mean() >= 0.98
        record_property(f"live vs offline {order}", f"live flag {lf.sum() * dt:.2f} s, "
                                                    f"offline {of.sum() * dt:.2f} s")
