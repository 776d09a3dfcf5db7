"""Checks of the arrays and numbers handed to the order tracker.

Every failure raises `RigError` (a `ConfigError` for plain values) naming the
argument, the offending value and what is allowed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numba import njit

from rig_nodes import validation
from rig_nodes.errors import RigError


def _plain(value: Any) -> Any:
    return value.item() if isinstance(value, np.generic) else value


def positive(where: str, value: Any, unit: str = "") -> float:
    return validation.positive(where, _plain(value), unit)


def optional_positive(where: str, value: Any, unit: str = "") -> float | None:
    return None if value is None else positive(where, value, unit)


def non_negative(where: str, value: Any, unit: str = "") -> float:
    return validation.non_negative(where, _plain(value), unit)


def finite(where: str, value: Any, unit: str = "") -> float:
    return validation.number(where, _plain(value), unit=unit)


def string(where: str, value: Any) -> str:
    return validation.string(where, value)


def channel_names(names: Any, where: str = "channel_names") -> tuple[str, ...]:
    if isinstance(names, str) or not isinstance(names, Sequence) or not names:
        raise RigError(f"{where} = {names!r}: must be a non-empty list of channel names")
    out = tuple(validation.string(f"{where}[{i}]", n) for i, n in enumerate(names))
    if len(set(out)) != len(out):
        raise RigError(f"{where} = {list(out)!r}: channel names must be unique")
    return out


def _first_bad(a: np.ndarray) -> tuple[int, ...]:
    return tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])


def _all_finite(a: np.ndarray) -> bool:
    # one reduction instead of an isfinite mask: a sum is finite iff every term is
    # (inf - inf and nan propagate); an overflow to inf only costs the slow path
    return bool(np.isfinite(np.add.reduce(a, axis=None)))


@njit(cache=True)
def _angle_scan(a):
    """(index of first non-finite sample or -1, index i of the largest |a[i+1]-a[i]|, it)."""
    worst, at = 0.0, 0
    for i in range(a.shape[0]):
        if not np.isfinite(a[i]):
            return i, at, worst
        if i:
            d = abs(a[i] - a[i - 1])
            if d > worst:
                worst, at = d, i - 1
    return -1, at, worst


def signal_matrix(signals: Any, names: tuple[str, ...] | None, where: str = "signals",
                  names_checked: bool = False) -> tuple[np.ndarray, tuple[str, ...]]:
    """(n, C) float64 C-contiguous array of finite samples, and the channel names.

    Accepts an (n, C) array, an (n,) array (one channel) or a mapping
    name -> (n,) array (names taken from the keys)."""
    if isinstance(signals, Mapping):
        keys = channel_names(list(signals.keys()), f"{where} keys")
        if names is not None and tuple(names) != keys:
            raise RigError(f"channel_names = {list(names)!r}: must match the keys of "
                           f"{where} ({list(keys)!r}) or be omitted")
        cols = [np.asarray(signals[k], dtype=float) for k in keys]
        lengths = {len(c) for c in cols}
        if len(lengths) != 1 or any(c.ndim != 1 for c in cols):
            shapes = {k: np.shape(signals[k]) for k in keys}
            raise RigError(f"{where} = <shapes {shapes}>: every channel must be a 1-D "
                           "array of the same length")
        arr, names = np.column_stack(cols), keys
    else:
        try:
            arr = np.asarray(signals, dtype=float)
        except (TypeError, ValueError):
            raise RigError(f"{where} = <{type(signals).__name__}>: must be an (n_samples, "
                           "n_channels) array of numbers") from None
        if arr.ndim == 1:
            arr = arr[:, None]
        if arr.ndim != 2:
            raise RigError(f"{where} = <array of shape {arr.shape}>: must be an (n_samples, "
                           "n_channels) array")
        if names is None:
            names = tuple(f"ch{i}" for i in range(arr.shape[1]))
        if not names_checked:
            names = channel_names(names)
        if arr.shape[1] != len(names):
            raise RigError(f"{where} = <array of shape {arr.shape}>: has {arr.shape[1]} "
                           f"channels but channel_names lists {len(names)} ({list(names)!r})")
    if arr.shape[0] == 0:
        raise RigError(f"{where} = <array of shape {arr.shape}>: must hold at least one sample")
    if not _all_finite(arr) and not np.all(np.isfinite(arr)):
        row, col = _first_bad(arr)
        raise RigError(f"{where}[{row}, {names[col]!r}] = {float(arr[row, col])!r}: samples "
                       "must be finite (NaN/inf not allowed; leave a gap in t0 for missing data)")
    return np.ascontiguousarray(arr), names


def angle_matrix(angles: Any, shafts: tuple[str, ...], n_samples: int, fs_hz: float,
                 where: str = "angles") -> np.ndarray:
    """(n, S) float64 matrix of unwrapped shaft angles for `shafts`."""
    if not isinstance(angles, Mapping):
        raise RigError(f"{where} = <{type(angles).__name__}>: must be a mapping shaft name -> "
                       f"(n_samples,) array of unwrapped angles (rad); shafts needed: "
                       f"{', '.join(shafts)}")
    lowered = {str(k).lower(): v for k, v in angles.items()}
    out = np.empty((n_samples, len(shafts)))
    for col, s in enumerate(shafts):
        if s not in lowered:
            raise RigError(f"{where} = <keys {sorted(angles.keys())}>: missing shaft {s!r}; "
                           f"the orders need angles for {', '.join(shafts)}")
        a = np.asarray(lowered[s], dtype=float)
        if a.ndim != 1 or len(a) != n_samples:
            raise RigError(f"{where}[{s!r}] = <array of shape {a.shape}>: must be 1-D with "
                           f"{n_samples} samples, one per signal sample")
        bad, i, jump = _angle_scan(np.ascontiguousarray(a))
        if bad >= 0:
            raise RigError(f"{where}[{s!r}][{bad}] = {float(a[bad])!r}: angles must be finite")
        if jump >= math.pi:
            raise RigError(
                f"{where}[{s!r}][{i + 1}] - [{i}] = {a[i + 1] - a[i]:.4g} rad: angles must "
                f"be unwrapped with |step| < pi per sample (speed < fs/2 = "
                f"{fs_hz / 2:g} rev/s); use numpy.unwrap")
        out[:, col] = a
    return out


def number_in(where: str, value: Any, low: float, high: float, unit: str = "") -> float:
    return validation.number(where, _plain(value), low=low, high=high, low_open=True,
                             unit=unit)
