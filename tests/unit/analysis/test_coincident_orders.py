"""Orders that coincide under the run's speed law: found exactly, tracked once, reported.

HP = 1.5 x LP (the rig's default law) plus a constant phase: 0.5xLP and 1xHP-1xLP are
one line, so are 1xHP and 1.5xLP, and 2xLP+1xHP and 3.5xLP; 1xLP and 2xHP meet none.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rig_nodes.analysis import StreamingOrderTracker, track_orders
from rig_nodes.analysis.coincidence import merge_map
from rig_nodes.analysis.order_spec import coincidence_ratios, coincident_pairs, parse_orders
from rig_nodes.analysis.result import OrderTrackResult
from rig_nodes.testing import synthetic as sy

FS = 5000.0
NOISE = 0.1
ORDERS = ("0.5xLP", "1xLP", "1xHP-1xLP", "1xHP", "1.5xLP", "2xLP+1xHP", "3.5xLP", "2xHP")
EXPECTED = {("0.5xLP", "1xHP-1xLP"), ("1xHP", "1.5xLP"), ("2xLP+1xHP", "3.5xLP")}
HP_PHASE = 0.7                   # rad: Psi_HP = 1.5 Psi_LP + 0.7


def test_the_speed_law_gives_exactly_the_coinciding_pairs():
    orders = parse_orders(ORDERS)
    pairs = {(orders[i].name, orders[j].name) for i, j in coincident_pairs(orders, 1.5)}
    assert pairs == EXPECTED
    assert coincident_pairs(orders, 1.4) == []
    # and the other way round: the ratios at which two orders are one line
    a, b = parse_orders(["0.5xLP", "1xHP-1xLP"])
    assert [float(r) for r in coincidence_ratios(a, b)] == [0.5, 1.5]
    assert coincidence_ratios(*parse_orders(["1xLP", "2xLP"])) == ()


def run_at_fixed_ratio(seconds=12.0, seed=5):
    """LP 25 -> 50 Hz, HP = 1.5 LP + 0.7 rad; lines 0.5xLP (A1), 1xHP (A2), 1xLP (A3)."""
    t = np.arange(int(seconds * FS)) / FS
    lp = sy.ramp_angle(t, 25, 50, seconds)
    hp = 1.5 * lp + HP_PHASE
    a1, a2, a3 = 3.0 * np.exp(0.5j), 3.0 * np.exp(-1.0j), 4.0 * np.exp(2.2j)
    rng = np.random.default_rng(seed)
    sig = (np.real(a1 * np.exp(0.5j * lp)) + np.real(a2 * np.exp(1j * hp))
           + np.real(a3 * np.exp(1j * lp)) + NOISE * rng.standard_normal(len(t)))
    return t, sig[:, None], {"lp": lp, "hp": hp}, (a1, a2, a3)


def _settled(res, k):
    return (res.quality[:, k, 0] & ~np.uint8(1)) == 0     # flags other than ORDERS_TOO_CLOSE


def check_tracked_once(res, truth, label):
    a1, a2, a3 = truth
    pairs = {tuple(e["orders"]) for e in res.coincidences()}
    assert pairs == EXPECTED, label
    names = [o.name for o in res.orders]
    for rep, alias, want, turn in (("0.5xLP", "1xHP-1xLP", a1, np.exp(-1j * HP_PHASE)),
                                   ("1xHP", "1.5xLP", a2, np.exp(1j * HP_PHASE))):
        i, j = names.index(rep), names.index(alias)
        ok = _settled(res, i) & (res.coincident_with[:, j] == i)
        assert ok.mean() > 0.7, (label, rep)
        est = res.amplitude[ok, i, 0]
        err = np.abs(est / want - 1.0)
        print(f"{label}: {rep} (also {alias}) tracked once: max error {100 * err.max():.3f} % "
              f"of the line")
        assert err.max() < 0.01                             # the whole line, not a share
        # the alias is the same line against its own carrier
        assert np.allclose(res.amplitude[ok, j, 0], est * turn, rtol=1e-9, atol=0)
        assert (res.quality[ok, j, 0] & 1).all()            # ORDERS_TOO_CLOSE
    k = names.index("1xLP")
    ok = res.quality[:, k, 0] == 0
    assert (res.coincident_with[:, k] == -1).all() and ok.mean() > 0.7
    assert np.abs(res.amplitude[ok, k, 0] / a3 - 1.0).max() < 0.01
    assert (res.coincident_with[:, names.index("2xHP")] == -1).all()


def test_coinciding_orders_are_tracked_once_offline(tmp_path):
    t, sig, ang, truth = run_at_fixed_ratio()
    res = track_orders(sig, ang, FS, ORDERS)
    check_tracked_once(res, truth, "offline")
    # the order map labels each line once, with all its names
    fig = res.plot_order_map(tmp_path / "order_map.png")
    assert [x.get_text() for x in fig.axes[0].texts] == [
        "0.5xLP = 1xHP-1xLP", "1xLP", "1xHP = 1.5xLP", "2xLP+1xHP = 3.5xLP", "2xHP"]
    # offline, the whole run coincides: every estimate of the alias comes from its line
    entry = next(e for e in res.coincidences() if e["orders"] == ["0.5xLP", "1xHP-1xLP"])
    assert entry["fraction_of_estimates"] == 1.0 and entry["tracked_as"] == "0.5xLP"
    assert entry["coincide_at_hp_lp_ratio"] == [0.5, 1.5]


def test_coinciding_orders_are_tracked_once_streaming():
    t, sig, ang, truth = run_at_fixed_ratio()
    tr = StreamingOrderTracker(["x"], FS, ORDERS, sweep_rate_hz_per_s=2 * 3.5 * 25 / 12)
    parts = [tr.process(sig[i:i + 500], {s: a[i:i + 500] for s, a in ang.items()}, t[i])
             for i in range(0, len(t), 500)]
    res = OrderTrackResult.concatenate(parts + [tr.flush()])
    check_tracked_once(res, truth, "streaming")


def test_crossing_lines_are_not_coincident():
    """1xLP through a constant 1xHP at the sweep rate the bandwidth is made for (B^2): the
    lines are within 5 % of B for 0.1 / B, far less than the settling time 1/B."""
    b, fs_est = math.sqrt(20.0), 400.0
    t = np.arange(401) / fs_est
    f = np.column_stack([40.0 + 20.0 * t, np.full(len(t), 50.0)])          # 20 Hz/s
    merge, _ = merge_map(f, b, fs_est, b, causal=False)
    assert (merge == -1).all()
    # held on one line for a settling time (90 steps) they are, for exactly that stretch
    need = math.ceil(fs_est / b)
    for length, merged in ((need - 1, 0), (need, need), (3 * need, 3 * need)):
        line = np.concatenate([np.full(100, 45.0), np.full(length, 50.0), np.full(100, 55.0)])
        f = np.column_stack([line, np.full(len(line), 50.0)])
        merge, _ = merge_map(f, b, fs_est, b, causal=False)
        assert (merge[:, 1] == 0).sum() == merged and (merge[:, 0] == -1).all()
        assert (merge[100:100 + length, 1] == (0 if merged else -1)).all()


@pytest.mark.parametrize("causal", [True, False])
def test_the_persistence_rule_is_the_same_in_pieces(causal):
    """Run lengths carried across calls: the streaming decision does not depend on how
    the steps are cut (causal); the offline one sees the whole stretch."""
    f = np.column_stack([np.full(3000, 30.0), np.full(3000, 30.0)])
    f[:1000, 1] = 35.0
    whole, _ = merge_map(f, 1.0, 200.0, 1.0, causal=causal)
    if causal:
        pieces, runs = [], None
        for i in range(0, 3000, 170):
            m, runs = merge_map(f[i:i + 170], 1.0, 200.0, 1.0, runs, causal=True)
            pieces.append(m)
        assert np.array_equal(np.concatenate(pieces), whole)
        assert (whole[1000:1199, 1] == -1).all() and (whole[1199:, 1] == 0).all()
    else:
        assert (whole[1000:, 1] == 0).all() and (whole[:1000, 1] == -1).all()
