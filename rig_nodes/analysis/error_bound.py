"""Error bound of the offline order estimates from close orders; ORDERS_TOO_CLOSE from it.

The fixed rule of bandwidth.py (flag two lines closer than 2B plus what their
separation changes in one settling time) is far wider than the error it
guards: the joint smoother separates close lines exactly while their envelopes
are cubic (its 2-pole model is a smoothing spline), however close the lines
are; what it cannot separate is envelope *curvature* (a resonance, the ends of
a ramp) while the lines are close.  At a 0.5 Hz/s crossing of 1xHP and 2xLP
the rule flagged 12 s where the error stayed below 0.05 %.

Where the data cannot tell two lines i, j apart, the smoother splits their
envelopes a_i, a_j by its prior alone: the error e of a_i (and -e P of a_j,
``P = exp(i (theta_i - theta_j))``) minimises
``|D^2 (a_i + e)|^2 + |D^2 (a_j - e P)|^2`` (D^2 the second difference), i.e.

    (D^T D^2 + P* D^T D^2 P) e = -D^T D^2 a_i + P* D^T D^2 a_j .

The operator on the left weighs the separation: for |f_i - f_j| >> B its
second term, ~ (2 pi (f_i - f_j) dt)^4, makes e ~ curvature / separation^4; for
close lines e spreads over the memory time 0.77 / |f_i - f_j| (the slowest root
of g^4 + (g - df)^4).  The estimates themselves are the minimiser, so inserting
them makes the right side vanish: the error in the ambiguous direction is not
observable from the data.  The bound therefore takes the two right-side terms
apart, each as if the whole curvature were the other line's,

    bound_i = sum_j ( |L^-1 D^T D^2 a_i| + |L^-1 P* D^T D^2 a_j| ) / |a_i| ,

with the estimates for a_i, a_j (so it is the error a wrong split *could* make
of what was measured).  It is a relative complex error: it bounds the relative
amplitude error and, as asin(bound), the phase error.  ORDERS_TOO_CLOSE is set
where it exceeds `AMPLITUDE_BOUND_PCT` (1 %); the phase criterion (1 deg) is
then implied (1 deg needs 1.75 %).  Pairs whose lines stay more than
`FAR_BANDWIDTHS` x B apart contribute nothing (< 1e-4 of the curvature, and the
output grid could alias their phase); the mirror lines (f_i + f_j, standstill)
stay with the LOW_SNR / SETTLING rules, and a copy of a coinciding order (coincidence.py)
keeps its flag.

Checked on noise-free signals (tests/unit/analysis/test_close_order_bound.py),
time flagged vs time the true error exceeds 1 % / 1 deg:

| case | true error > 1 % | new flag | old 2B rule |
|---|---|---|---|
| 2xLP x 1xHP crossing at 0.5 Hz/s (error < 0.05 %) | 0 s | 0 s | 12.2 s |
| 1xHP 0.3 Hz above 2xLP: ramp, 30 s dwell, ramp | 21.2 / 26.4 s | 25.7 / 32.2 s | 39 s |
| 1xLP x 1xHP crossing on both resonances | 1.04 / 1.19 s | 1.14 / 1.31 s | 3.0 s |

and the flag covers every erroneous estimate.  Offline only: the streaming tracker has no future
data and keeps the fixed rule (and OrderTrack has no field for the bound).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np

from rig_nodes.analysis.quality import Quality
from rig_nodes.analysis.result import OrderTrackResult

AMPLITUDE_BOUND_PCT = 1.0
PHASE_BOUND_DEG = 1.0          # implied by the amplitude bound (asin(1 %) = 0.57 deg)
FAR_BANDWIDTHS = 10.0          # lines farther apart than this x B: no contribution


def close_order_bound(result: OrderTrackResult) -> np.ndarray:
    """(n, K, C) relative error bound (fraction) of each estimate from close orders; NaN
    where the estimate is at the noise floor (LOW_SNR)."""
    from scipy.sparse import diags
    from scipy.sparse.linalg import splu
    n, k_orders, n_ch = result.amplitude.shape
    bound = np.zeros((n, k_orders, n_ch))
    far = FAR_BANDWIDTHS * result.bandwidth_hz
    freq = result.signed_frequency_hz          # the carriers' phases turn with the sign
    taken = result.coincident_with              # (n, K): the order an estimate is a copy of
    for lo, hi in _runs(result.times):
        m = hi - lo
        if m < 8:
            continue
        t = result.times[lo:hi]
        dt = float(np.median(np.diff(t)))
        f = freq[lo:hi]
        theta = 2.0 * math.pi * np.concatenate(
            [np.zeros((1, k_orders)), np.cumsum(0.5 * (f[1:] + f[:-1]) * dt, axis=0)])
        d2 = diags([np.ones(m - 2), -2.0 * np.ones(m - 2), np.ones(m - 2)], [0, 1, 2],
                   shape=(m - 2, m))
        dtd = (d2.T @ d2).tocsc()
        amp = result.amplitude[lo:hi]
        for i in range(k_orders):
            for j in range(k_orders):
                sep = np.abs(np.abs(f[:, i]) - np.abs(f[:, j]))
                if j == i or not (sep < far).any():
                    continue
                if taken is not None and ((taken[lo:hi, i] == j) | (taken[lo:hi, j] == i)).any():
                    continue        # one line tracked once (coincidence.py), flagged there
                p = np.exp(1j * (theta[:, i] - theta[:, j]))
                op = dtd + diags(p.conj()) @ dtd @ diags(p)
                # a tiny ridge keeps the operator regular where the lines run together
                op = op + diags(np.full(m, 1e-12 * float(np.abs(op.diagonal()).max())))
                lu = splu(op.tocsc().astype(complex))
                own = lu.solve(np.asarray(dtd @ amp[:, i, :], dtype=complex))
                other = lu.solve(np.asarray(p.conj()[:, None] * (dtd @ amp[:, j, :]),
                                            dtype=complex))
                part = np.abs(own) + np.abs(other)
                part[sep >= far] = 0.0
                bound[lo:hi, i, :] += part
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = bound / np.abs(result.amplitude)
    rel[(result.quality & Quality.LOW_SNR) > 0] = np.nan
    return rel


def reflag_close_orders(result: OrderTrackResult) -> tuple[OrderTrackResult, np.ndarray]:
    """The result with ORDERS_TOO_CLOSE where the bound exceeds 1 % (instead of the fixed
    separation rule) and the bound in percent, (n, K, C)."""
    pct = 100.0 * close_order_bound(result)
    over = np.nan_to_num(pct, nan=0.0) > AMPLITUDE_BOUND_PCT
    if result.coincident_with is not None:          # a copy of a coinciding order stays
        over |= (result.coincident_with >= 0)[:, :, None]     # flagged (coincidence.py)
    close = np.uint8(Quality.ORDERS_TOO_CLOSE)
    q = (result.quality & ~close) | np.where(over, close, np.uint8(0))
    meta = dict(result.meta)
    meta["orders_too_close"] = (f"close-order error bound above {AMPLITUDE_BOUND_PCT:g} % "
                                "(rig_nodes/analysis/error_bound.py)")
    return replace(result, quality=q.astype(np.uint8), meta=meta), pct


def bound_deg(pct) -> np.ndarray:
    """Phase error bound (deg) of a relative complex error bound in percent."""
    return np.degrees(np.arcsin(np.clip(np.asarray(pct, float) / 100.0, 0.0, 1.0)))


def _runs(times: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges of evenly spaced estimates (a gap between segments splits them)."""
    if len(times) < 2:
        return [(0, len(times))]
    dt = np.diff(times)
    cuts = np.nonzero(dt > 1.5 * float(np.median(dt)))[0] + 1
    edges = [0, *cuts.tolist(), len(times)]
    return list(itertools.pairwise(edges))
