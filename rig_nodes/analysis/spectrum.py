"""Full spectrum (forward and backward whirl) and waterfall of x/y probe pairs (no ROS).

Full spectrum.  A probe station has probes x (along the model's +y) and y (along +z,
docs/conventions.md); its orbit as a complex signal is ``z(t) = x(t) + i y(t)``.  An
orbit is a sum of circles ``z = sum_k R_k e^{i (2 pi f_k t + phi_k)}``: a circle with
f > 0 turns from +y to +z, the shaft's direction (forward whirl), one with f < 0 against
it (backward whirl).  The FFT of z therefore separates the two: positive frequencies are
forward, negative backward, and |Z(f)| is the radius of that circle (0-pk).  A line on
one probe only (a straight-line orbit, ``x = A cos``) is the sum of a forward and a
backward circle of radius A/2 each; an ellipse of semi-axes a >= b turning forward is a
forward circle (a + b)/2 and a backward one (a - b)/2.

Estimation.  Each segment is Hann-windowed (mean removed) and scaled by the window sum,
so a steady circle of radius R reads R at its bin; a line between bins is read by
interpolating the two largest bins of its peak (Grandke's interpolation for the Hann
window: exact for one steady line, as the tests check), which gives its frequency and
radius to far better than the bin spacing.  The frequency resolution is 1 / window.

Waterfall (cascade).  Full spectra of successive segments (`window_s` long, every
`step_s`) with each segment's mean LP and HP speed: spectra against speed.  Along a
run-up a line sweeps through a segment, so the waterfall is for seeing which lines are
there and where they grow, not for reading amplitudes to better than the sweep smears
them (the order tracker is for that); at a dwell they agree (tests).  Main lines: the
peaks of each segment above `MIN_LINE_FRACTION` of the run's largest and above the
noise floor, each named by the orders whose frequency it is (order_spec.py; several
names when orders coincide under the speed law), the strongest of each kind reported.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rig_nodes import validation as v
from rig_nodes.analysis.order_spec import Order, parse_order
from rig_nodes.errors import RigError

DEFAULT_WINDOW_S = 1.0
DEFAULT_STEP_S = 0.5
MAX_SEGMENTS = 4000                # a 24 h run at 0.5 s steps is thinned to this many
MAX_WINDOW_SAMPLES = 1 << 22       # 4 Mi samples per FFT
DEFAULT_MAX_LINES = 12             # main lines listed per station
MIN_LINE_FRACTION = 0.02           # of the largest line of the station's waterfall
NOISE_FLOOR_FACTOR = 10.0          # a line stands this far above the median bin
WATERFALL_DYNAMIC_RANGE = 1e-3     # colour scale of the waterfall plot: 60 dB below its top
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
#: Orders a line may be named after, besides the tracked ones: harmonics and
#: sub-harmonics of each shaft and the simplest LP/HP combinations.
CANDIDATE_ORDERS = tuple(
    [f"{n}xLP" for n in ("0.5", "1", "1.5", "2", "2.5", "3", "4", "5")]
    + [f"{n}xHP" for n in ("0.5", "1", "1.5", "2", "2.5", "3", "4", "5")]
    + ["1xHP-1xLP", "2xLP-1xHP", "2xHP-1xLP", "1xLP+1xHP", "2xLP+1xHP", "2xHP-2xLP",
       "1xLP+2xHP", "2xHP-3xLP"])


def stations(channel_names: Sequence[str]) -> list[tuple[str, int, int]]:
    """(station, x column, y column) of every ``<station>_x`` with a ``<station>_y``."""
    names = list(channel_names)
    return [(n[:-2], i, names.index(n[:-2] + "_y")) for i, n in enumerate(names)
            if n.endswith("_x") and n[:-2] + "_y" in names]


@dataclass(frozen=True)
class FullSpectrum:
    """|Z(f)| of z = x + i y: radius (0-pk, probe unit) of the circle turning at f (Hz;
    f > 0 forward, f < 0 backward), f ascending."""

    freqs_hz: np.ndarray
    amplitude_0pk: np.ndarray
    resolution_hz: float

    def line(self, f_hz: float) -> tuple[float, float]:
        """(frequency, radius) of the peak nearest `f_hz` (signed), interpolated."""
        k = int(np.argmin(np.abs(self.freqs_hz - f_hz)))
        lo, hi = max(k - 2, 0), min(k + 3, len(self.freqs_hz))
        k = lo + int(np.argmax(self.amplitude_0pk[lo:hi]))
        return _interpolated(self.freqs_hz, self.amplitude_0pk, k, self.resolution_hz)


def _hann(n: int) -> np.ndarray:
    # periodic Hann: exact coherent gain 1/2 and the closed-form interpolation below
    return 0.5 - 0.5 * np.cos(2.0 * math.pi * np.arange(n) / n)


def full_spectrum(x: Any, y: Any, fs_hz: float, max_hz: float | None = None) -> FullSpectrum:
    """Full spectrum of one x/y pair (module doc); `max_hz` keeps |f| <= max_hz."""
    xa, ya = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if xa.ndim != 1 or xa.shape != ya.shape:
        raise RigError(f"x, y: shapes {xa.shape} and {ya.shape}: must be two (n,) arrays "
                       "of the same length")
    n = len(xa)
    if n < 8:
        raise RigError(f"x, y: {n} samples; need at least 8 for a spectrum")
    if n > MAX_WINDOW_SAMPLES:
        raise RigError(f"x, y: {n} samples; at most {MAX_WINDOW_SAMPLES} per spectrum")
    if not (np.all(np.isfinite(xa)) and np.all(np.isfinite(ya))):
        raise RigError("x, y: non-finite samples; a spectrum needs finite input")
    fs = v.positive("fs_hz", fs_hz, "Hz")
    z = (xa - xa.mean()) + 1j * (ya - ya.mean())
    w = _hann(n)
    spec = np.fft.fftshift(np.fft.fft(z * w)) / w.sum()
    freqs = np.fft.fftshift(np.fft.fftfreq(n, 1.0 / fs))
    amp = np.abs(spec)
    if max_hz is not None:
        keep = np.abs(freqs) <= max_hz
        freqs, amp = freqs[keep], amp[keep]
    return FullSpectrum(freqs, amp, fs / n)


def _interpolated(freqs: np.ndarray, amp: np.ndarray, k: int,
                  df: float) -> tuple[float, float]:
    """Hann-window interpolation of the peak at bin k: for one steady line between bins
    k and k + d the ratio of the two largest bins a = |X(k+1)| / |X(k)| gives
    d = (2a - 1) / (a + 1) and the radius |X(k)| pi d (1 - d^2) / sin(pi d)."""
    if k <= 0 or k >= len(amp) - 1 or amp[k] <= 0.0:
        return float(freqs[k]), float(amp[k])
    right = amp[k + 1] >= amp[k - 1]
    ratio = (amp[k + 1] if right else amp[k - 1]) / amp[k]
    d = (2.0 * ratio - 1.0) / (ratio + 1.0)
    d = min(max(d, 0.0), 0.5)
    gain = 1.0 if d < 1e-9 else math.pi * d * (1.0 - d * d) / math.sin(math.pi * d)
    return float(freqs[k] + (d if right else -d) * df), float(amp[k] * gain)


@dataclass
class Waterfall:
    """Full spectra of successive segments of one station (module doc)."""

    station: str
    unit: str
    window_s: float
    step_s: float
    times_s: np.ndarray            # segment centres
    lp_rpm: np.ndarray             # mean speed over each segment
    hp_rpm: np.ndarray
    freqs_hz: np.ndarray           # signed, ascending
    amplitude_0pk: np.ndarray      # (segments, freqs)
    lines: list[dict[str, Any]] = field(default_factory=list)

    @property
    def resolution_hz(self) -> float:
        return 1.0 / self.window_s

    def spectrum(self, i: int) -> FullSpectrum:
        return FullSpectrum(self.freqs_hz, self.amplitude_0pk[i], self.resolution_hz)

    def summary(self) -> dict[str, Any]:
        return {"station": self.station, "segments": len(self.times_s),
                "lines": self.lines}


def segment_starts(n: int, fs: float, window_s: float, step_s: float) -> tuple[np.ndarray, int]:
    """First sample of every segment and the segment length; at most MAX_SEGMENTS (the
    step widens on a long record)."""
    length = int(round(window_s * fs))
    if length > n:
        return np.zeros(0, dtype=np.int64), length
    step = max(1, int(round(step_s * fs)))
    count = (n - length) // step + 1
    if count > MAX_SEGMENTS:
        step = max(step, (n - length) // (MAX_SEGMENTS - 1))
        count = (n - length) // step + 1
    return np.arange(count, dtype=np.int64) * step, length


def waterfalls(probes: np.ndarray, channel_names: Sequence[str], fs_hz: float,
               angles: dict[str, np.ndarray], *, unit: str = "um", t0: float = 0.0,
               window_s: Any = DEFAULT_WINDOW_S, step_s: Any = DEFAULT_STEP_S,
               max_hz: Any = None, orders: Sequence[Any] = (),
               max_lines: int = DEFAULT_MAX_LINES) -> list[Waterfall]:
    """One `Waterfall` per x/y station of a contiguous record (probes (n, C), angles of
    'lp' and 'hp' at the same samples); lines named after `orders` and CANDIDATE_ORDERS."""
    fs = v.positive("fs_hz", fs_hz, "Hz")
    win = v.number("window_s", window_s, low=0.01, high=60.0, unit="s")
    step = v.number("step_s", step_s, low=0.001, high=3600.0, unit="s")
    top = None if max_hz is None else v.positive("max_hz", max_hz, "Hz")
    if win * fs > MAX_WINDOW_SAMPLES:
        raise v.fail("window_s", win, f"must be <= {MAX_WINDOW_SAMPLES / fs:.4g} s at "
                                      f"{fs:g} Hz ({MAX_WINDOW_SAMPLES} samples)")
    probes = np.asarray(probes, dtype=float)
    starts, length = segment_starts(probes.shape[0], fs, win, step)
    names = [parse_order(o, "orders").name for o in orders]
    candidates = list(dict.fromkeys(names + list(CANDIDATE_ORDERS)))
    cand_orders = [parse_order(c) for c in candidates]
    out = []
    for station, ix, iy in stations(channel_names):
        rows, lp, hp, times = [], [], [], []
        freqs = np.zeros(0)
        for s in starts:
            seg = slice(int(s), int(s) + length)
            sp = full_spectrum(probes[seg, ix], probes[seg, iy], fs, top)
            freqs = sp.freqs_hz
            rows.append(sp.amplitude_0pk)
            times.append(t0 + (s + 0.5 * length) / fs)
            lp.append(_mean_speed(angles.get("lp"), seg, length, fs))
            hp.append(_mean_speed(angles.get("hp"), seg, length, fs))
        amp = np.array(rows) if rows else np.zeros((0, 0))
        wf = Waterfall(station, unit, win, step, np.array(times), np.array(lp) * RPM_PER_RAD_S,
                       np.array(hp) * RPM_PER_RAD_S, freqs, amp)
        wf.lines = main_lines(wf, cand_orders, max_lines)
        out.append(wf)
    return out


def _mean_speed(angle: np.ndarray | None, seg: slice, length: int, fs: float) -> float:
    if angle is None:
        return math.nan
    a = angle[seg]
    return float((a[-1] - a[0]) / ((length - 1) / fs)) if length > 1 else math.nan


def name_line(f_hz: float, lp_rad_s: float, hp_rad_s: float, orders: Sequence[Order],
              tolerance_hz: float) -> list[str]:
    """Names of the orders whose line frequency |f| is within `tolerance_hz` of |f_hz|."""
    out = []
    known = {"lp": math.isfinite(lp_rad_s), "hp": math.isfinite(hp_rad_s)}
    for o in orders:
        if not all(known[s] for s in o.shafts):
            continue                          # a shaft without angles: cannot say
        f = abs(o.frequency_hz(lp_rad_s if known["lp"] else 0.0,
                               hp_rad_s if known["hp"] else 0.0))
        if f > 0 and abs(f - abs(f_hz)) <= tolerance_hz:
            out.append(o.name)
    return out


def main_lines(wf: Waterfall, orders: Sequence[Order],
               max_lines: int = DEFAULT_MAX_LINES) -> list[dict[str, Any]]:
    """The strongest line of each kind (named orders and direction, or an unnamed
    frequency) over the waterfall, largest first (module doc)."""
    if not wf.amplitude_0pk.size:
        return []
    amp = wf.amplitude_0pk
    largest = float(amp.max())
    if largest <= 0:
        return []
    best: dict[tuple, dict[str, Any]] = {}
    df = wf.resolution_hz
    for i in range(amp.shape[0]):
        row = amp[i]
        floor = NOISE_FLOOR_FACTOR * float(np.median(row))
        level = max(MIN_LINE_FRACTION * largest, floor)
        peaks = np.flatnonzero((row[1:-1] >= level) & (row[1:-1] >= row[:-2])
                               & (row[1:-1] > row[2:])) + 1
        for k in peaks:
            f, a = _interpolated(wf.freqs_hz, row, int(k), df)
            if abs(f) < 2 * df:
                continue                     # what is left of the mean: not a whirl line
            lp, hp = wf.lp_rpm[i] / RPM_PER_RAD_S, wf.hp_rpm[i] / RPM_PER_RAD_S
            names = name_line(f, lp, hp, orders, 1.5 * df)
            direction = "forward" if f > 0 else "backward"
            key = (tuple(names), direction) if names else (round(f / (4 * df)), direction)
            if key not in best or a > best[key]["amplitude_0pk"]:
                best[key] = {"frequency_hz": f, "direction": direction, "orders": names,
                             "amplitude_0pk": a, "amplitude_pkpk": 2 * a,
                             "time_s": float(wf.times_s[i]), "lp_rpm": float(wf.lp_rpm[i]),
                             "hp_rpm": float(wf.hp_rpm[i])}
    lines = sorted(best.values(), key=lambda d: -d["amplitude_0pk"])[:max_lines]
    for d in lines:
        d[f"amplitude_0pk_{wf.unit}"] = d.pop("amplitude_0pk")
        d[f"amplitude_pkpk_{wf.unit}"] = d.pop("amplitude_pkpk")
    return lines


SPECTRUM_CONVENTION = ("full spectrum of z = x + i y per probe station (x along +y, y along "
                       "+z): f > 0 forward whirl, f < 0 backward; amplitude = radius of "
                       "that circular component, 0-pk (pk-pk = 2 x); Hann window, peaks "
                       "interpolated")


def plot_waterfall(wf: Waterfall, path, orders: Sequence[Any] = (), *,
                   amplitude: str = "pkpk"):
    """Top: the waterfall as an image, signed frequency (backward left, forward right)
    against LP speed, colour = amplitude, with the order lines at +/-f.  Bottom: the full
    spectrum of the segment with the largest line."""
    from rig_nodes.analysis.plots import _figure, _save
    scale = 2.0 if amplitude == "pkpk" else 1.0
    label = "pk-pk" if amplitude == "pkpk" else "0-pk"
    fig, (ax_w, ax_s) = _figure(2, size=(9.0, 8.0))
    if not wf.amplitude_0pk.size:
        ax_w.set_title(f"waterfall {wf.station}: record shorter than one window")
        _save(fig, path)
        return fig
    amp = scale * wf.amplitude_0pk
    y = wf.lp_rpm if np.all(np.isfinite(wf.lp_rpm)) else wf.times_s
    order_rows = np.argsort(y, kind="stable")
    from matplotlib.colors import LogNorm
    vmax = float(amp.max()) or 1.0
    vmin = vmax * WATERFALL_DYNAMIC_RANGE
    mesh = ax_w.pcolormesh(wf.freqs_hz, y[order_rows], np.clip(amp[order_rows], vmin, None),
                           shading="nearest", cmap="magma", norm=LogNorm(vmin, vmax))
    fig.colorbar(mesh, ax=ax_w, label=f"radius [{wf.unit} {label}] (log)")
    lp, hp = wf.lp_rpm / RPM_PER_RAD_S, wf.hp_rpm / RPM_PER_RAD_S
    for spec in orders:
        o = parse_order(spec, "orders")
        f = np.abs(o.frequency_hz(np.nan_to_num(lp), np.nan_to_num(hp)))
        for sign in (1.0, -1.0):
            ax_w.plot(sign * f[order_rows], y[order_rows], lw=0.6, ls="--", color="w",
                      alpha=0.6)
        ax_w.annotate(o.name, (f[order_rows][-1], y[order_rows][-1]), fontsize=7, color="w",
                      xytext=(2, -8), textcoords="offset points")
    ax_w.axvline(0.0, color="0.6", lw=0.6)
    ax_w.set_xlim(wf.freqs_hz[0], wf.freqs_hz[-1])
    ax_w.set_ylabel("LP speed [r/min]" if y is wf.lp_rpm else "time [s]")
    ax_w.set_title(f"waterfall {wf.station} (full spectrum of x + i y; window "
                   f"{wf.window_s:g} s): backward whirl left, forward right")
    i = int(np.argmax(amp.max(axis=1)))
    ax_s.plot(wf.freqs_hz, amp[i], lw=0.8)
    for line in wf.lines[:6]:
        f, a = line["frequency_hz"], scale * line[f"amplitude_0pk_{wf.unit}"]
        if abs(line["time_s"] - wf.times_s[i]) < 0.5 * wf.step_s:
            ax_s.annotate(", ".join(line["orders"]) or f"{f:.1f} Hz", (f, a), fontsize=7,
                          xytext=(3, 3), textcoords="offset points")
    ax_s.axvline(0.0, color="0.6", lw=0.6)
    ax_s.set_xlabel("frequency [Hz] (negative: backward whirl)")
    ax_s.set_ylabel(f"radius [{wf.unit} {label}]")
    ax_s.set_title(f"full spectrum at t = {wf.times_s[i]:.1f} s (LP {wf.lp_rpm[i]:.0f} r/min, "
                   f"HP {wf.hp_rpm[i]:.0f} r/min)")
    for ax in (ax_w, ax_s):
        ax.grid(True, alpha=0.3)
    _save(fig, path)
    return fig


def record_waterfalls(record: Any, orders: Sequence[Any], *, window_s: Any = None,
                      max_hz: float | None = None) -> list[Waterfall]:
    """Waterfalls of a bag record (analysis.bag_record.BagRecord): every contiguous segment
    cut into windows, the rows of all segments joined per station.  `max_hz` None: up to
    4 x the fastest shaft's frequency in the record (and at least 50 Hz)."""
    window = DEFAULT_WINDOW_S if window_s is None else window_s
    if max_hz is None:
        top = 0.0
        for seg in record.segments:
            for a in seg.angles.values():
                if len(a) > 1:
                    top = max(top, float(np.max(np.abs(np.diff(a)))) * record.fs_hz
                              / (2.0 * math.pi))
        max_hz = max(50.0, 4.0 * top)
    max_hz = min(float(max_hz), 0.5 * record.fs_hz)
    joined: dict[str, list[Waterfall]] = {}
    for seg in record.segments:
        for wf in waterfalls(seg.probes, record.channel_names, record.fs_hz, seg.angles,
                             unit=record.unit, t0=seg.t0, window_s=window,
                             step_s=0.5 * float(window), max_hz=max_hz, orders=orders):
            if len(wf.times_s):
                joined.setdefault(wf.station, []).append(wf)
    out = []
    names = [parse_order(o, "orders") for o in orders]
    cand = [parse_order(c) for c in dict.fromkeys([o.name for o in names]
                                                  + list(CANDIDATE_ORDERS))]
    for station, parts in joined.items():
        first = parts[0]
        wf = Waterfall(station, first.unit, first.window_s, first.step_s,
                       np.concatenate([p.times_s for p in parts]),
                       np.concatenate([p.lp_rpm for p in parts]),
                       np.concatenate([p.hp_rpm for p in parts]), first.freqs_hz,
                       np.concatenate([p.amplitude_0pk for p in parts]))
        wf.lines = main_lines(wf, cand)
        out.append(wf)
    return out


def spectrum_summary(wfs: Sequence[Waterfall]) -> dict[str, Any]:
    """The JSON summary of a run's waterfalls: conventions and the main lines per station."""
    first = wfs[0] if wfs else None
    return {"convention": SPECTRUM_CONVENTION,
            "window_s": None if first is None else first.window_s,
            "step_s": None if first is None else first.step_s,
            "resolution_hz": None if first is None else first.resolution_hz,
            "max_frequency_hz": None if first is None or not len(first.freqs_hz)
            else float(first.freqs_hz[-1]),
            "stations": {wf.station: wf.summary() for wf in wfs}}
