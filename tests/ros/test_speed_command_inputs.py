"""Oversized and malformed input to the speed-command node over ROS: refused at once
with the size and the limit, never echoed, the node keeps running at the last valid
setpoint; inline goals get the verdict `rig schedule --check` gives; bad parameters
are one error line (exit 2)."""

from __future__ import annotations

import re
import time

import pytest

from rig_nodes.cli import main

from speed_rig import FAST, NODE, RPM, Rig, rss_kib

MB5 = 5 * 1024 * 1024
EXIT_SAFEGUARD_S = 60.0
#: Most a 5 MB refusal may leave behind in the node (before the fix: about 120 MB).
RSS_GROWTH_LIMIT_KIB = 48 * 1024


@pytest.fixture
def rig(spawn, rclpy_node, spin_until):
    child = spawn.module(NODE, "--ros-args", *FAST, name="speed_command")
    r = Rig(rclpy_node, spin_until, child)
    r.ready()
    return r


def settle_at(rig, lp, hp):
    rig.command([lp, hp, 300.0])
    tag = f"speed command [{lp:g}, {hp:g}, 300]"
    rig.state_with(f"{tag}: reached")


def test_a_5_mb_goal_is_refused_at_once_and_the_node_keeps_running(rig):
    settle_at(rig, 600, 900)
    rss_before = rss_kib(rig.child.pid)
    mark = len(rig.states)
    response = rig.result(rig.send_goal([], yaml="x" * MB5))
    assert not response.result.success
    assert response.result.message == (
        f"inline schedule: rejected: inline YAML: {MB5} bytes; a schedule is at most 65536 "
        "bytes (64 KiB), refused unread")
    state = rig.state_with("refused unread", after=mark)
    assert state.state == "rejected" and state.schedule == ""
    heartbeats = len(rig.states)
    rig.wait(lambda: len(rig.states) >= heartbeats + 3, "three more schedule_state messages")
    assert all(len(s.message) < 200 for s in rig.states[mark:])           # nothing echoed
    assert all(s[1:] == pytest.approx((600 * RPM, 900 * RPM), rel=1e-12)
               for s in rig.setpoints_after(10))
    assert rss_kib(rig.child.pid) - rss_before < RSS_GROWTH_LIMIT_KIB

    mark = len(rig.states)                       # a 5 MB name, too
    response = rig.result(rig.send_goal([], name="n" * MB5))
    assert not response.result.success and len(response.result.message) < 400
    assert f"({MB5} characters)" in response.result.message
    state = rig.state_with("must be a plain name", after=mark)
    assert len(state.schedule) <= 128

    settle_at(rig, 1200, 1800)                   # still taking commands
    assert rig.child.running()


GOOD = ("lp: {start: 0, segments: [{kind: hold, duration: 5.0e0}, "
        "{kind: ramp, to: 6.0e2, rate: 3.0e2}]}\nhp: {ratio: 15e-1}\n")
BAD = {
    "string number": "lp: {start: '300', segments: [{kind: hold, duration: 1}]}\n"
                     "hp: {ratio: 1.5}\n",
    "not a mapping": "root:x:0:0:root:/root:/bin/bash\n",
    "ends in band": "lp: {start: 0, segments: [{kind: ramp, to: 3.5e3, rate: 300}]}\n"
                    "hp: {ratio: 1.5}\n",
    "too large": GOOD + "#" + "x" * 70000 + "\n",
}


def check_reason(text, tmp_path, capsys):
    path = tmp_path / "probe.yaml"
    path.write_text(text)
    assert main(["schedule", "--check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    return re.sub(rf"^rig schedule: error: (schedule file {re.escape(repr(str(path)))}|"
                  r"schedule 'probe'): ", "", err)


def test_inline_goals_get_the_verdict_of_rig_schedule_check(rig, tmp_path, capsys):
    path = tmp_path / "good.yaml"
    path.write_text(GOOD)
    assert main(["schedule", "--check", str(path)]) == 0
    feedback = []
    handle = rig.send_goal(feedback, yaml=GOOD)
    response = rig.result(handle)
    assert response.result.success, response.result.message
    assert response.result.duration_s == pytest.approx(7.0, abs=1e-9)     # 5 s + 600/300 s
    assert rig.setpoints_after(1)[0][1:] == pytest.approx((600 * RPM, 900 * RPM), rel=1e-12)

    for key, text in BAD.items():
        response = rig.result(rig.send_goal([], yaml=text))
        assert not response.result.success, key
        node_reason = re.sub(r"^inline schedule: rejected: (inline YAML: )?", "",
                             response.result.message)
        assert node_reason == check_reason(text, tmp_path, capsys), key
    assert rig.setpoints_after(1)[0][1:] == pytest.approx((600 * RPM, 900 * RPM), rel=1e-12)


@pytest.mark.parametrize("args, line", [
    (["-p", "publish_rate_hz:=0"], "publish_rate_hz = 0: must be a finite number >= 1 and "
                                   "<= 1000 (Hz)"),
    (["-p", "hp_ratio:=11.0"], "hp_ratio = 11.0: must be a finite number >= -10 and <= 10"),
    (["-p", "max_command_rate_hz:=5000"], "max_command_rate_hz = 5000: must be a finite "
                                          "number >= 1 and <= 1000 (Hz)"),
    (["-p", "diagnostics_period_s:=abc"], "diagnostics_period_s = 'abc': must be a finite "
                                          "number >= 0.1 and <= 60 (s)"),
    (["-p", "default_rate_rpm_s:=1000.0"], "default_rate_rpm_s = 1000.0: must be a finite "
                                           "number >= 50 and <= 300"),
    (["-p", "schedules_dir:=/nonexistent"], "schedules_dir = '/nonexistent': must be an "
                                            "existing directory"),
    (["-p", "limits_file:=/etc/passwd"], "speed limits file '/etc/passwd': not a speed "
                                         "limits file: the YAML is a text string"),
    (["-p", "use_sim_time:=5"], "Trying to set parameter 'use_sim_time' to '5' of type "
                                "'INTEGER', expecting type 'BOOL'"),
    (["-p", "publish_rate_hz"], "failed to initialize rcl: Couldn't parse parameter override "
                                "rule: '-p publish_rate_hz'"),
])
def test_a_bad_parameter_is_one_error_line_and_exit_2(spawn, args, line):
    child = spawn.module(NODE, "--ros-args", *args, name="speed_command_bad")
    deadline = time.monotonic() + EXIT_SAFEGUARD_S
    while child.running():
        if time.monotonic() > deadline:
            pytest.fail(f"{child.describe()} did not exit\n{child.logs()}")
        time.sleep(0.05)
    assert child.returncode == 2, child.logs()
    err = child.stderr()
    assert err.count("\n") == 1 and err.startswith(f"speed_command: error: {line}"), err
    assert "root:x" not in err
