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

and the flag covers every erroneous estimate.  The streaming tracker (live analyzer) flags from
`CausalCloseOrderBound`, the bound of the record so far, and publishes it as
OrderTrack.error_bound_pct.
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
NYQUIST_SHARE = 0.8           # causal bound: pairs up to this x the output grid's Nyquist
MEMORY_TIME = 0.77             # x 1 / |f_i - f_j|: how far back the split of two lines reaches


def close_order_bound(result: OrderTrackResult) -> np.ndarray:
    """(n, K, C) relative error bound (fraction) of each estimate from close orders; NaN
    where the estimate is at the noise floor (LOW_SNR)."""
    return bound_of_arrays(result.times, result.amplitude, result.signed_frequency_hz,
                           result.quality, result.coincident_with, result.bandwidth_hz)


def bound_of_arrays(times: np.ndarray, amplitude: np.ndarray, signed_freq_hz: np.ndarray,
                    quality: np.ndarray, coincident_with: np.ndarray | None,
                    bandwidth_hz: float) -> np.ndarray:
    """`close_order_bound` of plain arrays (times (n,), amplitude (n, K, C) complex,
    signed order frequencies (n, K) Hz, quality (n, K, C), coincident_with (n, K))."""
    n, k_orders, n_ch = amplitude.shape
    bound = np.zeros((n, k_orders, n_ch))
    far = FAR_BANDWIDTHS * bandwidth_hz
    freq = signed_freq_hz                       # the carriers' phases turn with the sign
    taken = coincident_with                     # (n, K): the order an estimate is a copy of
    for lo, hi in _runs(times):
        m = hi - lo
        if m < 8:
            continue
        dt = float(np.median(np.diff(times[lo:hi])))
        f = freq[lo:hi]
        theta = 2.0 * math.pi * np.concatenate(
            [np.zeros((1, k_orders)), np.cumsum(0.5 * (f[1:] + f[:-1]) * dt, axis=0)])
        amp = amplitude[lo:hi]
        curv = [_dtd_apply(amp[:, i, :]) for i in range(k_orders)]     # D^T D^2 a_i
        for i in range(k_orders):
            for j in range(k_orders):
                sep = np.abs(np.abs(f[:, i]) - np.abs(f[:, j]))
                if j == i or not (sep < far).any():
                    continue
                if taken is not None and ((taken[lo:hi, i] == j) | (taken[lo:hi, j] == i)).any():
                    continue        # one line tracked once (coincidence.py), flagged there
                p = np.exp(1j * (theta[:, i] - theta[:, j]))
                rhs = np.concatenate([curv[i], p.conj()[:, None] * curv[j]], axis=1)
                sol = _solve_split(p, rhs.astype(complex))
                part = np.abs(sol[:, :n_ch]) + np.abs(sol[:, n_ch:])
                part[sep >= far] = 0.0
                bound[lo:hi, i, :] += part
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = bound / np.abs(amplitude)
    rel[(quality & Quality.LOW_SNR) > 0] = np.nan
    return rel


def _dtd_bands(m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Diagonals 0, 1, 2 of D^T D^2 (D^2 the (m-2, m) second difference), symmetric."""
    d0 = np.full(m, 6.0)
    d0[[0, -1]], d0[[1, -2]] = 1.0, 5.0
    d1 = np.full(m - 1, -4.0)
    d1[[0, -1]] = -2.0
    d2 = np.ones(m - 2)
    return d0, d1, d2


def _dtd_apply(x: np.ndarray) -> np.ndarray:
    """D^T D^2 x along axis 0."""
    d2x = x[:-2] - 2.0 * x[1:-1] + x[2:]
    out = np.zeros_like(d2x, shape=x.shape)
    out[:-2] += d2x
    out[1:-1] -= 2.0 * d2x
    out[2:] += d2x
    return out


def _solve_split(p: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve (D^T D^2 + P* D^T D^2 P) e = rhs, P = diag(p) (|p| = 1), as a banded system;
    a tiny ridge keeps the operator regular where the lines run together."""
    from scipy.linalg import solve_banded
    m = len(p)
    d0, d1, d2 = _dtd_bands(m)
    ab = np.zeros((5, m), dtype=complex)
    ab[2] = 2.0 * d0                                    # |p_r|^2 = 1 on the diagonal
    ab[1, 1:] = d1 * (1.0 + p[:-1].conj() * p[1:])      # row r, column r + 1
    ab[3, :-1] = d1 * (1.0 + p[1:].conj() * p[:-1])     # row r + 1, column r
    ab[0, 2:] = d2 * (1.0 + p[:-2].conj() * p[2:])
    ab[4, :-2] = d2 * (1.0 + p[2:].conj() * p[:-2])
    ab[2] += 1e-12 * float(np.abs(ab[2]).max())
    return solve_banded((2, 2), ab, rhs, overwrite_ab=True, check_finite=False)


def reflag_close_orders(result: OrderTrackResult) -> tuple[OrderTrackResult, np.ndarray]:
    """The result with ORDERS_TOO_CLOSE where the bound exceeds 1 % (instead of the fixed
    separation rule) and the bound in percent, (n, K, C) (also its `error_bound_pct`)."""
    pct = 100.0 * close_order_bound(result)
    return flag_from_bound(result, pct), pct


def flag_from_bound(result: OrderTrackResult, pct: np.ndarray,
                    undecided: np.ndarray | None = None) -> OrderTrackResult:
    """`result` with ORDERS_TOO_CLOSE where `pct` (n, K, C) exceeds 1 %, and `pct` as its
    `error_bound_pct`; where `undecided` (n, K, C) the result's own flag (the fixed rule)
    stays."""
    over = np.nan_to_num(pct, nan=0.0) > AMPLITUDE_BOUND_PCT
    if undecided is not None:
        over |= undecided & ((result.quality & Quality.ORDERS_TOO_CLOSE) > 0)
    if result.coincident_with is not None:
        # two coinciding orders are one line (coincidence.py): both the copy and the
        # order it was taken from stay flagged
        merged = result.coincident_with
        rows, copies = np.nonzero(merged >= 0)
        over |= (merged >= 0)[:, :, None]
        over[rows, merged[rows, copies].astype(np.intp), :] = True
    close = np.uint8(Quality.ORDERS_TOO_CLOSE)
    q = (result.quality & ~close) | np.where(over, close, np.uint8(0))
    meta = dict(result.meta)
    meta["orders_too_close"] = (f"close-order error bound above {AMPLITUDE_BOUND_PCT:g} % "
                                "(rig_nodes/analysis/error_bound.py)")
    return replace(result, quality=q.astype(np.uint8), meta=meta, error_bound_pct=pct)


class CausalCloseOrderBound:
    """The bound of a stream of estimates, each from the estimates up to it.

    The live analyzer has no future estimates: the bound of estimate m is the
    offline bound (`bound_of_arrays`) of the record *ending* with it.  The error
    system of that record is banded and Hermitian positive definite, and
    appending an estimate changes only its last two rows (the free end of D^2),
    so one forward elimination runs along the stream: each new estimate reduces
    the row two back for good, finishes the two end rows on a copy and reads the
    last unknown.  O(1) work and memory per estimate and pair of orders, and the
    values do not depend on how the stream was cut into blocks.  A gap (times not
    evenly spaced) restarts it, as `_runs` splits a record; so does an order at
    rest (amplitude exactly 0, no line) for the pairs it is in.  For the first
    `MIN_ROWS` estimates of a pair (0.8 s at the analyzer's 10 estimates/s), and
    while its record is shorter than the pair's memory time 0.77 / |f_i - f_j|
    (lines that run together: the split is still the prior's), there is no bound
    (NaN) and the fixed separation rule (bandwidth.py) keeps deciding the flag; so
    too for pairs the output grid cannot carry (separation above 0.8 x its Nyquist
    frequency, 4 Hz at 10 estimates/s, where the phase between the lines aliases).

    Against the offline bound of the whole record the causal one has a free end
    where the offline one still sees the curvature to come: it is larger where a
    resonance builds up while the lines are close (tolerance stated in
    tests/unit/analysis/test_causal_close_order_bound.py).
    """

    RIDGE = 12e-12          # 1e-12 x the largest diagonal (2 x 6), as `_solve_split`
    MIN_ROWS = 8            # as `bound_of_arrays`: no bound on shorter records

    def __init__(self, orders_count: int, channels: int, bandwidth_hz: float):
        self.k, self.c = int(orders_count), int(channels)
        self.far_hz = FAR_BANDWIDTHS * float(bandwidth_hz)
        pairs = [(i, j) for i in range(self.k) for j in range(self.k) if i != j]
        self.pi = np.array([p[0] for p in pairs], dtype=np.intp)
        self.pj = np.array([p[1] for p in pairs], dtype=np.intp)
        self.reset()

    def reset(self) -> None:
        n_p = len(self.pi)
        self.t_last: float | None = None
        self.dt = 0.0
        self.theta = np.zeros(self.k)
        self.f_last = np.zeros(self.k)
        self.count = np.full(n_p, -1, dtype=np.int64)       # row index in each pair's run
        self.taken = np.zeros(n_p, dtype=bool)
        self.amp = np.zeros((3, self.k, self.c), complex)   # rows m-2, m-1, m
        self.p = np.ones((5, n_p), complex)                 # rows m-4 .. m
        self.d2x = np.zeros((2, self.k, self.c), complex)   # D^2 a at rows m-4, m-3
        self.u = np.ones((2, n_p, 3), complex)              # reduced rows m-4, m-3 [d, +1, +2]
        self.y = np.zeros((2, n_p, 2 * self.c), complex)

    def update(self, result: OrderTrackResult) -> OrderTrackResult:
        """`result` (the tracker's newest estimates) flagged from, and carrying, the bound."""
        n = len(result)
        pct = np.zeros((n, self.k, self.c))
        young = np.zeros((n, self.k), dtype=bool)
        if n:
            freq = result.signed_frequency_hz
            coincident = result.coincident_with
            for r in range(n):
                pct[r], young[r] = self._row(float(result.times[r]), result.amplitude[r],
                                             freq[r],
                                             None if coincident is None else coincident[r])
            with np.errstate(divide="ignore", invalid="ignore"):
                pct = 100.0 * pct / np.abs(result.amplitude)
            pct[young] = np.nan
            pct[(result.quality & Quality.LOW_SNR) > 0] = np.nan
        undecided = np.broadcast_to(young[:, :, None], pct.shape)
        return flag_from_bound(result, pct, undecided)

    # -- one estimate ------------------------------------------------------------------------
    def _row(self, t: float, amp: np.ndarray, f: np.ndarray,
             coincident) -> tuple[np.ndarray, np.ndarray]:
        """Bound (K, C) of one estimate, absolute, and which orders have a close pair too
        young for a bound (fewer than `MIN_ROWS` estimates since its lines started)."""
        pi, pj = self.pi, self.pj
        if self.t_last is not None:
            step = t - self.t_last
            if self.dt and not (0.5 * self.dt < step < 1.5 * self.dt):
                self.reset()                                # a gap: a new record
            else:
                self.dt = step
                self.theta = self.theta + math.pi * (f + self.f_last) * step
        self.t_last, self.f_last = t, np.array(f, dtype=float)
        at_rest = ~(amp != 0).any(axis=1)
        restart = at_rest[pi] | at_rest[pj]
        self.count = np.where(restart, 0, self.count + 1)
        if coincident is not None:
            self.taken |= (coincident[pi] == pj) | (coincident[pj] == pi)
        self.taken[restart] = False
        self.amp = np.concatenate([self.amp[1:], amp[None]])
        self.p = np.concatenate([self.p[1:], np.exp(1j * (self.theta[pi] - self.theta[pj]))[None]])
        a = self.amp
        d2_new = a[0] - 2.0 * a[1] + a[2]                  # D^2 a at row m-2
        c = self.count
        if (c >= 2).any():
            self._reduce(c - 2, d2_new, c >= 2)
        self.d2x = np.concatenate([self.d2x[1:], d2_new[None]])
        out = self._end_value()
        sep = np.abs(np.abs(f[pi]) - np.abs(f[pj]))
        # on a coarse output grid (the analyzer's 10 estimates/s) a separation near the
        # grid's Nyquist frequency aliases to a small one: the grid cannot carry the bound
        # of such a pair, and the fixed rule decides for it (below, as for young pairs)
        grid = np.inf if not self.dt else NYQUIST_SHARE * 0.5 / self.dt
        near = (sep < min(self.far_hz, grid)) & ~self.taken
        aliased = (sep >= grid) & (sep < self.far_hz) & ~self.taken
        # too young: too few estimates, or a record shorter than the pair's memory time
        # (0.77 / separation: the split is still the prior's, e.g. lines run together)
        span = (c + 1) * self.dt
        young_pair = near & ((c < self.MIN_ROWS - 1) | (MEMORY_TIME * self.dt == 0.0)
                             | (MEMORY_TIME > span * np.maximum(sep, 1e-300)))
        out[~near | young_pair] = 0.0
        young_pair |= aliased
        bound = np.zeros((self.k, self.c))
        np.add.at(bound, pi, out)
        young = np.zeros(self.k, dtype=bool)
        young[pi[young_pair]] = True
        return bound, young

    def _entry(self, base, row: int, col: int) -> np.ndarray:
        """(pairs,) entry a[row, col] = base (1 + conj(p_row) p_col); rows as -5..-1 (m-4..m)."""
        return base * (1.0 + self.p[row].conj() * self.p[col])

    def _rhs(self, dtd: np.ndarray, row: int) -> np.ndarray:
        """(pairs, 2C): D^T D^2 a_i and conj(p_row) D^T D^2 a_j at a row; dtd (pairs, K, C)
        or (K, C)."""
        ar = np.arange(len(self.pi))
        own = dtd[ar, self.pi] if dtd.ndim == 3 else dtd[self.pi]
        other = dtd[ar, self.pj] if dtd.ndim == 3 else dtd[self.pj]
        return np.concatenate([own, self.p[row].conj()[:, None] * other], axis=1)

    @staticmethod
    def _eliminate(l2, l1, d, u1, u2, y, piv2, y2, piv1, y1):
        """Row [l2, l1, d, u1, u2] reduced by the pivot rows two and one before it."""
        f2 = l2 / piv2[:, 0]
        l1 = l1 - f2 * piv2[:, 1]
        d = d - f2 * piv2[:, 2]
        y = y - f2[:, None] * y2
        f1 = l1 / piv1[:, 0]
        d = d - f1 * piv1[:, 1]
        u1 = u1 - f1 * piv1[:, 2]
        y = y - f1[:, None] * y1
        return np.stack([d, u1, u2], axis=1), y

    def _reduce(self, r: np.ndarray, d2_new: np.ndarray, valid: np.ndarray) -> None:
        """Reduce row m-2 (index r in its pair's run) for good: its entries are final."""
        d0 = np.where(r == 0, 1.0, np.where(r == 1, 5.0, 6.0))
        l2 = np.where(r >= 2, self._entry(1.0, -3, -5), 0.0)
        l1 = np.where(r >= 1, self._entry(np.where(r == 1, -2.0, -4.0), -3, -4), 0.0)
        d = 2.0 * d0 + self.RIDGE + 0j
        u1 = self._entry(np.where(r == 0, -2.0, -4.0), -3, -2)
        u2 = self._entry(1.0, -3, -1)
        dtd = (d2_new[None] - 2.0 * (r >= 1)[:, None, None] * self.d2x[1][None]
               + (r >= 2)[:, None, None] * self.d2x[0][None])
        u_new, y_new = self._eliminate(l2, l1, d, u1, u2, self._rhs(dtd, -3),
                                       self.u[0], self.y[0], self.u[1], self.y[1])
        v = valid[:, None]
        self.u = np.stack([np.where(v, self.u[1], self.u[0]), np.where(v, u_new, self.u[1])])
        self.y = np.stack([np.where(v, self.y[1], self.y[0]), np.where(v, y_new, self.y[1])])

    def _end_value(self) -> np.ndarray:
        """(pairs, 2C) last unknown of the record ending now: rows m-1 and m finished with
        the free-end entries of D^T D^2 (5, -2, 1) on a copy."""
        d2_last, d2_prev = self.d2x[1], self.d2x[0]        # D^2 a at rows m-2, m-3
        u_m1, y_m1 = self._eliminate(
            self._entry(1.0, -2, -4), self._entry(-4.0, -2, -3), 10.0 + self.RIDGE + 0j,
            self._entry(-2.0, -2, -1), np.zeros(len(self.pi), complex),
            self._rhs(-2.0 * d2_last + d2_prev, -2), self.u[0], self.y[0], self.u[1], self.y[1])
        u_m, y_m = self._eliminate(
            self._entry(1.0, -1, -3), self._entry(-2.0, -1, -2), 2.0 + self.RIDGE + 0j,
            np.zeros(len(self.pi), complex), np.zeros(len(self.pi), complex),
            self._rhs(d2_last, -1), self.u[1], self.y[1], u_m1, y_m1)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = y_m / u_m[:, 0:1]
        x = np.nan_to_num(x)
        return np.abs(x[:, :self.c]) + np.abs(x[:, self.c:])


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
