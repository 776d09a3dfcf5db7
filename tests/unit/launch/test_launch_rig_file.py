"""config/rig.launch.yaml: what it starts, and that it agrees with the node parameter files."""

from __future__ import annotations

import importlib.util

import pytest

from rig_nodes.cli import main as rig_cli
from rig_nodes.errors import ConfigError
from rig_nodes.launch import ParamFile, ParamValue, read_launch_file
from rig_nodes.launch.packages import bringup_executables
from rig_nodes.paths import CONFIG_DIR
from rig_nodes.validation import load_yaml

RIG_FILE = CONFIG_DIR / "rig.launch.yaml"
NODES = ["simulator", "speed_command", "analyzer", "recorder", "rerun_bridge"]


@pytest.fixture(scope="module")
def rig():
    return read_launch_file(RIG_FILE)


def node_params(path) -> dict:
    return load_yaml(path)["/**"]["ros__parameters"]


def test_the_whole_rig_runs_in_namespace_rig(rig):
    assert [s.label for s in rig.processes] == NODES
    for spec in rig.processes:
        assert spec.node.package == "rig_bringup"
        assert spec.node.fqn == f"/rig/{spec.label}"
        assert spec.output == "screen"
        # The executable is one colcon installs, so `ros2 launch` finds it as well.
        assert bringup_executables()[spec.node.executable].module == spec.node.module


def test_recording_and_viz_are_optional(rig):
    assert [s.label for s in read_launch_file(RIG_FILE, {"record": "false", "viz": "false"})
            .processes] == ["simulator", "speed_command", "analyzer"]
    with pytest.raises(ConfigError, match="launch argument model = 'beam': must be one of "
                                          "lumped, fe"):
        read_launch_file(RIG_FILE, {"model": "beam"})


def test_argument_defaults_are_the_parameter_files_values(rig):
    """A launch argument overrides its parameter; by default it must not change anything."""
    simulator = rig.process("simulator").node
    (params_file,) = [p for p in simulator.params if isinstance(p, ParamFile)]
    from_file = node_params(params_file.path)
    overrides = {p.name: p.value for p in simulator.params if isinstance(p, ParamValue)
                 if p.name != "peers"}
    assert set(overrides) == {"schedule", "realtime", "model", "rotor_config", "duration_s",
                              "seed", "faults"}
    assert overrides == {name: from_file[name] for name in overrides}
    # The parameter file comes first, so the launch arguments win over it.
    assert isinstance(simulator.params[0], ParamFile)


def test_launch_arguments_reach_the_simulator(tmp_path):
    description = read_launch_file(RIG_FILE, {"schedule": "runup", "realtime": "false",
                                              "bag": str(tmp_path / "run1")})
    sim = {p.name: p.value for p in description.process("simulator").node.params
           if isinstance(p, ParamValue)}
    assert sim == {"schedule": "runup", "realtime": False, "model": "lumped",
                   "rotor_config": "", "duration_s": 0.0, "seed": 0, "faults": "",
                   "peers": "simulator speed_command analyzer recorder rerun_bridge"}
    recorder = description.process("recorder")
    assert recorder.node.params[0] == ParamValue("output", str(tmp_path / "run1"),
                                                 recorder.node.params[0].source)
    assert recorder.sigterm_timeout == 10.0


@pytest.mark.parametrize("record", ["true", "false"])
@pytest.mark.parametrize("viz", ["true", "false"])
@pytest.mark.parametrize("speed_command", ["true", "false"])
def test_every_node_is_told_exactly_the_nodes_launched_with_it(record, viz, speed_command):
    """`peers` is what readiness checks against (rig_nodes/contract.py): a node missing
    from it would start the run before its taker listens, an extra one would wait forever."""
    from rig_nodes.contract import parse_peers
    description = read_launch_file(RIG_FILE, {"record": record, "viz": viz,
                                              "speed_command": speed_command})
    launched = [s.label for s in description.processes]
    for spec in description.processes:
        (peers,) = [p.value for p in spec.node.params
                    if isinstance(p, ParamValue) and p.name == "peers"]
        assert sorted(parse_peers(peers)) == sorted(launched), spec.label
    assert len(launched) == 2 + sum(flag == "true" for flag in (record, viz, speed_command))


@pytest.mark.parametrize("label", NODES)
def test_every_node_has_its_module_and_parameter_files(rig, label):
    spec = rig.process(label)
    files = [p.path for p in spec.node.params if isinstance(p, ParamFile)]
    missing = [str(f) for f in files if not f.is_file()]
    if importlib.util.find_spec(spec.node.module) is None:
        missing.insert(0, spec.node.module)
    assert not missing
    assert all(f.parent == CONFIG_DIR for f in files)
    assert spec.problems() == []


def test_dry_run_prints_every_command_line(capsys):
    code = rig_cli(["launch", "--print", "--domain-id", "7", "viz:=false"])
    out, err = capsys.readouterr()
    lines = out.splitlines()
    assert lines[0].startswith(f"# {RIG_FILE}: 4 processes, ROS_DOMAIN_ID=7, "
                               "ROS_AUTOMATIC_DISCOVERY_RANGE=")
    commands = {line.split("]")[0][1:]: line for line in lines if line.startswith("[")}
    assert list(commands) == ["simulator", "speed_command", "analyzer", "recorder"]
    assert (" -m rig_nodes.nodes.simulator --ros-args -r __node:=simulator -r __ns:=/rig "
            f"--params-file {CONFIG_DIR / 'simulator.yaml'} -p 'schedule:=\"\"' "
            "-p realtime:=true -p model:=lumped -p 'rotor_config:=\"\"' -p duration_s:=0.0 "
            "-p seed:=0 -p 'faults:=\"\"' -p 'peers:=simulator speed_command analyzer "
            "recorder'") \
        in commands["simulator"]
    problems = read_launch_file(RIG_FILE, {"viz": "false"}).problems()
    assert code == (2 if problems else 0)
    assert err.count("would fail") == len(problems)


def test_show_args_and_bad_arguments(capsys):
    assert rig_cli(["launch", "--show-args"]) == 0
    out = capsys.readouterr().out
    for name in ("schedule", "realtime", "model", "record", "bag", "viz"):
        assert f"  {name}:=" in out
    assert rig_cli(["launch", "--print", "recrd:=false"]) == 2
    assert "launch argument recrd:='false'" in capsys.readouterr().err
    assert rig_cli(["launch", "rig_bringup", "rig.launch.yaml", "--show-args"]) == 0
    assert rig_cli(["launch", "rig_bringup", "nope.launch.yaml"]) == 2
    assert "rig_bringup has no launch file 'nope.launch.yaml'" in capsys.readouterr().err


@pytest.mark.parametrize("value, says", [
    ("nan", "simulator: duration_s = nan: must be a finite number >= 0 and <= 86400 (s)"),
    ("abc", "simulator: duration_s = 'abc': must be a finite number >= 0"),
    ("-1", "simulator: duration_s = -1"),
])
def test_launch_arguments_are_checked_by_the_node_schema_before_anything_starts(value, says):
    """A bad launch argument is a problem of the launch (nothing is started: rig launch
    exits 2 naming it), not a node that fails after the others started."""
    problems = read_launch_file(RIG_FILE, {"duration": value}).problems()
    assert len(problems) == 1 and says in problems[0], problems
    assert "rig.launch.yaml:" in problems[0]


def test_a_number_given_as_text_reaches_the_node_as_a_number():
    """YAML 1.1 reads 1e3 as a string, and rcl ignores a string override of a parameter
    the parameter file gives as a number: the launcher types it from the schema."""
    description = read_launch_file(RIG_FILE, {"duration": "1e3", "seed": "7"})
    assert not description.problems()
    argv = description.process("simulator").node.ros_arguments()
    assert "duration_s:=1000.0" in argv and "seed:=7" in argv
