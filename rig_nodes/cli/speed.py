"""`rig speed --lp 3000 [--hp 4500] [--rate 100]`: command shaft speeds.

Publishes one std_msgs/Float64MultiArray on /rig/speed_command and waits
until the speed node acknowledges it on /rig/schedule_state (accepted or
rejected, with the reason), or says that no speed node is running.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import signal
import time
from collections.abc import Callable, Iterator

from rig_nodes import contract
from rig_nodes.errors import RigError

DEFAULT_NAMESPACE = contract.NAMESPACE
#: A command or request not answered within this long is sent again, s.
RESEND_S = 1.0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "speed", help="command LP/HP speed setpoints (r/min) to the speed node",
        description="Send one speed command to the speed node and wait for its answer. "
                    "Without --hp, HP follows LP at the node's hp_ratio. Both shafts ramp "
                    "from the current setpoint and arrive together; --rate is the LP rate.")
    p.add_argument("--lp", type=float, required=True, help="LP speed setpoint, r/min")
    p.add_argument("--hp", type=float, help="HP speed setpoint, r/min (default: hp_ratio x LP)")
    p.add_argument("--rate", type=float, help="LP ramp rate, r/min/s (default: the node's "
                                              "default_rate_rpm_s)")
    p.add_argument("--wait", action="store_true", help="also wait until the target is reached")
    add_ros_arguments(p)
    p.set_defaults(func=run)


def add_ros_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--namespace", default=DEFAULT_NAMESPACE,
                   help=f"namespace of the speed node (default {DEFAULT_NAMESPACE})")
    p.add_argument("--timeout", type=float, default=10.0,
                   help="seconds to wait for the speed node (default 10)")


_NAMESPACE = re.compile(r"/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*/?")


def check_namespace(value: str) -> str:
    """A ROS namespace (what rclpy would refuse with a traceback is refused here)."""
    from rig_nodes.validation import fail
    if len(value) > 200 or not _NAMESPACE.fullmatch(value):
        raise fail("--namespace", value, "must be a ROS namespace such as /rig (letters, "
                                         "digits and _, parts separated by /)")
    return value


def check_timeout(value: float) -> float:
    from rig_nodes.validation import number
    return number("--timeout", value, low=0.0, low_open=True, high=3600.0, unit="s")


def run(args) -> int:
    from rig_nodes.schedule import command_data, command_tag, parse_command
    timeout = check_timeout(args.timeout)
    check_namespace(args.namespace)
    names = {"lp": "--lp", "hp": "--hp", "rate": "--rate"}
    for key, flag in names.items():    # argparse accepts nan/inf: refuse them here
        value = getattr(args, key)
        if value is not None and not math.isfinite(value):
            raise RigError(f"{flag} = {value!r}: must be a finite number")
    try:
        parse_command(command_data(args.lp, args.hp if args.hp is not None else
                                   (0.0 if args.rate is not None else None), args.rate))
    except RigError as exc:
        raise RigError(_cli_names(str(exc))) from None

    with ros_session("rig_speed") as session:
        hp = args.hp
        if hp is None and args.rate is not None:   # a rate needs an explicit HP: ask the node
            hp = session.node_ratio(args.namespace, timeout) * args.lp
        data = command_data(args.lp, hp, args.rate)
        tag = command_tag(data)
        try:
            return session.send_command(args.namespace, data, tag, timeout, args.wait)
        except Interrupted:
            print("rig speed: interrupted (a command already sent stays in effect)")
            return 130


def _cli_names(message: str) -> str:
    for index, flag in (("data[0] (lp)", "--lp"), ("data[1] (hp)", "--hp"),
                        ("data[2] (rate)", "--rate")):
        message = message.replace(index, flag)
    return message


class Interrupted(Exception):
    """Ctrl-C while waiting (raised between spins, never inside rclpy)."""


class RosSession:
    """A short-lived rclpy node for one CLI command.

    rclpy's own signal handlers are off; the first Ctrl-C only sets a flag that
    `spin_until` turns into `Interrupted` between spins (so the command can
    still cancel cleanly); a second Ctrl-C raises KeyboardInterrupt at once.
    """

    def __init__(self, name: str):
        self.interrupts = 0
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(f"{name}_{os.getpid()}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def on_sigint(self, signum, frame) -> None:
        self.interrupts += 1
        if self.interrupts > 1:
            raise KeyboardInterrupt

    def spin_until(self, done: Callable[[], bool], timeout: float | None,
                   interruptible: bool = True) -> bool:
        """Spin until `done()`; False if `timeout` (s) ran out first; raises
        `Interrupted` after a Ctrl-C if `interruptible`."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while not done():
            if interruptible and self.interrupts:
                raise Interrupted
            if deadline is not None and time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.05)
        return True

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()

    # --- speed node requests ----------------------------------------------------------
    def node_ratio(self, namespace: str, timeout: float) -> float:
        """The speed node's hp_ratio parameter."""
        from rcl_interfaces.srv import GetParameters
        service = f"{namespace.rstrip('/')}/{contract.SPEED_COMMAND}/get_parameters"
        client = self.node.create_client(GetParameters, service)
        answer = self.call(client, GetParameters.Request(names=["hp_ratio"]), timeout,
                           f"the speed node's hp_ratio ({service})")
        if answer is None:
            raise RigError(no_node_message(namespace, timeout, f"service {service}"))
        if not answer.values:
            raise RigError(f"the speed node did not report hp_ratio on {service}")
        return float(answer.values[0].double_value)

    def send_command(self, namespace: str, data: list[float], tag: str, timeout: float,
                     wait_reached: bool) -> int:
        """Send one command once the speed node is matched both ways; resend it until the
        node acknowledges it (a command is idempotent: the same target and rate from
        wherever the setpoint is), so no command is lost to discovery."""
        from rig_interfaces.msg import ScheduleState
        from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
        ns = namespace.rstrip("/")
        topic = f"{ns}/{contract.SPEED_COMMAND_TOPIC}"
        pub = self.node.create_publisher(Float64MultiArray, topic, 10)
        # The node quotes this label in its acknowledgement, so an earlier equal command's
        # state (same tag) is never taken for the answer to this one.
        request = f"{os.getpid()}-{time.monotonic_ns() % 10**9}"
        acknowledgement = f"{tag} (request {request}):"
        replies: list = []
        heard: list = []

        def on_state(msg) -> None:
            heard.append(True)
            if msg.message.startswith(acknowledgement) or (
                    replies and msg.message.startswith(tag + ":")):
                replies.append(msg)     # the answer, then the state it leads to

        state_topic = f"{ns}/{contract.SCHEDULE_STATE}"
        sub = self.node.create_subscription(ScheduleState, state_topic, on_state, 10)
        self.wait_matched(timeout, [
            (lambda: pub.get_subscription_count() > 0, f"subscriber of {topic}"),
            (lambda: sub.get_publisher_count() > 0, f"publisher of {state_topic}"),
            (lambda: bool(heard), f"message on {state_topic}")], namespace)
        deadline = time.monotonic() + timeout
        command = Float64MultiArray(layout=MultiArrayLayout(dim=[MultiArrayDimension(
            label=request, size=len(data), stride=len(data))]), data=data)
        while not replies:
            pub.publish(command)
            if self.spin_until(lambda: bool(replies), min(RESEND_S, timeout)):
                break
            if time.monotonic() > deadline:
                raise RigError(f"{tag}: sent, but the speed node did not acknowledge it on "
                               f"{state_topic} within {timeout:g} s")
        reply = replies[-1]
        said = reply.message.replace(f" (request {request})", "")
        if reply.state == ScheduleState.STATE_REJECTED:
            print(f"rig speed: {said}")
            return 1
        print(said)
        if wait_reached:
            if reply.state == ScheduleState.STATE_RUNNING:    # else: already there
                self.spin_until(lambda: replies[-1].state != ScheduleState.STATE_RUNNING,
                                None)
                print(replies[-1].message)
            return 0 if replies[-1].state == ScheduleState.STATE_DONE else 1
        return 0

    def wait_matched(self, timeout: float, conditions: list[tuple[Callable[[], bool], str]],
                     namespace: str) -> None:
        """Spin until every condition holds (both directions of the pairs a command uses:
        discovery is neither instant nor symmetric); RigError naming the first that did
        not within ``timeout`` s."""
        if self.spin_until(lambda: all(ok() for ok, _ in conditions), timeout):
            return
        missing = next(what for ok, what in conditions if not ok())
        raise RigError(no_node_message(namespace, timeout, missing))

    def call(self, client, request, timeout: float, what: str):
        """A service call that survives a request or response lost to discovery: re-sent
        every RESEND_S until answered (the rig's services are idempotent queries)."""
        if not self.spin_until(client.service_is_ready, timeout):
            return None
        deadline = time.monotonic() + timeout
        while True:
            future = client.call_async(request)
            if self.spin_until(future.done, min(RESEND_S, timeout)):
                return future.result()
            client.remove_pending_request(future)
            if time.monotonic() > deadline:
                raise RigError(f"{what}: no answer within {timeout:g} s")


def no_node_message(namespace: str, timeout: float, what: str) -> str:
    return (f"no speed node is running: found no {what} within {timeout:g} s; start one with "
            f"`python -m rig_nodes.nodes.speed_command` (namespace {namespace})")


@contextlib.contextmanager
def ros_session(name: str) -> Iterator[RosSession]:
    from rig_nodes.ros_env import ensure_ros_environment
    ensure_ros_environment()
    session = RosSession(name)
    previous = signal.signal(signal.SIGINT, session.on_sigint)
    try:
        yield session
    finally:
        signal.signal(signal.SIGINT, previous)
        session.close()
