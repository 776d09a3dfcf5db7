"""YAML launch files (the ros2 launch YAML frontend) read into a `LaunchDescription`.

A faithful subset of ``launch_yaml`` + ``launch_ros``: the same file works
with ``ros2 launch`` in a full ROS 2 install. A file is a mapping with one
key, ``launch``, holding a list of actions; each action is a one-key mapping
``{type: {attribute: value, ...}}``:

``arg``       name, default, description, choice: [{value}]
``let``       name, value
``node``      pkg, exec, name, namespace, param: [{from} | {name, value} |
              {name, param: [...]}], remap: [{from, to}], args, ros_args,
              output (screen | log | both), env: [{name, value}], cwd,
              on_exit (shutdown), sigterm_timeout, sigkill_timeout
``executable``  cmd, name, cwd, env, output, on_exit, sigterm_timeout,
              sigkill_timeout (a plain process, no ROS arguments)
``group``     children, scoped (default true), forwarding (default true),
              keep: [{name, value}]
``push-ros-namespace``  namespace (relative ones nest; popped at the end of
              a scoped group)
``include``   file, arg: [{name, value}] (YAML launch files only)
``set_env`` / ``unset_env``  name (, value) for the processes started after it

Every action also takes ``if`` / ``unless`` (``true``/``false``/``1``/``0``
after substitution). Substitutions: see `rig_nodes.launch.substitutions`.

Everything is evaluated while reading, in file order, like launch's
visitor does for these actions: command-line arguments are set first,
``arg`` keeps a value that is already set (command line, include ``arg``,
an earlier ``let``) and otherwise takes its default, and an include shares
the scope of the action that includes it (wrap it in a ``group`` to scope
it). A relative ``include`` file or parameter file is relative to the
working directory, as in ros2 launch: write ``$(dirname)/...`` for paths
next to the launch file.

Unlike ros2 launch, which ignores them, command-line arguments that no
``arg`` declares are an error (they are nearly always typos), and so are
all attributes and actions outside this subset, each named with its file
and line.
"""

from __future__ import annotations

import os
import re
import shlex
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from rig_nodes.errors import ConfigError
from rig_nodes.launch.description import (
    OUTPUT_MODES,
    LaunchArgument,
    LaunchDescription,
    NodeSpec,
    Param,
    ParamFile,
    ParamValue,
    ProcessSpec,
    check_param_value,
    guess_param_value,
)
from rig_nodes.launch.packages import find_package_share, node_module
from rig_nodes.launch.substitutions import SubstitutionContext, substitute
from rig_nodes.launch.yaml_tree import YNode, load_yaml_tree

CONDITIONS = ("if", "unless")
#: action type -> (required attributes, optional attributes)
ACTIONS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "arg": (("name",), ("default", "description", "choice")),
    "let": (("name", "value"), ()),
    "node": (("exec",), ("pkg", "name", "namespace", "param", "remap", "args", "ros_args",
                         "output", "env", "cwd", "on_exit", "sigterm_timeout",
                         "sigkill_timeout")),
    "executable": (("cmd",), ("name", "cwd", "env", "output", "on_exit", "sigterm_timeout",
                              "sigkill_timeout")),
    "group": (("children",), ("scoped", "forwarding", "keep")),
    "push-ros-namespace": (("namespace",), ()),
    "push_ros_namespace": (("namespace",), ()),
    "include": (("file",), ("arg",)),
    "set_env": (("name", "value"), ()),
    "unset_env": (("name",), ()),
}
#: Real ros2 launch vocabulary outside the subset: named as such in errors.
NOT_IMPLEMENTED_ACTIONS = (
    "append_env", "prepend_env", "replace_env", "reset_env", "timer", "log", "for",
    "reset", "set_parameter", "set_parameters_from_file", "set_remap", "set_use_sim_time",
    "set_ros_log_dir", "node_container", "composable_node", "load_composable_node",
    "lifecycle_node", "ros_timer", "opaque_function")
NOT_IMPLEMENTED_ATTRIBUTES = (
    "launch-prefix", "launch_prefix", "respawn", "respawn_delay", "respawn_max_retries",
    "shell", "emulate_tty", "exec_name", "node-name", "allow_substs", "type",
    "log_cmd", "cached_output")

_NODE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_NAMESPACE = re.compile(r"^/$|^(/[A-Za-z_][A-Za-z0-9_]*)+$")
_PARAM_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")
_ARG_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_-]*$")
MAX_INCLUDE_DEPTH = 32


def read_launch_file(path: str | Path, arguments: Mapping[str, str] | None = None,
                     environ: Mapping[str, str] | None = None) -> LaunchDescription:
    """Read a YAML launch file with command-line ``arguments`` (``name -> value``).

    ``environ`` is what ``$(env)`` and the ament index see (default: os.environ).
    Raises ConfigError naming the file, line, field and value of the first problem.
    """
    arguments = dict(arguments or {})
    for name, value in arguments.items():
        if not _ARG_NAME.match(name) or not isinstance(value, str):
            raise ConfigError(f"launch argument {name!r} = {value!r}: names are letters, "
                              "digits, _ and -; values are strings")
    reader = _Reader(dict(os.environ if environ is None else environ))
    scope = _Scope(variables=dict(arguments), env={}, ros_namespace=None)
    reader.read_file(Path(path), scope)
    undeclared = [name for name in arguments if name not in reader.arguments]
    if undeclared:
        declared = ", ".join(reader.arguments) or "none"
        raise ConfigError(f"launch argument {undeclared[0]}:={arguments[undeclared[0]]!r}: "
                          f"{path} does not declare it (its arguments: {declared})")
    return LaunchDescription(Path(path), tuple(reader.arguments.values()),
                             tuple(reader.processes))


def parse_launch_arguments(tokens: list[str]) -> dict[str, str]:
    """``["a:=1", "b:=x"]`` (the command line's form) -> ``{"a": "1", "b": "x"}``."""
    out: dict[str, str] = {}
    for token in tokens:
        name, sep, value = token.partition(":=")
        if not sep or not _ARG_NAME.match(name):
            raise ConfigError(f"launch argument {token!r}: must be name:=value (name of "
                              "letters, digits, _ and -)")
        out[name] = value
    return out


@dataclass
class _Scope:
    variables: dict[str, str]
    env: dict[str, str | None]            # set_env / unset_env for processes after it
    ros_namespace: str | None

    def copy(self) -> _Scope:
        return _Scope(dict(self.variables), dict(self.env), self.ros_namespace)


@dataclass
class _Reader:
    environ: dict[str, str]
    arguments: dict[str, LaunchArgument] = field(default_factory=dict)
    processes: list[ProcessSpec] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)       # include stack
    node_sources: dict[str, str] = field(default_factory=dict)   # fqn -> file:line

    # --- files and actions ---------------------------------------------------------------
    def read_file(self, path: Path, scope: _Scope) -> None:
        absolute = Path(os.path.abspath(path))
        if absolute in self.files:
            raise ConfigError(f"{path}: included again from inside itself (include chain: "
                              f"{' -> '.join(map(str, self.files + [absolute]))})")
        if len(self.files) >= MAX_INCLUDE_DEPTH:
            raise ConfigError(f"{path}: includes nested deeper than {MAX_INCLUDE_DEPTH}")
        if path.suffix not in (".yaml", ".yml"):
            raise ConfigError(f"launch file {str(path)!r}: rig launch reads YAML launch files "
                              "(.yaml, .yml) only")
        tree = load_yaml_tree(path)
        if not tree.is_mapping() or list(tree.value) != ["launch"]:
            keys = list(tree.value) if tree.is_mapping() else tree.plain()
            raise ConfigError(f"{tree.where}: top level = {keys!r}: a launch file is a "
                              "mapping with the single key 'launch'")
        actions = tree.value["launch"]
        if not actions.is_sequence():
            raise ConfigError(f"{actions.where}: launch = {actions.plain()!r}: must be a "
                              "list of actions")
        self.files.append(absolute)
        try:
            self.actions(actions, scope, "launch")
        finally:
            self.files.pop()

    def actions(self, items: YNode, scope: _Scope, path: str) -> None:
        for i, item in enumerate(items.value):
            self.action(item, scope, f"{path}[{i}]")

    def action(self, item: YNode, scope: _Scope, path: str) -> None:
        if not item.is_mapping() or len(item.value) != 1:
            raise ConfigError(f"{item.where}: {path} = {item.plain()!r}: an action is a "
                              "mapping with one key, its type (e.g. node: {...})")
        kind, body = next(iter(item.value.items()))
        path = f"{path}.{kind}"
        if kind not in ACTIONS:
            if kind in NOT_IMPLEMENTED_ACTIONS:
                raise ConfigError(f"{item.where}: {path}: the ros2 launch action {kind!r} is "
                                  f"not implemented by rig launch (it implements: "
                                  f"{', '.join(ACTIONS)})")
            raise ConfigError(f"{item.where}: {path}: unknown action {kind!r} (rig launch "
                              f"implements: {', '.join(ACTIONS)})")
        self.check_attributes(kind, body, path)
        if not self.condition_holds(body, scope, path):
            return
        # push-ros-namespace and its alias push_ros_namespace share one handler.
        getattr(self, "do_" + kind.replace("-", "_"))(body, scope, path)

    def check_attributes(self, kind: str, body: YNode, path: str) -> None:
        required, optional = ACTIONS[kind]
        if not body.is_mapping():
            raise ConfigError(f"{body.where}: {path} = {body.plain()!r}: must be a mapping of "
                              f"attributes ({', '.join(required + optional)})")
        allowed = required + optional + CONDITIONS
        for key in body.value:
            if key in allowed:
                continue
            if key in NOT_IMPLEMENTED_ATTRIBUTES:
                raise ConfigError(f"{body.key_where(key)}: {path}.{key}: the ros2 launch "
                                  f"attribute {key!r} is not implemented by rig launch "
                                  f"(allowed here: {', '.join(allowed)})")
            raise ConfigError(f"{body.key_where(key)}: {path}.{key}: unknown attribute "
                              f"(allowed here: {', '.join(allowed)})")
        for key in required:
            if key not in body.value:
                raise ConfigError(f"{body.where}: {path}: missing attribute {key!r} "
                                  f"(required: {', '.join(required)})")

    def condition_holds(self, body: YNode, scope: _Scope, path: str) -> bool:
        holds = True
        for key in CONDITIONS:
            if key in body.value:
                value = self.boolean(body, key, scope, path)
                holds = holds and (value if key == "if" else not value)
        return holds

    # --- actions -------------------------------------------------------------------------
    def do_arg(self, body: YNode, scope: _Scope, path: str) -> None:
        name = self.name(body, scope, path)
        default = self.text(body, "default", scope, path)
        # As in DeclareLaunchArgument.parse: description and choices are not substituted.
        description = self.raw(body, "description", path) or ""
        choices = tuple(self.raw(entry, "value", f"{path}.choice[{i}]", required=True)
                        for i, entry in enumerate(self.entries(body, "choice", path, ("value",))))
        if name in scope.variables:
            value = scope.variables[name]
        elif default is not None:
            value = default
        else:
            raise ConfigError(f"{body.where}: launch argument {name!r} has no default and was "
                              f"not given: pass {name}:=VALUE"
                              + (f" ({description})" if description else ""))
        if choices and value not in choices:
            raise ConfigError(f"{body.where}: launch argument {name} = {value!r}: must be one "
                              f"of {', '.join(choices)}")
        scope.variables[name] = value
        self.arguments[name] = LaunchArgument(name, value, default, description, choices,
                                              body.where)

    def do_let(self, body: YNode, scope: _Scope, path: str) -> None:
        name = self.name(body, scope, path)
        scope.variables[name] = self.text(body, "value", scope, path, required=True)

    def do_set_env(self, body: YNode, scope: _Scope, path: str) -> None:
        scope.env[self.text(body, "name", scope, path, required=True)] = \
            self.text(body, "value", scope, path, required=True)

    def do_unset_env(self, body: YNode, scope: _Scope, path: str) -> None:
        scope.env[self.text(body, "name", scope, path, required=True)] = None

    def do_push_ros_namespace(self, body: YNode, scope: _Scope, path: str) -> None:
        pushed = self.text(body, "namespace", scope, path, required=True)
        scope.ros_namespace = self.namespace(prefix_namespace(scope.ros_namespace, pushed),
                                             body, path)

    def do_group(self, body: YNode, scope: _Scope, path: str) -> None:
        scoped = self.boolean(body, "scoped", scope, path, default=True)
        forwarding = self.boolean(body, "forwarding", scope, path, default=True)
        keep = {self.text(e, "name", scope, f"{path}.keep[{i}]", required=True):
                self.text(e, "value", scope, f"{path}.keep[{i}]", required=True)
                for i, e in enumerate(self.entries(body, "keep", path, ("name", "value")))}
        children = body.value["children"]
        if not children.is_sequence():
            raise ConfigError(f"{children.where}: {path}.children = {children.plain()!r}: must "
                              "be a list of actions")
        if not scoped:
            scope.variables.update(keep)
            self.actions(children, scope, f"{path}.children")
            return
        if forwarding:
            inner = scope.copy()
            inner.variables.update(keep)
        else:   # a fresh scope: only what `keep` names, the process environment as it started
            inner = _Scope(variables=keep, env={}, ros_namespace=None)
        self.actions(children, inner, f"{path}.children")

    def do_include(self, body: YNode, scope: _Scope, path: str) -> None:
        file = self.text(body, "file", scope, path, required=True)
        if Path(file).suffix not in (".yaml", ".yml"):
            raise ConfigError(f"{body.key_where('file')}: {path}.file = {file!r}: rig launch "
                              "includes YAML launch files (.yaml, .yml) only")
        for i, entry in enumerate(self.entries(body, "arg", path, ("name", "value"))):
            where = f"{path}.arg[{i}]"
            scope.variables[self.name(entry, scope, where)] = \
                self.text(entry, "value", scope, where, required=True)
        try:
            self.read_file(Path(file), scope)
        except ConfigError as exc:
            raise ConfigError(f"{exc} (included from {body.where})") from None

    def do_node(self, body: YNode, scope: _Scope, path: str) -> None:
        package = self.text(body, "pkg", scope, path)
        executable = self.text(body, "exec", scope, path, required=True)
        if package is None:
            raise ConfigError(f"{body.where}: {path}: missing attribute 'pkg': rig launch "
                              "starts package executables only (pkg + exec)")
        try:
            node_module(package, executable)
        except ValueError as exc:
            raise ConfigError(f"{body.key_where('exec')}: {path} pkg = {package!r}, exec = "
                              f"{executable!r}: {exc}") from None
        name = self.text(body, "name", scope, path)
        if name is not None and not _NODE_NAME.match(name):
            raise ConfigError(f"{body.key_where('name')}: {path}.name = {name!r}: a node name "
                              "is letters, digits and _, not starting with a digit")
        namespace = prefix_namespace(scope.ros_namespace, self.text(body, "namespace", scope,
                                                                    path))
        if namespace is not None:
            namespace = self.namespace(namespace, body, path)
        cwd = self.text(body, "cwd", scope, path)
        node = NodeSpec(
            package=package, executable=executable, name=name, namespace=namespace,
            params=tuple(self.params(body, scope, path, cwd)),
            remaps=tuple((self.text(e, "from", scope, f"{path}.remap[{i}]", required=True),
                          self.text(e, "to", scope, f"{path}.remap[{i}]", required=True))
                         for i, e in enumerate(self.entries(body, "remap", path,
                                                            ("from", "to")))),
            args=tuple(self.words(body, "args", scope, path)),
            ros_args=tuple(self.words(body, "ros_args", scope, path)))
        if node.fqn is not None:
            if node.fqn in self.node_sources:
                raise ConfigError(f"{body.where}: {path}: a second node named {node.fqn} "
                                  f"(the first is at {self.node_sources[node.fqn]})")
            self.node_sources[node.fqn] = body.where
        self.add_process(body, scope, path, label=name or executable, node=node, cwd=cwd)

    def do_executable(self, body: YNode, scope: _Scope, path: str) -> None:
        cmd = self.words(body, "cmd", scope, path)
        if not cmd:
            raise ConfigError(f"{body.key_where('cmd')}: {path}.cmd: empty command")
        name = self.text(body, "name", scope, path)
        self.add_process(body, scope, path, label=name or Path(cmd[0]).name, cmd=tuple(cmd),
                         cwd=self.text(body, "cwd", scope, path))

    def add_process(self, body: YNode, scope: _Scope, path: str, *, label: str,
                    cwd: str | None, node: NodeSpec | None = None,
                    cmd: tuple[str, ...] = ()) -> None:
        env = dict(scope.env)
        for i, entry in enumerate(self.entries(body, "env", path, ("name", "value"))):
            where = f"{path}.env[{i}]"
            env[self.text(entry, "name", scope, where, required=True)] = \
                self.text(entry, "value", scope, where, required=True)
        output = self.text(body, "output", scope, path) or "log"
        if output not in OUTPUT_MODES:
            raise ConfigError(f"{body.key_where('output')}: {path}.output = {output!r}: must be "
                              f"one of {', '.join(OUTPUT_MODES)}")
        on_exit = self.text(body, "on_exit", scope, path)
        if on_exit not in (None, "shutdown"):
            raise ConfigError(f"{body.key_where('on_exit')}: {path}.on_exit = {on_exit!r}: "
                              "only 'shutdown' is supported (as in ros2 launch)")
        taken = {spec.label for spec in self.processes}
        unique, n = label, 1
        while unique in taken:
            n += 1
            unique = f"{label}-{n}"
        self.processes.append(ProcessSpec(
            label=unique, source=body.where, node=node, cmd=cmd, env=env, cwd=cwd,
            output=output, on_exit_shutdown=on_exit == "shutdown",
            sigterm_timeout=self.seconds(body, "sigterm_timeout", path),
            sigkill_timeout=self.seconds(body, "sigkill_timeout", path)))

    # --- parameters ----------------------------------------------------------------------
    def params(self, body: YNode, scope: _Scope, path: str, cwd: str | None) -> list[Param]:
        out: list[Param] = []
        for i, entry in enumerate(self.entries(body, "param", path, ("from", "name", "value",
                                                                     "param"))):
            where = f"{path}.param[{i}]"
            if "from" in entry.value:
                if set(entry.value) != {"from"}:
                    raise ConfigError(f"{entry.where}: {where}: 'from' (a parameter file) takes "
                                      "no other attribute")
                file = Path(self.text(entry, "from", scope, where, required=True))
                absolute = file if file.is_absolute() else Path(cwd or os.getcwd()) / file
                out.append(ParamFile(absolute, entry.key_where("from")))
            else:
                out.extend(self.named_params(entry, scope, where, prefix=""))
        return out

    def named_params(self, entry: YNode, scope: _Scope, where: str,
                     prefix: str) -> list[ParamValue]:
        if "name" not in entry.value:
            raise ConfigError(f"{entry.where}: {where}: a parameter needs 'from' (a file) or "
                              "'name' with 'value' or nested 'param'")
        name = prefix + self.text(entry, "name", scope, where, required=True)
        if not _PARAM_NAME.match(name):
            raise ConfigError(f"{entry.key_where('name')}: {where}.name = {name!r}: parameter "
                              "names are dot-separated words of letters, digits and _")
        if ("value" in entry.value) == ("param" in entry.value):
            raise ConfigError(f"{entry.where}: {where} ({name}): give either 'value' or nested "
                              "'param', not both or neither")
        if "param" in entry.value:
            out = []
            for j, sub in enumerate(self.entries(entry, "param", where, ("name", "value",
                                                                         "param"))):
                out.extend(self.named_params(sub, scope, f"{where}.param[{j}]", f"{name}."))
            return out
        node = entry.value["value"]
        try:
            value = self.param_value(node, scope, f"{where}.value")
        except ValueError as exc:
            raise ConfigError(f"{node.where}: {where}.value ({name}) = {node.plain()!r}: "
                              f"{exc}") from None
        return [ParamValue(name, value, node.where)]

    def param_value(self, node: YNode, scope: _Scope, field_path: str):
        """Strings are read as YAML after substitution (launch_ros's rule); lists item-wise."""
        if isinstance(node.value, str):
            return guess_param_value(substitute(node.value, self.context(scope), node.where,
                                                field_path))
        if node.is_sequence():
            items = [self.param_value(item, scope, f"{field_path}[{k}]")
                     for k, item in enumerate(node.value)]
            return check_param_value(items)
        return check_param_value(node.plain())

    # --- attribute helpers ---------------------------------------------------------------
    def context(self, scope: _Scope) -> SubstitutionContext:
        environ = dict(self.environ)
        for key, value in scope.env.items():
            if value is None:
                environ.pop(key, None)
            else:
                environ[key] = value
        return SubstitutionContext(
            variables=scope.variables, environ=environ, launch_file=self.files[-1],
            find_package_share=lambda package: find_package_share(package, environ))

    def raw(self, body: YNode, key: str, path: str, required: bool = False) -> str | None:
        """A string attribute as written (no substitutions)."""
        node = body.value.get(key) if body.is_mapping() else None
        if node is None:
            if required:
                raise ConfigError(f"{body.where}: {path}: missing attribute {key!r}")
            return None
        if not isinstance(node.value, str):
            raise ConfigError(f"{node.where}: {path}.{key} = {node.plain()!r}: must be a string "
                              "(quote it in YAML, e.g. \"5.0\")")
        return node.value

    def text(self, body: YNode, key: str, scope: _Scope, path: str,
             required: bool = False) -> str | None:
        """A string attribute with its substitutions evaluated."""
        text = self.raw(body, key, path, required)
        if text is None:
            return None
        return substitute(text, self.context(scope), body.value[key].where, f"{path}.{key}")

    def name(self, body: YNode, scope: _Scope, path: str) -> str:
        name = self.text(body, "name", scope, path, required=True)
        if not _ARG_NAME.match(name):
            raise ConfigError(f"{body.key_where('name')}: {path}.name = {name!r}: names are "
                              "letters, digits, _ and -")
        return name

    def words(self, body: YNode, key: str, scope: _Scope, path: str) -> list[str]:
        text = self.text(body, key, scope, path)
        if text is None:
            return []
        try:
            return shlex.split(text)
        except ValueError as exc:
            raise ConfigError(f"{body.key_where(key)}: {path}.{key} = {text!r}: {exc}") from None

    def boolean(self, body: YNode, key: str, scope: _Scope, path: str,
                default: bool | None = None) -> bool:
        node = body.value.get(key)
        if node is None:
            return bool(default)
        if isinstance(node.value, bool) and key not in CONDITIONS:
            return node.value
        text = self.text(body, key, scope, path)
        if text.lower() in ("true", "1"):
            return True
        if text.lower() in ("false", "0"):
            return False
        raise ConfigError(f"{node.where}: {path}.{key} = {text!r}: must be true, false, 1 or 0")

    def seconds(self, body: YNode, key: str, path: str) -> float | None:
        node = body.value.get(key)
        if node is None:
            return None
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not 0 <= value < float("inf"):
            raise ConfigError(f"{node.where}: {path}.{key} = {node.plain()!r}: must be a "
                              "number of seconds >= 0")
        return float(value)

    def entries(self, body: YNode, key: str, path: str,
                allowed: tuple[str, ...]) -> list[YNode]:
        """A list attribute of mappings (param, remap, env, ...), keys checked."""
        node = body.value.get(key)
        if node is None:
            return []
        # Empty lists too: launch_yaml cannot read them (it looks at the first item).
        if not node.is_sequence() or not node.value or \
                not all(e.is_mapping() for e in node.value):
            raise ConfigError(f"{node.where}: {path}.{key} = {node.plain()!r}: must be a "
                              f"non-empty list of mappings with keys {', '.join(allowed)}")
        for i, entry in enumerate(node.value):
            for k in entry.value:
                if k not in allowed:
                    what = ("the ros2 launch attribute is not implemented by rig launch"
                            if k in NOT_IMPLEMENTED_ATTRIBUTES else "unknown key")
                    raise ConfigError(f"{entry.key_where(k)}: {path}.{key}[{i}].{k}: {what} "
                                      f"(allowed: {', '.join(allowed)})")
        return node.value

    def namespace(self, namespace: str, body: YNode, path: str) -> str:
        if not _NAMESPACE.match(namespace):
            raise ConfigError(f"{body.where}: {path}: namespace {namespace!r}: must be / or "
                              "/-separated words of letters, digits and _ (not starting with a "
                              "digit), without a trailing /")
        return namespace


def prefix_namespace(base: str | None, namespace: str | None) -> str | None:
    """launch_ros's rule: an absolute namespace stands alone, a relative one nests in ``base``."""
    if namespace is None:
        return base
    if namespace.startswith("/") or base is None:
        joined = namespace
    else:
        joined = base.rstrip("/") + "/" + namespace
    return joined if joined.startswith("/") else "/" + joined
