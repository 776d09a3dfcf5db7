"""Test-side endpoints of the speed-command node (tests/ros/test_speed_command*.py,
tests/ros/test_schedule_cli_process.py): what it publishes, what it takes."""

from __future__ import annotations

import math
from pathlib import Path

RPM = 2 * math.pi / 60
NODE = "rig_nodes.nodes.speed_command"
# Fast ramps keep the runs short; 300 r/min/s is the LP acceleration limit.
FAST = ["-p", "default_rate_rpm_s:=300.0", "-p", "publish_rate_hz:=50.0"]
LONG_YAML = """name: long
lp: {start: 0, segments: [{kind: ramp, to: 3000, rate: 100}]}
hp: {ratio: 1.5}
"""


def rig_cli(spawn, *args, name="rig"):
    """The installed `rig` console script, next to the venv's python."""
    from rig_nodes.ros_env import venv_python
    return spawn([Path(venv_python()).parent / "rig", *args], name=name)


class Rig:
    def __init__(self, node, spin_until, child):
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.action import ActionClient
        from rig_interfaces.action import RunSchedule
        from rig_interfaces.msg import ScheduleState
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray
        from std_srvs.srv import Trigger
        self.node, self.spin_until, self.child = node, spin_until, child
        self.setpoints: list[tuple[int, float, float]] = []   # (stamp ns, lp, hp rad/s)
        self.states: list = []
        self.diagnostics: list[dict[str, str]] = []           # the speed node's key/values
        node.create_subscription(JointState, "/rig/speed_setpoint", self._on_setpoint, 100)
        node.create_subscription(ScheduleState, "/rig/schedule_state", self.states.append, 1000)
        node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 100)
        self.command_pub = node.create_publisher(Float64MultiArray, "/rig/speed_command", 10)
        self.action = ActionClient(node, RunSchedule, "/rig/run_schedule")
        self.services = {name: node.create_client(Trigger, f"/rig/schedule/{name}")
                         for name in ("pause", "resume", "abort")}
        self.RunSchedule, self.Float64MultiArray, self.Trigger = (RunSchedule,
                                                                  Float64MultiArray, Trigger)

    def _on_setpoint(self, msg) -> None:
        assert list(msg.name) == ["lp", "hp"]
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        self.setpoints.append((stamp, msg.velocity[0], msg.velocity[1]))

    def _on_diagnostics(self, msg) -> None:
        for status in msg.status:
            if status.name == "/rig/speed_command":
                values = {kv.key: kv.value for kv in status.values}
                values["level"] = int.from_bytes(status.level, "little") \
                    if isinstance(status.level, bytes) else int(status.level)
                self.diagnostics.append(values)

    def wait(self, predicate, what, timeout=20.0):
        self.spin_until(predicate, timeout=timeout, what=what, watch=[self.child])

    def ready(self):
        self.wait(lambda: self.command_pub.get_subscription_count() > 0 and self.setpoints
                  and self.action.server_is_ready()
                  and all(c.service_is_ready() for c in self.services.values()),
                  "the speed node's topics, action and services")

    def command(self, data):
        self.command_pub.publish(self.Float64MultiArray(data=[float(v) for v in data]))

    def state_with(self, text, after=0):
        """Wait for a ScheduleState (received after index `after`) whose message has `text`."""
        def found():
            return any(text in s.message for s in self.states[after:])
        self.wait(found, f"schedule_state with {text!r}")
        return next(s for s in self.states[after:] if text in s.message)

    def setpoints_after(self, n, start=None):
        start = len(self.setpoints) if start is None else start
        self.wait(lambda: len(self.setpoints) >= start + n, f"{n} more setpoints")
        return self.setpoints[start:start + n]

    def trigger(self, name):
        future = self.services[name].call_async(self.Trigger.Request())
        self.wait(future.done, f"/rig/schedule/{name} response")
        return future.result()

    def send_goal(self, feedback, **goal):
        sent = self.action.send_goal_async(self.RunSchedule.Goal(**goal),
                                           feedback_callback=lambda f: feedback.append(f.feedback))
        self.wait(sent.done, "goal response")
        handle = sent.result()
        assert handle.accepted
        return handle

    def result(self, handle):
        future = handle.get_result_async()
        self.wait(future.done, "action result", timeout=60.0)
        return future.result()

    def diagnostics_where(self, predicate, what, timeout=30.0):
        """Wait for a /diagnostics report of the speed node that satisfies `predicate`."""
        self.wait(lambda: any(predicate(d) for d in self.diagnostics), what, timeout)
        return next(d for d in self.diagnostics if predicate(d))


def rss_kib(pid: int) -> int:
    """Resident memory of a process, KiB (Linux)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise AssertionError(f"no VmRSS for pid {pid}")
