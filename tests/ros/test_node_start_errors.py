"""Every rig node refuses bad ROS arguments and absurd parameters with one line and
exit 2, no traceback.

rcl refuses a malformed remap rule, a `-p` without a value, a missing
parameter file and an unknown ROS argument before the node exists; the node
says which, in one line (rig_nodes/nodes/startup.py).
"""

from __future__ import annotations

import subprocess

import pytest

from rig_nodes.ros_env import venv_python

NODES = ("simulator", "speed_command", "analyzer", "recorder", "rerun_bridge")
BAD_ARGUMENTS = {
    "remap": (["-r", "::=::"], "Couldn't parse remap rule: '-r ::=::'"),
    "unknown": (["--frobnicate"], "unknown ROS arguments ['--frobnicate']"),
    "no value": (["-p", "sample_rate_hz"], "Couldn't parse parameter override rule"),
    "params file": (["--params-file", "/nonexistent/p.yaml"], "Couldn't parse params file"),
    # Absurd values: refused with the parameter, the value and its range.
    "bandwidth 1e300": (["-p", "bandwidth_hz:=1e300"],
                        "bandwidth_hz = 1e+300: must be a finite number >= 0 and <= 100 (Hz)"),
    "max speed 1e300": (["-p", "max_speed_rpm:=1e300"],
                        "max_speed_rpm = 1e+300: must be a finite number > 0 and <= 100000"),
    "period 1e300": (["-p", "diagnostics_period:=1e300", "-p", "output:=bag"],
                     "diagnostics_period = 1e+300: must be a finite number >= 0.01"),
    "bad fault": (["-p", "faults:=rub:clearance_um=-1"],
                  "faults[0] rub.clearance_um = -1.0: must be a finite number >= 1 and <= "
                  "10000 (um)"),
    # Names a node does not have were ignored by rclpy; the node lists the ones it has.
    "unknown parameter": (["-p", "bandwith_hz:=2.0"],
                          "bandwith_hz: unknown parameter of the analyzer node; known: "
                          "orders, bandwidth_hz, sweep_rate_rpm_per_s"),
    # ROS has no empty array: `[]` arrives unset (it used to mean the default orders).
    "no orders": (["-p", "orders:=[]"], "orders = []: must list at least one order"),
    # rcl ignores a parameter file it cannot parse as YAML; the node refuses it.
    "binary params file": (["--params-file", "/bin/true"],
                           "parameter file '/bin/true': not a parameter file: binary data"),
}


# Every node for what each handles itself; rcl's own parsing (the same for all) on one.
CASES = [(node, case) for node in NODES for case in ("remap", "unknown")] + \
    [("simulator", "no value"), ("simulator", "params file"),
     ("analyzer", "bandwidth 1e300"), ("simulator", "max speed 1e300"),
     ("recorder", "period 1e300"), ("simulator", "bad fault"), ("analyzer", "unknown parameter"),
     ("analyzer", "no orders"), ("speed_command", "binary params file")]


@pytest.mark.parametrize(("node", "case"), CASES)
def test_bad_ros_arguments_are_one_line_and_exit_2(node, case, ros_env, tmp_path):
    args, says = BAD_ARGUMENTS[case]
    done = subprocess.run([venv_python(), "-m", f"rig_nodes.nodes.{node}", "--ros-args",
                           *args], env=ros_env, capture_output=True, text=True, timeout=120,
                          cwd=tmp_path, stdin=subprocess.DEVNULL)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and says in lines[0], done.stderr
    assert "Traceback" not in done.stderr + done.stdout
