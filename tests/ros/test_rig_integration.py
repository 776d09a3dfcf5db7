"""The rig as a whole, launched from config/rig.launch.yaml as separate processes.

Each test launches on this run's isolated ROS_DOMAIN_ID with localhost
discovery; the `rig` fixture stops every process also when a test fails.
- a speed command published from the test reaches the simulator, and the
  analyzer's 1× amplitudes match the model's steady-state response;
- a full short run-up (`rig run`): the analyzer's critical speeds match the model;
- record -> replay -> analyzer gives the same order tracks as live;
- a killed node: the launcher reports it, the others stop cleanly, the bag is readable.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rig_nodes.launch import Launch, read_launch_file
from rig_nodes.paths import CONFIG_DIR

RPM = 2 * math.pi / 60
RIG_FILE = CONFIG_DIR / "rig.launch.yaml"


@pytest.fixture
def rig(ros_domain_id, tmp_path):
    """launch(**launch_args) -> a started Launch; all are stopped at teardown."""
    launches = []

    def launch(**args):
        description = read_launch_file(RIG_FILE, {k: str(v).lower() if isinstance(v, bool)
                                                  else str(v) for k, v in args.items()})
        run = Launch(description, domain_id=ros_domain_id, log_dir=tmp_path / "launch-logs")
        launches.append(run)
        run.start()
        run.wait_until_up(120)
        return run

    yield launch
    for run in reversed(launches):
        run.close()


class Tracks:
    """/rig/order_tracks as (stamp, {(channel, order): (amplitude_0pk, math_phase, speed)})."""

    def __init__(self, node):
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rig_interfaces.msg import OrderTrackArray
        self.items = []
        self.node = node
        self.sub = node.create_subscription(
            OrderTrackArray, "/rig/order_tracks", self._on,
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))

    def close(self) -> None:
        self.node.destroy_subscription(self.sub)

    def _on(self, msg) -> None:
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        self.items.append((t, {(tr.channel, tr.order): (tr.amplitude_0pk, tr.math_phase_deg,
                                                        tr.speed_rpm, tr.quality)
                               for tr in msg.tracks}))


def test_speed_command_reaches_the_simulator_and_the_analyzer_matches_the_model(
        rig, rclpy_node, spin_until):
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    launch = rig(record=False, viz=False)
    shafts = []
    rclpy_node.create_subscription(JointState, "/rig/shafts", shafts.append, 100)
    tracks = Tracks(rclpy_node)
    command = rclpy_node.create_publisher(Float64MultiArray, "/rig/speed_command", 10)
    spin_until(lambda: shafts and command.get_subscription_count() > 0, timeout=60,
               what="the rig's shaft state and the speed node")
    command.publish(Float64MultiArray(data=[2000.0, 3000.0, 300.0]))   # r/min, r/min/s
    spin_until(lambda: abs(shafts[-1].velocity[0] - 2000 * RPM) < 1e-3 * RPM, timeout=60,
               what="LP to settle at 2000 r/min")
    settled = shafts[-1].header.stamp.sec + shafts[-1].header.stamp.nanosec * 1e-9
    # Transients decay with ζω ≈ 10/s; 2 s more and the analyzer's lag (< 1 s).
    spin_until(lambda: tracks.items and tracks.items[-1][0] > settled + 3.0, timeout=60,
               what="order tracks 3 s after settling")
    assert not [p.label for p in launch.failed]

    from rig_nodes.model import (
        RAD_S_PER_RPM,
        build_lumped,
        default_unbalances,
        load_rotor_config,
        unbalance_response,
    )
    cfg = load_rotor_config()
    ref = unbalance_response(build_lumped(cfg), default_unbalances(cfg), [2000 * RAD_S_PER_RPM],
                             hp_speeds=[3000 * RAD_S_PER_RPM])
    late = [tr for t, tr in tracks.items if t > settled + 2.0]
    assert len(late) >= 5
    checked = 0
    for order in ("1xLP", "1xHP"):
        expected = ref.probes(order)[0] * 1e6                         # µm, complex
        for c, name in enumerate(ref.probe_names()):
            amp, phase, speed, quality = late[-1][(name, order)]
            assert quality == 0
            assert speed == pytest.approx(2000 if order == "1xLP" else 3000, rel=1e-6)
            want = expected[c]
            assert amp == pytest.approx(abs(want), rel=0.01), (order, name)
            dphi = (phase - np.degrees(np.angle(want)) + 180) % 360 - 180
            assert abs(dphi) < 1.0, (order, name)
            checked += 1
    assert checked == 16


SLOW_RUNUP = """name: short_runup
description: LP 3200 -> 3850 r/min at 30 r/min/s through the first critical, HP at 1.5 x LP
lp: {start: 3200, segments: [{kind: hold, duration: 2}, {kind: ramp, to: 3850, rate: 30}]}
hp: {ratio: 1.5}
"""


def test_full_short_runup_critical_speeds_match_the_model(ros_domain_id, tmp_path):
    """`rig run` on a slow short run-up through the first critical speed: every measured
    1×LP critical equals the model's steady-state peak at that probe within 0.5 % (a
    run-up peaks slightly late: +0.1-0.3 % at 30 r/min/s), and the model's critical
    speed (Campbell crossing, Table 1's 3528 r/min) lies inside its half-power band."""
    schedule = tmp_path / "short_runup.yaml"
    schedule.write_text(SLOW_RUNUP)
    rig = Path(sys.executable).parent / "rig"
    proc = subprocess.run(
        [str(rig), "run", "--schedule", str(schedule), "--json", "--domain-id",
         str(ros_domain_id), "--output", str(tmp_path / "report"), "--bag",
         str(tmp_path / "bag")], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    result = json.loads(proc.stdout)
    assert {"report_dir", "bag", "rrd", "critical_speeds"} <= set(result)
    lp = [c for c in result["critical_speeds"] if c["order"] == "1xLP"]
    assert {c["probe"] for c in lp} == {f"D{i}_{a}" for i in range(1, 5) for a in "xy"}
    for c in lp:
        assert {"order", "probe", "measured_rpm", "predicted_rpm"} <= set(c)
        assert c["predicted_rpm"] == pytest.approx(3528.0, rel=1e-4)
        assert c["measured_rpm"] == pytest.approx(c["model_peak_rpm"], rel=0.005), c["probe"]
        half_width = c["measured_rpm"] / c["amplification_factor"] / 2
        assert abs(c["measured_rpm"] - c["predicted_rpm"]) < half_width, c["probe"]
    report = Path(result["report_dir"])
    for name in ("summary.md", "result.json", "campbell.png", "modes.png"):
        assert (report / name).stat().st_size > 0
    assert "3528" in (report / "summary.md").read_text()
    # the .rrd comes from a background process after the report: it appears whole
    assert wait_for_rrd(Path(result["rrd"]), result["rrd_writer_pid"]).stat().st_size > 0


def wait_for_rrd(rrd: Path, pid: int, timeout_s: float = 300.0) -> Path:
    """The background writer's .rrd: wait until the file is there or the writer is gone."""
    import time
    deadline = time.monotonic() + timeout_s
    while not rrd.exists() and time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            break                               # the writer ended: the file is there or not
        time.sleep(0.2)
    log = rrd.parent / "rrd.log"
    assert rrd.exists(), log.read_text() if log.exists() else "no rrd.log"
    return rrd


def recorded_tracks(bag):
    """The live analyzer's /rig/order_tracks as the recorder stored them."""
    from rclpy.serialization import deserialize_message
    from rig_interfaces.msg import OrderTrackArray

    from rig_nodes.bag import BagReader
    out = Tracks.__new__(Tracks)
    out.items = []
    for m in BagReader(bag).messages(["/rig/order_tracks"]):
        out._on(deserialize_message(m.data, OrderTrackArray))
    return out.items


def test_record_replay_analyzer_equals_live(rig, rclpy_node, spin_until, spawn, tmp_path):
    """The live analyzer's estimates (recorded in the bag) and those of a fresh analyzer
    fed by `rig replay` of the same bag are identical."""
    bag = tmp_path / "bag"
    # Only to see how far the live analyzer is. Subscribed before the launch: the rig starts
    # sim time as soon as its own nodes are wired up, and a batch run of 8 s is over in
    # about a second, before a subscriber created afterwards would be discovered.
    progress = Tracks(rclpy_node)
    launch = rig(schedule="runup", realtime=False, duration=8.0, viz=False, bag=bag,
                 speed_command=False)
    sim = launch.process("simulator")
    spin_until(lambda: sim.returncode is not None, timeout=120, what="the batch run to end")
    # It publishes what its lag holds back after 2 s without data.
    spin_until(lambda: progress.items and progress.items[-1][0] > 7.5, timeout=120,
               what="the live analyzer to reach the end of the run")
    results = {r.label: r for r in launch.stop("test over")}
    assert not any(r.failed for r in results.values()), results
    live = recorded_tracks(bag)
    assert len(live) >= 70                  # 10 estimates/s over 8 s of sim time
    assert live[0][0] < 0.05                 # from the first block on

    replayed = Tracks(rclpy_node)
    analyzer = spawn.module("rig_nodes.nodes.analyzer", "--ros-args", "-r", "__ns:=/rig",
                            "--params-file", str(CONFIG_DIR / "analyzer.yaml"), name="analyzer")
    spin_until(lambda: rclpy_node.count_publishers("/rig/order_tracks") >= 1, timeout=60,
               what="the replay analyzer", watch=[analyzer])
    player = spawn([str(Path(sys.executable).parent / "rig"), "replay", str(bag), "--rate", "4",
                    "--topics", "/rig/probes", "/rig/shaft_block", "--clock",
                    "--wait-for-subscribers", "1"], name="replay")
    spin_until(lambda: player.returncode is not None, timeout=120, what="the replay to end")
    assert player.returncode == 0
    spin_until(lambda: len(replayed.items) >= len(live), timeout=60,
               what=f"{len(live)} estimates from the replay analyzer", watch=[analyzer])
    assert [t for t, _ in replayed.items] == [t for t, _ in live]
    for (t, a), (_, b) in zip(live, replayed.items):
        assert a == b, t             # bit-identical estimates, quality flags included


def test_a_killed_node_is_reported_and_the_rest_stop_cleanly(rig, tmp_path, rclpy_node,
                                                             spin_until):
    from rig_interfaces.msg import SampleBlock
    bag = tmp_path / "bag"
    blocks = []
    rclpy_node.create_subscription(SampleBlock, "/rig/probes", blocks.append, 100)
    launch = rig(realtime=True, viz=False, bag=bag)     # returns when the rig is wired up
    # The recorder was matched before the first block, so a block seen here is in the bag.
    spin_until(lambda: len(blocks) >= 2, timeout=60, what="two probe blocks")
    analyzer = launch.process("analyzer")
    os.kill(analyzer.pid, signal.SIGKILL)
    results = {r.label: r for r in launch.wait(timeout=60)}
    assert results["analyzer"].failed and results["analyzer"].returncode == -signal.SIGKILL
    assert "SIGKILL" in results["analyzer"].reason
    for label in ("simulator", "speed_command", "recorder"):
        assert results[label].returncode == 0, results[label].describe()
        assert "SIGINT" in results[label].signals_sent
        assert "SIGKILL" not in results[label].signals_sent
    from rig_nodes.bag import BagReader
    reader = BagReader(bag)
    assert reader.complete
    assert reader.topics["/rig/probes"].message_count > 0
    assert sum(1 for _ in reader.messages(["/rig/probes"])) == \
        reader.topics["/rig/probes"].message_count
