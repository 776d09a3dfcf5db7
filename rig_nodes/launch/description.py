"""A launch file after reading: the processes to start, fully resolved.

Every substitution and condition has been evaluated by the frontend
(`rig_nodes.launch.frontend`); what is left is data: which nodes, with which
names, namespaces, parameters and remappings, and how to stop them. `argv`
turns a process into its command line, with the ROS arguments in the order
launch_ros gives them; `problems` lists what would stop a process from
starting (missing module or parameter file) without starting anything.

No ROS import here.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rig_nodes.launch.packages import node_module

#: Output modes of ros2 launch's ``output`` attribute. ``log``: only stderr
#: reaches the screen (as in ros2 launch, where rclpy's logs are on stderr).
OUTPUT_MODES = ("screen", "log", "both")


@dataclass(frozen=True)
class LaunchArgument:
    name: str
    value: str
    default: str | None
    description: str
    choices: tuple[str, ...]
    source: str                      # file:line of the `arg`


@dataclass(frozen=True)
class ParamFile:
    path: Path
    source: str


@dataclass(frozen=True)
class ParamValue:
    name: str
    value: bool | int | float | str | tuple    # a ROS parameter type (tuples: arrays)
    source: str


Param = ParamFile | ParamValue


@dataclass(frozen=True)
class NodeSpec:
    """What a ``node`` action says, resolved (launch_ros Node attributes)."""

    package: str
    executable: str
    name: str | None                 # None: the node's own default name
    namespace: str | None            # absolute, or None: the node's own default
    params: tuple[Param, ...] = ()
    remaps: tuple[tuple[str, str], ...] = ()
    args: tuple[str, ...] = ()
    ros_args: tuple[str, ...] = ()

    @property
    def module(self) -> str:
        return node_module(self.package, self.executable)

    @property
    def fqn(self) -> str | None:
        """Fully qualified node name, when the launch file fixes it (readiness needs it)."""
        if self.name is None or self.namespace is None:
            return None
        return f"{self.namespace.rstrip('/')}/{self.name}"

    def ros_arguments(self) -> list[str]:
        """``--ros-args -r __node:=... -r __ns:=... --params-file F -p n:=v -r a:=b``."""
        out: list[str] = []
        if self.name is not None:
            out += ["-r", f"__node:={self.name}"]
        if self.namespace is not None:
            out += ["-r", f"__ns:={self.namespace}"]
        # Files and single values in the launch file's order: rcl applies them in
        # order, so a later one overrides an earlier one.
        for param in self.params:
            if isinstance(param, ParamFile):
                out += ["--params-file", str(param.path)]
            else:
                value = typed_value(self.module, param.name, param.value)
                out += ["-p", f"{param.name}:={ros_param_text(value)}"]
        for source, target in self.remaps:
            out += ["-r", f"{source}:={target}"]
        return ["--ros-args", *out] if out else []


@dataclass(frozen=True)
class ProcessSpec:
    """One process to start: a ``node`` or an ``executable`` action."""

    label: str                        # unique; output lines are prefixed "[label] "
    source: str                       # file:line of the action
    node: NodeSpec | None = None
    cmd: tuple[str, ...] = ()         # `executable` actions only
    env: Mapping[str, str | None] = field(default_factory=dict)   # None: unset it
    cwd: str | None = None
    output: str = "log"
    on_exit_shutdown: bool = False
    sigterm_timeout: float | None = None   # None: the launcher's default
    sigkill_timeout: float | None = None

    def argv(self, python: str) -> list[str]:
        if self.node is None:
            return list(self.cmd)
        node = self.node
        argv = [python, "-m", node.module, *node.args]
        if node.ros_args:
            argv += ["--ros-args", *node.ros_args]
        return argv + node.ros_arguments()

    def problems(self) -> list[str]:
        """What would make this process fail at once (checked without starting it)."""
        found = []
        if self.node is not None:
            try:
                module = self.node.module
            except ValueError as exc:
                return [f"{self.source}: {self.label}: {exc}"]
            if importlib.util.find_spec(module) is None:
                found.append(f"{self.source}: {self.label}: module {module} (pkg "
                             f"{self.node.package}, exec {self.node.executable}) does not exist")
            found += node_param_problems(self.label, self.node)
            for param in self.node.params:
                if isinstance(param, ParamFile) and not param.path.is_file():
                    found.append(f"{param.source}: {self.label}: parameter file "
                                 f"{str(param.path)!r} does not exist")
        return found


@dataclass(frozen=True)
class LaunchDescription:
    file: Path
    arguments: tuple[LaunchArgument, ...]
    processes: tuple[ProcessSpec, ...]

    def problems(self) -> list[str]:
        return [p for spec in self.processes for p in spec.problems()]

    def process(self, label: str) -> ProcessSpec:
        for spec in self.processes:
            if spec.label == label:
                return spec
        raise KeyError(f"no process {label!r} (processes: "
                       f"{', '.join(s.label for s in self.processes)})")


# --- parameter values --------------------------------------------------------------------

def _schema_of(module: str):
    from rig_nodes.contract import NODE_MODULES
    from rig_nodes.parameters import NODE_PARAMETERS
    node = NODE_MODULES.get(module)
    return NODE_PARAMETERS.get(node) if node else None


def typed_value(module: str, name: str, value: Any) -> Any:
    """A value typed as the rig node's schema says (a number given as text, e.g. a launch
    argument ``duration:=1e3``, which YAML 1.1 reads as a string, becomes the number):
    rcl ignores a string override of a parameter its file gives as a number."""
    schema = _schema_of(module)
    param = schema.params.get(name) if schema is not None else None
    if param is not None and param.kind == "number" and isinstance(value, str):
        try:
            number = float(value)
        except ValueError:
            return value
        return int(number) if param.integer and number.is_integer() else number
    return value


def node_param_problems(label: str, node: NodeSpec) -> list[str]:
    """The launch file's parameter values of a rig node checked by its schema (the node
    would refuse them at start, after the launch had started the others)."""
    from rig_nodes.errors import RigError
    schema = _schema_of(node.module)
    if schema is None:
        return []
    found = []
    for param in node.params:
        if isinstance(param, ParamFile) or param.name == "use_sim_time":
            continue
        try:
            schema.check_names([param.name])
            schema[param.name].validate(typed_value(node.module, param.name, param.value))
        except RigError as exc:
            found.append(f"{param.source}: {label}: {exc}")
    return found


def guess_param_value(text: str) -> bool | int | float | str | tuple:
    """A string from a launch file read as YAML, as launch_ros does (``"3.0"`` is a double).

    Raises ValueError when the YAML is not a ROS parameter value (a mapping,
    or a list of mixed types).
    """
    try:
        value = yaml.safe_load(text) if text else ""
    except yaml.YAMLError:
        return text           # not YAML at all: a string (launch_ros would refuse it)
    if value is None:
        return text           # "~" or "null": keep the words, ROS has no null parameter
    return check_param_value(value)


def check_param_value(value: Any) -> bool | int | float | str | tuple:
    """``value`` if it is a ROS parameter value; lists become tuples."""
    if isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (list, tuple)):
        if not value:
            raise ValueError("an empty list has no ROS parameter type")
        kind = type(value[0])
        if kind not in (bool, int, float, str) or any(type(v) is not kind for v in value):
            raise ValueError("a list parameter needs items of one type (bool, int, float "
                             f"or string), got {list(value)!r}")
        return tuple(value)
    raise ValueError(f"not a ROS parameter value (a {type(value).__name__}); use nested "
                     "`param` entries for a group of parameters")


def ros_param_text(value: bool | int | float | str | tuple) -> str:
    """The YAML text of ``-p name:=<text>`` that rcl reads back as ``value``.

    Strings are written bare when YAML reads them back as the same string
    (``lumped``, ``/rig/probes``), double-quoted otherwise (``""``,
    ``"true"``, ``"3.0"``), so they stay strings.
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        text = repr(value)
        mantissa, e, exponent = text.partition("e")
        # YAML 1.1 (PyYAML, launch_ros) reads 1e-05 as a string: it needs "1.0e-05".
        return text if "." in mantissa or not e else f"{mantissa}.0e{exponent}"
    if isinstance(value, str):
        return value if _plain_string(value) else _double_quoted(value)
    # In a flow list, a bare string could hold a ',' or ']': quote every one.
    return "[" + ", ".join(_double_quoted(v) if isinstance(v, str) else ros_param_text(v)
                           for v in value) + "]"


def _double_quoted(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _plain_string(text: str) -> bool:
    """Safe to write without quotes: YAML 1.1 reads it as this very string, and rcl,
    which also takes C number syntax (1e-5, inf), cannot read it as a number."""
    try:
        float(text)
        return False
    except ValueError:
        pass
    try:
        return text.strip() == text and yaml.safe_load(text) == text
    except yaml.YAMLError:
        return False
