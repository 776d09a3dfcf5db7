"""Order tracks as per-(channel, order) series, from the analyzer's messages or offline.

`OrderSeries` is what the logger draws as Bode (amplitude pk-pk and Bently
phase lag vs time or speed) and polar traces.  It comes either from the
analyzer's ``OrderTrackArray`` messages (live or recorded) or, for a bag
without them, from `track_orders` run here on the full-rate probe samples
with the shaft angles of ``shaft_block`` (or, lacking that, angles rebuilt
from the keyphasor events).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from rig_nodes.analysis import OrderTrackResult, angle_from_keyphasor, track_orders
from rig_nodes.analysis.orders import parse_order, parse_orders, shafts_of
from rig_nodes.errors import RigError
from rig_nodes.msgs import KeyphasorData, OrderTrackArrayData
from rig_nodes.units import RPM_PER_RAD_S
from rig_nodes.viz.streams import SampleRun


@dataclass(frozen=True)
class OrderSeries:
    channel: str
    order: str                       # "1xLP", ...
    unit: str                        # of the amplitudes, e.g. "um"
    times: np.ndarray                # s
    amplitude_pkpk: np.ndarray
    phase_lag_deg: np.ndarray        # Bently lag, 0..360
    quality: np.ndarray              # uint8 bit set (0 = OK)
    lp_rpm: np.ndarray | None = None
    hp_rpm: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.times)


def series_from_messages(arrays: Iterable[OrderTrackArrayData]) -> list[OrderSeries]:
    """Group the tracks of OrderTrackArray messages by (channel, order), in arrival order.

    Each array's LP (HP) speed is the ``speed_rpm`` of its LP (HP) orders; the
    rows of an array without such an order get NaN there, and a series with
    no known speed at all has no speed timeline.
    """
    cols: dict[tuple[str, str], dict[str, list]] = {}
    for arr in arrays:
        speeds = {}
        for tr in arr.tracks:
            shaft = _one_shaft(tr.order)
            if shaft is not None:       # a combination's speed_rpm is LP's; take it from LP
                speeds.setdefault(shaft, tr.speed_rpm)
        for tr in arr.tracks:
            c = cols.setdefault((tr.channel, tr.order), {
                "unit": tr.unit, "t": [], "a": [], "p": [], "q": [], "lp": [], "hp": []})
            c["t"].append(arr.t)
            c["a"].append(tr.amplitude_pkpk)
            c["p"].append(tr.phase_lag_deg)
            c["q"].append(tr.quality)
            c["lp"].append(speeds.get("lp", math.nan))
            c["hp"].append(speeds.get("hp", math.nan))
    out = []
    for (channel, order), c in cols.items():
        lp, hp = np.array(c["lp"]), np.array(c["hp"])
        out.append(OrderSeries(channel, order, c["unit"], np.array(c["t"], float),
                               np.array(c["a"], float), np.array(c["p"], float),
                               np.array(c["q"], np.uint8),
                               None if np.all(np.isnan(lp)) else lp,
                               None if np.all(np.isnan(hp)) else hp))
    return out


def _one_shaft(name: str) -> str | None:
    """The shaft of a one-shaft order name (``0.5xLP`` -> 'lp'); None for a combination or
    a name that is not an order."""
    try:
        o = parse_order(name, "order")
    except RigError:
        return None
    return None if o.is_combination else o.shaft


def series_from_result(result: OrderTrackResult) -> list[OrderSeries]:
    """One series per (channel, order) of an `OrderTrackResult`."""
    speeds = {s: w * RPM_PER_RAD_S for s, w in result.shaft_speed_rad_s.items()}
    amp, lag = result.amplitude_pkpk, result.phase_lag_deg
    out = []
    for c, channel in enumerate(result.channel_names):
        for k, order in enumerate(result.orders):
            out.append(OrderSeries(channel, order.name, result.unit, result.times,
                                   amp[:, k, c], lag[:, k, c], result.quality[:, k, c],
                                   speeds.get("lp"), speeds.get("hp")))
    return out


def concatenate(parts: Sequence[list[OrderSeries]]) -> list[OrderSeries]:
    """Join the series of consecutive runs, (channel, order) by (channel, order)."""
    grouped: dict[tuple[str, str], list[OrderSeries]] = {}
    for series_list in parts:
        for s in series_list:
            grouped.setdefault((s.channel, s.order), []).append(s)
    out = []
    for group in grouped.values():
        if len(group) == 1:
            out.append(group[0])
            continue

        def cat(name):
            vals = [getattr(s, name) for s in group]
            if any(v is None for v in vals):
                return None
            return np.concatenate(vals)
        first = group[0]
        out.append(OrderSeries(first.channel, first.order, first.unit, cat("times"),
                               cat("amplitude_pkpk"), cat("phase_lag_deg"), cat("quality"),
                               cat("lp_rpm"), cat("hp_rpm")))
    return out


# -- offline tracking of recorded probes ----------------------------------------------------

AngleSource = Callable[[SampleRun], "dict[str, np.ndarray] | None"]


def angles_from_shaft_runs(shaft_runs: Sequence[SampleRun]) -> AngleSource:
    """Angles at a probe run's samples from the ``shaft_block`` runs (same sample numbers).

    Returns None for a probe run whose samples the shaft runs do not all cover.
    """
    def lookup(run: SampleRun) -> dict[str, np.ndarray] | None:
        for s in shaft_runs:
            if s.first_index <= run.first_index and run.end_index <= s.end_index \
                    and abs(s.dt - run.dt) <= 1e-12 * run.dt:
                a = run.first_index - s.first_index
                return {shaft: s.column(f"{shaft}_angle")[a:a + run.n]
                        for shaft in ("lp", "hp") if f"{shaft}_angle" in s.channel_names}
        return None
    return lookup


def angles_from_keyphasor(events: Sequence[KeyphasorData]) -> AngleSource:
    """Angles rebuilt from the once-per-rev events (spline through 2 pi steps)."""
    per_shaft: dict[str, list[KeyphasorData]] = {}
    for e in events:
        per_shaft.setdefault(e.shaft, []).append(e)
    tables = {}
    for shaft, evs in per_shaft.items():
        evs = sorted(evs, key=lambda e: e.first_revolution)
        rev = np.concatenate([e.first_revolution + np.arange(len(e.times)) for e in evs])
        times = np.concatenate([np.asarray(e.times, float) for e in evs])
        rev, idx = np.unique(rev, return_index=True)
        if len(rev) >= 2 and np.all(np.diff(rev) == 1):   # a lost message breaks the count
            tables[shaft] = (times[idx], int(rev[0]))

    def lookup(run: SampleRun) -> dict[str, np.ndarray] | None:
        if not tables:
            return None
        t = run.times
        return {s: angle_from_keyphasor(times, t, first) for s, (times, first) in tables.items()}
    return lookup


def track_runs(probe_runs: Sequence[SampleRun], angles: AngleSource,
               orders: Sequence[str]) -> tuple[list[OrderSeries], list[str]]:
    """Offline order tracks of every probe run with angles; (series, warnings).

    A run is cut at non-finite samples (a tracker needs finite input); pieces
    too short for the tracker's filters, or without angles, are skipped with
    a warning saying so.
    """
    need = shafts_of(parse_orders(list(orders)))
    parts, notes = [], []
    for run in probe_runs:
        ang = angles(run)
        if ang is None or any(s not in ang for s in need):
            notes.append(f"samples {run.first_index}..{run.end_index - 1} "
                         f"(t = {run.times[0]:.3f}..{run.times[-1]:.3f} s): no shaft angles "
                         f"for {', '.join(need)}; no order tracks there")
            continue
        for a, b in _finite_pieces(run.samples):
            piece = {s: ang[s][a:b] for s in need}
            try:
                result = track_orders(run.samples[a:b], piece, 1.0 / run.dt, list(orders),
                                      channel_names=list(run.channel_names),
                                      unit=run.units[0], t0=(run.first_index + a) * run.dt)
            except RigError as exc:
                notes.append(f"t = {(run.first_index + a) * run.dt:.3f} s: not order-tracked "
                             f"({exc})")
                continue
            parts.append(series_from_result(result))
    return concatenate(parts), notes


def _finite_pieces(samples: np.ndarray) -> list[tuple[int, int]]:
    good = np.all(np.isfinite(samples), axis=1)
    if good.all():
        return [(0, len(samples))]
    edges = np.flatnonzero(np.diff(np.concatenate([[0], good.astype(np.int8), [0]])))
    return list(zip(edges[0::2], edges[1::2]))
