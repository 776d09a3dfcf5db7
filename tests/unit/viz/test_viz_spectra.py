"""Full spectra and waterfall in the recording (viz/spectra.py through RigLogger).

A forward circular orbit of radius R at 40 Hz (LP at 2400 r/min) is a bar of 2R (pk-pk)
at +40 Hz in ``spectra/<station>/full`` and waterfall points at (40 Hz, LP 40 Hz); a
backward one sits at -40 Hz.  Windows hang on global sample numbers: any blocking gives
the same spectra.  A row waits for the shaft speed at its time.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rig_nodes.viz import entities as ent
from rig_nodes.viz.batches import BarBatch, CloudBatch
from rig_nodes.viz.options import ViewOptions, parse_view_options
from rig_nodes.viz.rig_logger import RigLogger
from rig_nodes.viz.spectra import SpectrumBuilder
from rig_nodes.viz.streams import SampleRun

FS = 2000.0
F = 40.0
R = 3.0


def probe_run(first, n, direction=1.0):
    t = (first + np.arange(n)) / FS
    z = R * np.exp(direction * 2j * math.pi * F * t)
    return SampleRun(first, 1.0 / FS, ("S1_x", "S1_y"), ("um", "um"),
                     np.column_stack([z.real, z.imag]))


def shaft_run(first, n):
    w = 2 * math.pi * F
    t = (first + np.arange(n)) / FS
    data = np.column_stack([w * t, np.full(n, w), 1.5 * w * t, np.full(n, 1.5 * w)])
    return SampleRun(first, 1.0 / FS, ("lp_angle", "lp_speed", "hp_angle", "hp_speed"),
                     ("rad", "rad/s", "rad", "rad/s"), data)


def spectra_of(batches):
    return [b for b in batches if isinstance(b, (BarBatch, CloudBatch))]


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_a_circular_orbit_is_one_bar_at_plus_or_minus_f(direction):
    logger = RigLogger(ViewOptions())
    out = spectra_of(logger.probes(probe_run(0, 4000, direction)))
    assert out == []                                   # waiting for the shaft speed
    out = spectra_of(logger.shaft_run(shaft_run(0, 4000)))
    bars = [b for b in out if isinstance(b, BarBatch)]
    clouds = [b for b in out if isinstance(b, CloudBatch)]
    assert len(bars) == len(clouds) == 3               # windows of 1 s every 0.5 s in 2 s
    for b in bars:
        assert b.path == ent.spectrum("S1", "full")
        k = int(np.argmax(b.values[0]))
        assert b.abscissa[k] == pytest.approx(direction * F)
        assert b.values[0][k] == pytest.approx(2 * R, rel=1e-9)     # pk-pk, on a bin
        other = b.abscissa * direction < 0
        assert b.values[0][other].max() < 1e-6 * R
        assert b.timelines.lp_rpm[0] == 2400 and b.timelines.hp_rpm[0] == 3600
    assert np.allclose([b.timelines.sim_time_s[0] for b in bars], [0.5, 1.0, 1.5], atol=1 / FS)
    for c in clouds:
        assert c.path == ent.spectrum("S1", "waterfall")
        assert np.allclose(c.positions[:, 1], F)      # y: LP speed in Hz
        top = c.positions[np.argmax(c.colors[:, 0].astype(int) + c.colors[:, 1]), 0]
        assert top == pytest.approx(direction * F)


def test_windows_do_not_depend_on_the_blocking():
    run = probe_run(123, 5000)
    xy = run.samples
    whole = SpectrumBuilder(2000, 1000, FS, 200.0).push(123, xy)
    pieces = []
    b = SpectrumBuilder(2000, 1000, FS, 200.0)
    i = 0
    for n in (7, 1500, 333, 2000, 1160):
        pieces += b.push(123 + i, xy[i:i + n])
        i += n
    assert [e for e, _ in whole] == [e for e, _ in pieces] == [2999, 3999, 4999]
    for (_, a), (_, c) in zip(whole, pieces):
        assert np.array_equal(a.amplitude_0pk, c.amplitude_0pk)


def test_rows_without_a_speed_go_out_at_the_end_or_when_too_old():
    logger = RigLogger(ViewOptions())
    out = spectra_of(logger.probes(probe_run(0, 4000)))
    assert out == []
    out = spectra_of(logger.probes(probe_run(4000, 6000)))    # 3 s later: the first go out
    assert out and all(b.timelines.lp_rpm is None for b in out)
    rest = spectra_of(logger.finish())
    times = [b.timelines.sim_time_s[0] for b in out + rest if isinstance(b, BarBatch)]
    assert np.allclose(sorted(times), np.arange(0.5, 4.51, 0.5), atol=1 / FS)


def test_spectra_can_be_switched_off_and_options_are_bounded():
    logger = RigLogger(ViewOptions(spectrum_step_s=0.0))
    assert spectra_of(logger.probes(probe_run(0, 4000)) + logger.finish()) == []
    from rig_nodes.errors import ConfigError
    with pytest.raises(ConfigError, match="spectrum_window_s = 100"):
        parse_view_options({"spectrum_window_s": 100})


def test_bode_tabs_for_fractional_and_combination_orders():
    """Order names with '/' and '+' are escaped entity-path parts: the blueprint's panels
    and the logger's rows name the same entities."""
    from rig_nodes.viz.blueprint import RigLayout, default_blueprint
    from rig_nodes.viz.orders import OrderSeries
    opts = parse_view_options({"bode_orders": ["1/3xHP", "2xLP+1xHP"],
                               "orders": ["1xHP-1xLP", "1/3xHP", "2xLP+1xHP"]})
    assert opts.bode_orders == ("1/3xHP", "2xLP+1xHP")
    layout = RigLayout(("S1_x", "S1_y"), (), opts.bode_orders)
    bp = default_blueprint(layout, None, opts)
    names = [t.name for t in bp.root_container.contents]
    assert "Bode 1/3xHP" in names and "Bode 2xLP+1xHP" in names and "Spectra" in names
    series = [OrderSeries("S1_x", "2xLP+1xHP", "um", np.array([0.0, 0.1]),
                          np.array([1.0, 1.1]), np.array([10.0, 11.0]),
                          np.zeros(2, np.uint8))]
    paths = {b.path for b in RigLogger(opts).order_series(series)}
    assert ent.order("S1_x", "2xLP+1xHP", "amplitude_pkpk") in paths
    assert ent.order("S1_x", "1/3xHP", "polar") == "orders/S1_x/1\\/3xHP/polar"   # escaped
