"""The default rerun blueprint: the panels a rotordynamicist looks at first.

Tabs:

* **Overview** -- all probe waveforms, shaft speeds, the orbits, 1x amplitudes;
* **Probes** -- waveforms per probe station (x and y, µm), last `waveform_window_s`;
* **Orbits** -- one x-y plot per station (last `orbit_window_s` of samples);
* **Shafts & forces** -- LP/HP speed (r/min) and bearing forces (N);
* **Bode <order>** -- amplitude (pk-pk) and Bently phase lag vs time (pick the
  ``lp_rpm`` timeline to read them vs LP speed), and the polar trace up to the
  time cursor;
* **Spectra** -- per probe station the full spectrum of x + i y at the time cursor
  (forward whirl at f > 0, backward at f < 0) and the waterfall up to the cursor
  (frequency against LP speed, both Hz: an order is the line f = n x LP);
* **Campbell** and **Mode shapes** -- static model content.

Contents are listed explicitly (entity paths of entities.py), so the layout
does not depend on what happened to arrive first.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import rerun.blueprint as rrb

from rig_nodes.viz import entities as ent
from rig_nodes.viz.model_scene import ModelScene
from rig_nodes.viz.options import ViewOptions


@dataclass(frozen=True)
class RigLayout:
    """The channels the blueprint has panels for."""

    probe_channels: tuple[str, ...]
    force_channels: tuple[str, ...]
    bode_orders: tuple[str, ...] = ("1xLP", "1xHP")

    @property
    def stations(self) -> list[tuple[str, str, str]]:
        return ent.stations(self.probe_channels)


def _recent(seconds: float) -> rrb.VisibleTimeRange:
    return rrb.VisibleTimeRange(ent.SIM_TIME,
                                start=rrb.TimeRangeBoundary.cursor_relative(seconds=-seconds),
                                end=rrb.TimeRangeBoundary.cursor_relative())


def _up_to_cursor() -> list[rrb.VisibleTimeRange]:
    # The whole trace up to the cursor, on either timeline the user picks.
    return [rrb.VisibleTimeRange(name, start=rrb.TimeRangeBoundary.infinite(),
                                 end=rrb.TimeRangeBoundary.cursor_relative())
            for name in (ent.SIM_TIME, ent.LP_RPM, ent.HP_RPM)]


def waveform_view(name: str, paths: Sequence[str], window_s: float,
                  unit: str) -> rrb.TimeSeriesView:
    return rrb.TimeSeriesView(name=f"{name} [{unit}]", origin="/", contents=list(paths),
                              time_ranges=[_recent(window_s)])


def orbit_view(station: str, short: bool = False) -> rrb.Spatial2DView:
    # short: the station first, so a narrow panel (Overview grid) still says which it is
    name = f"{station} orbit [µm]" if short else f"orbit {station} (x right, y up) [µm]"
    return rrb.Spatial2DView(name=name, origin="/", contents=[ent.orbit(station)])


def shaft_speed_views() -> list[rrb.TimeSeriesView]:
    """LP and HP speed in panels of their own: on one axis the LP line sat below the
    lowest tick (HP = 1.5 LP) and could not be read at a critical speed."""
    return [rrb.TimeSeriesView(name=f"{s.upper()} speed [r/min]", origin="/",
                               contents=[ent.shaft(s)]) for s in ent.SHAFT_NAMES]


def bode_tab(layout: RigLayout, order: str) -> rrb.Container:
    channels = layout.probe_channels
    amp = rrb.TimeSeriesView(
        name=f"{order} amplitude [µm pk-pk]", origin="/",
        contents=[ent.order(c, order, "amplitude_pkpk") for c in channels])
    phase = rrb.TimeSeriesView(
        name=f"{order} phase lag [deg, Bently]", origin="/",
        contents=[ent.order(c, order, "phase_lag_deg") for c in channels],
        axis_y=rrb.ScalarAxis(range=(0.0, 360.0)))
    polar = rrb.Spatial2DView(
        name=f"{order} polar (radius µm pk-pk, lag clockwise from top)", origin="/",
        contents=[ent.order(c, order, "polar") for c in channels],
        time_ranges=_up_to_cursor())
    return rrb.Horizontal(rrb.Vertical(amp, phase), polar, column_shares=[3, 2],
                          name=f"Bode {order}")


def spectra_tab(layout: RigLayout) -> rrb.Container:
    rows = []
    for station, _, _ in layout.stations:
        full = rrb.BarChartView(
            name=f"{station} full spectrum: radius [µm pk-pk] vs frequency [Hz] "
                 "(f < 0 backward whirl)", origin="/",
            contents=[ent.spectrum(station, "full")])
        fall = rrb.Spatial2DView(
            name=f"{station} waterfall: frequency [Hz] vs LP speed [Hz = r/min / 60]",
            origin="/", contents=[ent.spectrum(station, "waterfall")],
            time_ranges=_up_to_cursor())
        rows.append(rrb.Horizontal(full, fall, column_shares=[1, 1]))
    if not rows:
        return rrb.TextDocumentView(name="Spectra (no x/y probe stations)")
    return rrb.Vertical(*rows, name="Spectra")


def default_blueprint(layout: RigLayout, scene: ModelScene | None = None,
                      options: ViewOptions | None = None,
                      active_tab: int = 0, follow: bool = False) -> rrb.Blueprint:
    """The rig's tabs; `active_tab` (index) is the one shown first; `follow`: the time
    cursor follows the newest data (the whole of a file as it loads) instead of
    starting at its first time."""
    o = options or ViewOptions()
    probes = [ent.probe(c) for c in layout.probe_channels]
    forces = [ent.force(c) for c in layout.force_channels]
    orbits = [orbit_view(s) for s, _, _ in layout.stations]

    overview = rrb.Horizontal(
        rrb.Vertical(waveform_view("probes", probes, o.waveform_window_s, "µm"),
                     *shaft_speed_views(), row_shares=[2, 1, 1]),
        rrb.Grid(*[orbit_view(s, short=True) for s, _, _ in layout.stations], grid_columns=2)
        if orbits else rrb.TextDocumentView(name="no probe stations"),
        rrb.Vertical(*[rrb.TimeSeriesView(
            name=f"{order} amplitude [µm pk-pk]", origin="/",
            contents=[ent.order(c, order, "amplitude_pkpk") for c in layout.probe_channels])
            for order in layout.bode_orders]),
        name="Overview")

    station_views = [waveform_view(f"station {s}", [ent.probe(x), ent.probe(y)],
                                   o.waveform_window_s, "µm")
                     for s, x, y in layout.stations]
    paired = {c for _, x, y in layout.stations for c in (x, y)}
    single = [c for c in layout.probe_channels if c not in paired]
    station_views += [waveform_view(c, [ent.probe(c)], o.waveform_window_s, "µm")
                      for c in single]
    tabs = [overview,
            rrb.Grid(*station_views, grid_columns=2, name="Probes"),
            rrb.Grid(*orbits, grid_columns=2, name="Orbits"),
            rrb.Vertical(*shaft_speed_views(),
                         waveform_view("bearing forces", forces, o.waveform_window_s, "N"),
                         row_shares=[1, 1, 2],
                         name="Shafts & forces")]
    tabs += [bode_tab(layout, order) for order in layout.bode_orders]
    tabs.append(spectra_tab(layout))
    if scene is not None:
        tabs.append(rrb.Spatial2DView(
            name="Campbell: frequency [c/min] vs LP speed [r/min]", origin=ent.MODEL,
            contents=[f"{ent.CAMPBELL}/**"]))
        if scene.modes:
            tabs.append(rrb.Horizontal(
                *[rrb.Spatial3DView(name=m.title, origin=ent.mode(m.number))
                  for m in scene.modes],
                name="Mode shapes"))
    if not 0 <= active_tab < len(tabs):
        raise ValueError(f"active_tab = {active_tab}: must be 0..{len(tabs) - 1}")
    return rrb.Blueprint(rrb.Tabs(*tabs, active_tab=active_tab),
                         rrb.TimePanel(timeline=ent.SIM_TIME,
                                       play_state="following" if follow else None),
                         collapse_panels=False)
