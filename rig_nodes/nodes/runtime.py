"""The one runtime of the rig's nodes: start, parameters, diagnostics, stop.

Every node of the rig (simulator, speed_command, analyzer, recorder,
rerun_bridge, player) is a `RigNode` started by `run`:

* **Environment**: `run` completes the ROS environment (`rig_nodes.ros_env`)
  before ``rclpy.init``, which is where rcl reads it (domain, log directory,
  DDS profile); importing rclpy and the message modules needs none of it, so
  node modules import normally (no import-order tricks).
* **Start-up input** is one line and exit 2: malformed ``--ros-args`` and a
  missing parameter file (rcl's refusal, `rig_nodes.nodes.startup`), a
  parameter file that is not a YAML parameter file, an unknown parameter
  name (with the list of known ones), a bad value (named, with what is allowed).
* **Parameters** come from the node's `Schema` (`rig_nodes.parameters`):
  declared with ROS descriptors (description, ranges, constraints, read-only
  where a change needs a restart), checked at start and on every change by
  the same `Param.validate` the YAML files are checked with; a refused change
  returns ``successful=false`` with the reason, an accepted one of a live
  parameter is handed to `RigNode.apply_parameters`.
* **Diagnostics**: `RigNode.publish_diagnostics` (one status per node, named
  by its fully qualified name).
* **Stop**: SIGINT and SIGTERM set `RigNode.stop` (no KeyboardInterrupt in a
  callback); the node's ``finish`` or ``loop`` decides the exit status. A
  second signal during the clean-up is ignored.

Two shapes of main loop, both in `run`: the executor spins in the main thread
and ``finish(node, signal_name)`` returns the status (nodes driven by their
callbacks); or ``loop(node)`` runs in the main thread while the executor spins
in a second one (the simulator's sample loop, the player's schedule).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Mapping
from typing import Any, TypeVar

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.timer import Timer

from rig_nodes import contract
from rig_nodes.errors import ConfigError, RigError
from rig_nodes.nodes import startup
from rig_nodes.parameters import NUMBER, Param, Schema
from rig_nodes.ros_env import ensure_ros_environment
from rig_nodes.validation import load_yaml

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
#: Parameters every rclpy node declares itself (not part of a schema).
ROS_PARAMETERS = ("use_sim_time", "start_type_description_service")

N = TypeVar("N", bound="RigNode")


def ros_qos(qos: contract.Qos, depth: int | None = None) -> QoSProfile:
    """The contract's QoS as an rclpy profile (``depth`` overrides the contract's)."""
    return QoSProfile(
        depth=qos.depth if depth is None else depth,
        history=HistoryPolicy.KEEP_ALL if qos.history == "keep_all" else HistoryPolicy.KEEP_LAST,
        reliability=(ReliabilityPolicy.BEST_EFFORT if qos.reliability == "best_effort"
                     else ReliabilityPolicy.RELIABLE),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if qos.durability == "transient_local"
                    else DurabilityPolicy.VOLATILE))


def descriptor(param: Param, read_only: bool) -> ParameterDescriptor:
    """What `ros2 param describe` shows: meaning, unit, default, what is allowed, live or
    read-only, and the range of a number with two bounds (rclpy then refuses a value
    outside it itself, "Parameter X out of range Min: a, Max: b, value: v"; the schema's
    check gives the reason for the rest: an open bound, a type, NaN, a relation)."""
    out = ParameterDescriptor(name=param.name, description=param.describe(),
                              additional_constraints=param.allowed(), read_only=read_only,
                              dynamic_typing=True)
    if param.kind == NUMBER and param.low is not None and param.high is not None:
        if param.integer:
            out.integer_range = [IntegerRange(from_value=int(param.low),
                                              to_value=int(param.high), step=0)]
        else:
            out.floating_point_range = [FloatingPointRange(
                from_value=float(param.low), to_value=float(param.high), step=0.0)]
    return out


class Stop:
    """A node's stop request: set once, by SIGINT/SIGTERM (``received``: the signal's name)."""

    def __init__(self) -> None:
        self._event = threading.Event()
        self.received: str | None = None

    def set(self, reason: str) -> None:
        if not self._event.is_set():
            self.received = reason
            self._event.set()

    def is_set(self) -> bool:
        return self._event.is_set()

    def wait(self, timeout: float | None = None) -> bool:
        return self._event.wait(timeout)


class StopSignal:
    """SIGINT/SIGTERM call ``on_stop(signal name)`` instead of raising, so nodes close
    their files and exit 0."""

    def __init__(self, on_stop: Callable[[str], None]):
        self._on_stop = on_stop
        self.received: str | None = None
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._handle)

    def _handle(self, signum: int, _frame: object) -> None:
        self.received = signal.Signals(signum).name
        self._on_stop(self.received)


class RigNode(Node):
    """A node whose parameters are its `Schema`'s; see the module docstring."""

    def __init__(self, schema: Schema, name: str, *, namespace: str | None = "rig",
                 option: Callable[[str], str] = str, **kwargs: Any):
        if namespace is not None:
            kwargs.setdefault("namespace", namespace)
        super().__init__(name, **kwargs)
        self.schema = schema
        #: Set by SIGINT/SIGTERM (`run`); loops and long callbacks end when it is.
        self.stop = Stop()
        self._option = option
        self._diagnostics_pub: Any = None
        self.values = self._declare_parameters(schema)
        self.add_on_set_parameters_callback(self._on_set_parameters)

    # --- parameters --------------------------------------------------------------------
    def _declare_parameters(self, schema: Schema) -> dict[str, Any]:
        overrides = dict(self._parameter_overrides)
        known = set(schema.names()) | set(ROS_PARAMETERS) | set(self._parameters)
        unknown = [n for n in overrides if n not in known and not n.startswith("qos_overrides.")]
        if unknown:
            raise ConfigError(f"{self._option(unknown[0])}: unknown parameter of the "
                              f"{schema.node} node; known: {', '.join(schema.names())}")
        # Declared without ranges first: a bad value is then refused by the schema's
        # check (its message names the parameter, the value and what is allowed),
        # not by rclpy's range check at declaration.
        raw = {p.name: self.declare_parameter(p.name, p.default, ParameterDescriptor(
            description=p.describe(), dynamic_typing=True)).value for p in schema}
        values = {p.name: p.validate(raw[p.name], self._option(p.name)) for p in schema}
        for p in schema:
            self.set_descriptor(p.name, descriptor(p, read_only=not p.live))
        return values

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        changed: dict[str, Any] = {}
        try:
            for param in params:
                if param.name not in self.schema:
                    continue              # use_sim_time and rclpy's own
                changed[param.name] = self.schema[param.name].validate(param.value)
            if changed:
                self.apply_parameters(changed)
        except RigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.values.update(changed)
        if changed:
            self.get_logger().info("parameters set: " + ", ".join(
                f"{k} = {v!r}" for k, v in changed.items()))
        return SetParametersResult(successful=True)

    def apply_parameters(self, changed: Mapping[str, Any]) -> None:
        """Apply checked new values of live parameters; raise RigError to refuse them
        (e.g. a rate the loaded speed limits do not allow). ``self.values`` still has
        the old ones. Nodes with live parameters override this."""

    def replace_timer(self, timer: Timer | None, period_s: float,
                      callback: Callable[[], None], **kwargs: Any) -> Timer:
        """A timer with a new period in place of ``timer`` (a live period parameter)."""
        if timer is not None:
            timer.cancel()
            self.destroy_timer(timer)
        return self.create_timer(period_s, callback, **kwargs)

    # --- diagnostics -------------------------------------------------------------------
    def diagnostics_name(self) -> str:
        return f"{self.get_namespace().rstrip('/')}/{self.get_name()}"

    def publish_diagnostics(self, level: bytes | int, message: str,
                            values: Mapping[str, object], *,
                            stamp: tuple[int, int] | None = None) -> None:
        """One DiagnosticStatus of this node on /diagnostics; ``stamp`` (sec, nanosec)
        defaults to the node clock."""
        if self._diagnostics_pub is None:
            self._diagnostics_pub = self.create_publisher(DiagnosticArray, contract.DIAGNOSTICS,
                                                          ros_qos(contract.RELIABLE_QOS))
        status = DiagnosticStatus(level=level if isinstance(level, bytes) else bytes([level]),
                                  name=self.diagnostics_name(), hardware_id="virtual_rig",
                                  message=message,
                                  values=[KeyValue(key=k, value=str(v)) for k, v in
                                          values.items()])
        msg = DiagnosticArray(status=[status])
        if stamp is None:
            msg.header.stamp = self.get_clock().now().to_msg()
        else:
            msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
        self._diagnostics_pub.publish(msg)


# --- start and stop ---------------------------------------------------------------------

def params_files(argv: Iterable[str]) -> list[str]:
    """The ``--params-file`` arguments of a command line (after ``--ros-args``)."""
    args = list(argv)
    return [args[i + 1] for i, a in enumerate(args[:-1]) if a == "--params-file"]


def check_params_files(argv: Iterable[str]) -> None:
    """Each ``--params-file`` is a YAML mapping read by the rig's bounded reader (rcl
    quietly ignores a binary or non-YAML file); ConfigError naming the file if not."""
    for path in params_files(argv):
        if not os.path.exists(path):
            continue              # rcl says so itself ("Couldn't parse params file")
        content = load_yaml(path, "parameter")
        for node, section in content.items():
            if not isinstance(section, dict) or "ros__parameters" not in section:
                raise ConfigError(f"--params-file {path}: {node!r} has no ros__parameters "
                                  "mapping; a ROS parameter file maps node names (or /**) to "
                                  "{ros__parameters: {name: value}}")


def run(program: str, argv: list[str] | None, factory: Callable[[], N], *,
        finish: Callable[[N, str | None], int] | None = None,
        loop: Callable[[N], int] | None = None,
        tick: Callable[[N], None] | None = None, period: float = 0.1,
        executor: Callable[[], Executor] = SingleThreadedExecutor) -> int:
    """Start the node made by ``factory`` and run it until it ends or a signal stops
    it; the exit status is ``loop``'s or ``finish``'s (0 without them), 2 for bad
    start-up input (one line on stderr)."""
    args = sys.argv if argv is None else argv
    ensure_ros_environment()
    try:
        check_params_files(args)
    except RigError as exc:
        print(f"{program}: error: {exc}", file=sys.stderr, flush=True)
        return 2
    if not startup.init(program, args, signal_handler_options=SignalHandlerOptions.NO):
        return 2
    node: N | None = None

    def on_stop(name: str) -> None:
        if node is not None:
            node.stop.set(name)
    stop = StopSignal(on_stop)
    spin = executor()
    spinner: threading.Thread | None = None
    try:
        node = startup.make_node(program, factory)
        if node is None:
            return 2
        if stop.received:
            node.stop.set(stop.received)
        spin.add_node(node)
        if loop is not None:
            spinner = threading.Thread(target=_spin_quietly, args=(spin,), daemon=True)
            spinner.start()
            return loop(node)
        while not node.stop.is_set():
            spin.spin_once(timeout_sec=period)
            if tick is not None:
                tick(node)
        return finish(node, node.stop.received) if finish is not None else 0
    except RigError as exc:
        print(f"{program}: error: {exc}", file=sys.stderr, flush=True)
        return 2
    except ExternalShutdownException:
        return 0
    finally:
        # A second Ctrl-C must not interrupt the clean-up (half-destroyed nodes crash).
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if spinner is None:
            # The main thread spun: no new callbacks start. Let the ones a multi-threaded
            # executor has handed to its threads end before the executor's guard condition,
            # which each triggers at its end, is destroyed by shutdown().
            pool = getattr(spin, "_executor", None)
            if pool is not None:
                pool.shutdown(wait=True)
        spin.shutdown(timeout_sec=5.0)
        if spinner is not None:
            spinner.join(timeout=5.0)
        # The context first (as rclpy's own signal handler does): what an executor thread
        # still holds then fails quietly instead of meeting a half-destroyed node.
        rclpy.try_shutdown()
        if node is not None:
            node.destroy_node()


def _spin_quietly(executor: Executor) -> None:
    """The callback thread of a node with its own loop; a shutdown ends it."""
    from rclpy._rclpy_pybind11 import RCLError
    try:
        executor.spin()
    except (ExternalShutdownException, RCLError):
        pass
