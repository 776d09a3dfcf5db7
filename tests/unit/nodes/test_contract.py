"""The rig's contract is the one place names and parameters are declared.

* No topic-name literal outside rig_nodes/contract.py: the product code and the
  benchmarks name topics through the contract (the tests may write them, to check).
* The parameter files under config/ and the launch file's parameters satisfy the
  node schemas of rig_nodes/parameters.py (the same checks a running node applies).
* Every node runs on the one runtime (rig_nodes/nodes/runtime.py).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
import yaml

from rig_nodes import contract
from rig_nodes.errors import ConfigError, RigError
from rig_nodes.parameters import NODE_PARAMETERS, Param, Schema
from rig_nodes.paths import CONFIG_DIR, REPO_ROOT

ALL_TOPICS = (*contract.WIRING, *contract.OTHER_TOPICS)
ABSOLUTE = {t.name for t in ALL_TOPICS} | {
    contract.rig_name(n) for n in (contract.PAUSE_SERVICE, contract.RESUME_SERVICE,
                                   contract.ABORT_SERVICE, contract.RUN_SCHEDULE_ACTION)}
RELATIVE = {t.relative for t in ALL_TOPICS} | {
    contract.PAUSE_SERVICE, contract.RESUME_SERVICE, contract.ABORT_SERVICE,
    contract.RUN_SCHEDULE_ACTION}
#: Calls whose name argument is a topic, service or action name.
NAMING_CALLS = {"create_publisher", "create_subscription", "create_service", "create_client",
                "ActionServer", "ActionClient", "resolve_topic_name", "count_publishers",
                "count_subscribers", "get_publishers_info_by_topic",
                "get_subscriptions_info_by_topic", "rig_name"}
NODE_MODULES = ("simulator", "speed_command", "analyzer", "recorder", "rerun_bridge", "player")


def sources() -> list[Path]:
    files = sorted((REPO_ROOT / "rig_nodes").rglob("*.py")) + sorted(
        (REPO_ROOT / "bench").glob("*.py"))
    return [f for f in files if f != REPO_ROOT / "rig_nodes" / "contract.py"]


def docstrings(tree: ast.AST) -> set[int]:
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                out.add(id(body[0].value))
    return out


def call_name(call: ast.Call) -> str:
    f = call.func
    return f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""


def topic_literals(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(), str(path))
    skip = docstrings(tree)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and \
                id(node) not in skip and node.value in ABSOLUTE:
            found.append(f"{path.relative_to(REPO_ROOT)}:{node.lineno}: {node.value!r}")
        if isinstance(node, ast.Call) and call_name(node) in NAMING_CALLS:
            for arg in node.args[:3]:
                if isinstance(arg, ast.Constant) and arg.value in RELATIVE:
                    found.append(f"{path.relative_to(REPO_ROOT)}:{arg.lineno}: "
                                 f"{call_name(node)}({arg.value!r})")
    return found


def test_no_topic_name_literal_outside_the_contract():
    found = [hit for path in sources() for hit in topic_literals(path)]
    assert not found, "topic names written outside rig_nodes/contract.py:\n" + "\n".join(found)


def test_the_literal_check_sees_a_literal(tmp_path):
    """The check above can fail: a publisher created with a written name is found."""
    sample = REPO_ROOT / "rig_nodes" / "_contract_probe.py"
    try:
        sample.write_text('def f(node):\n    node.create_publisher(int, "probes", 10)\n'
                          '    return "/rig/probes"\n')
        assert len(topic_literals(sample)) == 2
    finally:
        sample.unlink()


def test_contract_is_consistent():
    names = [t.name for t in ALL_TOPICS]
    assert len(names) == len(set(names))
    for t in ALL_TOPICS:
        assert set(t.publishers) | set(t.subscribers) <= set(contract.RIG_NODES), t.name
        assert t.type.count("/") == 2 and t.qos.depth >= 1 and t.meaning, t.name
        assert t.rate_hz is None or t.rate_hz > 0
        assert contract.topic(t.relative) is t
    # batch flow control waits for acknowledgements at most every half of the queue
    ack = NODE_PARAMETERS[contract.SIMULATOR]["ack_every_blocks"]
    assert ack.high is not None and 2 * ack.high <= contract.DATA_QOS.depth


@pytest.mark.parametrize("node", list(NODE_PARAMETERS))
def test_every_default_passes_its_own_check_and_is_described(node):
    schema = NODE_PARAMETERS[node]
    values = schema.validate({})
    assert set(values) == set(schema.names())
    for param in schema:
        assert param.meaning and param.describe().startswith(param.meaning)


@pytest.mark.parametrize("node, file", [(contract.SIMULATOR, "simulator.yaml"),
                                        (contract.SPEED_COMMAND, "speed_node.yaml"),
                                        (contract.ANALYZER, "analyzer.yaml"),
                                        (contract.RERUN_BRIDGE, "rerun_bridge.yaml")])
def test_parameter_files_satisfy_the_schema(node, file):
    schema: Schema = NODE_PARAMETERS[node]
    content = yaml.safe_load((CONFIG_DIR / file).read_text())
    values = dict(content["/**"]["ros__parameters"])
    values.pop("use_sim_time", None)                 # rclpy's own parameter
    schema.validate(values)                          # raises ConfigError naming a bad one
    # ... and the schema's check is what refuses a bad value in the file
    name, param = next((n, p) for n, p in schema.params.items() if p.high is not None)
    with pytest.raises(ConfigError, match=name):
        schema.validate({**values, name: param.high * 10 + 1})


def test_launch_file_parameters_are_known_to_their_node():
    launch = yaml.safe_load((CONFIG_DIR / "rig.launch.yaml").read_text())["launch"]
    checked = 0
    for entry in launch:
        node = entry.get("node")
        if not node:
            continue
        schema = NODE_PARAMETERS[node["name"]]
        for param in node.get("param", []):
            if "name" in param and param["name"] != "use_sim_time":
                assert param["name"] in schema, (node["name"], param["name"])
                checked += 1
    assert checked >= 10


def test_unknown_parameter_names_are_refused_with_the_known_ones():
    schema = NODE_PARAMETERS[contract.ANALYZER]
    with pytest.raises(ConfigError) as err:
        schema.validate({"bandwith_hz": 1.0})
    assert str(err.value).startswith("bandwith_hz: unknown parameter of the analyzer node; "
                                     "known: orders, bandwidth_hz")


def test_empty_orders_are_refused():
    """ROS has no empty array: `-p orders:=[]` arrives unset, and is refused."""
    orders: Param = NODE_PARAMETERS[contract.ANALYZER]["orders"]
    for value in (None, []):
        with pytest.raises(RigError, match=r"orders = \[\]: must list at least one order"):
            orders.validate(value)


@pytest.mark.parametrize("module", NODE_MODULES)
def test_every_node_runs_on_the_runtime(module):
    text = (REPO_ROOT / "rig_nodes" / "nodes" / f"{module}.py").read_text()
    assert "runtime.run(" in text and "runtime.RigNode" in text
    assert "ensure_ros_environment" not in text and "noqa: E402" not in text
    assert "DiagnosticStatus(" not in text           # runtime.RigNode.publish_diagnostics
