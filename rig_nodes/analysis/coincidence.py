"""Orders whose lines coincide under the run's speed law: detected, tracked once, flagged.

Two orders coincide when their line frequencies |f_i| and |f_j| are the same: under a
speed law HP = rho x LP this holds for every speed when rho is one of
order_spec.coincidence_ratios (``1xHP-1xLP`` and ``0.5xLP`` at rho = 1.5; ``1xHP`` and
``1.5xLP`` at rho = 1.5).  Their carriers then differ by a constant phase only and
no filter can tell the two apart: the joint estimator would split the one line between
them in a proportion set by its prior.  So they are never estimated as two.

Criterion, on the decimated speeds (per estimation step): the lines are within
``COINCIDENT_BANDWIDTHS * B`` (5 % of the tracking bandwidth: over one settling time 1/B
their carriers drift apart by less than 18 deg) and both are estimated (above the minimum
order frequency), and this has lasted at least one settling time 1/B.  The last condition
keeps lines that merely cross (a run-up of 1xLP through a fixed 1xHP) apart: a crossing at
the sweep rate the automatic bandwidth is made for (B^2) spends 0.1 / B inside the
tolerance, a tenth of a settling time; the joint estimator separates crossing lines
(bandwidth.py, "Close orders"), and they are flagged ORDERS_TOO_CLOSE as before.

Handling.  While order j coincides with an earlier-listed order i (the lowest such i), j
is inactive in the estimator (no measurement weight, kalman.py) so i takes the whole line;
j's estimate is i's, expressed against j's own carrier
(``A_j = A_i exp(i (theta_i - theta_j))``, the same sinusoid), with i's flags plus
ORDERS_TOO_CLOSE; the result's `coincident_with` says which order it was taken from.  The
offline smoother knows the whole record and treats a whole coincident stretch so; the
streaming tracker decides causally, from the first settling time of a stretch on (its
first settling time is jointly estimated, flagged ORDERS_TOO_CLOSE: the lines are within
2B).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rig_nodes.analysis import bandwidth as bw
from rig_nodes.analysis.order_spec import coincidence_ratios

COINCIDENT_BANDWIDTHS = 0.05     # tolerance on |f_i| - |f_j|, in bandwidths


def persistence_steps(bandwidth_hz: float, fs_est_hz: float) -> int:
    """Estimation steps a coincidence must last: one settling time."""
    return max(1, int(math.ceil(bw.settling_time(bandwidth_hz) * fs_est_hz)))


def _run_lengths(close: np.ndarray, carried: int) -> np.ndarray:
    """Length of the run of True ending at each step (0 where False); a run open at the
    start continues one of length `carried`."""
    n = len(close)
    idx = np.arange(n)
    last_false = np.maximum.accumulate(np.where(close, -1, idx))
    run = idx - last_false
    return np.where(close, np.where(last_false < 0, run + carried, run), 0)


def merge_map(line_freq_hz: np.ndarray, bandwidth_hz: float, fs_est_hz: float,
              min_order_hz: float, carried: np.ndarray | None = None,
              causal: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(merge (n, K) int64, runs (K, K)): merge[t, j] = i when order j is taken from
    order i at step t (module doc), -1 otherwise.  `line_freq_hz` (n, K): |f| per step.
    `carried` (K, K): run lengths open at the end of the previous call (streaming);
    `causal` False marks a whole stretch that lasts long enough (offline)."""
    f = np.abs(np.asarray(line_freq_hz, dtype=float))
    n, k = f.shape
    merge = np.full((n, k), -1, dtype=np.int64)
    runs = np.zeros((k, k), dtype=np.int64)
    if k < 2 or n == 0:
        return merge, runs
    tol = COINCIDENT_BANDWIDTHS * bandwidth_hz
    need = persistence_steps(bandwidth_hz, fs_est_hz)
    active = f >= min_order_hz
    for i in range(k):
        for j in range(i + 1, k):
            close = (np.abs(f[:, i] - f[:, j]) < tol) & active[:, i] & active[:, j]
            if not close.any():
                continue
            run = _run_lengths(close, 0 if carried is None else int(carried[i, j]))
            runs[i, j] = run[-1]
            if causal:
                hit = run >= need
            else:
                ahead = _run_lengths(close[::-1], 0)[::-1]    # steps to the stretch's end
                hit = close & (run + ahead - 1 >= need)
            free = hit & (merge[:, j] < 0)
            merge[free, j] = i
    return merge, runs


def summarize(result: Any) -> list[dict[str, Any]]:
    """One entry per coinciding pair of an `OrderTrackResult`: which order was taken from
    which, for how many estimates and when, and the HP/LP ratios at which they coincide."""
    cw = getattr(result, "coincident_with", None)
    if cw is None or not len(result.times) or not (cw >= 0).any():
        return []
    out = []
    n = len(result.times)
    for j, o in enumerate(result.orders):
        for i in sorted(set(cw[:, j][cw[:, j] >= 0].tolist())):
            rows = np.flatnonzero(cw[:, j] == i)
            rep = result.orders[i]
            lp = result.shaft_speed_rad_s.get("lp")
            hp = result.shaft_speed_rad_s.get("hp")
            ratio = None
            if lp is not None and hp is not None and np.all(lp[rows] > 0):
                ratio = float(np.median(hp[rows] / lp[rows]))
            out.append({
                "orders": [rep.name, o.name],
                "tracked_as": rep.name,
                "estimates": int(len(rows)),
                "fraction_of_estimates": len(rows) / n,
                "from_s": float(result.times[rows[0]]),
                "to_s": float(result.times[rows[-1]]),
                "hp_lp_ratio": ratio,
                "coincide_at_hp_lp_ratio": [float(r) for r in coincidence_ratios(rep, o)],
            })
    return out


def notes(entries: list[dict[str, Any]]) -> list[str]:
    """One warning line per coinciding pair."""
    lines = []
    for e in entries:
        a, b = e["orders"]
        at = "" if e["hp_lp_ratio"] is None else f" at HP/LP = {e['hp_lp_ratio']:.4g}"
        lines.append(f"orders {a} and {b} coincide (one line{at}) for "
                     f"{100 * e['fraction_of_estimates']:.0f} % of the estimates "
                     f"({e['from_s']:.2f}-{e['to_s']:.2f} s): tracked once as {a}; {b} there "
                     f"is the same line, flagged ORDERS_TOO_CLOSE")
    return lines
