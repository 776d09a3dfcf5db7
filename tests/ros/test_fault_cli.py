"""`rig fault` from another shell: the set_faults service's client, each call its own process.

A simulator runs in real time at LP 3000 / HP 4500 r/min (its own process, as `rig launch`
starts it). `rig fault add` sets a coupling misalignment that the simulator then reports
acting, `rig fault list` reads the latched /rig/faults, bad requests are refused with one
line naming the field and what is allowed (exit 2) while the simulator keeps running, and
`rig fault clear` leaves no fault.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from rig_nodes.paths import CONFIG_DIR

SIM = "rig_nodes.nodes.simulator"
RIG = str(Path(sys.executable).parent / "rig")
SAFEGUARD_S = 120.0


def rig_fault(env, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([RIG, "fault", *args, "--timeout", "60"], env=env, text=True,
                          capture_output=True, timeout=SAFEGUARD_S, stdin=subprocess.DEVNULL)


def one_error_line(done: subprocess.CompletedProcess) -> str:
    assert done.returncode == 2, (done.stdout, done.stderr)
    assert "Traceback" not in done.stderr, done.stderr
    errors = [line for line in done.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1 and errors[0].startswith("rig fault: error: "), done.stderr
    return errors[0]


def test_rig_fault_adds_lists_refuses_and_clears(spawn, ros_domain_id):
    from rig_nodes.ros_env import ros_environment
    env = ros_environment(ros_domain_id)
    sim = spawn.module(SIM, "--ros-args", "--params-file", str(CONFIG_DIR / "simulator.yaml"),
                       "-p", "lp_initial_rpm:=3000.0", "-p", "hp_initial_rpm:=4500.0",
                       name="simulator")
    sim.wait_for_output("ready:", stream="stderr", timeout=SAFEGUARD_S)

    # refused before ROS starts: an unknown kind, an id that is no name
    assert "kind = 'crak': must be one of" in one_error_line(rig_fault(env, "add", "crak"))
    assert "id = 'a b'" in one_error_line(rig_fault(env, "add", "rub", "--id", "a b"))

    added = rig_fault(env, "add", "coupling_misalignment:parallel_um=500", "--id", "mis")
    assert added.returncode == 0, (added.stdout, added.stderr)
    assert added.stdout.startswith("add: accepted"), added.stdout
    assert "mis: coupling_misalignment" in added.stdout and "parallel_um=500.0" in added.stdout

    # refused by the node (its range), which keeps running with the fault it had
    line = one_error_line(rig_fault(env, "change", "mis", "parallel_um=9000"))
    assert "parallel_um = 9000.0" in line and "<= 5000" in line, line
    assert sim.running(), sim.logs()

    listed = rig_fault(env, "list")
    assert listed.returncode == 0, listed.stderr
    assert "mis: coupling_misalignment" in listed.stdout and ", acting;" in listed.stdout
    assert "parallel_um=500.0" in listed.stdout

    cleared = rig_fault(env, "clear")
    assert cleared.returncode == 0, cleared.stderr
    assert cleared.stdout.startswith("clear: accepted") and ": none" in cleared.stdout
    assert ": none" in rig_fault(env, "list").stdout
