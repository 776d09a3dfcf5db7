"""Quality flags of an order estimate.

The bit values are the ``quality`` constants of the ROS message
``rig_interfaces/msg/OrderTrack``; they are OR-ed per (time, order, channel).
"""

from __future__ import annotations

from enum import IntFlag


class Quality(IntFlag):
    OK = 0
    ORDERS_TOO_CLOSE = 1   # another order (or the order's own mirror) within c*B; also an
                           # order taken from a coinciding one (coincidence.py); offline
                           # (rig analyze): the close-order error bound > 1 % (error_bound.py)
    LOW_SNR = 2            # phase 1-sigma uncertainty above the threshold, order above
                           # the anti-alias passband, or below the minimum order frequency
                           # (standstill: no estimate, amplitude 0)
    SETTLING = 4           # within one settling time of the start/end of the data
    DROPPED_INPUT = 8      # within one settling time of a gap in the input


def flag_names(flags: int) -> list[str]:
    """Names of the bits set in `flags` (empty list for OK)."""
    return [str(q.name) for q in Quality if q.value and int(flags) & q.value]
