"""Rerun bridge node end to end: simulator (batch) -> bridge (save mode) -> .rrd.

The .rrd must pass ``rerun rrd verify`` and hold the live entities with as
many rows as the blocks the bridge reports it received (1000-sample blocks:
50 waveform rows at 1 kHz, 5 shaft-speed rows at 100 Hz each), plus the
order tracks and the malformed message the test itself publishes, and the
static model panels.  Timeouts are safeguards, never speed assertions.

The simulator runs in batch mode at a constant 3000/4500 r/min until the
test stops it, once the bridge has reported enough blocks on /diagnostics: a
batch simulator does not wait for subscribers, so a fixed short run could end
before discovery has matched the bridge at all.
"""

from __future__ import annotations

import re
import time

import numpy as np
import pytest

from rig_nodes.viz.rrd_read import entity_rows, scalar_column, verify_rrd

BLOCK = 1000
PER_BLOCK = {"probes": BLOCK // 20, "bearing_forces": BLOCK // 20, "shaft_block": BLOCK // 200}
FINAL = re.compile(r"received: (?P<received>[^;]*); dropped: (?P<dropped>[^;]*); "
                   r"malformed: (?P<malformed>\d+)")


def final_counts(child) -> dict:
    text = child.stdout() + child.stderr()
    match = FINAL.search(text)
    assert match, f"no final summary in the bridge's log:\n{text}"

    def parse(s):
        return {k: int(v) for k, v in (item.split() for item in s.split(", "))}
    return {"received": parse(match["received"]), "dropped": parse(match["dropped"]),
            "malformed": int(match["malformed"])}


def diagnostics(rclpy_node) -> dict:
    from diagnostic_msgs.msg import DiagnosticArray
    latest: dict[str, str] = {}

    def on_msg(msg):
        for status in msg.status:
            if status.name.endswith("rerun_bridge"):
                latest.clear()
                latest.update({kv.key: kv.value for kv in status.values})
                latest["level"] = int.from_bytes(status.level, "little") \
                    if isinstance(status.level, bytes) else int(status.level)
    rclpy_node.create_subscription(DiagnosticArray, "/diagnostics", on_msg, 10)
    return latest


def start_bridge(spawn, path, *extra):
    bridge = spawn.module("rig_nodes.nodes.rerun_bridge", "--ros-args", "--params-file",
                          "config/rerun_bridge.yaml", "-p", f"path:={path}",
                          "-p", "diagnostics_period_s:=0.2", *extra, name="bridge")
    bridge.wait_for_output("ready:", timeout=60, stream="stderr")
    return bridge


LP_RPM, HP_RPM = 3000.0, 4500.0


def run_simulator(spawn, spin_until, diag, bridge, blocks: int):
    """Batch simulator at constant speed until the bridge has received `blocks` probe blocks."""
    sim = spawn.module("rig_nodes.nodes.simulator", "--ros-args", "--params-file",
                       "config/simulator.yaml", "-p", "realtime:=false", "-p", "duration_s:=0.0",
                       "-p", f"block_size:={BLOCK}", "-p", f"lp_initial_rpm:={LP_RPM}",
                       "-p", f"hp_initial_rpm:={HP_RPM}", name="simulator")
    spin_until(lambda: int(diag.get("received probes", 0)) >= blocks, timeout=120,
               what=f"the bridge to receive {blocks} probe blocks", watch=[bridge, sim])
    assert sim.stop() == 0, sim.logs()
    time.sleep(1.0)                                  # let the last flush happen (not a test)
    return sim


def check_rows(path, counts):
    assert verify_rrd(path).ok, verify_rrd(path).output
    rows, static = entity_rows(path)
    got = counts["received"]
    assert got["probes"] >= 1, "the bridge received no probe block"
    for rel, paths in (("probes", ("probes/D1_x", "probes/D4_y")),
                       ("bearing_forces", ("forces/B1_y", "forces/B5_z")),
                       ("shaft_block", ("shafts/lp_rpm", "shafts/hp_rpm"))):
        for p in paths:
            assert rows.get(p, 0) == got[rel] * PER_BLOCK[rel], (p, rows.get(p), got)
    for station in ("D1", "D2", "D3", "D4"):
        assert 0 <= rows.get(f"orbits/{station}", 0) <= got["probes"]
    assert {"model/campbell/branches", "model/modes/1/LP", "model/modes/3/HP"} <= static
    t, speed = scalar_column(path, "shafts/lp_rpm")
    assert np.all(np.diff(t) > 0) and t[0] >= 0.0
    np.testing.assert_allclose(speed, LP_RPM, rtol=1e-9)
    np.testing.assert_allclose(scalar_column(path, "shafts/hp_rpm")[1], HP_RPM, rtol=1e-9)
    t_probe, _ = scalar_column(path, "probes/D1_x")
    # waveform rows every 20th sample of 20 kHz, on the sim_time of the block stamps
    np.testing.assert_allclose(np.round(t_probe * 1000.0), t_probe * 1000.0, atol=1e-6)
    return rows


def test_live_run_to_rrd_with_order_tracks_and_a_malformed_block(
        spawn, rclpy_node, spin_until, tmp_path):
    import array

    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rig_interfaces.msg import OrderTrack, OrderTrackArray, SampleBlock
    path = tmp_path / "live.rrd"
    bridge = start_bridge(spawn, path)
    diag = diagnostics(rclpy_node)
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    tracks_pub = rclpy_node.create_publisher(OrderTrackArray, "/rig/order_tracks", qos)
    probes_pub = rclpy_node.create_publisher(SampleBlock, "/rig/probes", qos)
    spin_until(lambda: tracks_pub.get_subscription_count() and probes_pub.get_subscription_count(),
               timeout=30, what="the bridge's subscriptions", watch=[bridge])
    bad = SampleBlock(sequence=0, sample_period=5e-5, n_samples=10, channel_names=["D1_x"],
                      units=["um"], data=array.array("d", [1.0] * 9))   # 9 values, not 10
    sent = []

    def publish_until_counted():
        # Best effort may lose the first messages after matching: send again until seen.
        i = len(sent)
        msg = OrderTrackArray(tracks=[OrderTrack(channel="D1_x", order="1xLP",
                                                 speed_rpm=1000.0 + 10 * i, amplitude_pkpk=5.0,
                                                 unit="um", phase_lag_deg=45.0)])
        msg.header.stamp.sec = i
        tracks_pub.publish(msg)
        probes_pub.publish(bad)
        sent.append(i)
        time.sleep(0.05)
        return int(diag.get("malformed probes", 0)) >= 1 \
            and int(diag.get("received order_tracks", 0)) >= 3
    spin_until(publish_until_counted, timeout=30, what="the bridge to count the test's messages",
               watch=[bridge])
    assert diag["level"] == 1                       # WARN: a malformed message was skipped
    run_simulator(spawn, spin_until, diag, bridge, 100)
    assert bridge.stop() == 0
    counts = final_counts(bridge)
    assert 1 <= counts["malformed"] <= len(sent)
    n_tracks = counts["received"]["order_tracks"]
    assert 3 <= n_tracks <= len(sent)
    rows = check_rows(path, counts)
    assert rows["orders/D1_x/1xLP/amplitude_pkpk"] == n_tracks
    t, lag = scalar_column(path, "orders/D1_x/1xLP/phase_lag_deg")
    np.testing.assert_allclose(lag, 45.0)
    speeds, _ = scalar_column(path, "orders/D1_x/1xLP/amplitude_pkpk", "lp_rpm")
    np.testing.assert_array_equal(speeds, 1000 + 10 * np.round(t).astype(int))   # stamp i
    assert "dropped probes" in diag and "last_flush_ms" in diag


def test_reliable_bridge_gets_every_block_of_a_batch_run(spawn, tmp_path):
    """reliable:=true (keep-all): the batch simulator, told to wait for one subscriber,
    is paced by the bridge, and all 100 probe blocks of 5 s end up in the file."""
    path = tmp_path / "reliable.rrd"
    bridge = start_bridge(spawn, path, "-p", "reliable:=true")
    sim = spawn.module("rig_nodes.nodes.simulator", "--ros-args", "--params-file",
                       "config/simulator.yaml", "-p", "realtime:=false", "-p", "duration_s:=5.0",
                       "-p", f"block_size:={BLOCK}", "-p", f"lp_initial_rpm:={LP_RPM}",
                       "-p", f"hp_initial_rpm:={HP_RPM}", "-p", "min_subscribers:=1",
                       name="simulator")
    assert sim.popen.wait(timeout=180) == 0, sim.logs()
    time.sleep(1.0)                                  # let the last flush happen (not a test)
    assert bridge.stop() == 0
    counts = final_counts(bridge)
    assert counts["dropped"] == {k: 0 for k in counts["dropped"]}
    assert counts["received"]["probes"] == 100
    rows = check_rows(path, counts)
    assert rows["probes/D2_x"] == 100 * PER_BLOCK["probes"]
    # full spectra and waterfall rows: 1 s windows every 0.5 s of the 5 s, per station
    for station in ("D1", "D2", "D3", "D4"):
        assert rows[f"spectra/{station}/full"] == rows[f"spectra/{station}/waterfall"] == 9


@pytest.mark.parametrize("param, text", [
    ("mode:=show", "mode = 'show': must be one of save, spawn, serve"),
    ("waveform_rate_hz:=-1.0", "waveform_rate_hz = -1.0"),
])
def test_bad_parameters_stop_the_node_naming_them(spawn, tmp_path, param, text):
    bridge = spawn.module("rig_nodes.nodes.rerun_bridge", "--ros-args", "-p",
                          f"path:={tmp_path / 'x.rrd'}", "-p", param, name="bridge")
    assert bridge.popen.wait(timeout=60) == 2
    assert text in bridge.stderr()
