"""Rig data -> batches for the recording (entity layout of entities.py).

`RigLogger` is the one converter both `rig view` (whole runs from a bag) and
the bridge node (runs of the blocks received since the last flush) feed; it
keeps the little state a stream needs (orbit history, which entities already
have their static style) so the two paths produce the same rows.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rig_nodes.msgs import JointStateData
from rig_nodes.units import RPM_PER_RAD_S
from rig_nodes.viz import entities as ent
from rig_nodes.viz.batches import (
    BarBatch,
    Batch,
    CloudBatch,
    FlipY,
    PointBatch,
    ScalarBatch,
    SeriesStyle,
    StripBatch,
    Timelines,
)
from rig_nodes.viz.options import ViewOptions, orbit_geometry, stride
from rig_nodes.viz.orders import OrderSeries
from rig_nodes.viz.spectra import (
    SPEED_WAIT_S,
    WATERFALL_FLOOR,
    SpectrumBuilder,
    SpeedHistory,
    log_colors,
)
from rig_nodes.viz.streams import OrbitBuilder, SampleRun, kept

SHAFT_SPEED_CHANNELS = {"lp": "lp_speed", "hp": "hp_speed"}


class RigLogger:
    """Stateful converter; `channel_order` (e.g. the model's probe channels) fixes colours."""

    def __init__(self, options: ViewOptions | None = None,
                 channel_order: Sequence[str] = ()):
        self.options = options or ViewOptions()
        self._order = list(channel_order)
        self._styled: set[str] = set()
        self._orbits: dict[str, OrbitBuilder] = {}
        self._orbit_dt: float | None = None
        self._spectra: dict[str, SpectrumBuilder] = {}
        self._spectrum_dt: float | None = None
        self._spectrum_rows: list[tuple[float, str, object]] = []   # waiting for a speed
        self._spectrum_top: dict[str, float] = {}                   # largest radius so far
        self._speeds = SpeedHistory()
        self._probe_end = -float("inf")

    # -- sample streams ---------------------------------------------------------------------
    def probes(self, run: SampleRun) -> list[Batch]:
        out = self._waveforms(run, ent.probe)
        out += self._orbit_batches(run)
        self._spectrum_push(run)
        out += self._spectrum_release()
        return out

    def finish(self) -> list[Batch]:
        """End of the data (a whole bag): the spectrum rows still waiting for a speed."""
        return self._spectrum_release(final=True)

    def forces(self, run: SampleRun) -> list[Batch]:
        return self._waveforms(run, ent.force)

    def shaft_run(self, run: SampleRun) -> list[Batch]:
        """Shaft speeds (r/min) from ``shaft_block``, decimated to `shaft_rate_hz`."""
        sl = kept(run.first_index, run.n, stride(self.options.shaft_rate_hz, 1.0 / run.dt))
        times = run.times[sl]
        rpm = {s: run.column(c)[sl] * RPM_PER_RAD_S
               for s, c in SHAFT_SPEED_CHANNELS.items() if c in run.channel_names}
        self._speeds.add(times, rpm)
        return self._speed_batches(times, rpm) + self._spectrum_release()

    def joint_states(self, states: Sequence[JointStateData]) -> list[Batch]:
        """Shaft speeds (r/min) from ``shafts`` JointState messages (one row per message)."""
        if not states:
            return []
        times = np.array([s.t for s in states])
        rpm = {name: np.array([s.velocity.get(name, np.nan) for s in states]) * RPM_PER_RAD_S
               for name in ent.SHAFT_NAMES if any(name in s.velocity for s in states)}
        self._speeds.add(times, rpm)
        return self._speed_batches(times, rpm) + self._spectrum_release()

    # -- order tracks -------------------------------------------------------------------------
    def order_series(self, series: Sequence[OrderSeries]) -> list[Batch]:
        out: list[Batch] = []
        for s in series:
            if not len(s):
                continue
            tl = Timelines(s.times, _rpm_timeline(s.lp_rpm), _rpm_timeline(s.hp_rpm))
            names = ent.order_names(s.channel, s.order, s.unit)
            rgba = self._color(s.channel)
            for quantity, values in (("amplitude_pkpk", s.amplitude_pkpk),
                                     ("phase_lag_deg", s.phase_lag_deg),
                                     ("quality", s.quality.astype(float))):
                path = ent.order(s.channel, s.order, quantity)
                out += self._style(path, names[quantity], rgba)
                out.append(ScalarBatch(path, tl, np.asarray(values, float)))
            path = ent.order(s.channel, s.order, "polar")
            out += self._flip(path)
            lag = np.radians(s.phase_lag_deg)
            # Radius pk-pk, angle = lag measured clockwise from the top (plots.py's polar).
            pos = np.column_stack([s.amplitude_pkpk * np.sin(lag),
                                   s.amplitude_pkpk * np.cos(lag)])
            colors = np.where((s.quality == 0)[:, None], np.array(rgba, np.uint8),
                              np.array(ent.FLAGGED, np.uint8)).astype(np.uint8)
            out.append(PointBatch(path, tl, pos, colors))
        return out

    # -- internals ------------------------------------------------------------------------------
    def _waveforms(self, run: SampleRun, path_of) -> list[Batch]:
        sl = kept(run.first_index, run.n, stride(self.options.waveform_rate_hz, 1.0 / run.dt))
        tl = Timelines(run.times[sl])
        out: list[Batch] = []
        for c, (name, unit) in enumerate(zip(run.channel_names, run.units)):
            path = path_of(name)
            out += self._style(path, ent.waveform_name(name, unit), self._color(name))
            out.append(ScalarBatch(path, tl, run.samples[sl, c]))
        return out

    def _orbit_batches(self, run: SampleRun) -> list[Batch]:
        if self._orbit_dt is None or abs(self._orbit_dt - run.dt) > 1e-12 * run.dt:
            self._orbits.clear()              # a new sample rate: new strip geometry
            self._orbit_dt = run.dt
        out: list[Batch] = []
        for station, cx, cy in ent.stations(run.channel_names):
            builder = self._orbits.get(station)
            if builder is None:
                builder = self._orbits[station] = OrbitBuilder(
                    *orbit_geometry(self.options, 1.0 / run.dt))
            e, strips = builder.push(run.first_index,
                                     run.samples[:, [run.channel_names.index(cx),
                                                     run.channel_names.index(cy)]])
            if len(e):
                path = ent.orbit(station)
                out += self._flip(path)
                out.append(StripBatch(path, Timelines(e * run.dt), strips))
        return out

    def _spectrum_push(self, run: SampleRun) -> None:
        o = self.options
        if o.spectrum_step_s <= 0:
            return
        fs = 1.0 / run.dt
        if self._spectrum_dt is None or abs(self._spectrum_dt - run.dt) > 1e-12 * run.dt:
            self._spectra.clear()             # a new sample rate: new windows
            self._spectrum_dt = run.dt
        window = max(8, int(round(o.spectrum_window_s * fs)))
        step = max(1, int(round(o.spectrum_step_s * fs)))
        for station, cx, cy in ent.stations(run.channel_names):
            builder = self._spectra.get(station)
            if builder is None:
                builder = self._spectra[station] = SpectrumBuilder(
                    window, step, fs, min(o.spectrum_max_hz, 0.5 * fs))
            xy = run.samples[:, [run.channel_names.index(cx), run.channel_names.index(cy)]]
            for e, spec in builder.push(run.first_index, xy):
                centre = (e + 0.5 - 0.5 * window) * run.dt
                self._spectrum_rows.append((centre, station, spec))
        self._probe_end = max(self._probe_end, run.end_index * run.dt)

    def _spectrum_release(self, final: bool = False) -> list[Batch]:
        """Rows whose time the speed history covers (or that waited too long) as batches."""
        if not self._spectrum_rows:
            return []
        ready, waiting = [], []
        for row in self._spectrum_rows:
            t = row[0]
            if final or t <= self._speeds.end or t < self._probe_end - SPEED_WAIT_S:
                ready.append(row)
            else:
                waiting.append(row)
        self._spectrum_rows = waiting
        out: list[Batch] = []
        for t, station, spec in sorted(ready, key=lambda r: (r[1], r[0])):
            lp, hp = self._speeds.at(t)
            tl = Timelines(np.array([t]), _rpm_timeline(np.array([lp])),
                           _rpm_timeline(np.array([hp])))
            amp = 2.0 * spec.amplitude_0pk                    # pk-pk
            out.append(BarBatch(ent.spectrum(station, "full"), tl, amp[None, :], spec.freqs_hz))
            top = max(self._spectrum_top.get(station, 0.0), float(amp.max(initial=0.0)))
            self._spectrum_top[station] = top
            keep = amp >= WATERFALL_FLOOR * top
            if top > 0 and keep.any():
                y = lp / 60.0 if np.isfinite(lp) else t
                pos = np.column_stack([spec.freqs_hz[keep], np.full(int(keep.sum()), y)])
                path = ent.spectrum(station, "waterfall")
                out += self._flip(path)
                out.append(CloudBatch(path, tl, pos, log_colors(amp[keep], top),
                                      np.array([len(pos)]), radius=0.4))
        if waiting:
            self._speeds.forget_before(min(r[0] for r in waiting) - 1.0)
        else:
            self._speeds.forget_before(self._speeds.end - 1.0)
        return out

    def _speed_batches(self, times: np.ndarray, rpm: dict[str, np.ndarray]) -> list[Batch]:
        if not len(times):
            return []
        tl = Timelines(times, _rpm_timeline(rpm.get("lp")), _rpm_timeline(rpm.get("hp")))
        out: list[Batch] = []
        for name, values in rpm.items():
            path = ent.shaft(name)
            out += self._style(path, f"{name.upper()} speed [r/min]",
                               ent.ROTOR_COLORS[name.upper()])
            out.append(ScalarBatch(path, tl, values))
        return out

    def _style(self, path: str, name: str, rgba) -> list[Batch]:
        if path in self._styled:
            return []
        self._styled.add(path)
        return [SeriesStyle(path, name, tuple(int(x) for x in rgba))]

    def _flip(self, path: str) -> list[Batch]:
        if path in self._styled:
            return []
        self._styled.add(path)
        return [FlipY(path)]

    def _color(self, channel: str):
        if channel not in self._order:
            self._order.append(channel)
        return ent.color(self._order.index(channel))


def _rpm_timeline(rpm: np.ndarray | None) -> np.ndarray | None:
    """Integer r/min for a sequence timeline; None when no value is finite."""
    if rpm is None:
        return None
    rpm = np.asarray(rpm, float)
    if not np.all(np.isfinite(rpm)):
        return None      # a timeline must be dense: rows without a speed get none
    return np.rint(rpm).astype(np.int64)
