"""YAML launch files -> processes: actions, scoping, command lines, and errors with file:line."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
import yaml

from rig_nodes.errors import ConfigError
from rig_nodes.launch import ParamFile, ParamValue, parse_launch_arguments, read_launch_file
from rig_nodes.launch.description import guess_param_value, ros_param_text
from rig_nodes.paths import REPO_ROOT

PY = "/venv/bin/python"
ENV = {"RIG_TEST_HOME": "/home/op"}


def write(tmp_path: Path, text: str, name: str = "test.launch.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).lstrip("\n"))
    return path


def read(path: Path, **args: str):
    return read_launch_file(path, args, environ=ENV)


def error(path: Path, **args: str) -> str:
    with pytest.raises(ConfigError) as info:
        read(path, **args)
    return str(info.value)


def ros_args_of(spec) -> list[str]:
    argv = spec.argv(PY)
    return argv[argv.index("--ros-args") + 1:]


def test_node_command_line_is_launch_ros_order(tmp_path):
    path = write(tmp_path, """
        launch:
        - node:
            pkg: rig_bringup
            exec: simulator
            name: sim
            namespace: /rig
            args: --flag "two words"
            param:
            - from: /abs/simulator.yaml
            - {name: realtime, value: false}
            - {name: duration_s, value: 12.5}
            - from: relative.yaml
            - {name: model, value: fe}
            remap:
            - {from: probes, to: /other/probes}
        """)
    (spec,) = read(path).processes
    assert spec.label == "sim" and spec.node.fqn == "/rig/sim"
    assert spec.argv(PY) == [
        PY, "-m", "rig_nodes.nodes.simulator", "--flag", "two words", "--ros-args",
        "-r", "__node:=sim", "-r", "__ns:=/rig",
        "--params-file", "/abs/simulator.yaml", "-p", "realtime:=false",
        "-p", "duration_s:=12.5", "--params-file", str(Path.cwd() / "relative.yaml"),
        "-p", "model:=fe", "-r", "probes:=/other/probes"]


def test_parameter_values_reach_the_node_with_their_types(tmp_path):
    """Each -p text read back as YAML (what rcl does) is the value launch_ros would set."""
    path = write(tmp_path, """
        launch:
        - arg: {name: rate, default: "2.0"}
        - node:
            pkg: rig_bringup
            exec: recorder
            param:
            - {name: a_double, value: $(var rate)}
            - {name: an_int, value: 7}
            - {name: a_bool_text, value: "true"}
            - {name: a_string, value: lumped}
            - {name: empty, value: ""}
            - {name: a_number_as_text, value: "'3.0'"}
            - {name: small, value: 1.0e-5}
            - {name: topics, value: [/rig/probes, $(var rate)x, "a, b"]}
            - {name: group, param: [{name: inner, value: 1}, {name: deeper, param: [{name: x, value: "y"}]}]}
        """)
    (spec,) = read(path).processes
    params = spec.node.params
    assert [p.name for p in params] == ["a_double", "an_int", "a_bool_text", "a_string", "empty",
                                         "a_number_as_text", "small", "topics", "group.inner",
                                         "group.deeper.x"]
    expected = [2.0, 7, True, "lumped", "", "3.0", 1e-5, ["/rig/probes", "2.0x", "a, b"], 1, "y"]
    rules = ros_args_of(spec)
    texts = [rules[i + 1] for i, a in enumerate(rules) if a == "-p"]
    for text, param, value in zip(texts, params, expected, strict=True):
        name, _, rendered = text.partition(":=")
        assert name == param.name
        assert yaml.safe_load(rendered) == value, text


def test_guess_and_render_round_trip_every_parameter_type():
    for text, value in [("3", 3), ("-2.5e-3", -2.5e-3), ("false", False), ("[1, 2]", (1, 2)),
                        ("hello world", "hello world"), ("", ""), ("null", "null")]:
        assert guess_param_value(text) == value
    for value in [0.1, 1e300, -0.0, 12, True, "it's", "\\path\"q", ("x,y", "z"), (1.5, 2.0)]:
        back = yaml.safe_load(ros_param_text(value))
        assert back == (list(value) if isinstance(value, tuple) else value)
    with pytest.raises(ValueError, match="one type"):
        guess_param_value("[1, a]")
    with pytest.raises(ValueError, match="not a ROS parameter value"):
        guess_param_value("{a: 1}")


def test_arguments_defaults_command_line_choices(tmp_path):
    path = write(tmp_path, """
        launch:
        - arg: {name: model, default: lumped, description: the model, choice: [{value: lumped}, {value: fe}]}
        - arg: {name: out}
        - node: {pkg: rig_bringup, exec: simulator, param: [{name: model, value: $(var model)}, {name: o, value: $(var out)}]}
        """)
    description = read(path, out="bags/x")
    assert [(a.name, a.value, a.default) for a in description.arguments] == [
        ("model", "lumped", "lumped"), ("out", "bags/x", None)]
    assert description.arguments[0].choices == ("lumped", "fe")
    assert read(path, out="o", model="fe").processes[0].node.params[0].value == "fe"

    assert error(path) == (f"{path}:3: launch argument 'out' has no default and was not given: "
                           "pass out:=VALUE")
    assert error(path, out="o", model="beam") == (
        f"{path}:2: launch argument model = 'beam': must be one of lumped, fe")
    assert error(path, out="o", modle="fe").startswith(
        "launch argument modle:='fe': ") and "its arguments: model, out" in error(
            path, out="o", modle="fe")


def test_command_line_tokens():
    assert parse_launch_arguments(["a:=1", "b-c:=x:=y", "e:="]) == {"a": "1", "b-c": "x:=y",
                                                                     "e": ""}
    with pytest.raises(ConfigError, match="'a=1': must be name:=value"):
        parse_launch_arguments(["a=1"])


def test_namespaces_push_nest_and_pop_with_scoped_groups(tmp_path):
    path = write(tmp_path, """
        launch:
        - push-ros-namespace: {namespace: rig}
        - group:
            children:
            - push_ros_namespace: {namespace: inner}
            - node: {pkg: rig_bringup, exec: simulator, name: a}
            - node: {pkg: rig_bringup, exec: simulator, name: b, namespace: sub}
            - node: {pkg: rig_bringup, exec: simulator, name: c, namespace: /abs}
        - node: {pkg: rig_bringup, exec: speed_command, name: d}
        - group:
            scoped: false
            children:
            - push-ros-namespace: {namespace: leaked}
        - node: {pkg: rig_bringup, exec: speed_command, name: e}
        """)
    fqns = {s.label: s.node.fqn for s in read(path).processes}
    assert fqns == {"a": "/rig/inner/a", "b": "/rig/inner/sub/b", "c": "/abs/c", "d": "/rig/d",
                    "e": "/rig/leaked/e"}


def test_yaml_anchors_and_merge_keys_work_as_in_safe_load(tmp_path):
    path = write(tmp_path, """
        launch:
        - node: &sim {<<: {pkg: rig_bringup, output: screen}, exec: simulator, name: a}
        - node: {<<: *sim, name: b}
        """)
    assert [(s.label, s.output, s.node.executable) for s in read(path).processes] == [
        ("a", "screen", "simulator"), ("b", "screen", "simulator")]


def test_node_without_name_or_namespace_keeps_its_own(tmp_path):
    path = write(tmp_path, "launch:\n- node: {pkg: rig_bringup, exec: recorder}\n")
    (spec,) = read(path).processes
    assert spec.node.fqn is None and spec.label == "recorder"
    assert "--ros-args" not in spec.argv(PY)


def test_let_conditions_and_scoped_variables(tmp_path):
    path = write(tmp_path, """
        launch:
        - arg: {name: record, default: "true"}
        - let: {name: tag, value: outer}
        - group:
            children:
            - let: {name: tag, value: inner}
            - node: {pkg: rig_bringup, exec: recorder, name: r1, param: [{name: t, value: $(var tag)}]}
        - node: {if: $(var record), pkg: rig_bringup, exec: recorder, name: r2, param: [{name: t, value: $(var tag)}]}
        - node: {unless: $(var record), pkg: rig_bringup, exec: player, name: p}
        - group:
            forwarding: false
            keep: [{name: kept, value: k}]
            children:
            - node: {pkg: rig_bringup, exec: player, name: p2, param: [{name: t, value: $(var kept)}]}
        """)
    specs = read(path).processes
    assert [(s.label, s.node.params[0].value) for s in specs] == [
        ("r1", "inner"), ("r2", "outer"), ("p2", "k")]
    assert [s.label for s in read(path, record="False").processes] == ["r1", "p", "p2"]
    assert error(path, record="maybe") == (f"{path}:8: launch[3].node.if = 'maybe': must be "
                                          "true, false, 1 or 0")


def test_forwarding_false_hides_outer_variables(tmp_path):
    path = write(tmp_path, """
        launch:
        - let: {name: x, value: "1"}
        - group:
            forwarding: false
            children:
            - node: {pkg: rig_bringup, exec: player, name: $(var x)}
        """)
    assert "launch configuration 'x' is not set" in error(path)


def test_include_passes_arguments_and_dirname_is_the_included_file(tmp_path):
    sub = tmp_path / "sub"
    sub.mkdir()
    write(sub, """
        launch:
        - arg: {name: who}
        - node:
            pkg: rig_bringup
            exec: player
            name: $(var who)
            param: [{from: $(dirname)/player.yaml}]
        """, name="inner.launch.yaml")
    path = write(tmp_path, """
        launch:
        - include:
            file: $(dirname)/sub/inner.launch.yaml
            arg: [{name: who, value: replay}]
        - node: {pkg: rig_bringup, exec: recorder, name: after, param: [{name: w, value: $(var who)}]}
        """)
    first, second = read(path).processes
    assert first.label == "replay"
    assert first.node.params == (ParamFile(sub / "player.yaml", f"{sub / 'inner.launch.yaml'}:7"),)
    # Includes are not scoped (as in ros2 launch): `who` is still set afterwards.
    assert second.node.params[0] == ParamValue("w", "replay", f"{path}:5")


def test_include_of_itself_is_refused(tmp_path):
    path = write(tmp_path, "launch:\n- include: {file: $(filename)}\n")
    assert "included again from inside itself" in error(path)


def test_environment_for_processes(tmp_path):
    path = write(tmp_path, """
        launch:
        - set_env: {name: RIG_A, value: "1"}
        - unset_env: {name: RIG_TEST_HOME}
        - executable:
            cmd: echo $(optenv RIG_TEST_HOME gone) $(env RIG_A)
            env: [{name: RIG_B, value: "2"}]
            sigterm_timeout: 1
            sigkill_timeout: 0.5
            on_exit: shutdown
        - executable: {cmd: echo again}
        """)
    first, second = read(path).processes
    assert first.cmd == ("echo", "gone", "1") and first.label == "echo"
    assert dict(first.env) == {"RIG_A": "1", "RIG_TEST_HOME": None, "RIG_B": "2"}
    assert (first.sigterm_timeout, first.sigkill_timeout, first.on_exit_shutdown) == (1.0, 0.5,
                                                                                      True)
    assert second.label == "echo-2" and second.sigterm_timeout is None


# --- errors name the file and line ------------------------------------------------------

@pytest.mark.parametrize("body, line, message", [
    ("- node: {pkg: rig_bringup, exec: simulator, nme: x}", 1,
     "launch[0].node.nme: unknown attribute (allowed here: exec, pkg, name"),
    ("- node:\n    pkg: rig_bringup\n    exec: simulator\n    respawn: true", 4,
     "launch[0].node.respawn: the ros2 launch attribute 'respawn' is not implemented"),
    ("- arg: {name: a, default: x}\n- timer: {period: 1}", 2,
     "launch[1].timer: the ros2 launch action 'timer' is not implemented by rig launch"),
    ("- nodes: {}", 1, "launch[0].nodes: unknown action 'nodes'"),
    ("- arg: {name: a, default: 5}", 1,
     "launch[0].arg.default = 5: must be a string (quote it in YAML"),
    ("- node: {pkg: rig_bringup}", 1, "launch[0].node: missing attribute 'exec'"),
    ("- node: {pkg: rig_bringup, exec: simulatr}", 1,
     "rig_bringup has no executable 'simulatr' (its console_scripts: analyzer, player"),
    ("- node: {pkg: demo_nodes_cpp, exec: talker}", 1,
     "rig launch starts only rig_bringup executables"),
    ("- node: {pkg: rig_bringup, exec: player, name: 2nd}", 1,
     "launch[0].node.name = '2nd': a node name is letters"),
    ("- node: {pkg: rig_bringup, exec: player, namespace: a//b}", 1,
     "namespace '/a//b': must be / or /-separated words"),
    ("- node: {pkg: rig_bringup, exec: player, name: p, namespace: x}\n- node: {pkg: "
     "rig_bringup, exec: recorder, name: p, namespace: /x}", 2,
     "a second node named /x/p (the first is at "),
    ("- node: {pkg: rig_bringup, exec: player, output: loud}", 1,
     "launch[0].node.output = 'loud': must be one of screen, log, both"),
    ("- node: {pkg: rig_bringup, exec: player, param: [{from: a.yaml, name: x}]}", 1,
     "'from' (a parameter file) takes no other attribute"),
    ("- node: {pkg: rig_bringup, exec: player, param: [{name: x}]}", 1,
     "launch[0].node.param[0] (x): give either 'value' or nested 'param'"),
    ("- node: {pkg: rig_bringup, exec: player, param: [{name: x, value: {a: 1}}]}", 1,
     "launch[0].node.param[0].value (x) = {'a': 1}: not a ROS parameter value"),
    ("- node: {pkg: rig_bringup, exec: player, remap: [{from: a, too: b}]}", 1,
     "launch[0].node.remap[0].too: unknown key (allowed: from, to)"),
    ("- node: {pkg: rig_bringup, exec: player, sigterm_timeout: -1}", 1,
     "launch[0].node.sigterm_timeout = -1: must be a number of seconds >= 0"),
    ("- node: {pkg: rig_bringup, exec: player, on_exit: restart}", 1,
     "only 'shutdown' is supported"),
    ("- node: {pkg: rig_bringup, exec: player, param: []}", 1,
     "launch[0].node.param = []: must be a non-empty list of mappings"),
    ("- group: {scoped: maybe, children: []}", 1,
     "launch[0].group.scoped = 'maybe': must be true, false, 1 or 0"),
    ("- include: {file: other.launch.py}", 1, "rig launch includes YAML launch files"),
    ("- node: {pkg: rig_bringup, exec: player, args: 'unclosed \"quote'}", 1,
     "No closing quotation"),
])
def test_errors_name_file_line_field_and_what_is_allowed(tmp_path, body, line, message):
    path = write(tmp_path, "# a comment line first\nlaunch:\n" + body + "\n")
    text = error(path)
    assert text.startswith(f"{path}:{line + 2}: "), text
    assert message in text, text


@pytest.mark.parametrize("text, message", [
    ("", ":1: launch file is empty"),
    ("launch: [\n", "malformed YAML"),
    ("nodes: []\n", ":1: top level = ['nodes']: a launch file is a mapping with the single key"),
    ("launch: {node: {}}\n", ":1: launch = {'node': {}}: must be a list of actions"),
    ("launch:\n- node: {pkg: rig_bringup, exec: player}\n  arg: {name: a}\n",
     ":2: launch[0] = {'node': "),
    ("launch:\n- arg: {name: a}\n- arg: {name: b, name: c}\n", ":3: key 'name' appears twice"),
])
def test_malformed_files(tmp_path, text, message):
    path = tmp_path / "bad.launch.yaml"
    path.write_text(text)
    assert message in error(path)


def test_missing_launch_file_and_missing_include(tmp_path):
    assert "cannot be read" in error(tmp_path / "none.launch.yaml")
    path = write(tmp_path, "launch:\n- include: {file: $(dirname)/absent.yaml}\n")
    text = error(path)
    assert "absent.yaml" in text and text.endswith(f"(included from {path}:2)")


def test_problems_are_found_before_anything_starts(tmp_path):
    path = write(tmp_path, """
        launch:
        - node: {pkg: rig_bringup, exec: simulator, param: [{from: /nonexistent/params.yaml}]}
        """)
    (problem,) = read(path).problems()
    assert problem == (f"{path}:2: simulator: parameter file '/nonexistent/params.yaml' does "
                       "not exist")
    assert REPO_ROOT.is_dir()
