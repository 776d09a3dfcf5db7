"""The ORDERS_TOO_CLOSE flag from the close-order error bound, against the true error.

Noise-free synthetic dual-rotor signals (exact shaft angles of piecewise-linear
speed paths, single-DOF steady-state envelopes along them: rig_nodes.analysis.
synthetic), tracked offline; the true error of each estimate is known. Done
when (issue 16): the flagged time is within 2x of the time the error really
exceeds 1 % / 1 deg, and covers it.

* crossing: 2xLP and 1xHP cross at 0.5 Hz/s (the fixed 2B rule flags 12 s;
  the error never reaches 1 %): nothing may be flagged;
* dwell: 1xHP runs 0.3 Hz above 2xLP through a ramp, a 30 s dwell and a ramp
  (the error exceeds 1 % on the ramps and decays through the dwell with the
  memory time 0.77 / 0.3 Hz);
* resonant crossing: 1xLP and 1xHP cross on a resonance of both (zeta 0.03).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from rig_nodes.analysis import Quality, track_orders
from rig_nodes.analysis.error_bound import bound_deg, reflag_close_orders
from rig_nodes.testing import synthetic as sy

FS = 2000.0
ORDERS = ("1xLP", "1xHP", "2xLP", "2xHP")


def piecewise(t, knots):
    """Angle (rad) and speed (rad/s) of a shaft whose frequency (Hz) is linear between knots."""
    tk, fk = zip(*knots)
    f = np.interp(t, tk, fk)
    angle = 2 * np.pi * np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) / FS)])
    return angle, 2 * np.pi * f


def record(lp_knots, hp_knots, duration, lp_res, hp_res):
    t = np.arange(int(duration * FS)) / FS
    lp, w_lp = piecewise(t, lp_knots)
    hp, w_hp = piecewise(t, hp_knots)
    truth = {"1xLP": sy.sdof_unbalance_response(w_lp, *lp_res),
             "1xHP": sy.sdof_unbalance_response(w_hp, *hp_res) + 1.0,
             "2xLP": 4.0 * np.exp(0.7j) + 0.5 * sy.sdof_unbalance_response(2 * w_lp, *hp_res),
             "2xHP": 3.0 * np.exp(-2.0j) * np.ones_like(t)}
    angles = {"lp": lp, "hp": hp}
    sig = sum(sy.harmonic(angles[o[2:].lower()], int(o[0]), a) for o, a in truth.items())
    return sig[:, None], angles, truth


CASES = {
    "crossing": lambda: record([(0, 30), (50, 40)], [(0, 47.5), (50, 92.5)], 50,
                               (2 * np.pi * 35, 0.05, 5, 0.3), (2 * np.pi * 80, 0.05, 3, -1)),
    "dwell": lambda: record([(0, 30), (5, 35), (35, 35), (40, 40)],
                            [(0, 60.3), (5, 70.3), (35, 70.3), (40, 80.3)], 40,
                            (2 * np.pi * 33, 0.05, 5, 0.3), (2 * np.pi * 71, 0.05, 3, -1)),
    "resonant crossing": lambda: record([(0, 50), (10, 80)], [(0, 75), (10, 60)], 10,
                                        (2 * np.pi * 66.7, 0.03, 5, 0.3),
                                        (2 * np.pi * 66.7, 0.03, 3, -1)),
}


@functools.lru_cache(maxsize=4)
def tracked(case):
    sig, angles, truth = CASES[case]()
    res = track_orders(sig, angles, FS, ORDERS, channel_names=["x"])
    idx = np.round(res.times * FS).astype(int)
    new, pct = reflag_close_orders(res)
    return res, new, pct, {k: v[idx] for k, v in truth.items()}


def durations(case, order):
    res, new, _, truth = tracked(case)
    k = res.order_index(order)
    est, true = res.amplitude[:, k, 0], truth[order]
    rel = np.abs(est - true) / np.abs(true)
    dphi = np.degrees(np.abs(np.angle(est / true)))
    judged = (res.quality[:, k, 0] & Quality.SETTLING) == 0
    bad = ((rel > 0.01) | (dphi > 1.0)) & judged
    flagged = ((new.quality[:, k, 0] & Quality.ORDERS_TOO_CLOSE) > 0) & judged
    old = ((res.quality[:, k, 0] & Quality.ORDERS_TOO_CLOSE) > 0) & judged
    dt = float(np.median(np.diff(res.times)))
    return bad.sum() * dt, flagged.sum() * dt, (bad & flagged).sum() * dt, old.sum() * dt, \
        rel[judged].max()


@pytest.mark.parametrize("order", ["1xHP", "2xLP"])
def test_a_crossing_without_error_is_not_flagged(order, record_property):
    bad, flagged, _, old, worst = durations("crossing", order)
    assert bad == 0.0 and worst < 0.001                 # the estimator is right throughout
    assert old > 10.0                                   # what the fixed rule flagged
    assert flagged == 0.0
    record_property("flag", f"crossing {order}: error max {100 * worst:.3f} %, old flag "
                            f"{old:.1f} s, new flag {flagged:.1f} s")


@pytest.mark.parametrize("case,orders", [("dwell", ("1xHP", "2xLP")),
                                         ("resonant crossing", ("1xLP", "1xHP"))])
def test_the_flag_covers_the_error_and_is_within_2x_of_it(case, orders, record_property):
    for order in orders:
        bad, flagged, both, old, _ = durations(case, order)
        assert bad > 0.5                                 # the case has an error to flag
        assert both >= 0.98 * bad                        # every erroneous estimate flagged
        assert flagged <= 2.0 * bad, (order, bad, flagged)
        record_property(f"flag {order}", f"{case} {order}: error > 1 % for {bad:.2f} s, "
                                         f"new flag {flagged:.2f} s, old flag {old:.2f} s")
    for order in set(ORDERS) - set(orders):             # the far orders: right, not flagged
        bad, flagged, *_ = durations(case, order)
        assert bad == 0.0 and flagged == 0.0


def test_the_bound_is_published_in_percent_and_degrees():
    _, _, pct, _ = tracked("resonant crossing")
    assert np.nanmax(pct) > 1.0 and np.nanmin(pct) >= 0.0
    assert bound_deg(1.0) == pytest.approx(math.degrees(math.asin(0.01)))
    assert bound_deg(1.75) == pytest.approx(1.0, abs=0.01)      # 1 deg needs 1.75 %
