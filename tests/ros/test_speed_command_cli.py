"""`rig speed` and `rig schedule` as separate processes against a running speed node."""

from __future__ import annotations

import os
import signal
from pathlib import Path

from rig_nodes.ros_env import venv_python

NODE = "rig_nodes.nodes.speed_command"
FAST = ["-p", "default_rate_rpm_s:=300.0", "-p", "publish_rate_hz:=50.0"]
EXIT_SAFEGUARD_S = 60.0
QUICK_YAML = """name: quick
lp: {start: 0, segments: [{kind: ramp, to: 600, rate: 300}, {kind: hold, duration: 0.5}]}
hp: {ratio: 1.5}
"""
LONG_YAML = """name: long
lp: {start: 0, segments: [{kind: ramp, to: 3000, rate: 100}]}
hp: {ratio: 1.5}
"""


def rig_cli(spawn, *args, name="rig"):
    """The installed `rig` console script, next to the venv's python."""
    return spawn([Path(venv_python()).parent / "rig", *args], name=name)


def test_rig_speed_without_a_node_says_so(spawn):
    cli = rig_cli(spawn, "speed", "--lp", "600", "--timeout", "1", "--namespace", "/nobody")
    assert cli.wait_exit(EXIT_SAFEGUARD_S) == 2, cli.logs()
    assert ("rig speed: error: no speed node is running: found no subscriber of "
            "/nobody/speed_command within 1 s") in cli.stderr()


def test_rig_speed_commands_are_acknowledged(spawn):
    node = spawn.module(NODE, "--ros-args", *FAST, name="speed_command")
    cli = rig_cli(spawn, "speed", "--lp", "600", "--hp", "900", "--rate", "300", "--wait",
                  "--timeout", "30")
    assert cli.wait_exit(EXIT_SAFEGUARD_S) == 0, cli.logs()
    out = cli.stdout()
    assert "speed command [600, 900, 300]: accepted, ramping to LP 600 r/min, HP 900 r/min in " \
           "2 s" in out
    assert "speed command [600, 900, 300]: reached LP 600 r/min, HP 900 r/min" in out

    bad = rig_cli(spawn, "speed", "--lp", "3500", "--timeout", "30", name="rig_bad")
    assert bad.wait_exit(EXIT_SAFEGUARD_S) == 1, bad.logs()
    assert "rig speed: speed command [3500]: rejected: lp ends at 3500 r/min inside forbidden " \
           "band [3350, 3705] r/min" in bad.stdout()

    # a rate without --hp: HP = the node's hp_ratio (1.5) x LP
    ratio = rig_cli(spawn, "speed", "--lp", "1200", "--rate", "300", "--timeout", "30",
                    name="rig_ratio")
    assert ratio.wait_exit(EXIT_SAFEGUARD_S) == 0, ratio.logs()
    assert "speed command [1200, 1800, 300]: accepted" in ratio.stdout()
    assert node.running()


def test_rig_schedule_prints_progress_and_ctrl_c_cancels(spawn, tmp_path):
    node = spawn.module(NODE, "--ros-args", *FAST, name="speed_command")
    quick = tmp_path / "quick.yaml"
    quick.write_text(QUICK_YAML)
    cli = rig_cli(spawn, "schedule", str(quick), "--timeout", "30")
    assert cli.wait_exit(EXIT_SAFEGUARD_S) == 0, cli.logs()
    out = cli.stdout()
    assert " %  t = " in out and "LP " in out                     # feedback lines
    assert "done: schedule 'quick': done after 2.5 s" in out

    long = tmp_path / "long.yaml"
    long.write_text(LONG_YAML)
    run = rig_cli(spawn, "schedule", str(long), "--timeout", "30", name="rig_long")
    run.wait_for_output(" %  t = ", timeout=30.0)
    os.kill(run.pid, signal.SIGINT)                               # the operator's Ctrl-C
    assert run.wait_exit(EXIT_SAFEGUARD_S) == 130, run.logs()                         # one line, no traceback
    assert run.stdout().splitlines()[-1].startswith(
        "rig schedule: interrupted: schedule 'long': aborted (goal canceled)")
    assert run.stderr() == ""
    assert node.running()
