"""The node runtime's pieces that need no running node: what `ros2 param describe`
shows for a schema parameter, and the check of `--params-file` arguments."""

from __future__ import annotations

import pytest

from rig_nodes.errors import ConfigError
from rig_nodes.nodes import runtime
from rig_nodes.parameters import NODE_PARAMETERS
from rig_nodes.paths import CONFIG_DIR


def test_descriptor_carries_meaning_unit_range_and_read_only():
    speed = NODE_PARAMETERS["speed_command"]
    rate = runtime.descriptor(speed["publish_rate_hz"], read_only=False)
    assert "speed_setpoint rate" in rate.description and "(live)" in rate.description
    assert (rate.floating_point_range[0].from_value,
            rate.floating_point_range[0].to_value) == (1.0, 1000.0)
    assert rate.additional_constraints == "must be a finite number >= 1 and <= 1000 (Hz)"
    assert rate.dynamic_typing and not rate.read_only
    ratio = runtime.descriptor(speed["hp_ratio"], read_only=False)   # checked by the schema
    assert "counter-rotating" in ratio.description and not ratio.floating_point_range
    rate = runtime.descriptor(speed["default_rate_rpm_s"], read_only=False)
    assert not rate.floating_point_range              # one-sided: the schema checks it
    assert "> 0" in rate.additional_constraints
    depth = runtime.descriptor(NODE_PARAMETERS["analyzer"]["queue_depth"], read_only=True)
    assert depth.read_only and (depth.integer_range[0].from_value,
                                depth.integer_range[0].to_value) == (1, 100000)


def test_qos_from_the_contract():
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

    from rig_nodes import contract
    data = runtime.ros_qos(contract.DATA_QOS)
    assert (data.depth, data.reliability, data.history) == (
        400, ReliabilityPolicy.RELIABLE, HistoryPolicy.KEEP_LAST)
    ready = runtime.ros_qos(contract.READY_QOS)
    assert ready.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert runtime.ros_qos(contract.COMMAND_QOS).history == HistoryPolicy.KEEP_ALL


def test_parameter_files_of_the_rig_pass_and_others_are_refused(tmp_path):
    files = sorted(str(p) for p in CONFIG_DIR.glob("*.yaml")
                   if p.name in ("simulator.yaml", "analyzer.yaml", "speed_node.yaml",
                                 "rerun_bridge.yaml"))
    runtime.check_params_files(["x", "--ros-args", *[a for f in files
                                                     for a in ("--params-file", f)]])
    runtime.check_params_files(["x", "--ros-args", "--params-file", str(tmp_path / "none")])
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(bytes(range(256)))
    with pytest.raises(ConfigError, match="not a parameter file: binary data"):
        runtime.check_params_files(["x", "--ros-args", "--params-file", str(binary)])
    flat = tmp_path / "flat.yaml"
    flat.write_text("rate: 2.0\n")
    with pytest.raises(ConfigError, match="'rate' has no ros__parameters mapping"):
        runtime.check_params_files(["x", "--ros-args", "--params-file", str(flat)])
