"""The simulation node in a child process, observed from this test process.

- batch run on a schedule: the published samples are bit-identical to the
  simulator core run here with the same parameters (the node is thin and the
  run deterministic), with contiguous sequence numbers, channels and units;
- a speed command published from another process reaches the simulator
  through the speed node and changes the shaft speed;
- bad setpoints are refused with a reason on /diagnostics, the node keeps
  running on the last valid setpoint.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rig_nodes.paths import CONFIG_DIR

RPM = 2 * math.pi / 60
SIM = "rig_nodes.nodes.simulator"
PARAMS = ["--ros-args", "--params-file", str(CONFIG_DIR / "simulator.yaml")]


def decode(raw: bytes) -> tuple:
    """(message, samples (n, channels)) of a serialized SampleBlock, by rclpy: the samples
    are in data (float64) or data32 (float32, sim.BLOCK_PRECISION)."""
    from rclpy.serialization import deserialize_message
    from rig_interfaces.msg import SampleBlock
    msg = deserialize_message(raw, SampleBlock)
    n, c = msg.n_samples, len(msg.channel_names)
    assert not (len(msg.data) and len(msg.data32))
    values = np.frombuffer(msg.data, "<f8") if len(msg.data) else \
        np.frombuffer(msg.data32, "<f4").astype(np.float64)
    return msg, values.reshape(n, c)


class Blocks:
    def __init__(self, node, topic):
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rig_interfaces.msg import SampleBlock
        self.items = []
        node.create_subscription(SampleBlock, topic, lambda raw: self.items.append(decode(raw)),
                                 QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE),
                                 raw=True)


def test_batch_run_equals_the_core_bit_for_bit(spawn, rclpy_node, spin_until):
    probes = Blocks(rclpy_node, "/rig/probes")
    shaft = Blocks(rclpy_node, "/rig/shaft_block")
    from rosgraph_msgs.msg import Clock
    clocks = []
    rclpy_node.create_subscription(Clock, "/clock", clocks.append, 100)
    sim = spawn.module(SIM, *PARAMS, "-p", "realtime:=false", "-p", "duration_s:=2.0",
                       "-p", "schedule:=runup", "-p", "min_subscribers:=1",
                       "-p", "probe_noise_um_rms:=0.3", "-p", "seed:=11", name="simulator")
    spin_until(lambda: len(probes.items) >= 20 and len(shaft.items) >= 20, timeout=60,
               what="20 blocks of probes and shaft channels", watch=[])
    spin_until(lambda: not sim.running(), timeout=30, what="the simulator to finish")
    assert sim.returncode == 0

    msgs = [m for m, _ in probes.items]
    assert [m.sequence for m in msgs] == list(range(20))
    assert list(msgs[0].channel_names) == ["D1_x", "D1_y", "D2_x", "D2_y", "D3_x", "D3_y",
                                           "D4_x", "D4_y"]
    assert list(msgs[0].units) == ["um"] * 8 and msgs[0].sample_period == 1 / 20000
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in msgs]
    assert np.allclose(np.diff(stamps), 0.1, atol=1e-9)
    assert clocks and clocks[-1].clock.sec == 2

    # The same run with the core in this process.
    from rig_nodes.model import build_lumped, default_unbalances, load_rotor_config
    from rig_nodes.schedule import load_schedule
    from rig_nodes.sim import BLOCK_PRECISION, Simulator, sim_config
    from rig_nodes.validation import load_yaml
    params = load_yaml(CONFIG_DIR / "simulator.yaml")["/**"]["ros__parameters"]
    from rig_nodes.sim.config import PARAMS as SIM_PARAMS
    sim_params = {k: val for k, val in params.items() if k in SIM_PARAMS}
    sim_params.update(probe_noise_um_rms=0.3, seed=11)
    cfg = load_rotor_config()
    core = Simulator(build_lumped(cfg), default_unbalances(cfg), sim_config(sim_params))
    sched = load_schedule("runup")
    n = core.config.block_size
    expected = []
    for _ in range(20):
        a, b = np.array(sched.setpoint(core.time)), np.array(sched.setpoint(core.time + n * core.dt))
        expected.append(core.run(n, a + (b - a) * (np.arange(n)[:, None] / n)).probes_um)
    got = np.vstack([d for _, d in probes.items])
    # the core's samples, as the node publishes probes: rounded to float32
    assert BLOCK_PRECISION["probes"] == "float32"
    assert np.array_equal(got, np.vstack(expected).astype(np.float32))
    shafts = np.vstack([d for _, d in shaft.items])
    assert shafts[-1, 1] == pytest.approx(sched.setpoint(2.0 - core.dt)[0], rel=0.02)


def test_speed_command_from_another_process_changes_the_shaft_speed(spawn, rclpy_node,
                                                                    spin_until):
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    shafts = []
    rclpy_node.create_subscription(JointState, "/rig/shafts", shafts.append, 100)
    sim = spawn.module(SIM, *PARAMS, "-p", "realtime:=true", "-p", "realtime_rate:=4.0",
                       name="simulator")
    speed = spawn.module("rig_nodes.nodes.speed_command", "--ros-args", "--params-file",
                         str(CONFIG_DIR / "speed_node.yaml"), "-p", "default_rate_rpm_s:=300.0",
                         name="speed_command")
    command = rclpy_node.create_publisher(Float64MultiArray, "/rig/speed_command", 10)
    spin_until(lambda: shafts and command.get_subscription_count() > 0, timeout=60,
               what="the simulator's shaft state and the speed node", watch=[sim, speed])
    assert shafts[-1].velocity[0] == pytest.approx(0.0, abs=1e-9)
    command.publish(Float64MultiArray(data=[600.0]))          # LP 600 r/min, HP locked 1.5x
    spin_until(lambda: shafts[-1].velocity[0] > 590 * RPM, timeout=60,
               what="LP to reach 600 r/min", watch=[sim, speed])
    spin_until(lambda: abs(shafts[-1].velocity[0] - 600 * RPM) < 0.5 * RPM, timeout=60,
               what="LP to settle at 600 r/min", watch=[sim, speed])
    assert shafts[-1].velocity[1] == pytest.approx(900 * RPM, rel=1e-3)
    assert list(shafts[-1].name) == ["lp", "hp"]


def test_bad_setpoints_are_refused_and_reported(spawn, rclpy_node, spin_until):
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import JointState
    shafts, diags = [], []
    rclpy_node.create_subscription(JointState, "/rig/shafts", shafts.append, 100)
    rclpy_node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 100)
    sim = spawn.module(SIM, *PARAMS, "-p", "realtime:=true", "-p", "realtime_rate:=4.0",
                       "-p", "diagnostics_period_s:=0.2", name="simulator")
    setpoint = rclpy_node.create_publisher(JointState, "/rig/speed_setpoint", 10)
    spin_until(lambda: shafts and setpoint.get_subscription_count() > 0, timeout=60,
               what="the simulator", watch=[sim])
    setpoint.publish(JointState(name=["lp", "hp"], velocity=[300 * RPM, 450 * RPM]))
    spin_until(lambda: abs(shafts[-1].velocity[0] - 300 * RPM) < 0.5 * RPM, timeout=60,
               what="LP at 300 r/min", watch=[sim])
    bad = [(["lp", "hp"], [math.nan, 1.0], "speed_setpoint.lp = nan"),
           (["lp", "hp"], [-5.0, 1.0], "speed_setpoint.lp = -5.0"),
           (["lp", "hp"], [1.0, 1e6], "speed_setpoint.hp = 1000000.0"),
           (["lp", "fan"], [1.0, 1.0], "speed_setpoint.name = 'fan'"),
           (["lp", "hp"], [1.0], "speed_setpoint.velocity")]
    for names, velocity, reason in bad:
        seen = len(diags)
        setpoint.publish(JointState(name=names, velocity=velocity))
        spin_until(lambda: any(reason in d.status[0].message for d in diags[seen:]),
                   timeout=30, what=f"the diagnostics to report {reason!r}", watch=[sim])
    assert diags[-1].status[0].level == diags[-1].status[0].WARN
    n_before = len(shafts)
    spin_until(lambda: len(shafts) > n_before + 5, timeout=30, what="more shaft states",
               watch=[sim])
    assert shafts[-1].velocity[0] == pytest.approx(300 * RPM, abs=0.5 * RPM)
    assert sim.running()
