"""What the viewer logs and how densely: shared by `rig view` and the bridge node.

Rates are output rates; each is turned into an integer stride of the input
sample rate, counted on the global sample number (t / dt), so which samples
are kept does not depend on how the data was cut into blocks -- live and
from a bag, the same samples end up in the recording.  Waveform decimation
keeps every stride-th sample (no anti-alias filter: it is for display; the
order tracks are computed from full-rate data).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from rig_nodes import validation as v
from rig_nodes.analysis.orders import parse_orders
from rig_nodes.errors import ConfigError, RigError


@dataclass(frozen=True)
class ViewOptions:
    waveform_rate_hz: float = 5000.0   # probes and forces; 0 = every sample
    shaft_rate_hz: float = 100.0       # shaft speeds from shaft_block; 0 = every sample
    orbit_rate_hz: float = 20.0        # orbit strips per second
    orbit_window_s: float = 0.1        # each strip shows the last this-many seconds
    orbit_max_points: int = 250        # points per strip at most (sets the strip stride)
    waveform_window_s: float = 1.0     # time-series panels show the last this-many seconds
    spectrum_window_s: float = 1.0     # full spectra of x + i y: window (1 Hz resolution)
    spectrum_step_s: float = 0.5       # one spectrum per station this often; 0 = no spectra
    spectrum_max_hz: float = 500.0     # frequencies kept, |f| <= this
    orders: tuple[str, ...] = ("1xLP", "1xHP", "2xLP", "2xHP")   # offline tracking
    bode_orders: tuple[str, ...] = ("1xLP", "1xHP")              # panels in the blueprint
    campbell_lp_max_rpm: float = 8000.0
    campbell_speeds: int = 121
    campbell_modes: int = 8
    mode_shapes: int = 3               # first forward modes drawn in 3-D
    mode_shape_lp_rpm: float = 0.0     # speed the mode shapes are computed at

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))


#: One line per option, for the bridge's parameter descriptions (rig_nodes/parameters.py).
VIEW_OPTION_MEANINGS = {
    "waveform_rate_hz": "probe / force samples kept per second, Hz (every n-th; 0 = all)",
    "shaft_rate_hz": "shaft speed samples per second from shaft_block, Hz (0 = all)",
    "orbit_rate_hz": "orbit strips per second, Hz",
    "orbit_window_s": "each orbit strip shows the last this-many seconds, s",
    "orbit_max_points": "points per orbit strip at most",
    "waveform_window_s": "waveform panels show the last this-many seconds, s",
    "spectrum_window_s": "full spectra of x + i y per probe station: window, s",
    "spectrum_step_s": "one spectrum per station this often, s (0 = no spectra)",
    "spectrum_max_hz": "spectrum frequencies kept, |f| <= this, Hz",
    "orders": "orders tracked offline when a bag has no order_tracks (rig view)",
    "bode_orders": "orders with Bode / polar panels",
    "campbell_lp_max_rpm": "Campbell diagram up to this LP speed, r/min",
    "campbell_speeds": "speeds in the Campbell sweep",
    "campbell_modes": "branches in the Campbell diagram",
    "mode_shapes": "first forward modes drawn in 3-D",
    "mode_shape_lp_rpm": "LP speed the mode shapes are computed at, r/min",
}


def parse_view_options(values: Mapping[str, Any] | None = None,
                       where: str = "") -> ViewOptions:
    """Validated options; unknown keys and bad values raise ConfigError naming them."""
    values = dict(values or {})
    prefix = f"{where}." if where else ""
    unknown = [k for k in values if k not in ViewOptions.names()]
    if unknown:
        raise v.fail(f"{prefix}{unknown[0]}", values[unknown[0]],
                     f"unknown option; allowed: {', '.join(ViewOptions.names())}")
    d = ViewOptions()
    get = lambda k: values.get(k, getattr(d, k))  # noqa: E731

    def rate(k):     # at most what any probe is sampled at (the simulator's bound)
        return v.number(prefix + k, get(k), low=0.0, high=1e6, unit="Hz; 0 = every sample")
    out = {
        "waveform_rate_hz": rate("waveform_rate_hz"),
        "shaft_rate_hz": rate("shaft_rate_hz"),
        "orbit_rate_hz": v.number(prefix + "orbit_rate_hz", get("orbit_rate_hz"), low=0.01,
                                  high=1000.0, unit="Hz"),
        "orbit_window_s": v.number(prefix + "orbit_window_s", get("orbit_window_s"),
                                   low=0.0, low_open=True, high=10.0, unit="s"),
        "orbit_max_points": v.number(prefix + "orbit_max_points", get("orbit_max_points"),
                                     low=8, high=10000, integer=True),
        "waveform_window_s": v.positive(prefix + "waveform_window_s", get("waveform_window_s"),
                                        "s"),
        "spectrum_window_s": v.number(prefix + "spectrum_window_s", get("spectrum_window_s"),
                                      low=0.01, high=60.0, unit="s"),
        "spectrum_step_s": v.number(prefix + "spectrum_step_s", get("spectrum_step_s"),
                                    low=0.0, high=3600.0, unit="s; 0 = no spectra"),
        "spectrum_max_hz": v.number(prefix + "spectrum_max_hz", get("spectrum_max_hz"),
                                    low=1.0, high=1e5, unit="Hz"),
        "orders": _orders(prefix + "orders", get("orders")),
        "bode_orders": _orders(prefix + "bode_orders", get("bode_orders")),
        "campbell_lp_max_rpm": v.number(prefix + "campbell_lp_max_rpm",
                                        get("campbell_lp_max_rpm"), low=1.0, high=1e6,
                                        unit="r/min"),
        "campbell_speeds": v.number(prefix + "campbell_speeds", get("campbell_speeds"), low=2,
                                    high=10000, integer=True),
        "campbell_modes": v.number(prefix + "campbell_modes", get("campbell_modes"), low=1,
                                   high=64, integer=True),
        "mode_shapes": v.number(prefix + "mode_shapes", get("mode_shapes"), low=0, high=12,
                                integer=True),
        "mode_shape_lp_rpm": v.number(prefix + "mode_shape_lp_rpm", get("mode_shape_lp_rpm"),
                                      low=0.0, high=1e6, unit="r/min"),
    }
    return ViewOptions(**out)


def _orders(where: str, value: Any) -> tuple[str, ...]:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, (list, tuple)):
        raise v.fail(where, value, "must be a list of orders like [1xLP, 1xHP]")
    try:
        return tuple(o.name for o in parse_orders(list(value), where))
    except ConfigError:
        raise
    except RigError as exc:   # parse_orders names the entry and what is allowed
        raise ConfigError(str(exc)) from None


def stride(rate_hz: float, fs_hz: float) -> int:
    """Input samples per kept sample for an output rate (0 or >= fs: every sample)."""
    if rate_hz <= 0 or rate_hz >= fs_hz:
        return 1
    return max(1, int(round(fs_hz / rate_hz)))


def orbit_geometry(options: ViewOptions, fs_hz: float) -> tuple[int, int, int]:
    """(period, window, stride) in input samples for the orbit strips."""
    period = max(1, int(round(fs_hz / options.orbit_rate_hz)))
    window = max(2, int(round(options.orbit_window_s * fs_hz)))
    step = max(1, math.ceil(window / options.orbit_max_points))
    return period, window, step
