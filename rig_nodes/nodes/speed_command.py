"""Speed-command node: the operator's speed setpoints for the LP and HP shafts.

Publishes (names relative to the node namespace, ``/rig`` by default):
  speed_setpoint   sensor_msgs/JointState, names lp/hp, velocity = setpoint rad/s,
                   at publish_rate_hz of the node clock (follows /clock with
                   use_sim_time:=true)
  schedule_state   rig_interfaces/ScheduleState, on every change and at
                   state_rate_hz of wall time
  /diagnostics     diagnostic_msgs/DiagnosticArray, every diagnostics_period_s of wall
                   time: command and goal counts, state, setpoints
Takes:
  speed_command    std_msgs/Float64MultiArray, data [lp] | [lp, hp] | [lp, hp, rate]
                   in r/min and r/min/s (rig_nodes/schedule/command.py)
  run_schedule     action rig_interfaces/RunSchedule (cancel = abort)
  schedule/pause, schedule/resume, schedule/abort   std_srvs/Trigger

All decisions are made by rig_nodes.schedule.SpeedController; this module
only moves messages.  Bad requests are logged (one line) and reported on
schedule_state; the node keeps publishing the last valid setpoint.

Command floods: the node, not DDS, decides what is dropped.  The subscription
keeps every sample (KEEP_ALL, reliable: a full reader holds the writer back
instead of overwriting), each wake-up drains what is queued, and at most
max_command_rate_hz commands per second are evaluated; a newer command
replaces one still waiting (rig_nodes/schedule/gate.py), so the last command
of a flood is the one in effect.  Every command is counted (received =
accepted + rejected + dropped + waiting), and what the middleware reports
lost (a writer that overwrote samples the node had not taken yet) too; the
counts are on /diagnostics and, once anything was dropped or lost, at the
end of every schedule_state message.  Inputs are bounded before any work
(rig_nodes/schedule/bounds.py): a goal's YAML to 64 KiB, refused unparsed.

Run: python -m rig_nodes.nodes.speed_command [--ros-args --params-file config/speed_node.yaml]
"""

from __future__ import annotations

import re
import sys
import threading
import time
from collections.abc import Mapping
from dataclasses import asdict, replace
from typing import Any

from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import MultiThreadedExecutor
from rig_interfaces.action import RunSchedule
from rig_interfaces.msg import ScheduleState
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from rig_nodes import contract
from rig_nodes.nodes import runtime
from rig_nodes.nodes.readiness import Readiness
from rig_nodes.nodes.speed_params import SpeedNodeParams
from rig_nodes.parameters import SPEED_COMMAND
from rig_nodes.paths import SCHEDULES_DIR
from rig_nodes.schedule import ABORTED, DONE, ControllerState, Outcome, SpeedController, load_limits
from rig_nodes.schedule.bounds import MAX_NAME_CHARS, bounded
from rig_nodes.schedule.command import command_tag
from rig_nodes.schedule.gate import CommandGate

NODE_NAME = contract.SPEED_COMMAND
_REQUEST_LABEL = re.compile(r"[A-Za-z0-9_.:-]{1,40}")
#: How often a running goal checks its run (wall time); only bounds latency.
_GOAL_POLL_S = 0.02
#: Commands taken per wake-up before timers and services get their turn.
DRAIN_LIMIT = 1000
#: Diagnostics stay WARN this long (wall) after a command was dropped or lost, s.
WARN_HOLD_S = 10.0
_STEADY = Clock(clock_type=ClockType.STEADY_TIME)


def request_of(msg: Float64MultiArray) -> str:
    """The sender's request id: `rig speed` labels its command (layout.dim[0].label) so
    that it can tell its acknowledgement from the state of an earlier, equal command;
    "" when there is none (e.g. `ros2 topic pub`) or it is not a short plain label."""
    dims = msg.layout.dim
    label = dims[0].label if dims else ""
    return label if _REQUEST_LABEL.fullmatch(label) else ""


def quote_request(out: Outcome, tag: str, request: str) -> Outcome:
    """The acknowledgement of a labelled command names its request after the tag:
    "speed command [3000] (request 4711-1): accepted, ...". Only this reply carries it;
    the state heartbeat keeps the plain message."""
    if not request or not out.state.message.startswith(tag):
        return out
    message = f"{tag} (request {request}){out.state.message[len(tag):]}"
    return replace(out, message=message, state=replace(out.state, message=message))


class SpeedCommandNode(runtime.RigNode):
    def __init__(self, **kwargs: Any):
        super().__init__(SPEED_COMMAND, NODE_NAME, **kwargs)
        p = self.params = SpeedNodeParams(**self.values)
        self._feedback_period = 1.0 / p.feedback_rate_hz
        self.controller = SpeedController(
            load_limits(p.limits_file or None),
            default_rate_rpm_s=p.default_rate_rpm_s, hp_ratio=p.hp_ratio,
            schedules_dir=p.schedules_dir or SCHEDULES_DIR)
        self.gate = CommandGate(p.max_command_rate_hz)
        self.goals = {"received": 0, "started": 0, "rejected": 0}
        self._lock = threading.Lock()
        self._last_published: tuple | None = None
        self._epoch_ns: int | None = None
        self._reported = (0, 0)              # (dropped, lost) at the last diagnostics
        self._last_loss_wall: float | None = None

        qos = runtime.ros_qos(contract.RELIABLE_QOS)
        self._setpoint_pub = self.create_publisher(JointState, contract.SPEED_SETPOINT, qos)
        self._state_pub = self.create_publisher(ScheduleState, contract.SCHEDULE_STATE, qos)
        # Wired up (rig_nodes/nodes/readiness.py) when the simulator and the recorder take
        # the setpoints and the state; the simulator starts sim time only then.
        self.readiness = Readiness(self, p.peers, {
            self.resolve_topic_name(contract.SPEED_SETPOINT): self._setpoint_pub,
            self.resolve_topic_name(contract.SCHEDULE_STATE): self._state_pub})
        self.readiness.announce_when_matched()
        self._command_sub = self.create_subscription(
            Float64MultiArray, contract.SPEED_COMMAND_TOPIC, self._on_command,
            runtime.ros_qos(contract.COMMAND_QOS),
            event_callbacks=SubscriptionEventCallbacks(
                message_lost=lambda info: self.gate.lost(info.total_count_change)))
        # A command that had to wait is evaluated by this timer once the gate opens
        # (always running: cancelling a timer that an executor thread has already
        # picked makes rclpy fail that call).
        self.create_timer(self.gate.interval_s, self._evaluate_due, clock=_STEADY)
        for name, handler in ((contract.PAUSE_SERVICE, self.controller.pause),
                              (contract.RESUME_SERVICE, self.controller.resume),
                              (contract.ABORT_SERVICE, self.controller.abort)):
            self.create_service(Trigger, name, self._trigger(handler))
        # Goals are always accepted so that a refusal can carry its reason in the
        # result; the execute callback blocks, hence its own reentrant group.
        self._action_server = ActionServer(
            self, RunSchedule, contract.RUN_SCHEDULE_ACTION, self._execute,
            goal_callback=lambda goal: GoalResponse.ACCEPT,
            cancel_callback=lambda goal: CancelResponse.ACCEPT,
            callback_group=ReentrantCallbackGroup())
        # Setpoints on the node clock (sim time when use_sim_time); the state
        # heartbeat on wall time, so it still beats while the simulation is paused.
        self._tick_timer = self.create_timer(1.0 / p.publish_rate_hz, self._tick)
        self._heartbeat_timer = self.create_timer(1.0 / p.state_rate_hz, self._heartbeat,
                                                  clock=_STEADY)
        self._diagnostics_timer = self.create_timer(p.diagnostics_period_s, self._diagnostics,
                                                    clock=_STEADY)
        self.get_logger().info(
            f"ready: {self.resolve_topic_name(contract.SPEED_SETPOINT)} at "
            f"{p.publish_rate_hz:g} Hz, commands on "
            f"{self.resolve_topic_name(contract.SPEED_COMMAND_TOPIC)} (at most "
            f"{p.max_command_rate_hz:g} per second evaluated), schedules from "
            f"{self.controller.schedules_dir}")

    def apply_parameters(self, changed: Mapping[str, Any]) -> None:
        """Rates, the HP ratio and the periods take effect at once; the default rate is
        checked against the loaded speed limits too (refused outside them)."""
        with self._lock:
            if "default_rate_rpm_s" in changed:
                self.controller.set_default_rate(changed["default_rate_rpm_s"])
            if "hp_ratio" in changed:
                self.controller.set_hp_ratio(changed["hp_ratio"])
        if "feedback_rate_hz" in changed:
            self._feedback_period = 1.0 / changed["feedback_rate_hz"]
        if "publish_rate_hz" in changed:
            self._tick_timer = self.replace_timer(self._tick_timer,
                                                  1.0 / changed["publish_rate_hz"], self._tick)
        if "state_rate_hz" in changed:
            self._heartbeat_timer = self.replace_timer(
                self._heartbeat_timer, 1.0 / changed["state_rate_hz"], self._heartbeat,
                clock=_STEADY)
        if "diagnostics_period_s" in changed:
            self._diagnostics_timer = self.replace_timer(
                self._diagnostics_timer, changed["diagnostics_period_s"], self._diagnostics,
                clock=_STEADY)
        self.params = replace(self.params, **changed)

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
        msg.message = bounded(state.message + self._flow_note())
        self._last_published = self._key(state)
        self._state_pub.publish(msg)

    def _flow_note(self) -> str:
        """The command counts, on schedule_state once anything was dropped or lost."""
        c = self.gate.counts
        if not (c.dropped or c.lost):
            return ""
        return f" [{c.summary(self.gate.max_rate_hz, self.gate.pending)}]"

    def _diagnostics(self) -> None:
        """/diagnostics: the counts, WARN while drops or losses are recent; a log line
        for new ones (at most one per period, however large the flood)."""
        c, now = self.gate.counts, time.monotonic()
        new_dropped, new_lost = c.dropped - self._reported[0], c.lost - self._reported[1]
        self._reported = (c.dropped, c.lost)
        summary = c.summary(self.gate.max_rate_hz, self.gate.pending)
        if new_dropped or new_lost:
            self._last_loss_wall = now
            self.get_logger().warning(
                f"speed commands: {new_dropped} dropped, {new_lost} lost in the last "
                f"{self.params.diagnostics_period_s:g} s; {summary}")
        with self._lock:
            state = self.controller.state()
        recent = self._last_loss_wall is not None and now - self._last_loss_wall < WARN_HOLD_S
        values = {f"commands_{k}": str(n) for k, n in asdict(c).items()}
        values.update({
            "commands_waiting": str(self.gate.pending),
            "max_command_rate_hz": f"{self.gate.max_rate_hz:g}",
            **{f"goals_{k}": str(n) for k, n in self.goals.items()},
            "state": state.state, "schedule": state.schedule,
            "lp_setpoint_rpm": f"{state.lp_setpoint_rpm:.6g}",
            "hp_setpoint_rpm": f"{state.hp_setpoint_rpm:.6g}",
            "message": bounded(state.message, 200)})
        self.publish_diagnostics(runtime.WARN if recent else runtime.OK,
                                 summary if recent else f"{state.state}; {summary}", values)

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
        """Take this command and everything queued behind it, then evaluate the newest
        if the gate is open (one wake-up per burst, not per message)."""
        self.gate.offer((msg.data, request_of(msg)))
        sub = self._command_sub
        for _ in range(DRAIN_LIMIT):
            with sub.handle:
                taken = sub.handle.take_message(Float64MultiArray, False)
            if taken is None:
                break
            self.gate.offer((taken[0].data, request_of(taken[0])))
        self._evaluate_due()

    def _evaluate_due(self) -> None:
        due = self.gate.take_due(time.monotonic())
        if due is None:
            return
        data, request = due
        try:
            with self._lock:
                out = self.controller.command(data, self._now())
        except Exception as exc:  # a defect must not stop the setpoint stream
            self.gate.settled(False)
            self.get_logger().error(f"speed command: internal error: {exc!r}")
            return
        self.gate.settled(out.accepted)
        self._report(quote_request(out, command_tag(data), request))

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
        # Reading and checking (up to 64 KiB of YAML) needs no lock: the setpoints
        # keep flowing meanwhile.
        loaded = (self.controller.load_named(goal.name) if goal.name else
                  self.controller.load_yaml(goal.yaml))
        # rclpy keeps the request for result_timeout (15 min): not its text.
        goal.name, goal.yaml = goal.name[:MAX_NAME_CHARS], ""
        with self._lock:
            out = self.controller.start(loaded, self._now())
            run = self.controller.run
            self.goals["received"] += 1
            self.goals["started" if out.accepted else "rejected"] += 1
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
            if state in (DONE, ABORTED) or superseded or self.stop.is_set():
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


def main(argv: list[str] | None = None) -> int:
    """Run until SIGINT/SIGTERM; 0 = stopped, 2 = bad arguments or parameters."""
    return runtime.run(NODE_NAME, argv, SpeedCommandNode,
                       executor=lambda: MultiThreadedExecutor(num_threads=4))


if __name__ == "__main__":
    sys.exit(main())
