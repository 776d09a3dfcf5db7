"""The speed-command node in a child process, driven from this test process
over topics, the RunSchedule action and the Trigger services."""

from __future__ import annotations

import math

import pytest

from speed_rig import FAST, NODE, RPM, Rig

QUICK_YAML = """name: quick
lp: {start: 0, segments: [{kind: ramp, to: 600, rate: 300}, {kind: hold, duration: 0.5}]}
hp: {ratio: 1.5}
"""
LONG_YAML = """name: long
lp: {start: 0, segments: [{kind: ramp, to: 3000, rate: 300}]}
hp: {ratio: 1.5}
"""


@pytest.fixture
def rig(spawn, rclpy_node, spin_until):
    child = spawn.module(NODE, "--ros-args", *FAST, name="speed_command")
    r = Rig(rclpy_node, spin_until, child)
    r.ready()
    return r


def test_topic_command_ramps_at_the_rate_and_bad_commands_keep_the_last_setpoint(rig):
    assert rig.setpoints[-1][1:] == (0.0, 0.0)
    start = len(rig.setpoints)
    rig.command([600, 900, 300])
    ack = rig.state_with("speed command [600, 900, 300]: accepted")
    assert ack.schedule == "command" and ack.state in ("running", "done")
    rig.wait(lambda: rig.setpoints[-1][1] == pytest.approx(600 * RPM, rel=1e-12),
             "LP setpoint 600 r/min")
    ramp = [s for s in rig.setpoints[start:] if 0.0 < s[1] < 600 * RPM * (1 - 1e-12)]
    assert len(ramp) >= 10                               # 2 s at 50 Hz
    for (t0, lp0, _hp0), (t1, lp1, hp1) in zip(ramp, ramp[1:]):
        slope = (lp1 - lp0) / ((t1 - t0) * 1e-9)        # on the node's own stamps
        assert slope == pytest.approx(300 * RPM, rel=1e-9)
        assert hp1 == pytest.approx(1.5 * lp1, rel=1e-9)
    rig.state_with("speed command [600, 900, 300]: reached")

    for data, reason in (([math.nan], "data[0] (lp) = nan: must be a finite number >= 0 (r/min)"),
                         ([7000], "lp speed 7000 r/min exceeds speed limit lp.max_speed_rpm = "
                                  "6600 r/min"),
                         ([3500], "lp ends at 3500 r/min inside forbidden band [3350, 3705]"),
                         ([-5, 900], "data[0] (lp) = -5.0")):
        mark = len(rig.states)
        rig.command(data)
        state = rig.state_with(reason, after=mark)
        assert state.state == "rejected" and "rejected" in state.message
        after = rig.setpoints_after(10)                  # still publishing, value unchanged
        assert all(s[1:] == pytest.approx((600 * RPM, 900 * RPM), rel=1e-12) for s in after)
    assert rig.child.running()


def test_action_runs_an_inline_schedule_with_feedback(rig):
    feedback = []
    handle = rig.send_goal(feedback, yaml=QUICK_YAML)
    response = rig.result(handle)
    assert response.result.success, response.result.message
    assert response.result.duration_s == pytest.approx(2.5, abs=1e-9)
    assert "schedule 'quick': done after 2.5 s" in response.result.message
    assert feedback, "no feedback"
    progress = [f.progress for f in feedback]
    assert progress == sorted(progress) and 0.0 <= progress[0] and progress[-1] == 1.0
    for f in feedback:
        assert f.hp_setpoint_rpm == pytest.approx(1.5 * f.lp_setpoint_rpm, rel=1e-9)
        assert f.lp_setpoint_rpm == pytest.approx(min(300 * f.elapsed_s, 600), rel=1e-9,
                                                  abs=1e-9)
    assert rig.setpoints_after(3)[-1][1:] == pytest.approx((600 * RPM, 900 * RPM), rel=1e-12)
    state = rig.state_with("schedule 'quick': done")
    assert state.schedule == "quick" and state.state == "done" and state.progress == 1.0


def test_action_rejects_unknown_names_with_the_reason(rig):
    response = rig.result(rig.send_goal([], name="nosuch"))
    assert not response.result.success
    assert "schedule name = 'nosuch': no such schedule" in response.result.message
    assert "available: coastdown, dwell_steps, hp_crossing, runup, table_hp" in \
        response.result.message
    state = rig.state_with("no such schedule")
    assert state.state == "rejected" and state.schedule == "nosuch"


def test_pause_resume_abort_services(rig):
    assert not rig.trigger("pause").success                 # nothing to pause yet
    feedback = []
    handle = rig.send_goal(feedback, yaml=LONG_YAML)
    rig.wait(lambda: rig.setpoints[-1][1] > 300 * RPM, "LP above 300 r/min")
    reply = rig.trigger("pause")
    assert reply.success and "paused at" in reply.message
    held = rig.setpoints_after(1)[0][1:]
    assert all(s[1:] == held for s in rig.setpoints_after(15))   # 0.3 s of a paused schedule
    assert rig.trigger("resume").success
    rig.wait(lambda: rig.setpoints[-1][1] > held[0], "LP moving again after resume")
    reply = rig.trigger("abort")
    assert reply.success and "aborted (abort requested)" in reply.message
    response = rig.result(handle)
    assert not response.result.success and "aborted" in response.result.message
    last = rig.setpoints_after(1)[0][1:]
    assert all(s[1:] == last for s in rig.setpoints_after(10))   # abort holds
    assert 0.0 < last[0] < 3000 * RPM and last[1] == pytest.approx(1.5 * last[0], rel=1e-9)


def test_cancel_aborts_and_holds(rig):
    feedback = []
    handle = rig.send_goal(feedback, yaml=LONG_YAML)
    rig.wait(lambda: len(feedback) >= 1 and rig.setpoints[-1][1] > 0.0, "the schedule moving")
    cancel = handle.cancel_goal_async()
    rig.wait(cancel.done, "cancel response")
    response = rig.result(handle)
    assert response.status == 5                               # GoalStatus.STATUS_CANCELED
    assert "aborted (goal canceled)" in response.result.message
    last = rig.setpoints_after(1)[0][1:]
    assert all(s[1:] == last for s in rig.setpoints_after(10))


def test_node_on_sim_time_follows_the_clock(spawn, rclpy_node, spin_until):
    from builtin_interfaces.msg import Time
    from rosgraph_msgs.msg import Clock
    child = spawn.module(NODE, "--ros-args", *FAST, "-p", "use_sim_time:=true",
                         name="speed_command_sim")
    clock_pub = rclpy_node.create_publisher(Clock, "/clock", 10)
    rig = Rig(rclpy_node, spin_until, child)

    def tick(ns):
        clock_pub.publish(Clock(clock=Time(sec=ns // 10**9, nanosec=ns % 10**9)))

    t0 = 100 * 10**9                          # sim time 100 s, in ns
    step = 250_000_000                        # 0.25 s sim steps
    sent = {t0}

    def clock_and_ready():
        tick(t0)
        return rig.command_pub.get_subscription_count() > 0 and bool(rig.setpoints)
    rig.wait(clock_and_ready, "setpoints on sim time 100 s")
    rig.command([600, 900, 300])             # received while sim time stands at 100 s
    rig.state_with("speed command [600, 900, 300]: accepted")
    for k in range(1, 10):                    # as fast as we like in wall time
        t = t0 + step * k
        sent.add(t)
        mark = len(rig.setpoints)
        tick(t)
        rig.wait(lambda: any(s[0] == t for s in rig.setpoints[mark:]),
                 f"a setpoint stamped {t * 1e-9} s")
    assert {s[0] for s in rig.setpoints} <= sent         # stamped with our clock only
    for stamp, lp, hp in rig.setpoints:
        expect = min(300.0 * max(stamp - t0, 0) * 1e-9, 600.0) * RPM   # the ramp on sim time
        assert lp == pytest.approx(expect, rel=1e-9, abs=1e-12)
        assert hp == pytest.approx(1.5 * expect, rel=1e-9, abs=1e-12)
    assert rig.setpoints[-1][1] == pytest.approx(600 * RPM, rel=1e-12)   # reached at 102 s
    rig.state_with("speed command [600, 900, 300]: reached")
