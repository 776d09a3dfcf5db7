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
    Batch,
    FlipY,
    PointBatch,
    ScalarBatch,
    SeriesStyle,
    StripBatch,
    Timelines,
)
from rig_nodes.viz.options import ViewOptions, orbit_geometry, stride
from rig_nodes.viz.orders import OrderSeries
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

    # -- sample streams ---------------------------------------------------------------------
    def probes(self, run: SampleRun) -> list[Batch]:
        out = self._waveforms(run, ent.probe)
        out += self._orbit_batches(run)
        return out

    def forces(self, run: SampleRun) -> list[Batch]:
        return self._waveforms(run, ent.force)

    def shaft_run(self, run: SampleRun) -> list[Batch]:
        """Shaft speeds (r/min) from ``shaft_block``, decimated to `shaft_rate_hz`."""
        sl = kept(run.first_index, run.n, stride(self.options.shaft_rate_hz, 1.0 / run.dt))
        times = run.times[sl]
        rpm = {s: run.column(c)[sl] * RPM_PER_RAD_S
               for s, c in SHAFT_SPEED_CHANNELS.items() if c in run.channel_names}
        return self._speed_batches(times, rpm)

    def joint_states(self, states: Sequence[JointStateData]) -> list[Batch]:
        """Shaft speeds (r/min) from ``shafts`` JointState messages (one row per message)."""
        if not states:
            return []
        times = np.array([s.t for s in states])
        rpm = {name: np.array([s.velocity.get(name, np.nan) for s in states]) * RPM_PER_RAD_S
               for name in ent.SHAFT_NAMES if any(name in s.velocity for s in states)}
        return self._speed_batches(times, rpm)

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
