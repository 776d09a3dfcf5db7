"""How a run is cut into blocks: one rule for the live node and `rig simulate`.

The simulator node and the offline run (rig_nodes/run/offline.py) both call
these, so the same config, schedule and seed give the same samples.
"""

from __future__ import annotations

import math

import numpy as np

#: With a schedule and no duration: keep running this long after it (s).
SCHEDULE_TAIL_S = 1.0


def end_time(duration_s: float, schedule, tail_s: float = SCHEDULE_TAIL_S) -> float:
    """Sim time at which the run stops: the duration, else the schedule's end + tail."""
    if duration_s:
        return duration_s
    return schedule.duration + tail_s if schedule is not None else math.inf


def is_over(sim_time: float, end: float, dt: float) -> bool:
    return sim_time >= end - 0.5 * dt


def block_setpoints(schedule, t0: float, n: int, dt: float) -> np.ndarray | None:
    """(n, 2) rad/s setpoints of the block starting at t0 (None without a schedule):
    piecewise-linear between block ends; the drive lag smooths the rest."""
    if schedule is None:
        return None
    t1 = t0 + n * dt
    a, b = np.array(schedule.setpoint(t0)), np.array(schedule.setpoint(t1))
    frac = np.arange(n)[:, None] / n
    return a + (b - a) * frac
