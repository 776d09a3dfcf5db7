"""`OrderTrackResult`: order estimates vs time, per order and channel."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from rig_nodes.analysis.orders import Order, parse_order
from rig_nodes.analysis.quality import Quality, flag_names
from rig_nodes.errors import RigError
from rig_nodes.units import RPM_PER_RAD_S


class AmplitudeViews:
    """Views of a complex amplitude ``A e^{iφ}`` of ``A cos(nΨ + φ)`` (the
    `amplitude` attribute): 0-pk, pk-pk, math phase and Bently lag."""

    amplitude: np.ndarray

    @property
    def amplitude_0pk(self) -> np.ndarray:
        return np.abs(self.amplitude)

    @property
    def amplitude_pkpk(self) -> np.ndarray:
        return 2.0 * np.abs(self.amplitude)

    @property
    def math_phase_deg(self) -> np.ndarray:
        """phi of ``A cos(n Psi + phi)``, degrees in (-180, 180]."""
        return np.degrees(np.angle(self.amplitude))

    @property
    def phase_lag_deg(self) -> np.ndarray:
        """Bently phase lag ``(-phi) mod 360``, degrees in [0, 360)."""
        return np.mod(-self.math_phase_deg, 360.0)


@dataclass(frozen=True)
class OrderTrackResult(AmplitudeViews):
    """Complex 0-pk amplitudes ``A e^{i phi}`` (docs/conventions.md) of each order
    on each channel, at `times` (s, the instant each estimate refers to).

    Arrays are indexed ``[time, order, channel]``.  `quality` holds OR-ed
    `Quality` bits.  `amplitude_sigma` is the approximate 1-sigma noise of each
    real component of the estimate (same unit), from the innovation variance.
    `lag_s` is the minimum look-ahead of the estimates: ``inf`` for the offline
    smoother, 0 for a causal filter.  `coincident_with` (n, K) int8: the order an
    estimate was taken from because the two lines coincide there (coincidence.py),
    -1 for none (None: a result made before coincidences were detected).
    `error_bound_pct` (n, K, C): the close-order error bound (error_bound.py).
    """

    times: np.ndarray
    orders: tuple[Order, ...]
    channel_names: tuple[str, ...]
    unit: str
    shaft_speed_rad_s: dict[str, np.ndarray]
    amplitude: np.ndarray
    quality: np.ndarray
    amplitude_sigma: np.ndarray
    bandwidth_hz: float
    lag_s: float
    fs_estimation_hz: float
    method: str
    meta: dict[str, Any] = field(default_factory=dict)
    coincident_with: np.ndarray | None = None
    # (n, K, C) close-order error bound of each estimate in percent of its amplitude
    # (error_bound.py), NaN at the noise floor; None where it was not computed
    error_bound_pct: np.ndarray | None = None

    # -- selection -------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.times)

    def order_index(self, order: Any) -> int:
        o = parse_order(order, "order")
        if o not in self.orders:
            raise RigError(f"order = {o.name!r}: not tracked; tracked orders: "
                           f"{', '.join(x.name for x in self.orders)}")
        return self.orders.index(o)

    def channel_index(self, channel: Any) -> int:
        if isinstance(channel, (int, np.integer)) and not isinstance(channel, bool):
            if 0 <= channel < len(self.channel_names):
                return int(channel)
        elif channel in self.channel_names:
            return self.channel_names.index(channel)
        raise RigError(f"channel = {channel!r}: unknown; channels: "
                       f"{', '.join(self.channel_names)}")

    # -- derived quantities --------------------------------------------------------------
    @property
    def speed_rad_s(self) -> np.ndarray:
        """(n, K) speed of each order's shaft (LP for a combination; order_spec.py), rad/s."""
        if not self.orders:
            return np.zeros((len(self.times), 0))
        return np.column_stack([self.shaft_speed_rad_s[o.shaft] for o in self.orders])

    @property
    def speed_rpm(self) -> np.ndarray:
        return self.speed_rad_s * RPM_PER_RAD_S

    @property
    def signed_frequency_hz(self) -> np.ndarray:
        """(n, K) a Omega_LP + b Omega_HP over 2 pi: negative where the carrier as written
        turns backward (order_spec.py)."""
        n = len(self.times)
        out = np.zeros((n, len(self.orders)))
        for k, o in enumerate(self.orders):
            for s, c in o.coefficients.items():
                out[:, k] += float(c) * self.shaft_speed_rad_s[s]
        return out / (2.0 * math.pi)

    @property
    def order_frequency_hz(self) -> np.ndarray:
        """(n, K) frequency of each order's line, |a Omega_LP + b Omega_HP| / 2 pi, Hz."""
        return np.abs(self.signed_frequency_hz)

    def coincidences(self) -> list[dict[str, Any]]:
        """The coinciding pairs of orders (coincidence.summarize)."""
        from rig_nodes.analysis.coincidence import summarize
        return summarize(self)

    # -- assembly ------------------------------------------------------------------------
    @classmethod
    def concatenate(cls, parts: Sequence[OrderTrackResult]) -> OrderTrackResult:
        """Join results of consecutive `StreamingOrderTracker` calls."""
        parts = list(parts)
        if not parts:
            raise RigError("parts = []: need at least one OrderTrackResult to concatenate")
        first = parts[0]
        for p in parts[1:]:
            if (p.orders, p.channel_names, p.unit) != (first.orders, first.channel_names,
                                                       first.unit):
                raise RigError("parts: results with different orders, channels or units "
                               "cannot be concatenated")
        cat = np.concatenate
        return replace(
            first,
            times=cat([p.times for p in parts]),
            shaft_speed_rad_s={s: cat([p.shaft_speed_rad_s[s] for p in parts])
                               for s in first.shaft_speed_rad_s},
            amplitude=cat([p.amplitude for p in parts]),
            quality=cat([p.quality for p in parts]),
            amplitude_sigma=cat([p.amplitude_sigma for p in parts]),
            coincident_with=None if any(p.coincident_with is None for p in parts)
            else cat([p.coincident_with for p in parts]),
            error_bound_pct=None if any(p.error_bound_pct is None for p in parts)
            else cat([p.error_bound_pct for p in parts]))

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready dict (lists of floats; phase in degrees; r/min)."""
        orders = []
        for k, o in enumerate(self.orders):
            chans = {}
            for c, name in enumerate(self.channel_names):
                chans[name] = {
                    f"amplitude_0pk_{self.unit}": self.amplitude_0pk[:, k, c].tolist(),
                    f"amplitude_pkpk_{self.unit}": self.amplitude_pkpk[:, k, c].tolist(),
                    "math_phase_deg": self.math_phase_deg[:, k, c].tolist(),
                    "phase_lag_deg": self.phase_lag_deg[:, k, c].tolist(),
                    "quality": self.quality[:, k, c].astype(int).tolist(),
                }
            orders.append({"name": o.name, "shaft": o.shaft,
                           "harmonic": None if o.harmonic is None else float(o.harmonic),
                           "coefficients": {sh: float(c) for sh, c in o.coefficients.items()},
                           "speed_rpm": self.speed_rpm[:, k].tolist(),
                           "frequency_hz": self.order_frequency_hz[:, k].tolist(),
                           "channels": chans})
        return {
            "times_s": self.times.tolist(),
            "unit": self.unit,
            "amplitude_convention": "complex 0-pk A e^{i phi} of A cos(n Psi + phi)",
            "channels": list(self.channel_names),
            "bandwidth_hz": self.bandwidth_hz,
            "lag_s": None if math.isinf(self.lag_s) else self.lag_s,
            "fs_estimation_hz": self.fs_estimation_hz,
            "method": self.method,
            "quality_bits": {q.name: int(q.value) for q in Quality},
            "orders": orders,
            "coincident_orders": self.coincidences(),
            "meta": {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                     for k, v in self.meta.items() if _jsonable(v)},
        }

    def flags_summary(self) -> dict[str, int]:
        """How many (time, order, channel) estimates carry each flag."""
        return {str(q.name): int(np.count_nonzero(self.quality & q.value))
                for q in Quality if q.value}

    def describe_flags(self, i: int, order: Any, channel: Any) -> list[str]:
        return flag_names(int(self.quality[i, self.order_index(order),
                                           self.channel_index(channel)]))

    # -- plots (matplotlib, written to PNG; the Figure is returned) --------------------------
    def plot_order_map(self, path, channel: Any = 0, **kwargs):
        from rig_nodes.analysis.plots import plot_order_map
        return plot_order_map(self, path, channel=channel, **kwargs)

    def plot_bode(self, path, orders=None, channels=None, **kwargs):
        from rig_nodes.analysis.plots import plot_bode
        return plot_bode(self, path, orders=orders, channels=channels, **kwargs)

    def plot_polar(self, path, orders=None, channels=None, **kwargs):
        from rig_nodes.analysis.plots import plot_polar
        return plot_polar(self, path, orders=orders, channels=channels, **kwargs)

    def critical_speeds(self, **kwargs):
        from rig_nodes.analysis.bode import find_critical_speeds
        return find_critical_speeds(self, **kwargs)


def _jsonable(v: Any) -> bool:
    return isinstance(v, (str, int, float, bool, type(None), list, dict))
