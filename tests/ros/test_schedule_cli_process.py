"""`rig schedule` as its own process: Ctrl-C (SIGINT to its process group, as a terminal
sends it) at start-up and while a schedule runs, and pause/resume/abort from another
process while it runs."""

from __future__ import annotations

import os
import signal

import pytest

from speed_rig import FAST, LONG_YAML, NODE, RPM, Rig, rig_cli

EXIT_SAFEGUARD_S = 60.0


def ctrl_c(child) -> None:
    os.killpg(child.pid, signal.SIGINT)


def lines_after_progress(out: str) -> list[str]:
    lines = out.splitlines()
    progress = [k for k, line in enumerate(lines) if " %  t = " in line]
    assert progress, out
    return lines[progress[-1] + 1:]


@pytest.fixture
def long_file(tmp_path):
    path = tmp_path / "long.yaml"
    path.write_text(LONG_YAML)
    return path


@pytest.fixture
def rig(spawn, rclpy_node, spin_until, tmp_path):
    schedules = tmp_path / "schedules"
    schedules.mkdir()
    (schedules / "long.yaml").write_text(LONG_YAML)
    child = spawn.module(NODE, "--ros-args", *FAST, "-p", f"schedules_dir:={schedules}",
                         name="speed_command")
    r = Rig(rclpy_node, spin_until, child)
    r.ready()
    return r


def test_ctrl_c_while_waiting_for_the_node_sends_nothing(spawn, long_file):
    cli = rig_cli(spawn, "schedule", str(long_file), "--namespace", "/nobody",
                  "--timeout", "60")
    cli.wait_for_output("rig schedule: waiting for the speed node (action "
                        "/nobody/run_schedule, up to 60 s)")
    ctrl_c(cli)
    assert cli.wait_exit(EXIT_SAFEGUARD_S) == 130, cli.logs()
    assert cli.stdout().splitlines()[-1] == "rig schedule: interrupted, nothing sent"
    assert cli.stdout().count("\n") == 2 and cli.stderr() == ""


def test_ctrl_c_while_running_cancels_on_the_node_in_one_line(rig, spawn, long_file):
    cli = rig_cli(spawn, "schedule", str(long_file), "--timeout", "30")
    cli.wait_for_output(" %  t = ", timeout=30.0)
    rig.wait(lambda: rig.setpoints[-1][1] > 0.0, "LP moving")
    mark = len(rig.states)
    ctrl_c(cli)
    assert cli.wait_exit(EXIT_SAFEGUARD_S) == 130, cli.logs()
    assert cli.stderr() == "", cli.logs()
    [line] = lines_after_progress(cli.stdout())
    assert line.startswith("rig schedule: interrupted: schedule 'long': aborted (goal "
                           "canceled) at ")
    state = rig.state_with("aborted (goal canceled)", after=mark)
    assert state.state == "aborted" and state.schedule == "long"
    assert_holds(rig, state)


def assert_holds(rig, state):
    """The setpoints come to the state's setpoints and stay there."""
    held = (state.lp_setpoint_rpm * RPM, state.hp_setpoint_rpm * RPM)
    assert 0.0 < held[0] < 3000 * RPM and held[1] == pytest.approx(1.5 * held[0], rel=1e-9)
    rig.wait(lambda: rig.setpoints[-1][1:] == pytest.approx(held, rel=1e-12),
             "the setpoint the state reports")
    assert all(s[1:] == pytest.approx(held, rel=1e-12) for s in rig.setpoints_after(10))


def test_pause_resume_abort_from_another_process_while_rig_schedule_runs(rig, spawn):
    cli = rig_cli(spawn, "schedule", "long", "--timeout", "30")      # by name, on the node
    rig.wait(lambda: rig.states and rig.states[-1].state == "running"
             and rig.setpoints[-1][1] > 100 * RPM, "schedule 'long' running past 100 r/min")
    mark = len(rig.states)
    reply = rig.trigger("pause")
    assert reply.success and "schedule 'long': paused at" in reply.message
    paused = rig.state_with("paused at", after=mark)
    assert paused.state == "paused"
    assert_holds(rig, paused)
    held = rig.setpoints[-1][1:]
    assert all(s[1:] == held for s in rig.setpoints_after(25))      # 0.5 s more at 50 Hz

    mark = len(rig.states)
    assert rig.trigger("resume").success
    assert rig.state_with("resumed at", after=mark).state == "running"
    rig.wait(lambda: rig.setpoints[-1][1] > held[0], "LP moving again after resume")

    mark = len(rig.states)
    reply = rig.trigger("abort")
    assert reply.success and "aborted (abort requested)" in reply.message
    aborted = rig.state_with("aborted (abort requested)", after=mark)
    assert aborted.state == "aborted" and aborted.lp_setpoint_rpm * RPM > held[0]
    assert cli.wait_exit(EXIT_SAFEGUARD_S) == 1, cli.logs()
    out = cli.stdout()
    assert "failed: schedule 'long': aborted (abort requested) at" in out
    assert " %  t = " in out and cli.stderr() == ""
    assert_holds(rig, aborted)
