"""Full spectra and waterfall of the probe stations for the recording (spectrum.py inside).

`SpectrumBuilder` cuts windows of one station's (x, y) stream at global sample numbers
(a window ends after every sample e with ``(e + 1) % step == 0``), so live blocks and a
whole bag give the same spectra, in any blocking.  Each window's full spectrum of
``x + i y`` (forward whirl at f > 0, backward at f < 0) becomes

* ``spectra/<station>/full``: a bar chart of the radius (pk-pk, µm) against the signed
  frequency (Hz), at the window's centre time -- the spectrum at the time cursor;
* ``spectra/<station>/waterfall``: the bins above `WATERFALL_FLOOR` of the strongest
  bin so far as points (x = frequency Hz, y = LP speed in Hz, i.e. r/min / 60, so an
  order's line is the straight line f = n x y), coloured by radius on a log scale; the
  view shows every row up to the cursor: the cascade grows as the run goes.

A row waits until the shaft speed at its time is known (shaft_block or JointState
speeds arrive on their own topics); rows older than `SPEED_WAIT_S` of sim time behind the
newest probe sample go out without a speed (placed at y = time in s).
"""

from __future__ import annotations

import math

import numpy as np

from rig_nodes.analysis.spectrum import FullSpectrum, full_spectrum

WATERFALL_FLOOR = 1e-2         # bins below this fraction of the station's largest: not drawn
WATERFALL_DECADES = 2.0        # colour scale: the floor to the largest
SPEED_WAIT_S = 2.0
# magma-like anchors (fraction of the log range -> RGB)
_ANCHORS = np.array([[0.0, 20, 11, 52], [0.35, 120, 28, 109], [0.65, 237, 105, 37],
                     [1.0, 252, 255, 164]])


def log_colors(values: np.ndarray, top: float) -> np.ndarray:
    """(n, 4) uint8 RGBA of radii on a log scale from top * 10^-WATERFALL_DECADES to top."""
    top = max(float(top), 1e-12)
    frac = np.clip(1.0 + np.log10(np.maximum(values, 1e-300) / top) / WATERFALL_DECADES,
                   0.0, 1.0)
    rgb = np.column_stack([np.interp(frac, _ANCHORS[:, 0], _ANCHORS[:, i]) for i in (1, 2, 3)])
    return np.column_stack([rgb, np.full(len(frac), 255.0)]).astype(np.uint8)


class SpectrumBuilder:
    """Windows of `window` samples of one station, every `step` samples (module doc)."""

    def __init__(self, window: int, step: int, fs_hz: float, max_hz: float):
        if min(window, step) < 1 or window < 8:
            raise ValueError("window must be >= 8 and step >= 1 samples")
        self.window, self.step, self.fs, self.max_hz = window, step, fs_hz, max_hz
        self._history = np.zeros((0, 2))
        self._history_end: int | None = None

    def push(self, first_index: int, xy: np.ndarray) -> list[tuple[int, FullSpectrum]]:
        """Feed samples ``first_index ...``; returns (last sample e, FullSpectrum) per window."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if self._history_end == first_index and len(self._history):
            data = np.concatenate([self._history, xy])
            start = first_index - len(self._history)
        else:
            data, start = xy, first_index
        end = first_index + len(xy)
        k0 = -(-(first_index + 1) // self.step)
        out: list[tuple[int, FullSpectrum]] = []
        for e in range(k0 * self.step - 1, end, self.step):
            lo = e - self.window + 1
            if lo < start:
                continue
            seg = data[lo - start:e - start + 1]
            if not np.all(np.isfinite(seg)):
                continue
            out.append((e, full_spectrum(seg[:, 0], seg[:, 1], self.fs, self.max_hz)))
        keep = min(self.window - 1, len(data))
        self._history = data[len(data) - keep:].copy() if keep else np.zeros((0, 2))
        self._history_end = end
        return out


class SpeedHistory:
    """Shaft speeds (r/min) against sim time, for placing spectrum rows."""

    def __init__(self):
        self.t = np.zeros(0)
        self.rpm = {"lp": np.zeros(0), "hp": np.zeros(0)}

    @property
    def end(self) -> float:
        return float(self.t[-1]) if len(self.t) else -math.inf

    def add(self, times: np.ndarray, rpm: dict[str, np.ndarray]) -> None:
        if not len(times):
            return
        order = np.argsort(np.concatenate([self.t, times]), kind="stable")
        self.t = np.concatenate([self.t, times])[order]
        for s in self.rpm:
            new = rpm.get(s, np.full(len(times), np.nan))
            self.rpm[s] = np.concatenate([self.rpm[s], new])[order]

    def at(self, t: float) -> tuple[float, float]:
        if not len(self.t) or t < self.t[0] - 1.0 or t > self.t[-1] + 1.0:
            return math.nan, math.nan
        return (float(np.interp(t, self.t, self.rpm["lp"])),
                float(np.interp(t, self.t, self.rpm["hp"])))

    def forget_before(self, t: float) -> None:
        keep = self.t >= t
        if keep.all() or not len(keep):
            return
        first = int(np.argmax(keep)) if keep.any() else len(keep)
        keep[max(0, first - 1)] = True                    # one sample before, to interpolate
        self.t = self.t[keep]
        self.rpm = {s: v[keep] for s, v in self.rpm.items()}
