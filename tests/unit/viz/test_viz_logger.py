"""RigLogger batches (paths, shapes, units, timelines, polar geometry), order series,
the bridge core fed message by message vs `rig view` on the same bag, and the
bridge's parameter checks."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from rig_nodes import msgs as M
from rig_nodes.analysis import track_orders
from rig_nodes.bag import BagReader
from rig_nodes.errors import ConfigError
from rig_nodes.viz import RigLogger, ViewOptions, export_bag
from rig_nodes.viz import entities as ent
from rig_nodes.viz.batches import FlipY, PointBatch, ScalarBatch, SeriesStyle, StripBatch, rows
from rig_nodes.viz.bridge_config import parse_bridge_config
from rig_nodes.viz.live import LiveBridgeCore
from rig_nodes.viz.orders import OrderSeries, series_from_messages, series_from_result
from rig_nodes.viz.rrd_read import entity_rows, scalar_column, verify_rrd
from rig_nodes.viz.sink import RecordingTarget, RerunSink, open_recording
from rig_nodes.viz.streams import SampleRun

FS = 20_000.0


def probe_run(first=0, n=4000):
    names = ("D1_x", "D1_y", "D2_x", "D2_y", "S9_x")
    samples = np.arange(first, first + n)[:, None] + np.arange(len(names))[None, :] / 10
    return SampleRun(first, 1 / FS, names, ("um",) * len(names), samples.astype(float))


def test_probe_batches_paths_shapes_and_units():
    batches = RigLogger(ViewOptions()).probes(probe_run())
    styles = {b.path: b for b in batches if isinstance(b, SeriesStyle)}
    scalars = [b for b in batches if isinstance(b, ScalarBatch)]
    strips = [b for b in batches if isinstance(b, StripBatch)]
    assert [b.path for b in scalars] == ["probes/D1_x", "probes/D1_y", "probes/D2_x",
                                         "probes/D2_y", "probes/S9_x"]
    assert styles["probes/D1_x"].name == "D1_x [µm]"
    for b in scalars:
        assert b.values.shape == (1000,) and b.timelines.sim_time_s.shape == (1000,)
        assert b.timelines.lp_rpm is None
    np.testing.assert_allclose(scalars[0].timelines.sim_time_s, np.arange(0, 4000, 4) / FS)
    np.testing.assert_array_equal(scalars[2].values, np.arange(0, 4000, 4) + 0.2)
    # orbits only for complete x/y stations; the 2-D entity gets the y-up transform
    assert [b.path for b in strips] == ["orbits/D1", "orbits/D2"]
    assert strips[0].strips.shape == (3, 250, 2)            # after samples 1999, 2999, 3999
    assert {b.path for b in batches if isinstance(b, FlipY)} == {"orbits/D1", "orbits/D2"}
    np.testing.assert_array_equal(strips[1].strips[-1, -1], [3999 + 0.2, 3999 + 0.3])


def test_styles_are_sent_once_per_entity():
    logger = RigLogger()
    first = logger.probes(probe_run(0, 2000))
    second = logger.probes(probe_run(2000, 2000))
    assert sum(isinstance(b, SeriesStyle) for b in first) == 5
    assert not any(isinstance(b, (SeriesStyle, FlipY)) for b in second)
    assert rows(first + second)["probes/D1_x"] == 1000


def test_shaft_speeds_in_rpm_with_speed_timelines():
    n = 2000
    lp = np.full(n, 2 * math.pi * 50.0)                     # 3000 r/min
    samples = np.column_stack([np.cumsum(lp) / FS, lp, np.cumsum(1.5 * lp) / FS, 1.5 * lp])
    run = SampleRun(0, 1 / FS, ("lp_angle", "lp_speed", "hp_angle", "hp_speed"),
                    ("rad", "rad/s", "rad", "rad/s"), samples)
    batches = RigLogger().shaft_run(run)
    sc = {b.path: b for b in batches if isinstance(b, ScalarBatch)}
    names = {b.path: b.name for b in batches if isinstance(b, SeriesStyle)}
    assert set(sc) == {"shafts/lp_rpm", "shafts/hp_rpm"}
    assert names["shafts/lp_rpm"] == "LP speed [r/min]"
    np.testing.assert_allclose(sc["shafts/lp_rpm"].values, 3000.0)
    np.testing.assert_allclose(sc["shafts/hp_rpm"].values, 4500.0)
    assert len(sc["shafts/lp_rpm"].values) == n // 200       # 100 Hz of 20 kHz
    assert set(sc["shafts/hp_rpm"].timelines.hp_rpm) == {4500}
    assert set(sc["shafts/lp_rpm"].timelines.lp_rpm) == {3000}


def test_order_series_from_tracking_give_pkpk_bently_lag_and_polar_position():
    """A = 5 um 0-pk at phi = +40 deg: 10 um pk-pk, lag 320 deg, polar point at 320 deg
    clockwise from the top = (10 sin 320, 10 cos 320)."""
    t = np.arange(int(3.0 * FS)) / FS
    psi = 2 * math.pi * 50.0 * t
    u = 5.0 * np.cos(psi + math.radians(40.0))
    result = track_orders(u[:, None], {"lp": psi}, FS, ["1xLP"], bandwidth_hz=2.0,
                          channel_names=["D1_x"])     # settles in 1/B = 0.5 s
    (series,) = series_from_result(result)
    assert (series.channel, series.order, series.unit) == ("D1_x", "1xLP", "um")
    batches = RigLogger().order_series([series])
    by = {b.path: b for b in batches if not isinstance(b, (SeriesStyle, FlipY))}
    names = {b.path: b.name for b in batches if isinstance(b, SeriesStyle)}
    amp = by["orders/D1_x/1xLP/amplitude_pkpk"].values
    lag = by["orders/D1_x/1xLP/phase_lag_deg"].values
    mid = (series.times > 0.75) & (series.times < 2.25)
    np.testing.assert_allclose(amp[mid], 10.0, rtol=1e-3)
    np.testing.assert_allclose(lag[mid], 320.0, atol=0.1)
    polar = by["orders/D1_x/1xLP/polar"]
    assert isinstance(polar, PointBatch)
    np.testing.assert_allclose(polar.positions[mid], np.column_stack(
        [10 * np.sin(np.radians(320.0)) * np.ones(mid.sum()),
         10 * np.cos(np.radians(320.0)) * np.ones(mid.sum())]), atol=0.02)
    assert names["orders/D1_x/1xLP/amplitude_pkpk"] == "D1_x 1xLP [µm pk-pk]"
    assert names["orders/D1_x/1xLP/phase_lag_deg"] == "D1_x 1xLP phase lag [deg]"
    assert set(by["orders/D1_x/1xLP/amplitude_pkpk"].timelines.lp_rpm) == {3000}
    # estimates flagged (settling at both ends) are drawn grey in the polar trace
    flagged = series.quality != 0
    assert flagged.any() and (~flagged).any()
    assert np.all(polar.colors[flagged] == ent.FLAGGED)
    assert np.all(polar.colors[~flagged] == ent.color(0))


def test_series_from_messages_group_by_channel_and_order():
    arrays = [M.OrderTrackArrayData(0.1 * i, (
        M.OrderTrackRow("D1_x", "1xLP", 1000.0 + i, 2.0, "um", 10.0, 0),
        M.OrderTrackRow("D1_x", "1xHP", 1500.0, 3.0, "um", 20.0, 2),
        M.OrderTrackRow("D2_y", "1xLP", 1000.0 + i, 4.0, "um", 30.0, 0))) for i in range(4)]
    arrays.append(M.OrderTrackArrayData(0.5, (M.OrderTrackRow("D1_x", "1xHP", 1600.0, 3.0,
                                                              "um", 20.0, 0),)))
    series = {(s.channel, s.order): s for s in series_from_messages(arrays)}
    assert set(series) == {("D1_x", "1xLP"), ("D1_x", "1xHP"), ("D2_y", "1xLP")}
    hp = series[("D1_x", "1xHP")]
    np.testing.assert_allclose(hp.times, [0, 0.1, 0.2, 0.3, 0.5])
    np.testing.assert_array_equal(hp.quality, [2, 2, 2, 2, 0])
    assert np.isnan(hp.lp_rpm[-1])                 # the last array has no LP order
    batch = next(b for b in RigLogger().order_series([hp]) if isinstance(b, ScalarBatch))
    assert batch.timelines.lp_rpm is None           # a timeline must be dense
    assert list(batch.timelines.hp_rpm) == [1500] * 4 + [1600]


def test_live_core_fed_message_by_message_writes_what_rig_view_writes(tmp_path):
    """Same bag, two paths: export_bag (runs of 200 blocks) and the bridge core
    (messages one by one, flushed at irregular moments) -> identical rows and values."""
    sys.path.insert(0, str(Path(__file__).parent))
    from test_viz_export import write_sim_bag

    from rig_nodes.model.config import load_rotor_config
    from rig_nodes.model.registry import build_model
    cfg = load_rotor_config(None)
    model = (cfg, build_model("lumped", cfg))
    bag = write_sim_bag(tmp_path / "same", model, 1.0, skip_blocks={5})
    view = export_bag(bag, tmp_path / "view.rrd").output
    live_path = tmp_path / "live.rrd"
    core = LiveBridgeCore(RerunSink(open_recording(RecordingTarget("save", live_path))),
                          ViewOptions())
    rng = np.random.default_rng(0)
    with BagReader(bag) as reader:
        for m in reader.messages():
            core.receive(m.topic.rsplit("/", 1)[1], m.data)
            if rng.random() < 0.3:
                core.flush()
    core.close()
    assert core.stats["probes"].dropped == 1 and core.stats["probes"].received == 19
    assert verify_rrd(live_path).ok
    view_rows, _ = entity_rows(view)
    live_rows, _ = entity_rows(live_path)
    assert live_rows == {k: v for k, v in view_rows.items() if not k.startswith("orders/")}
    for path in ("probes/D3_y", "forces/B4_z", "shafts/lp_rpm"):
        np.testing.assert_array_equal(scalar_column(live_path, path)[1],
                                      scalar_column(view, path)[1])


def test_live_core_counts_malformed_messages_and_keeps_going(tmp_path):
    core = LiveBridgeCore(RerunSink(open_recording(RecordingTarget("save", tmp_path / "m.rrd"))))
    good = M.encode(M.sample_block_values(0.0, 1 / FS, 0, ["D1_x"], ["um"], np.ones((8, 1))),
                    M.SAMPLE_BLOCK)
    core.receive("probes", good[:30])
    core.receive("probes", b"\x00\x01\x00\x00garbage")
    core.receive("probes", good)
    core.close()
    st = core.stats["probes"]
    assert (st.received, st.malformed) == (1, 2) and "probes message" in st.last_error
    assert entity_rows(tmp_path / "m.rrd")[0]["probes/D1_x"] == 2     # samples 0 and 4


def test_serve_mode_gives_a_grpc_uri_and_takes_data():
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    target = RecordingTarget("serve", grpc_port=port)
    sink = RerunSink(open_recording(target))
    assert target.uri == f"rerun+http://127.0.0.1:{port}/proxy"
    sink.send(RigLogger().probes(probe_run(0, 2000)))
    sink.close()
    assert sink.rows["probes/D1_x"] == 500 and sink.rows["orbits/D1"] == 1


def test_recording_targets_are_checked():
    from rig_nodes.errors import RigError
    with pytest.raises(RigError, match="mode = 'show'"):
        open_recording(RecordingTarget("show"))
    with pytest.raises(RigError, match="cannot write the .rrd there"):
        open_recording(RecordingTarget("save", Path("/proc/no/such/dir/x.rrd")))


def test_bridge_parameters_are_checked_by_name():
    c = parse_bridge_config({"mode": "save", "path": "/tmp/x.rrd", "waveform_rate_hz": 0})
    assert c.target.path.name == "x.rrd" and c.view.waveform_rate_hz == 0.0
    assert not c.reliable and c.queue_depth == 100
    assert parse_bridge_config({}).target.path.parent.name == "rerun"
    for values, text in (({"mode": "show"}, "mode = 'show': must be one of save, spawn, serve"),
                         ({"flush_period_s": 0}, "flush_period_s = 0"),
                         ({"reliable": "yes"}, "reliable = 'yes': must be true or false"),
                         ({"orbit_max_points": 3}, "orbit_max_points = 3"),
                         ({"bode_orders": ["1xLP", "9xMP"]}, "bode_orders[1] = '9xMP'"),
                         ({"colour": 1}, "colour: unknown parameter of the rerun_bridge node; known: mode")):
        with pytest.raises(ConfigError, match=text.replace("[", r"\[").replace("]", r"\]")):
            parse_bridge_config(values)


def test_entity_paths_escape_odd_names():
    assert ent.probe("D1_x") == "probes/D1_x"
    assert ent.order("D1_x", "1xLP", "polar") == "orders/D1_x/1xLP/polar"
    assert ent.probe("probe 1/x") == r"probes/probe\ 1\/x"
    with pytest.raises(ValueError):
        ent.order("D1_x", "1xLP", "amplitude")
    assert ent.stations(["D1_x", "D1_y", "D2_x", "S_y"]) == [("D1", "D1_x", "D1_y")]


def test_order_series_skip_empty():
    empty = OrderSeries("D1_x", "1xLP", "um", np.zeros(0), np.zeros(0), np.zeros(0),
                        np.zeros(0, np.uint8))
    assert RigLogger().order_series([empty]) == []
