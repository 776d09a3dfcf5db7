"""Joint multi-order Kalman filter and fixed-interval smoother (numba cores).

State per order k (real components of the complex envelope a_k):
``x[4k:4k+4] = (Re a_k[t], Im a_k[t], Re a_k[t-1], Im a_k[t-1])`` with the
2-pole structural equation ``a[t+1] = 2 a[t] - a[t-1] + w`` (see bandwidth.py).
Measurement of every channel: ``y_c[t] = sum_k Re a_k cos(theta_k) -
Im a_k sin(theta_k) + v`` with ``var v = R = 1``.  H depends only on the
angles and all channels share Q and R, so the covariance recursion and gain
are computed once per sample and applied to all channels (x is n x C).

Smoother: the adjoint (Bryson-Frazier / de Jong) form, which needs per step
only the gain k_t, the measurement vector h_t, the innovations e_t and
1/S_t -- not the n x n covariance -- plus, at output steps only, the current
rows of x_{t|t-1} and P_{t|t-1}:

    r_{t-1} = h_t e_t / S_t + L_t' r_t,   L_t' r = F' r - h_t (k_t' F' r)
    x_{t|N} = x_{t|t-1} + P_{t|t-1} r_{t-1},   r_N = 0.

With a diffuse prior on the first state this is exactly the global
Vold-Kalman least-squares solution (vold_kalman_ls.py checks that).  The
prior is diffuse in the envelope's level (variance DIFFUSE_PRIOR) and in its
slope per step only as far as an envelope can move: its whole prior spread
within one settling time 1/B (variance DIFFUSE_PRIOR (B/fs)^2).  An
uncorrelated prior on a[t-1] (slope variance 2 x DIFFUSE_PRIOR) made every
direction the data does not see yet grow like 2e6 t^2 per step -- to 9e9 in
a run-up starting at 2 Hz, close to where rounding breaks the recursion.  The
smoother matches the least-squares solution as closely as before (3e-7 of
the largest amplitude in test_order_tracking.py).

Orders without a usable frequency.  An order whose frequency is below the
minimum (standstill, or turning so slowly that its line and its mirror at -f
are not resolved, bandwidth.min_order_frequency) has no measurement the data
can attribute to it: its carrier does not turn, and the part of its 2-pole
state the constant measurement vector does not see would be an integrated
random walk -- covariance growing like t^3, the estimate drifting along its
last slope, and after ~15 s the rounding of that covariance makes S <= 0
(NaN sigmas, then a division by zero).  So such an order is *inactive* at that
step: its measurement weight is zero and after the step its state is put back
to the diffuse prior, uncorrelated with the others (a transition F = 0 with
prior covariance, which the adjoint pass applies as well, so the smoother
stays the exact smoother of that model).  When the order comes back it starts
exactly like a fresh run.  As a guard against any other unobservable
direction (two tracked lines held exactly on top of each other), an order
whose predicted variance exceeds `MAX_VARIANCE` is reset the same way; so the
covariance is bounded by construction, and S = 1 + h'Ph >= 1 (kept so against
rounding) is never zero.
"""

from __future__ import annotations

import numpy as np
from numba import njit

DIFFUSE_PRIOR = 1.0e6   # initial state variance in units of R: shrinkage 1e-6
# Reset an order whose predicted variance (per component, units of R) exceeds this:
# it then knows less about its state than the prior does.  A variance left to grow
# in an unobservable direction loses positive definiteness near 5e10 (two orders
# held on one line: the 1e-5 of the observed direction drowns in the rounding).
MAX_VARIANCE = 1.0e3 * DIFFUSE_PRIOR


@njit(cache=True)
def _forward(y, theta, act, q, w, x, P, alpha, nv, j0, every, slot0,
             kg, hv, ev, si, rs, xo, po, xf, nvo):
    """Steps j = j0 + t; every `every`-th j is an output, stored in row j // every - slot0.
    act[t, k] = 0: order k is inactive at step t (no measurement, reset after it);
    rs[t, k] = 1 records that order k's state was reset after step t (to the prior,
    with slope variance w)."""
    m, n_ch = y.shape
    n_ord = theta.shape[1]
    n = 4 * n_ord
    ph = np.empty(n)
    tmp = np.empty(n)
    for t in range(m):
        for k in range(n_ord):
            if act[t, k]:
                hv[t, 2 * k] = np.cos(theta[t, k])
                hv[t, 2 * k + 1] = -np.sin(theta[t, k])
            else:
                hv[t, 2 * k] = 0.0
                hv[t, 2 * k + 1] = 0.0
        # ph = P h (h is non-zero only at the 'current' entries 4k, 4k+1)
        for i in range(n):
            acc = 0.0
            for k in range(n_ord):
                acc += P[i, 4 * k] * hv[t, 2 * k] + P[i, 4 * k + 1] * hv[t, 2 * k + 1]
            ph[i] = acc
        s = 1.0
        for k in range(n_ord):
            s += hv[t, 2 * k] * ph[4 * k] + hv[t, 2 * k + 1] * ph[4 * k + 1]
        if not s >= 1.0:        # S = R + h'Ph >= R = 1; only rounding could say less
            s = 1.0
        sinv = 1.0 / s
        si[t] = sinv
        for i in range(n):
            kg[t, i] = ph[i] * sinv
        j = j0 + t
        slot = j // every - slot0 if j % every == 0 else -1
        if slot >= 0:
            for k in range(n_ord):
                for r in range(2):
                    for c in range(n_ch):
                        xo[slot, 2 * k + r, c] = x[4 * k + r, c]
                    for i in range(n):
                        po[slot, 2 * k + r, i] = P[4 * k + r, i]
        for c in range(n_ch):
            pred = 0.0
            for k in range(n_ord):
                pred += hv[t, 2 * k] * x[4 * k, c] + hv[t, 2 * k + 1] * x[4 * k + 1, c]
            e = y[t, c] - pred
            ev[t, c] = e
            # innovation variance is S * sigma^2: running estimate of sigma^2
            nv[0, c] = (1.0 - alpha) * nv[0, c] + alpha * e * e * sinv
            for i in range(n):
                x[i, c] += kg[t, i] * e
        nv[1, 0] = (1.0 - alpha) * nv[1, 0] + alpha
        if slot >= 0:
            for k in range(n_ord):
                for r in range(2):
                    for c in range(n_ch):
                        xf[slot, 2 * k + r, c] = x[4 * k + r, c]
            for c in range(n_ch):
                nvo[slot, c] = nv[0, c] / nv[1, 0]
        # P <- P - ph ph' / S  (kept exactly symmetric)
        for i in range(n):
            for jj in range(i, n):
                v = P[i, jj] - ph[i] * ph[jj] * sinv
                P[i, jj] = v
                P[jj, i] = v
        # predict: x <- F x, P <- F P F' + Q with F = [[2, -1], [1, 0]] per component
        for k in range(n_ord):
            for r in range(2):
                a, b = 4 * k + r, 4 * k + 2 + r
                for c in range(n_ch):
                    cur = x[a, c]
                    x[a, c] = 2.0 * cur - x[b, c]
                    x[b, c] = cur
                for i in range(n):          # rows
                    cur = P[a, i]
                    tmp[i] = cur
                    P[a, i] = 2.0 * cur - P[b, i]
                    P[b, i] = tmp[i]
                for i in range(n):          # columns
                    cur = P[i, a]
                    P[i, a] = 2.0 * cur - P[i, b]
                    P[i, b] = cur
                P[a, a] += q
        # inactive orders, and any whose variance ran away: back to the prior
        for k in range(n_ord):
            a = 4 * k
            reset = act[t, k] == 0 or not P[a, a] + P[a + 1, a + 1] <= 2.0 * MAX_VARIANCE
            rs[t, k] = 1 if reset else 0
            if reset:
                for r in range(4):
                    row = a + r
                    for c in range(n_ch):
                        x[row, c] = 0.0
                    for i in range(n):
                        P[row, i] = 0.0
                        P[i, row] = 0.0
                _prior_block(P, a, w)


@njit(cache=True)
def _prior_block(P, a, w):
    """The prior of one order (rows a..a+3: current Re, Im, previous Re, Im): level
    variance DIFFUSE_PRIOR, slope a[t] - a[t-1] of variance w, independent."""
    for r in range(2):
        cur, prev = a + r, a + 2 + r
        P[cur, cur] = DIFFUSE_PRIOR
        P[prev, prev] = DIFFUSE_PRIOR + w
        P[cur, prev] = DIFFUSE_PRIOR
        P[prev, cur] = DIFFUSE_PRIOR


@njit(cache=True)
def _backward(kg, hv, ev, si, rs, j0, every, slot0, xo, po, r, lo, hi, xs):
    """Adjoint pass over store rows hi-1 .. lo (step j = j0 + row), r in/out."""
    n, n_ch = r.shape
    n_ord = n // 4
    ftr = np.empty((n, n_ch))
    for t in range(hi - 1, lo - 1, -1):
        for k in range(n_ord):
            for rr in range(2):
                a, b = 4 * k + rr, 4 * k + 2 + rr
                for c in range(n_ch):
                    if rs[t, k]:            # reset after step t: F = 0 for this order
                        ftr[a, c] = 0.0
                        ftr[b, c] = 0.0
                    else:
                        ftr[a, c] = 2.0 * r[a, c] + r[b, c]
                        ftr[b, c] = -r[a, c]
        for c in range(n_ch):
            kfr = 0.0
            for i in range(n):
                kfr += kg[t, i] * ftr[i, c]
            coef = ev[t, c] * si[t] - kfr
            for i in range(n):
                r[i, c] = ftr[i, c]
            for k in range(n_ord):
                r[4 * k, c] += hv[t, 2 * k] * coef
                r[4 * k + 1, c] += hv[t, 2 * k + 1] * coef
        j = j0 + t
        if j % every == 0:
            slot = j // every - slot0
            for row in range(2 * n_ord):
                for c in range(n_ch):
                    acc = xo[slot, row, c]
                    for i in range(n):
                        acc += po[slot, row, i] * r[i, c]
                    xs[slot, row, c] = acc


class _Growable:
    """Arrays that share a leading axis, with amortised appends and front drops."""

    def __init__(self, shapes: dict[str, tuple[int, ...]], dtypes: dict[str, type]):
        self._shapes, self._dtypes = shapes, dtypes
        self.size = 0
        self._alloc(256)

    def _alloc(self, cap: int) -> None:
        old = getattr(self, "arrays", None)
        self.arrays: dict[str, np.ndarray] = {
            k: np.zeros((cap,) + s, dtype=self._dtypes.get(k, np.float64))
            for k, s in self._shapes.items()}
        if old is not None:
            for k in old:
                self.arrays[k][:self.size] = old[k][:self.size]

    def reserve(self, extra: int) -> None:
        cap = next(iter(self.arrays.values())).shape[0]
        if self.size + extra > cap:
            self._alloc(max(2 * cap, self.size + extra))

    def drop_front(self, count: int) -> None:
        count = min(count, self.size)
        if count <= 0:
            return
        keep = self.size - count
        for a in self.arrays.values():
            a[:keep] = a[count:self.size]
        self.size = keep

    def __getitem__(self, key: str) -> np.ndarray:
        return self.arrays[key]


class KalmanOrderEstimator:
    """Forward filter over one contiguous run plus the stored data for smoothing.

    Steps carry their global decimated index j; every `output_every`-th j
    (j % output_every == 0) is an output step whose ordinal is j // output_every.
    """

    def __init__(self, n_orders: int, n_channels: int, q: float, output_every: int,
                 noise_alpha: float, slope_variance: float):
        self.n_ord, self.n_ch, self.process_variance = n_orders, n_channels, float(q)
        # prior variance of the envelope slope per step
        self.slope_variance = float(slope_variance)
        self.n_states = 4 * n_orders
        self.every = int(output_every)
        self.alpha = float(noise_alpha)
        n, k2, c = self.n_states, 2 * n_orders, n_channels
        self.steps = _Growable({"kg": (n,), "hv": (k2,), "ev": (c,), "si": (),
                                "rs": (n_orders,)}, {"rs": np.uint8})
        # restart: per order, the step from which its state has run since the prior
        # (the run's first step, or the step after its latest reset)
        self.outs = _Growable({"xo": (k2, c), "po": (k2, n), "xf": (k2, c), "nv": (c,),
                               "xs": (k2, c), "speed": (2,), "accel": (2,), "sample": (),
                               "step": (), "restart": (n_orders,), "carrier": (n_orders,),
                               "merge": (n_orders,)},
                              {"sample": np.int64, "step": np.int64, "restart": np.int64,
                               "merge": np.int64})
        self.reset()

    # -- run bookkeeping -------------------------------------------------------------
    def reset(self) -> None:
        """Start a new run: diffuse prior, empty store."""
        self.x = np.zeros((self.n_states, self.n_ch))
        self.P = np.zeros((self.n_states, self.n_states))
        for k in range(self.n_ord):
            _prior_block(self.P, 4 * k, self.slope_variance)
        self.nv = np.zeros((2, self.n_ch))
        self.steps.size = self.outs.size = 0
        self.first_step: int | None = None   # j of the first step of the run
        self.base_step = 0            # j of store row 0
        self.base_out = 0             # ordinal of output row 0
        self._restart = np.zeros(self.n_ord, dtype=np.int64)

    @property
    def stored_end(self) -> int:
        """One past the last j processed (== base_step if nothing is stored)."""
        return self.base_step + self.steps.size

    def forward(self, steps: np.ndarray, theta: np.ndarray, signals: np.ndarray,
                speeds: np.ndarray, accels: np.ndarray, samples: np.ndarray,
                active: np.ndarray, carriers: np.ndarray | None = None,
                merge: np.ndarray | None = None) -> None:
        """active (m, K) bool: the order has a usable frequency at that step.  Kept with
        each output for the tracker: `carriers` (m, K) phases and `merge` (m, K) (the order
        an order is taken from, -1 for none; coincidence.py)."""
        m = len(steps)
        if m == 0:
            return
        if self.first_step is None:
            self.first_step = self.base_step = int(steps[0])
            self.base_out = -(-int(steps[0]) // self.every)
            self._restart[:] = int(steps[0])
        j0 = int(steps[0])
        if j0 != self.stored_end:
            raise AssertionError("decimated steps must be contiguous within a run")
        first_out = -(-j0 // self.every)                 # ordinal of the first output here
        n_out = max(0, -(-(j0 + m) // self.every) - first_out)
        st, ou = self.steps, self.outs
        st.reserve(m)
        ou.reserve(n_out)
        r0, o0 = st.size, ou.size
        if n_out and first_out - self.base_out != o0:
            # the numba kernel does not bounds-check: refuse to write anywhere else
            raise AssertionError("output slots out of step with the output store")
        sa, oa = st.arrays, ou.arrays
        _forward(signals, theta, np.ascontiguousarray(active, dtype=np.uint8),
                 self.process_variance, self.slope_variance,
                 self.x, self.P, self.alpha, self.nv, j0, self.every, self.base_out,
                 sa["kg"][r0:], sa["hv"][r0:], sa["ev"][r0:], sa["si"][r0:], sa["rs"][r0:],
                 oa["xo"], oa["po"], oa["xf"], oa["nv"])
        # a reset after step t restarts the order at t + 1
        rs = sa["rs"][r0:r0 + m]
        pick = slice((first_out * self.every) - j0, m, self.every)
        if rs.any():
            restart = np.where(rs.astype(bool), (j0 + 1 + np.arange(m))[:, None], -1)
            restart = np.vstack([self._restart[None, :], restart])
            restart = np.maximum.accumulate(restart, axis=0)  # [t]: latest restart <= j0 + t
            restart_out, restart_last = restart[:-1][pick], restart[-1].copy()
        else:                        # the usual block: no reset, every row the last restart
            restart_out = restart_last = self._restart
        if n_out:
            rows = slice(o0, o0 + n_out)
            oa["speed"][rows, :speeds.shape[1]] = speeds[pick]
            oa["accel"][rows, :accels.shape[1]] = accels[pick]
            oa["sample"][rows] = samples[pick]
            oa["step"][rows] = steps[pick]
            oa["restart"][rows] = restart_out
            oa["carrier"][rows] = 0.0 if carriers is None else carriers[pick]
            oa["merge"][rows] = -1 if merge is None else merge[pick]
        self._restart = restart_last
        st.size += m
        ou.size += n_out

    def next_resets(self, out_steps: np.ndarray) -> np.ndarray:
        """(n, K): per output step j and order, the first stored step t >= j after which
        the order was reset (its estimate has no data beyond t); a large value if none."""
        rs = self.steps["rs"][:self.steps.size].astype(bool)
        out = np.full((len(out_steps), self.n_ord), np.iinfo(np.int64).max // 2, np.int64)
        if not rs.any():             # the usual stretch: no reset stored
            return out
        for k in range(self.n_ord):
            at = np.flatnonzero(rs[:, k]) + self.base_step
            pos = np.searchsorted(at, out_steps)
            ok = pos < len(at)
            out[ok, k] = at[pos[ok]]
        return out

    def smooth(self, back_end: int) -> None:
        """Backward pass from step back_end - 1 (r = 0 there) to the store start;
        fills `xs` of every output row passed."""
        st, ou = self.steps, self.outs
        hi = back_end - self.base_step
        r = np.zeros((self.n_states, self.n_ch))
        _backward(st["kg"], st["hv"], st["ev"], st["si"], st["rs"], self.base_step, self.every,
                  self.base_out, ou["xo"], ou["po"], r, 0, hi, ou["xs"])

    def output_rows(self, step_lo: int, step_hi: int) -> slice:
        """Output rows whose step j lies in [step_lo, step_hi)."""
        lo = max(-(-step_lo // self.every) - self.base_out, 0)
        hi = min(-(-step_hi // self.every) - self.base_out, self.outs.size)
        return slice(lo, max(lo, hi))

    def discard_before(self, step: int) -> None:
        """Forget stored steps j < step (and their outputs)."""
        n_steps = step - self.base_step
        if n_steps <= 0:
            return
        out_first = -(-step // self.every)
        self.steps.drop_front(n_steps)
        self.outs.drop_front(out_first - self.base_out)
        self.base_step, self.base_out = step, out_first
