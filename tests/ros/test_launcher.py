"""`rig launch` with real nodes: the simulator and the speed node on this run's domain.

Checked from outside the launcher: its exit status and output, the nodes'
own log lines (their names and namespace come from the launch file), this
test's own view of the ROS graph, and the pids of the nodes after the end.
Timeouts are safeguards against hangs, not speed assertions.
"""

from __future__ import annotations

import os
import re
import signal
import textwrap
from pathlib import Path

import pytest

from rig_nodes.ros_env import venv_python

RIG = "import sys; from rig_nodes.cli import main; sys.exit(main())"
SAFEGUARD_S = 120.0     # a first run compiles the simulator's numba kernels
BATCH_SIM_S = 300.0     # sim seconds of the batch run: 6000 blocks of 1000 samples at 20 kHz
SAMPLE_RATE_HZ = 20000.0
NODES = {"simulator": "/rig/simulator", "speed_command": "/rig/speed_command"}


def write_launch(tmp_path: Path, realtime: bool) -> Path:
    """Simulator (batch with on_exit: shutdown, or real time) + speed node.

    The simulator runs for the launch argument ``duration`` (default 0: forever).
    """
    sim_extra = "" if realtime else "    on_exit: shutdown\n"
    path = tmp_path / "two_nodes.launch.yaml"
    path.write_text(textwrap.dedent("""\
        launch:
        - arg: {name: duration, default: "0.0"}
        - push-ros-namespace: {namespace: rig}
        - node:
            pkg: rig_bringup
            exec: simulator
            name: simulator
            output: screen
        %s    param:
            - from: $(find-pkg-share rig_bringup)/config/simulator.yaml
            - {name: realtime, value: "%s"}
            - {name: duration_s, value: $(var duration)}
            - {name: sample_rate_hz, value: %s}
            - {name: block_size, value: 1000}
        - node:
            pkg: rig_bringup
            exec: speed_command
            name: speed_command
            output: screen
            param:
            - from: $(find-pkg-share rig_bringup)/config/speed_node.yaml
        """) % (sim_extra, "true" if realtime else "false", SAMPLE_RATE_HZ))
    return path


class Launcher:
    """`rig launch FILE --domain-id D` in a child process, read through its log files."""

    def __init__(self, spawn, path: Path, domain: int, args: list[str]):
        self.child = spawn([venv_python(), "-c", RIG, "launch", "--domain-id", str(domain),
                            "--log-dir", str(path.parent / "launch-log"), str(path), *args],
                           name="rig-launch")

    def wait_for(self, text: str) -> None:
        self.child.wait_for_output(text, timeout=SAFEGUARD_S, stream="stderr")

    def pid(self, label: str) -> int:
        return int(re.search(rf"\[launch\] started {label} \(pid (\d+)\)",
                             self.child.stderr()).group(1))

    def exit_code(self) -> int:
        return self.child.popen.wait(timeout=SAFEGUARD_S)


@pytest.fixture
def launcher(spawn, ros_domain_id, tmp_path):
    """Factory; at teardown, nodes a failed test left behind are killed (own process groups)."""
    started: list[Launcher] = []

    def make(realtime: bool, *args: str) -> Launcher:
        started.append(Launcher(spawn, write_launch(tmp_path, realtime), ros_domain_id,
                                list(args)))
        return started[-1]

    yield make
    for launch in started:
        launch.child.stop()
        for label in NODES:
            try:
                os.killpg(launch.pid(label), signal.SIGKILL)
            except (AttributeError, ProcessLookupError, PermissionError):
                pass


def gone(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] == "Z"
    except FileNotFoundError:
        return True


def graph(node) -> set[str]:
    return {f"{ns.rstrip('/')}/{name}" for name, ns in node.get_node_names_and_namespaces()}


def prefixed_lines_only(text: str, labels) -> list[str]:
    """Lines that do not start with one of the ``[label] `` prefixes."""
    return [line for line in text.splitlines()
            if line and not line.startswith(tuple(f"[{label}] " for label in labels))]


def test_batch_run_comes_up_prefixes_output_and_ends_with_the_simulator(launcher):
    launch = launcher(False, f"duration:={BATCH_SIM_S}")   # the default, 0, runs forever
    code = launch.exit_code()
    out, err = launch.child.stdout(), launch.child.stderr()
    assert code == 0, launch.child.logs()
    assert "[launch] speed_command is up (/rig/speed_command, " in err
    # The simulator is not required to be seen here: a batch run lasts a few seconds,
    # and on a loaded machine DDS discovery can take as long (participants announce
    # themselves every 3 s after the first burst), so it may end before the launcher
    # saw it, which is no error. The real-time tests below check that both come up.
    # The nodes' own loggers carry the launch file's names and namespace; the block
    # count shows the launch file's block_size won over the parameter file's.
    blocks = round(BATCH_SIM_S * SAMPLE_RATE_HZ / 1000)
    assert re.search(rf"^\[simulator\] \[INFO\] \[[\d.]+\] \[rig\.simulator\]: done: "
                     rf"{BATCH_SIM_S:.3f} s of sim time, {blocks} blocks, in [\d.]+ s "
                     rf"\([\d.]+x real time\)$", err, re.M), err
    assert re.search(r"^\[speed_command\] \[INFO\] \[[\d.]+\] \[rig\.speed_command\]: ready:",
                     err, re.M), err
    # Nothing unprefixed: no stray output of the launcher's own ROS graph watcher either.
    assert prefixed_lines_only(err, [*NODES, "launch"]) == []
    assert prefixed_lines_only(out, NODES) == []
    assert "simulator ended (exit code 0); on_exit: shutdown" in err
    assert re.search(r"speed_command\s+pid \d+\s+ok: exit code 0 after SIGINT", err), err
    assert "[launch] all 2 processes ended cleanly" in err


def summary(err: str, label: str, pid: int) -> str:
    """The launcher's closing verdict on one node: 'ok: ...' or 'FAILED: ...'."""
    match = re.search(rf"^\[launch\]\s+{label}\s+pid {pid}\s+(ok|FAILED): (.*)$", err, re.M)
    assert match, err
    return f"{match.group(1)}: {match.group(2)}"


def check_stopped_by_sigint_alone(err: str, label: str, pid: int) -> bool:
    """SIGINT was enough (no SIGTERM/SIGKILL); True if the node reported an error exit.

    The launcher passes on how the node ended: a node that exits non-zero when
    asked to stop is a failure, and must have said why itself.
    """
    verdict = summary(err, label, pid)
    assert verdict in ("ok: exit code 0 after SIGINT", "ok: stopped by SIGINT") or \
        re.fullmatch(r"FAILED: exit code [1-9]\d* after SIGINT", verdict), verdict
    if verdict.startswith("FAILED"):
        assert f"[{label}] Traceback (most recent call last):" in err, err
    assert gone(pid)
    return verdict.startswith("FAILED")


def test_ctrl_c_stops_both_nodes_with_sigint(launcher, rclpy_node, spin_until):
    launch = launcher(realtime=True)
    launch.wait_for("[launch] all nodes are up")
    # This test's own view of the graph agrees with the launcher's.
    spin_until(lambda: set(NODES.values()) <= graph(rclpy_node), what="both nodes in the graph",
               watch=[launch.child])
    pids = {label: launch.pid(label) for label in NODES}
    launch.child.popen.send_signal(signal.SIGINT)
    code = launch.exit_code()
    err = launch.child.stderr()
    assert "[launch] stopping simulator, speed_command (SIGINT received)" in err
    assert summary(err, "speed_command", pids["speed_command"]) == \
        "ok: exit code 0 after SIGINT"
    # NOTE the simulator node currently exits 1 on SIGINT (RCLError: it publishes its
    # last diagnostics after rclpy has shut down); the launcher must say so and fail.
    failed = [label for label in NODES if check_stopped_by_sigint_alone(err, label, pids[label])]
    assert code == (1 if failed else 130), launch.child.logs()   # 130: stopped by Ctrl-C
    # A participant that exits sends its departure once, best effort; when that datagram is
    # lost, this test's participant drops it only when its lease (Fast DDS default: 20 s)
    # expires. The safeguard is therefore longer than the lease.
    spin_until(lambda: not set(NODES.values()) & graph(rclpy_node), timeout=30.0,
               what="both nodes to leave the graph")


def test_a_killed_node_is_reported_and_the_other_stopped(launcher):
    launch = launcher(realtime=True)
    launch.wait_for("[launch] all nodes are up")
    victim, survivor = launch.pid("speed_command"), launch.pid("simulator")
    os.kill(victim, signal.SIGKILL)
    assert launch.exit_code() == 1, launch.child.logs()
    err = launch.child.stderr()
    assert f"[launch] speed_command (pid {victim}) failed: killed by SIGKILL" in err
    assert "[launch] stopping simulator (speed_command failed: killed by SIGKILL)" in err
    assert summary(err, "speed_command", victim) == "FAILED: killed by SIGKILL"
    check_stopped_by_sigint_alone(err, "simulator", survivor)
