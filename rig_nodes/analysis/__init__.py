"""Order tracking and derived rotordynamic results (numerical core, no ROS).

Main entry points::

    track_orders(signals, angles, fs, orders=None, bandwidth_hz=None, ...) -> OrderTrackResult
    StreamingOrderTracker(channel_names, fs, orders=None, bandwidth_hz=None, lag_s=None, ...)
        .process(samples, angles, t0) -> OrderTrackResult ; .flush()
    find_critical_speeds(result, operating_range_rpm=(lo, hi), ...) -> list[CriticalSpeed]
    angle_from_keyphasor(times, t) -> unwrapped angle
"""

from rig_nodes.analysis.bode import (
                                     BodeCurve,
                                     CriticalSpeed,
                                     bode_curve,
                                     bode_curves,
                                     find_critical_speeds,
                                     required_separation_margin_pct,
                                     separation_margin_pct,
)
from rig_nodes.analysis.keyphasor import angle_from_keyphasor
from rig_nodes.analysis.orders import DEFAULT_ORDERS, SHAFTS, Order, parse_order, parse_orders
from rig_nodes.analysis.quality import Quality, flag_names
from rig_nodes.analysis.result import OrderTrackResult
from rig_nodes.analysis.tracker import StreamingOrderTracker, track_orders

__all__ = [
    "BodeCurve", "CriticalSpeed", "DEFAULT_ORDERS", "Order", "OrderTrackResult", "Quality",
    "SHAFTS", "StreamingOrderTracker", "angle_from_keyphasor", "bode_curve", "bode_curves",
    "find_critical_speeds", "flag_names", "parse_order", "parse_orders",
    "required_separation_margin_pct", "separation_margin_pct", "track_orders",
]
