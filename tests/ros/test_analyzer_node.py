"""The analyzer node in a child process: from the simulator node, and from blocks this
test publishes with a sequence gap.  Timeouts are safeguards, never speed assertions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rig_nodes.model import (
    RAD_S_PER_RPM,
    build_lumped,
    default_unbalances,
    load_rotor_config,
    unbalance_response,
)
from rig_nodes.paths import CONFIG_DIR

ANALYZER = "rig_nodes.nodes.analyzer"
SIMULATOR = "rig_nodes.nodes.simulator"
FS, BLOCK = 5000.0, 500                 # 0.1 s blocks
ORDERS = ("1xLP", "1xHP", "2xLP", "2xHP")
DROPPED_INPUT, SETTLING = 8, 4
ROI_UM = 2.5                            # amplitudes asserted above this (noise 0.05 um RMS)


class Tracks:
    """OrderTrackArray messages received on /rig/order_tracks, as arrays."""

    def __init__(self, node):
        from rig_interfaces.msg import OrderTrackArray
        self.msgs = []
        node.create_subscription(OrderTrackArray, "/rig/order_tracks", self.msgs.append, 1000)

    def last_time(self) -> float:
        return self.msgs[-1].header.stamp.sec + 1e-9 * self.msgs[-1].header.stamp.nanosec \
            if self.msgs else -1.0

    def arrays(self):
        """times (n,), channels, and per order: complex 0-pk (n, C), quality (n, C), speed."""
        times = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in self.msgs])
        first = self.msgs[0].tracks
        channels = list(dict.fromkeys(t.channel for t in first))
        out = {}
        for order in dict.fromkeys(t.order for t in first):
            idx = [i for i, t in enumerate(first) if t.order == order]
            amp = np.array([[m.tracks[i].amplitude_0pk * np.exp(1j * math.radians(
                m.tracks[i].math_phase_deg)) for i in idx] for m in self.msgs])
            q = np.array([[m.tracks[i].quality for i in idx] for m in self.msgs])
            speed = np.array([m.tracks[idx[0]].speed_rpm for m in self.msgs])
            out[order] = (amp, q, speed)
        return times, channels, out


class Diagnostics:
    def __init__(self, node, name="/rig/analyzer"):
        from diagnostic_msgs.msg import DiagnosticArray
        self.statuses = []

        def on(msg):
            self.statuses += [s for s in msg.status if s.name == name]
        node.create_subscription(DiagnosticArray, "/diagnostics", on, 100)

    def values(self, status) -> dict:
        return {kv.key: kv.value for kv in status.values}

    @staticmethod
    def level(status) -> int:
        return ord(status.level)        # a uint8 field comes back as one byte


def test_tracks_of_the_simulator_at_constant_speed_match_the_model(
        spawn, spin_until, rclpy_node):
    lp_rpm, hp_rpm, duration = 3000.0, 4500.0, 4.0
    tracks, diag = Tracks(rclpy_node), Diagnostics(rclpy_node)
    analyzer = spawn.module(ANALYZER, "--ros-args", "--params-file",
                            str(CONFIG_DIR / "analyzer.yaml"), "-p", "idle_flush_s:=1.0",
                            name="analyzer")
    analyzer.wait_for_output("ready:", stream="stderr", timeout=60)
    sim = spawn.module(SIMULATOR, "--ros-args", "--params-file",
                       str(CONFIG_DIR / "simulator.yaml"), "-p", "realtime:=false",
                       "-p", f"duration_s:={duration}", "-p", f"sample_rate_hz:={FS}",
                       "-p", f"block_size:={BLOCK}", "-p", f"lp_initial_rpm:={lp_rpm}",
                       "-p", f"hp_initial_rpm:={hp_rpm}", "-p", "min_subscribers:=1",
                       name="simulator")
    # the run ends at 4 s; the analyzer publishes the last estimates after 1 s idle
    spin_until(lambda: tracks.last_time() > duration - 0.1, timeout=90,
               what="order tracks up to the end of the run", watch=[analyzer])
    times, channels, orders = tracks.arrays()
    assert list(orders) == list(ORDERS)
    assert np.all(np.diff(times) > 0) and np.allclose(np.diff(times), 0.1, atol=1e-6)
    first = tracks.msgs[-1]
    assert first.bandwidth_hz == pytest.approx(math.sqrt(2 * 150 / 60), rel=1e-6)
    assert first.lag_s == pytest.approx(1 / first.bandwidth_hz, rel=0.05)
    for t in first.tracks:
        assert t.unit == "um" and t.amplitude_pkpk == pytest.approx(2 * t.amplitude_0pk)
        assert t.phase_lag_deg == pytest.approx((-t.math_phase_deg) % 360.0, abs=1e-9)
        n = int(t.order[0])
        assert t.frequency_hz == pytest.approx(n * t.speed_rpm / 60.0)

    cfg = load_rotor_config()
    model = unbalance_response(build_lumped(cfg), default_unbalances(cfg),
                               [lp_rpm * RAD_S_PER_RPM], hp_speeds=[hp_rpm * RAD_S_PER_RPM])
    names = [c.name for c in model.system.probe_channels]
    assert channels == names
    steady = times > 1.5                 # the simulator starts at rest: free vibration decays
    compared = 0
    for order, rpm in (("1xLP", lp_rpm), ("1xHP", hp_rpm)):
        amp, q, speed = orders[order]
        want = model.probes(order)[0] * 1e6
        assert speed[steady] == pytest.approx(rpm, rel=1e-9)
        ok = steady[:, None] & (q == 0) & (np.abs(want) >= ROI_UM)[None, :]
        compared += ok.sum()
        err = np.abs(amp) / np.abs(want)[None, :] - 1
        phase = np.degrees(np.angle(amp / want[None, :]))
        print(f"{order}: {ok.sum()} estimates, max amplitude error "
              f"{100 * np.abs(err[ok]).max():.3f} %, phase {np.abs(phase[ok]).max():.3f} deg")
        assert np.abs(err[ok]).max() < 0.01
        assert np.abs(phase[ok]).max() < 1.0
        # the end of the run is flagged SETTLING, never DROPPED_INPUT
        assert (q[-1] & SETTLING).all() and not (q & DROPPED_INPUT).any()
    assert compared > 0.5 * 2 * len(names) * steady.sum()
    spin_until(lambda: diag.statuses, timeout=10, what="analyzer diagnostics",
               watch=[analyzer])
    last = diag.values(diag.statuses[-1])
    assert diag.level(diag.statuses[-1]) == 0          # OK
    assert last["lost_blocks /rig/probes"] == "0" and last["lost_blocks /rig/shaft_block"] == "0"
    assert int(last["pairs"]) == int(duration * FS / BLOCK)
    sim.stop()


def fed_analyzer(spawn, rclpy_node, spin_until):
    """An analyzer on wall time fed by this test: (process, {topic: publisher}), matched."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rig_interfaces.msg import SampleBlock
    analyzer = spawn.module(ANALYZER, "--ros-args", "--params-file",
                            str(CONFIG_DIR / "analyzer.yaml"), "-p", "idle_flush_s:=1.0",
                            "-p", "use_sim_time:=false", name="analyzer")
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {t: rclpy_node.create_publisher(SampleBlock, t, qos)
            for t in ("/rig/probes", "/rig/shaft_block")}
    spin_until(lambda: all(p.get_subscription_count() for p in pubs.values()), timeout=60,
               what="the analyzer's subscriptions", watch=[analyzer])
    return analyzer, pubs


def synthetic_blocks(n_blocks: int):
    """Constant speed LP 50 Hz, HP 75 Hz; 1xLP 10 um at 30 deg, 1xHP 4 um at -60 deg on
    probe x, the y probe lagging by 90 deg (forward orbit).  Angles exact."""
    t = np.arange(n_blocks * BLOCK) / FS
    lp, hp = 2 * math.pi * 50.0 * t, 2 * math.pi * 75.0 * t
    a_lp, a_hp = 10.0 * np.exp(1j * math.radians(30)), 4.0 * np.exp(-1j * math.radians(60))
    truth = {"1xLP": np.array([a_lp, a_lp * -1j]), "1xHP": np.array([a_hp, a_hp * -1j])}
    probes = np.column_stack([np.real(truth["1xLP"][c] * np.exp(1j * lp)
                                      + truth["1xHP"][c] * np.exp(1j * hp)) for c in range(2)])
    shaft = np.column_stack([lp, np.full_like(t, 2 * math.pi * 50), hp,
                             np.full_like(t, 2 * math.pi * 75)])
    return probes, shaft, truth


def test_dropped_and_bad_blocks_show_on_diagnostics_and_as_dropped_input(
        spawn, spin_until, rclpy_node):
    """Probe blocks 20-21 are not sent, block 40 has a NaN sample, block 50 is cut
    short: each is reported (WARN on /diagnostics, counts) and bridged by the tracker
    (DROPPED_INPUT around it); the node keeps running and the rest is exact."""

    from rig_nodes.msgs import SampleBlockEncoder
    from rig_nodes.sim import SHAFT_CHANNELS, SHAFT_UNITS
    tracks, diag = Tracks(rclpy_node), Diagnostics(rclpy_node)
    analyzer, pubs = fed_analyzer(spawn, rclpy_node, spin_until)
    n_blocks, dropped, nan_block, cut_block = 60, {20, 21}, 40, 50
    probes, shaft, truth = synthetic_blocks(n_blocks)
    probes[nan_block * BLOCK + 7, 1] = float("nan")
    enc = {"/rig/probes": SampleBlockEncoder("test", ["P_x", "P_y"], ["um", "um"]),
           "/rig/shaft_block": SampleBlockEncoder("test", SHAFT_CHANNELS, SHAFT_UNITS)}
    data = {"/rig/probes": probes, "/rig/shaft_block": shaft}
    for seq in range(n_blocks):
        sl = slice(seq * BLOCK, (seq + 1) * BLOCK)
        sec, nsec = divmod(round(seq * BLOCK / FS * 1e9), 10**9)
        for topic, pub in pubs.items():
            if topic == "/rig/probes" and seq in dropped:
                continue
            raw = enc[topic].encode(sec, nsec, seq, 1 / FS, data[topic][sl])
            if topic == "/rig/probes" and seq == cut_block:
                raw = raw[:len(raw) // 2]
            pub.publish(raw)
    end = n_blocks * BLOCK / FS

    def warned():   # the latest loss, and how many in all
        return any(diag.level(s) == 1 and "lost 1 block on /rig/probes (sequence 50), 3 on "
                   "this topic in all" in s.message for s in diag.statuses)
    spin_until(lambda: warned() and tracks.last_time() > end - 0.1, timeout=60,
               what="the WARN about the lost blocks and the last order tracks",
               watch=[analyzer])
    assert "lost 2 blocks on /rig/probes (sequence 20..21)" in analyzer.stderr()
    spin_until(lambda: diag.values(diag.statuses[-1]).get("malformed") == "1", timeout=10,
               what="diagnostics counting the cut block", watch=[analyzer])
    values = diag.values(diag.statuses[-1])
    # the cut block cannot be decoded, so its sequence number is missing too
    assert values["lost_blocks /rig/probes"] == "3"
    assert values["lost_blocks /rig/shaft_block"] == "0"
    assert values["rejected"] == "1" and values["malformed"] == "1"
    assert analyzer.running()
    messages = " ".join(s.message for s in diag.statuses)
    assert "1 rejected block(s) skipped" in messages and "must be finite" in messages
    assert "1 malformed block(s) skipped" in messages and "truncated" in messages
    times, channels, orders = tracks.arrays()
    assert channels == ["P_x", "P_y"]
    gaps = [(2.0, 2.2), (4.0, 4.1), (5.0, 5.1)]          # no probe samples there
    settle = 1.0 / tracks.msgs[0].bandwidth_hz
    for a, b in gaps:
        assert not ((times > a + 1e-6) & (times < b - 1e-6)).any()
    for order in ("1xLP", "1xHP"):
        amp, q, _ = orders[order]
        for a, b in gaps:
            near = ((times > a - settle) & (times <= a)) | ((times >= b) & (times < b + settle))
            assert near.any() and (q[near] & DROPPED_INPUT).all()
        clean = (q == 0).all(axis=1)
        assert clean.sum() >= 15
        err = np.abs(amp[clean] - truth[order][None, :]) / np.abs(truth[order])[None, :]
        assert err.max() < 0.01


@pytest.mark.parametrize("param, words", [
    ("orders:=[1xLP, 3xFOO]", "orders[1] = '3xFOO'"),
    ("lag_s:=-2.0", "lag_s = -2.0"),
])
def test_bad_parameters_are_named_and_the_node_exits_2(spawn, param, words):
    analyzer = spawn.module(ANALYZER, "--ros-args", "-p", param, name="analyzer")
    assert analyzer.popen.wait(timeout=60) == 2
    err = analyzer.stderr()
    assert words in err and "analyzer: error:" in err


def standstill_then_run_up(idle_s: float, seed: int = 4):
    """Probe x, y and shaft blocks: `idle_s` at 0 r/min (noise only, angles held), then
    LP 0 -> 3000 r/min at 300 r/min/s and 3 s there, HP = 1.5 x LP; while turning,
    1xLP 10 um at 30 deg and 1xHP 4 um at -60 deg, y lagging x by 90 deg."""
    n_idle = int(round(idle_s * FS))
    ramp_s, hold_s, rate = 10.0, 3.0, 300.0 / 60.0 * 2 * math.pi      # rad/s^2
    t = np.arange(int(round((ramp_s + hold_s) * FS))) / FS
    w = np.where(t < ramp_s, rate * t, rate * ramp_s)
    psi = np.where(t < ramp_s, 0.5 * rate * t * t,
                   0.5 * rate * ramp_s ** 2 + rate * ramp_s * (t - ramp_s))
    lp = np.concatenate([np.full(n_idle, 1.3), 1.3 + psi])
    hp = np.concatenate([np.full(n_idle, 0.4), 0.4 + 1.5 * psi])
    w_lp = np.concatenate([np.zeros(n_idle), w])
    truth = {"1xLP": 10.0 * np.exp(1j * math.radians(30)) * np.array([1, -1j]),
             "1xHP": 4.0 * np.exp(-1j * math.radians(60)) * np.array([1, -1j])}
    turning = (w_lp > 0)[:, None]
    probes = np.where(turning, np.real(truth["1xLP"][None, :] * np.exp(1j * lp)[:, None]
                                       + truth["1xHP"][None, :] * np.exp(1j * hp)[:, None]),
                      0.0)
    probes += 0.05 * np.random.default_rng(seed).standard_normal(probes.shape)
    shaft = np.column_stack([lp, w_lp, hp, 1.5 * w_lp])
    return probes, shaft, truth


def test_a_long_standstill_neither_stops_the_node_nor_publishes_garbage(
        spawn, spin_until, rclpy_node):
    """25 s of sim time at 0 r/min, sent as fast as the node takes it, then a run-up.
    Before the fix the estimates of the standing orders drifted (2e5 um after 25 s here;
    1e114 um and a ZeroDivisionError that killed the node after ~18 s on the rig).  Now
    they are 0 with QUALITY_LOW_SNR, the node keeps running, and after the run-up it
    tracks to 1 %."""

    from rig_nodes.msgs import SampleBlockEncoder
    from rig_nodes.sim import SHAFT_CHANNELS, SHAFT_UNITS
    low_snr = 2
    tracks, diag = Tracks(rclpy_node), Diagnostics(rclpy_node)
    analyzer, pubs = fed_analyzer(spawn, rclpy_node, spin_until)
    idle_s = 25.0
    probes, shaft, truth = standstill_then_run_up(idle_s)
    enc = {"/rig/probes": SampleBlockEncoder("test", ["P_x", "P_y"], ["um", "um"]),
           "/rig/shaft_block": SampleBlockEncoder("test", SHAFT_CHANNELS, SHAFT_UNITS)}
    data = {"/rig/probes": probes, "/rig/shaft_block": shaft}

    def send(first: int, last: int) -> None:
        for seq in range(first, last):
            sl = slice(seq * BLOCK, (seq + 1) * BLOCK)
            sec, nsec = divmod(round(seq * BLOCK / FS * 1e9), 10**9)
            for topic, pub in pubs.items():
                pub.publish(enc[topic].encode(sec, nsec, seq, 1 / FS, data[topic][sl]))

    n_idle, n_all = int(idle_s * FS / BLOCK), len(shaft) // BLOCK
    send(0, n_idle)
    # the standstill has been processed up to the smoother's lag before the run-up comes
    spin_until(lambda: tracks.last_time() > idle_s - 1.0, timeout=120,
               what="order tracks through the standstill", watch=[analyzer])
    assert analyzer.running()
    send(n_idle, n_all)
    end = n_all * BLOCK / FS
    spin_until(lambda: tracks.last_time() > end - 0.1, timeout=120,
               what="the order tracks of the run-up", watch=[analyzer])
    assert analyzer.running()
    times, _, orders = tracks.arrays()
    assert np.allclose(np.diff(times), 0.1, atol=1e-6)          # none skipped
    idle = times < idle_s
    assert idle.sum() >= 10 * idle_s - 2
    for order in ORDERS:
        amp, q, _ = orders[order]
        assert np.isfinite(amp).all() and np.abs(amp).max() < 20.0     # 2 x the largest truth
        assert (np.abs(amp[idle]) == 0).all() and (q[idle] & low_snr).all()
    for order in ("1xLP", "1xHP"):
        amp, q, _ = orders[order]
        ok = (times > idle_s)[:, None] & (q == 0)
        err = np.abs(amp / truth[order][None, :] - 1)[ok]
        print(f"{order} after the standstill: {ok.sum()} estimates, max error "
              f"{100 * err.max():.3f} %")
        assert ok.sum() >= 100 and err.max() < 0.01
    spin_until(lambda: diag.statuses and "failed" in diag.values(diag.statuses[-1]),
               timeout=10, what="analyzer diagnostics", watch=[analyzer])
    values = diag.values(diag.statuses[-1])
    assert values["failed"] == "0" and values["rejected"] == "0"


def test_a_block_the_tracker_fails_on_is_logged_counted_and_the_node_goes_on(
        rclpy_node, spin_until, monkeypatch):
    """The node in this process, its tracker made to raise ZeroDivisionError on the block
    at 1.0 s (what the Kalman step did at standstill before the fix): the node counts it
    as 'failed', says so on /diagnostics, starts a fresh tracker with the next block and
    publishes correct estimates from there on."""
    from rig_nodes.analysis import StreamingOrderTracker
    from rig_nodes.msgs import SampleBlockEncoder
    from rig_nodes.nodes import analyzer as analyzer_node
    from rig_nodes.sim import SHAFT_CHANNELS, SHAFT_UNITS

    class Flaky(StreamingOrderTracker):
        def process(self, samples, angles, t0):
            if abs(t0 - 1.0) < 1e-9:
                raise ZeroDivisionError("float division by zero")
            return super().process(samples, angles, t0)

    monkeypatch.setattr(analyzer_node, "StreamingOrderTracker", Flaky)
    tracks = Tracks(rclpy_node)
    node = analyzer_node.Analyzer(context=rclpy_node.context)
    try:
        n_blocks = 40
        probes, shaft, truth = synthetic_blocks(n_blocks)
        enc = {"probes": SampleBlockEncoder("test", ["P_x", "P_y"], ["um", "um"]),
               "shaft": SampleBlockEncoder("test", SHAFT_CHANNELS, SHAFT_UNITS)}
        trackers = []
        for seq in range(n_blocks):
            sl = slice(seq * BLOCK, (seq + 1) * BLOCK)
            sec, nsec = divmod(round(seq * BLOCK / FS * 1e9), 10**9)
            for kind, data in (("shaft", shaft), ("probes", probes)):
                node._on_block(kind, enc[kind].encode(sec, nsec, seq, 1 / FS, data[sl]))
            trackers.append(node.tracker)
        node._end_run()
        assert node.counts["failed"] == 1 and node.counts["pairs"] == n_blocks
        assert node.counts["rejected"] == 0 and node.counts["malformed"] == 0
        assert trackers[9] is not None and trackers[10] is None          # dropped ...
        assert trackers[11] is not None and trackers[11] is not trackers[9]   # ... renewed
        text, _ = node.problems["failed"]
        assert "block 10: tracker failed (ZeroDivisionError: float division by zero)" in text
        published = node.counts["estimates published"]
        spin_until(lambda: len(tracks.msgs) >= published, timeout=30,
                   what="the estimates the node published")
        times, _, orders = tracks.arrays()
        after = times > 1.1
        assert after.sum() >= 25
        for order in ("1xLP", "1xHP"):
            amp, q, _ = orders[order]
            clean = after[:, None] & (q == 0)
            assert clean.sum() >= 20
            assert (np.abs(amp / truth[order][None, :] - 1)[clean]).max() < 0.01
    finally:
        node.destroy_node()
