"""Parameters of every running node, set over ROS as `ros2 param set` does: an
out-of-range value is refused with the reason (outside a two-sided range: rclpy's check
of the descriptor's range; otherwise the schema's check, as for the YAML), a read-only
one is refused, and a valid live one takes effect.

Each node runs as its own process (the runtime of rig_nodes/nodes/runtime.py); the
test waits for its readiness line, then calls its SetParameters service. "Takes
effect" is seen in what the node then does: a setpoint over the new limit refused,
an HP setpoint at the new ratio, diagnostics at the new period where the old one
(3600 s) would have published none, a replay that ends at the new rate where the old
one would have taken hours.
"""

from __future__ import annotations

import math

import pytest

from rig_nodes import contract
from rig_nodes.parameters import NODE_PARAMETERS

from bag_fixtures import T0_NS, TOPICS, make_messages, write_bag
from speed_rig import FAST, NODE, RPM, Rig

#: Safeguard of each wait, s (the machine may be loaded; nothing here is a timing claim).
SAFEGUARD_S = 120.0


class Parameters:
    """SetParameters / DescribeParameters of one node (the services every node has)."""

    def __init__(self, node, spin_until, fqn: str, watch):
        from rcl_interfaces.srv import DescribeParameters, SetParameters
        self.node, self.spin_until, self.fqn, self.watch = node, spin_until, fqn, watch
        self.set_client = node.create_client(SetParameters, f"{fqn}/set_parameters")
        self.describe_client = node.create_client(DescribeParameters,
                                                  f"{fqn}/describe_parameters")
        self.SetParameters, self.DescribeParameters = SetParameters, DescribeParameters

    def _call(self, client, request):
        self.spin_until(client.service_is_ready, SAFEGUARD_S, f"{client.srv_name}",
                        watch=self.watch)
        future = client.call_async(request)
        self.spin_until(future.done, SAFEGUARD_S, f"answer of {client.srv_name}",
                        watch=self.watch)
        return future.result()

    def set(self, name: str, value) -> tuple[bool, str]:
        from rclpy.parameter import Parameter
        request = self.SetParameters.Request(
            parameters=[Parameter(name, value=value).to_parameter_msg()])
        result = self._call(self.set_client, request).results[0]
        return result.successful, result.reason

    def describe(self, name: str):
        return self._call(self.describe_client,
                          self.DescribeParameters.Request(names=[name])).descriptors[0]


def diagnostics_of(rclpy_node, name: str) -> list:
    from diagnostic_msgs.msg import DiagnosticArray
    seen: list = []

    def take(msg) -> None:
        seen.extend(s for s in msg.status if s.name == name)
    rclpy_node.create_subscription(DiagnosticArray, contract.DIAGNOSTICS, take, 100)
    return seen


def refused(params: Parameters, name: str, value, says: str) -> None:
    ok, reason = params.set(name, value)
    assert not ok, f"{name} = {value!r} was accepted"
    assert says in reason, reason


def test_speed_command(spawn, rclpy_node, spin_until):
    child = spawn.module(NODE, "--ros-args", *FAST, name="speed_command")
    rig = Rig(rclpy_node, spin_until, child)
    rig.ready()
    params = Parameters(rclpy_node, spin_until, rig_fqn(contract.SPEED_COMMAND), [child])
    described = params.describe("default_rate_rpm_s")
    assert not described.read_only and "r/min/s" in described.description
    assert "> 0" in described.additional_constraints
    rate = params.describe("publish_rate_hz").floating_point_range[0]
    assert (rate.from_value, rate.to_value) == (1.0, 1000.0)
    # The example: a negative rate used to be "successful" and ignored.
    refused(params, "default_rate_rpm_s", -5.0,
            "default_rate_rpm_s = -5.0: must be a finite number > 0 (r/min/s)")
    # In the schema's range but over the loaded LP acceleration limit (300 r/min/s).
    refused(params, "default_rate_rpm_s", 1000.0, "max_acceleration_rpm_s")
    refused(params, "hp_ratio", math.nan, "hp_ratio")
    refused(params, "publish_rate_hz", 2000.0, "Parameter publish_rate_hz out of range Min: 1.0, "
                                               "Max: 1000.0")
    refused(params, "hp_ratio", 11.0, "hp_ratio = 11.0: must be a finite number >= -10 and <= 10")
    refused(params, "hp_ratio", 0.0, "hp_ratio = 0.0: must not be 0")
    refused(params, "limits_file", "/tmp/other.yaml", "read-only")
    assert params.describe("limits_file").read_only

    assert params.set("hp_ratio", 2.0) == (True, "")
    assert params.set("default_rate_rpm_s", 150.0) == (True, "")
    start = len(rig.setpoints)
    rig.command([300])                         # LP only: HP = hp_ratio x LP, default rate
    rig.state_with("speed command [300]: accepted")
    rig.wait(lambda: rig.setpoints[-1][1] == pytest.approx(300 * RPM, rel=1e-12),
             "LP setpoint 300 r/min", timeout=SAFEGUARD_S)
    ramp = [s for s in rig.setpoints[start:] if 0.0 < s[1] < 300 * RPM * (1 - 1e-12)]
    assert len(ramp) >= 10                     # 2 s at 50 Hz
    for (t0, lp0, _), (t1, lp1, hp1) in zip(ramp, ramp[1:]):
        assert (lp1 - lp0) / ((t1 - t0) * 1e-9) == pytest.approx(150 * RPM, rel=1e-9)
        assert hp1 == pytest.approx(2.0 * lp1, rel=1e-9)
    assert child.running()


def test_simulator(spawn, rclpy_node, spin_until):
    from sensor_msgs.msg import JointState
    # A light simulator: 2 kHz in blocks of 200, real time.
    child = spawn.module("rig_nodes.nodes.simulator", "--ros-args", "-p",
                         "sample_rate_hz:=2000.0", "-p", "block_size:=200", name="simulator")
    child.wait_for_output("ready:", stream="stderr", timeout=SAFEGUARD_S)
    params = Parameters(rclpy_node, spin_until, rig_fqn(contract.SIMULATOR), [child])
    refused(params, "max_speed_rpm", 0.0, "max_speed_rpm = 0.0: must be a finite number > 0")
    refused(params, "max_speed_rpm", 1e300, "Parameter max_speed_rpm out of range")
    refused(params, "sample_rate_hz", 4000.0, "read-only")
    assert params.set("max_speed_rpm", 1000.0) == (True, "")

    publisher = rclpy_node.create_publisher(JointState, contract.rig_name(
        contract.SPEED_SETPOINT), 10)
    spin_until(lambda: publisher.get_subscription_count() > 0, SAFEGUARD_S,
               "the simulator's setpoint subscription", watch=[child])
    publisher.publish(JointState(name=["lp", "hp"], velocity=[2000 * RPM, 3000 * RPM]))
    # 1000 r/min = 104.72 rad/s is the new hard limit (the default is 20 000 r/min).
    child.wait_for_output("<= 104.72 (rad/s)", stream="stderr", timeout=SAFEGUARD_S)
    assert "setpoint rejected" in child.stderr()
    assert child.running()


@pytest.mark.parametrize("node, module, args, period", [
    (contract.ANALYZER, "rig_nodes.nodes.analyzer", [], "diagnostics_period_s"),
    (contract.RECORDER, "rig_nodes.nodes.recorder",
     ["-r", "__node:=recorder", "-r", "__ns:=/rig"], "diagnostics_period"),
    (contract.RERUN_BRIDGE, "rig_nodes.nodes.rerun_bridge", ["-p", "model_panels:=false"],
     "diagnostics_period_s"),
])
def test_diagnostics_period_of(node, module, args, period, spawn, rclpy_node, spin_until,
                               tmp_path):
    """A period of 3600 s publishes nothing for an hour; set to 0.05 s, the node reports."""
    extra = {contract.RECORDER: ["-p", f"output:={tmp_path / 'bag'}"],
             contract.RERUN_BRIDGE: ["-p", f"path:={tmp_path / 'live.rrd'}"]}.get(node, [])
    child = spawn.module(module, "--ros-args", *args, "-p", f"{period}:=3600.0", *extra,
                         name=node)
    child.wait_for_output("ready:", stream="stderr", timeout=SAFEGUARD_S)
    fqn = rig_fqn(node)
    seen = diagnostics_of(rclpy_node, fqn)
    params = Parameters(rclpy_node, spin_until, fqn, [child])
    low = NODE_PARAMETERS[node][period].low
    refused(params, period, 0.0, f"Parameter {period} out of range Min: {low}")
    refused(params, period, "often", f"{period} = 'often'")
    refused(params, "queue_depth", 10, "read-only")
    assert not seen
    assert params.set(period, 0.05) == (True, "")
    spin_until(lambda: len(seen) >= 3, SAFEGUARD_S, f"diagnostics of {fqn}", watch=[child])
    assert child.running()


def test_player(spawn, rclpy_node, spin_until, tmp_path):
    """At rate 0.001 the 0.2 s between the bag's messages take 200 s each; at 1000 the
    rest of the replay is over at once."""
    messages = [m for m in make_messages(3, period_ns=200_000_000) if m.topic == "/chatter"]
    bag = write_bag(tmp_path / "bag", messages)
    assert [m.log_time_ns for m in messages][0] >= T0_NS and TOPICS
    child = spawn.module("rig_nodes.nodes.player", "--ros-args", "-p", f"bag:={bag}",
                         "-p", "rate:=0.001", name="player")
    child.wait_for_output("ready: playing 3 messages", stream="stderr", timeout=SAFEGUARD_S)
    params = Parameters(rclpy_node, spin_until, "/rig_player", [child])
    refused(params, "rate", 0.0, "rate = 0.0: must be a finite number > 0 and <= 1000")
    refused(params, "rate", 1e6, "Parameter rate out of range")
    refused(params, "loop", True, "read-only")
    assert params.set("rate", 1000.0) == (True, "")
    assert child.wait_exit(timeout=SAFEGUARD_S) == 0
    assert "done: played 3 messages" in child.stderr()


def rig_fqn(node: str) -> str:
    return contract.rig_name(node)
