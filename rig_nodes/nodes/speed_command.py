"""Speed-command node: the operator's speed setpoints for the LP and HP shafts.

Publishes (names relative to the node namespace, ``/rig`` by default):
  speed_setpoint   sensor_msgs/JointState, names lp/hp, velocity = setpoint rad/s,
                   at publish_rate_hz of the node clock (follows /clock with
                   use_sim_time:=true)
  schedule_state   rig_interfaces/ScheduleState, on every change and at
                   state_rate_hz of wall time
Takes:
  speed_command    std_msgs/Float64MultiArray, data [lp] | [lp, hp] | [lp, hp, rate]
                   in r/min and r/min/s (rig_nodes/schedule/command.py)
  run_schedule     action rig_interfaces/RunSchedule (cancel = abort)
  schedule/pause, schedule/resume, schedule/abort   std_srvs/Trigger

All decisions are made by rig_nodes.schedule.SpeedController; this module
only moves messages.  Bad requests are logged (one line) and reported on
schedule_state; the node keeps publishing the last valid setpoint.

Run: python -m rig_nodes.nodes.speed_command [--ros-args --params-file config/speed_node.yaml]
"""

from __future__ import annotations

import sys
import threading
import time

from rig_nodes.ros_env import ensure_ros_environment

ensure_ros_environment()

import rclpy  # noqa: E402  (the environment must be complete before rclpy loads)
from rclpy.action import ActionServer, CancelResponse, GoalResponse  # noqa: E402
from rclpy.callback_groups import ReentrantCallbackGroup  # noqa: E402
from rclpy.clock import Clock, ClockType  # noqa: E402
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rcl_interfaces.msg import ParameterDescriptor  # noqa: E402
from rig_interfaces.action import RunSchedule  # noqa: E402
from rig_interfaces.msg import ScheduleState  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Float64MultiArray  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from rig_nodes.errors import RigError  # noqa: E402
from rig_nodes.paths import SCHEDULES_DIR  # noqa: E402
from rig_nodes.schedule import (ABORTED, DONE, ControllerState, Outcome,  # noqa: E402
                                SpeedController, load_limits)
from rig_nodes.nodes.readiness import Readiness  # noqa: E402
from rig_nodes.validation import fail, number  # noqa: E402

NODE_NAME = "speed_command"
DEFAULT_NAMESPACE = "rig"
SETPOINT_TOPIC = "speed_setpoint"
STATE_TOPIC = "schedule_state"
COMMAND_TOPIC = "speed_command"
ACTION_NAME = "run_schedule"
PAUSE_SERVICE, RESUME_SERVICE, ABORT_SERVICE = ("schedule/pause", "schedule/resume",
                                                "schedule/abort")
PARAMETERS = {
    "publish_rate_hz": 100.0,
    "state_rate_hz": 2.0,
    "feedback_rate_hz": 2.0,
    "default_rate_rpm_s": 100.0,
    "hp_ratio": 1.5,
    "limits_file": "",
    "schedules_dir": "",
}
#: How often a running goal checks its run (wall time); only bounds latency.
_GOAL_POLL_S = 0.02


class SpeedCommandNode(Node):
    def __init__(self, **kwargs):
        kwargs.setdefault("namespace", DEFAULT_NAMESPACE)
        super().__init__(NODE_NAME, **kwargs)
        # Dynamic typing so that `-p hp_ratio:=2` (an integer) is not a type error;
        # the values are validated below with messages naming the parameter.
        p = {name: self.declare_parameter(
                 name, default, ParameterDescriptor(dynamic_typing=True)).value
             for name, default in PARAMETERS.items()}
        for name in ("limits_file", "schedules_dir"):
            if not isinstance(p[name], str):
                raise fail(name, p[name], "must be a path (string); \"\" for the default")
        rate = number("publish_rate_hz", p["publish_rate_hz"], low=1.0, high=1000.0, unit="Hz")
        state_rate = number("state_rate_hz", p["state_rate_hz"], low=0.1, high=100.0, unit="Hz")
        self._feedback_period = 1.0 / number("feedback_rate_hz", p["feedback_rate_hz"],
                                             low=0.1, high=100.0, unit="Hz")
        self.controller = SpeedController(
            load_limits(p["limits_file"] or None),
            default_rate_rpm_s=p["default_rate_rpm_s"], hp_ratio=p["hp_ratio"],
            schedules_dir=p["schedules_dir"] or SCHEDULES_DIR)
        self._lock = threading.Lock()
        self._last_published: tuple | None = None
        self._epoch_ns: int | None = None

        self._setpoint_pub = self.create_publisher(JointState, SETPOINT_TOPIC, 10)
        self._state_pub = self.create_publisher(ScheduleState, STATE_TOPIC, 10)
        # Wired up (rig_nodes/nodes/readiness.py) when the simulator and the recorder take
        # the setpoints and the state; the simulator starts sim time only then.
        peers = self.declare_parameter("peers", "",
                                       ParameterDescriptor(dynamic_typing=True)).value
        self.readiness = Readiness(self, peers, {
            self.resolve_topic_name(SETPOINT_TOPIC): self._setpoint_pub,
            self.resolve_topic_name(STATE_TOPIC): self._state_pub})
        self.readiness.announce_when_matched()
        self.create_subscription(Float64MultiArray, COMMAND_TOPIC, self._on_command, 10)
        for name, handler in ((PAUSE_SERVICE, self.controller.pause),
                              (RESUME_SERVICE, self.controller.resume),
                              (ABORT_SERVICE, self.controller.abort)):
            self.create_service(Trigger, name, self._trigger(handler))
        # Goals are always accepted so that a refusal can carry its reason in the
        # result; the execute callback blocks, hence its own reentrant group.
        self._action_server = ActionServer(
            self, RunSchedule, ACTION_NAME, self._execute,
            goal_callback=lambda goal: GoalResponse.ACCEPT,
            cancel_callback=lambda goal: CancelResponse.ACCEPT,
            callback_group=ReentrantCallbackGroup())
        # Setpoints on the node clock (sim time when use_sim_time); the state
        # heartbeat on wall time, so it still beats while the simulation is paused.
        self.create_timer(1.0 / rate, self._tick)
        self.create_timer(1.0 / state_rate, self._heartbeat,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f"ready: {self.resolve_topic_name(SETPOINT_TOPIC)} at {rate:g} Hz, commands on "
            f"{self.resolve_topic_name(COMMAND_TOPIC)}, schedules from "
            f"{self.controller.schedules_dir}")

    # --- time and publishing --------------------------------------------------------
    def _seconds(self, stamp) -> float:
        """Controller time: seconds since the first reading of the node clock.

        Counting from an epoch keeps the float exact to well below a µs (wall
        time as float seconds since 1970 only resolves 0.24 µs).
        """
        if self._epoch_ns is None:
            self._epoch_ns = stamp.nanoseconds
        return (stamp.nanoseconds - self._epoch_ns) * 1e-9

    def _now(self) -> float:
        return self._seconds(self.get_clock().now())

    def _tick(self) -> None:
        with self._lock:
            stamp = self.get_clock().now()
            lp, hp = self.controller.update(self._seconds(stamp))
            state = self.controller.state()
        msg = JointState()
        msg.header.stamp = stamp.to_msg()
        msg.name = ["lp", "hp"]
        msg.velocity = [lp, hp]
        self._setpoint_pub.publish(msg)
        if self._key(state) != self._last_published:
            self._publish_state(state)

    def _heartbeat(self) -> None:
        with self._lock:
            state = self.controller.state()
        self._publish_state(state)

    @staticmethod
    def _key(state: ControllerState) -> tuple:
        return state.schedule, state.state, state.message

    def _publish_state(self, state: ControllerState) -> None:
        msg = ScheduleState()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.schedule = state.schedule
        msg.state = state.state
        msg.progress = float(state.progress)
        msg.elapsed_s = float(state.elapsed_s)
        msg.lp_setpoint_rpm = float(state.lp_setpoint_rpm)
        msg.hp_setpoint_rpm = float(state.hp_setpoint_rpm)
        msg.message = state.message
        self._last_published = self._key(state)
        self._state_pub.publish(msg)

    def _report(self, out: Outcome) -> None:
        """One log line per request, and the resulting state on schedule_state now."""
        # Two call sites: rclpy refuses one log call site with changing severity.
        if out.accepted:
            self.get_logger().info(out.message)
        else:
            self.get_logger().warning(out.message)
        self._publish_state(out.state)

    # --- requests -------------------------------------------------------------------
    def _on_command(self, msg: Float64MultiArray) -> None:
        try:
            with self._lock:
                out = self.controller.command(list(msg.data), self._now())
        except Exception as exc:  # a defect must not stop the setpoint stream
            self.get_logger().error(f"speed command {list(msg.data)}: internal error: {exc!r}")
            return
        self._report(out)

    def _trigger(self, handler):
        def serve(request, response):
            try:
                with self._lock:
                    out = handler(self._now())
            except Exception as exc:  # a defect must not stop the setpoint stream
                response.success, response.message = False, f"internal error: {exc!r}"
                self.get_logger().error(response.message)
                return response
            self._report(out)
            response.success, response.message = out.accepted, out.message
            return response
        return serve

    def _execute(self, goal_handle):
        goal = goal_handle.request
        with self._lock:
            now = self._now()
            if goal.name:
                out = self.controller.run_named(goal.name, now)
            else:
                out = self.controller.run_yaml(goal.yaml, now)
            run = self.controller.run
        self._report(out)
        if not out.accepted:
            goal_handle.abort()
            return RunSchedule.Result(success=False, message=out.message, duration_s=0.0)
        next_feedback = 0.0
        while True:
            with self._lock:
                if goal_handle.is_cancel_requested and run.active:
                    self._report(self.controller.abort(self._now(), "goal canceled"))
                state = run.state
                message = self.controller.state().message
                feedback = RunSchedule.Feedback(
                    progress=float(run.progress), elapsed_s=float(run.elapsed_s),
                    lp_setpoint_rpm=self.controller.setpoint_rpm[0],
                    hp_setpoint_rpm=self.controller.setpoint_rpm[1],
                    segment=run.schedule.describe_at(run.elapsed_s))
                superseded = self.controller.run is not run
            if state in (DONE, ABORTED) or superseded:
                break
            if time.monotonic() >= next_feedback:
                goal_handle.publish_feedback(feedback)
                next_feedback = time.monotonic() + self._feedback_period
            time.sleep(_GOAL_POLL_S)
        goal_handle.publish_feedback(feedback)
        result = RunSchedule.Result(success=state == DONE, message=message,
                                    duration_s=float(run.elapsed_s))
        if state == DONE:
            goal_handle.succeed()
        elif goal_handle.is_cancel_requested:
            goal_handle.canceled()
        else:
            goal_handle.abort()
        return result


def main(argv=None) -> int:
    rclpy.init(args=argv if argv is not None else sys.argv)
    try:
        try:
            node = SpeedCommandNode()
        except RigError as exc:
            print(f"{NODE_NAME}: error: {exc}", file=sys.stderr)
            return 2
        executor = MultiThreadedExecutor(num_threads=4)
        executor.add_node(node)
        try:
            executor.spin()
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            executor.shutdown()
            node.destroy_node()
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
