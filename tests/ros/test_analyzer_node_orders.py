"""The analyzer node tracks fractional and combination orders given in its `orders`
parameter (order_spec.py), fed by this test at constant speed: LP 40 Hz, HP 92 Hz.
Timeouts are safeguards, never speed assertions."""

from __future__ import annotations

import math

import numpy as np
from test_analyzer_node import ANALYZER, BLOCK, FS, Tracks

from rig_nodes.paths import CONFIG_DIR

ORDERS = ("0.5xLP", "1xHP-1xLP", "2xLP+1xHP", "1/3xHP")
F_LP, F_HP = 40.0, 92.0


def blocks(n_blocks: int):
    """Lines 0.5xLP 5 um at 20 deg, 1xHP-1xLP 3 um at -70 deg, 2xLP+1xHP 4 um at 110 deg
    and 1/3xHP 2.5 um at 0 deg on probe x; y lags by 90 deg.  Angles exact."""
    t = np.arange(n_blocks * BLOCK) / FS
    lp, hp = 2 * math.pi * F_LP * t, 2 * math.pi * F_HP * t + 0.3
    lines = {"0.5xLP": (5.0, 20.0, 0.5 * lp), "1xHP-1xLP": (3.0, -70.0, hp - lp),
             "2xLP+1xHP": (4.0, 110.0, 2 * lp + hp), "1/3xHP": (2.5, 0.0, hp / 3)}
    truth, probes = {}, np.zeros((len(t), 2))
    for name, (a, deg, theta) in lines.items():
        amp = a * np.exp(1j * math.radians(deg)) * np.array([1, -1j])
        truth[name] = amp
        probes += np.real(amp[None, :] * np.exp(1j * theta)[:, None])
    probes += 0.05 * np.random.default_rng(8).standard_normal(probes.shape)
    shaft = np.column_stack([lp, np.full_like(t, 2 * math.pi * F_LP), hp,
                             np.full_like(t, 2 * math.pi * F_HP)])
    return probes, shaft, truth


def test_the_node_tracks_fractional_and_combination_orders(spawn, spin_until, rclpy_node):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rig_interfaces.msg import SampleBlock

    from rig_nodes.msgs import SampleBlockEncoder
    from rig_nodes.sim import SHAFT_CHANNELS, SHAFT_UNITS
    tracks = Tracks(rclpy_node)
    analyzer = spawn.module(ANALYZER, "--ros-args", "--params-file",
                            str(CONFIG_DIR / "analyzer.yaml"), "-p", "idle_flush_s:=1.0",
                            "-p", "use_sim_time:=false", "-p",
                            f"orders:=[{', '.join(ORDERS)}]", name="analyzer")
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {t: rclpy_node.create_publisher(SampleBlock, t, qos)
            for t in ("/rig/probes", "/rig/shaft_block")}
    spin_until(lambda: all(p.get_subscription_count() for p in pubs.values()), timeout=60,
               what="the analyzer's subscriptions", watch=[analyzer])
    n_blocks = 60
    probes, shaft, truth = blocks(n_blocks)
    enc = {"/rig/probes": SampleBlockEncoder("test", ["P_x", "P_y"], ["um", "um"]),
           "/rig/shaft_block": SampleBlockEncoder("test", SHAFT_CHANNELS, SHAFT_UNITS)}
    data = {"/rig/probes": probes, "/rig/shaft_block": shaft}
    for seq in range(n_blocks):
        sl = slice(seq * BLOCK, (seq + 1) * BLOCK)
        sec, nsec = divmod(round(seq * BLOCK / FS * 1e9), 10**9)
        for topic, pub in pubs.items():
            pub.publish(enc[topic].encode(sec, nsec, seq, 1 / FS, data[topic][sl]))
    end = n_blocks * BLOCK / FS
    spin_until(lambda: tracks.last_time() > end - 0.2, timeout=120,
               what="the order tracks", watch=[analyzer])
    assert analyzer.running()
    times, channels, orders = tracks.arrays()
    assert list(orders) == list(ORDERS) and channels == ["P_x", "P_y"]
    first = tracks.msgs[-1].tracks
    freq = {t.order: t.frequency_hz for t in first}
    assert abs(freq["1xHP-1xLP"] - (F_HP - F_LP)) < 1e-6
    assert abs(freq["2xLP+1xHP"] - (2 * F_LP + F_HP)) < 1e-6
    assert abs(freq["1/3xHP"] - F_HP / 3) < 1e-6
    for order in ORDERS:
        amp, q, speed = orders[order]
        ok = (q == 0).all(axis=1)
        err = np.abs(amp[ok] / truth[order][None, :] - 1.0)
        print(f"node {order}: {ok.sum()} estimates, max error {100 * err.max():.3f} %")
        assert ok.sum() >= 20 and err.max() < 0.01
        shaft_hz = F_HP if order == "1/3xHP" else F_LP      # a combination's axis is LP
        assert np.allclose(speed, 60.0 * shaft_hz, rtol=1e-9)
