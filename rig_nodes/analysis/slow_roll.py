"""Slow-roll compensation: subtract the vector measured at slow roll from every estimate.

At slow roll (a speed range well below the first critical) a proximity probe
sees runout -- mechanical and electrical, the surface under the probe -- not
vibration: its 1x vector there is the same at every speed, so subtracting it
leaves the rotor's response (API 670 / Bently practice).  For each order and
probe the compensation vector is the mean complex amplitude of the unflagged
estimates whose shaft speed (the order's own shaft, r/min) lies in the chosen
range; it is subtracted from all estimates of that order and probe.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from rig_nodes.analysis.bode import operating_range
from rig_nodes.analysis.result import OrderTrackResult
from rig_nodes.errors import RigError


def slow_roll_vectors(result: OrderTrackResult, speed_range_rpm: Any) -> np.ndarray:
    """(K, C) complex 0-pk vectors: the mean unflagged estimate in the speed range."""
    try:
        lo, hi = operating_range(speed_range_rpm)
    except RigError:
        raise RigError(f"slow_roll_rpm = {speed_range_rpm!r}: must be (low, high) r/min, "
                       "0 < low <= high") from None
    out = np.zeros(result.amplitude.shape[1:], complex)
    speeds = result.speed_rpm
    for k, o in enumerate(result.orders):
        inside = (speeds[:, k] >= lo) & (speeds[:, k] <= hi)
        for c in range(result.amplitude.shape[2]):
            use = inside & (result.quality[:, k, c] == 0)
            if not use.any():
                raise RigError(f"slow_roll_rpm = [{lo:g}, {hi:g}]: no unflagged {o.name} "
                               f"estimate of {result.channel_names[c]} at {o.shaft.upper()} "
                               f"{lo:g}-{hi:g} r/min (the run covers "
                               f"{speeds[:, k].min():.0f}-{speeds[:, k].max():.0f} r/min)")
            out[k, c] = result.amplitude[use, k, c].mean()
    return out


def compensate(result: OrderTrackResult, speed_range_rpm: Any) -> tuple[OrderTrackResult,
                                                                         np.ndarray]:
    """(the result minus its slow-roll vectors, the vectors)."""
    vectors = slow_roll_vectors(result, speed_range_rpm)
    meta = dict(result.meta)
    lo, hi = operating_range(speed_range_rpm)
    meta["slow_roll_rpm"] = [lo, hi]
    return replace(result, amplitude=result.amplitude - vectors[None], meta=meta), vectors
