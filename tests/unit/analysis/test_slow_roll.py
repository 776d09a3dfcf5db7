"""Slow-roll compensation takes a constant runout vector out of the 1x Bode data.

Synthetic run-up (closed form): 1xLP = single-DOF unbalance response + a
constant runout vector (what a probe sees of a scratched or magnetised
target), noise-free. Compensated over the slow-roll range, the estimates are
the unbalance response alone; the subtracted vector is the runout.
"""

import math

import numpy as np
import pytest

from rig_nodes.analysis import track_orders
from rig_nodes.analysis.slow_roll import compensate
from rig_nodes.errors import RigError
from rig_nodes.testing import synthetic as sy

FS = 2000.0
RUNOUT = 2.0 * np.exp(0.5j)          # um 0-pk


@pytest.fixture(scope="module")
def tracked():
    t = np.arange(int(20 * FS)) / FS
    lp, w = sy.ramp_angle(t, 3.0, 83.0, 20.0), sy.ramp_speed(t, 3.0, 83.0, 20.0)
    truth = sy.sdof_unbalance_response(w, 2 * math.pi * 50.0, 0.05, 5.0, 0.3)
    sig = sy.harmonic(lp, 1, truth + RUNOUT)[:, None]
    res = track_orders(sig, {"lp": lp}, FS, ["1xLP"], channel_names=["D1_x"])
    return res, truth[np.round(res.times * FS).astype(int)]


def test_compensated_estimates_are_the_response_without_runout(tracked):
    res, truth = tracked
    comp, vectors = compensate(res, (300.0, 600.0))         # r/min: 5-10 Hz, r = 0.1-0.2
    # at slow roll the response itself is r^2 / (1 - r^2) x 5 um: 0.05-0.2 um, so the
    # vector is the runout plus that small part (its mean over the range)
    w = res.speed_rad_s[:, 0]
    rpm = res.speed_rpm[:, 0]
    inside = (rpm >= 300) & (rpm <= 600) & (res.quality[:, 0, 0] == 0)
    expected = RUNOUT + sy.sdof_unbalance_response(w[inside], 2 * math.pi * 50.0, 0.05, 5.0,
                                                   0.3).mean()
    assert vectors[0, 0] == pytest.approx(expected, abs=1e-3)
    fast = (res.speed_rpm[:, 0] > 1500) & (res.quality[:, 0, 0] == 0)
    est = comp.amplitude[fast, 0, 0]
    offset = expected - RUNOUT                           # the slow-roll response removed too
    np.testing.assert_allclose(est, truth[fast] - offset, atol=0.01 * np.abs(truth[fast]).max())
    raw_err = np.abs(res.amplitude[fast, 0, 0] - truth[fast]).max()
    assert raw_err > 1.5                                 # uncompensated: the runout is in it


def test_a_slow_roll_range_outside_the_run_is_refused(tracked):
    res, _ = tracked
    with pytest.raises(RigError, match=r"slow_roll_rpm = \[9000, 9500\]: no unflagged 1xLP"):
        compensate(res, (9000.0, 9500.0))
    with pytest.raises(RigError, match="slow_roll_rpm"):
        compensate(res, (600.0, 300.0))
