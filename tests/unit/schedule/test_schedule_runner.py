"""Runner state machine and the speed controller, driven by a hand-made clock."""

import math

import pytest

from rig_nodes.errors import RigError
from rig_nodes.schedule import (
    ABORTED,
    COMMAND,
    DONE,
    IDLE,
    PAUSED,
    REJECTED,
    RUNNING,
    ScheduleRunner,
    SpeedController,
    load_limits,
    load_schedule,
)

RPM = 2 * math.pi / 60


def test_runner_runs_to_done_and_holds_the_end():
    s = load_schedule("runup")
    r = ScheduleRunner(s, now=100.0)
    assert r.state == RUNNING and r.progress == 0.0
    assert r.update(100.0 + 30.0) == pytest.approx(s.setpoint(30.0), rel=1e-15)
    assert r.progress == pytest.approx(0.5, rel=1e-12)
    r.update(100.0 + 60.0)
    assert r.state == DONE and r.progress == 1.0 and r.elapsed_s == pytest.approx(60.0)
    assert r.update(1000.0) == s.setpoint(60.0)


def test_pause_resume_shifts_the_rest_by_the_paused_time():
    s = load_schedule("runup")
    r = ScheduleRunner(s, now=10.0)
    r.update(20.0)
    r.pause(20.0)
    held = r.setpoint
    for t in (21.0, 25.0, 29.9):
        assert r.update(t) == held and r.state == PAUSED
    r.resume(30.0)
    for t in (30.0, 35.5, 50.0):
        assert r.update(t) == pytest.approx(s.setpoint(t - 10.0 - 10.0), rel=1e-15)
    assert r.elapsed_s == pytest.approx(30.0, abs=1e-12)
    r.update(10.0 + 10.0 + 60.0)
    assert r.state == DONE


def test_abort_holds_the_last_value():
    s = load_schedule("runup")
    r = ScheduleRunner(s, now=0.0)
    r.update(20.0)
    r.abort(21.0)
    held = s.setpoint(21.0)
    assert r.state == ABORTED and r.setpoint == pytest.approx(held, rel=1e-15)
    assert r.update(50.0) == r.setpoint and r.update(1e5) == pytest.approx(held, rel=1e-15)
    with pytest.raises(RigError, match="resume: schedule 'runup' is aborted, not paused"):
        r.resume(60.0)
    with pytest.raises(RigError, match="is aborted, not running or paused"):
        r.abort(60.0)


def test_clock_running_backwards_stalls_instead_of_rewinding():
    s = load_schedule("runup")
    r = ScheduleRunner(s, now=0.0)
    r.update(30.0)
    at30 = r.setpoint
    assert r.update(5.0) == at30             # sim clock reset to 5 s
    assert r.update(6.0) == pytest.approx(s.setpoint(31.0), rel=1e-12)


def controller(**kw):
    return SpeedController(load_limits(), **kw)


def test_direct_command_ramps_from_current_setpoint_at_rate():
    c = controller(default_rate_rpm_s=100.0, hp_ratio=1.5)
    assert c.state().state == IDLE
    out = c.command([3000.0, 4500.0, 200.0], now=5.0)
    assert out.accepted and out.state.state == RUNNING and out.state.schedule == COMMAND
    assert out.message.startswith("speed command [3000, 4500, 200]: accepted")
    lp, hp = c.update(5.0 + 7.5)                       # 200 r/min/s for 7.5 s
    assert lp == pytest.approx(1500 * RPM, rel=1e-12) and hp == pytest.approx(2250 * RPM)
    c.update(5.0 + 15.0)
    st = c.state()
    assert st.state == DONE and st.lp_setpoint_rpm == pytest.approx(3000, rel=1e-12)
    assert "reached" in st.message
    # LP only: HP locked by the ratio, default rate 100 r/min/s from 3000 r/min
    out = c.command([2000.0], now=100.0)
    assert out.accepted
    assert c.update(105.0) == pytest.approx((2500 * RPM, 3750 * RPM), rel=1e-12)
    # a new command retargets from wherever the ramp is
    assert c.command([1000.0, 1500.0], now=105.0).accepted
    assert c.update(110.0) == pytest.approx((2000 * RPM, 3000 * RPM), rel=1e-12)


def test_schedule_starts_with_an_approach_ramp_and_reports_progress():
    c = controller(default_rate_rpm_s=100.0)
    out = c.run_named("runup", now=0.0)
    assert out.accepted and "3 s approach" in out.message
    assert c.update(1.5) == pytest.approx((150 * RPM, 225 * RPM), rel=1e-12)
    c.update(3.0 + 30.0)
    st = c.state()
    assert st.schedule == "runup" and st.state == RUNNING
    assert st.progress == pytest.approx(33.0 / 63.0, rel=1e-12)
    assert st.lp_setpoint_rpm == pytest.approx(300 + 100 * 28, rel=1e-12)
    assert "lp.segments[1]" in c.describe_segment()
    c.update(63.0)
    assert c.state().state == DONE and c.state().hp_setpoint_rpm == pytest.approx(9000.0)


def test_pause_resume_abort_through_the_controller():
    c = controller()
    c.run_named("runup", now=0.0)
    c.update(10.0)                                     # LP 300 + 100·5 = 800 r/min
    assert c.pause(10.0).accepted and c.state().state == PAUSED
    assert c.update(20.0) == pytest.approx((800 * RPM, 1200 * RPM), rel=1e-12)
    assert c.resume(20.0).accepted
    assert c.update(25.0) == pytest.approx((1300 * RPM, 1950 * RPM), rel=1e-12)
    out = c.abort(25.0)
    assert out.accepted and c.state().state == ABORTED and "holding" in out.message
    assert c.update(99.0) == pytest.approx((1300 * RPM, 1950 * RPM), rel=1e-12)


def test_pause_inside_a_forbidden_band_is_refused_and_the_run_goes_on():
    c = controller()
    c.run_named("runup", now=0.0)                    # 3 s approach, 2 s hold, ramp from 300
    c.update(3.0 + 2.0 + 33.0)                       # LP 3600 r/min, inside [3350, 3705]
    out = c.pause(38.0)
    assert not out.accepted and out.state.state == REJECTED
    assert "lp setpoint 3600 r/min is inside forbidden band [3350, 3705]" in out.message
    assert c.state().state == RUNNING                # the run is not disturbed


def test_abort_inside_a_band_is_accepted_with_a_warning():
    c = controller()
    c.run_named("runup", now=0.0)
    out = c.abort(38.0)
    assert out.accepted and "WARNING: lp holds inside forbidden band [3350, 3705]" in out.message


def test_second_schedule_and_commands_are_refused_while_one_runs():
    c = controller()
    c.run_named("runup", now=0.0)
    out = c.run_named("coastdown", now=1.0)
    assert not out.accepted and "schedule 'runup' is running; abort it first" in out.message
    out = c.command([1000.0], now=1.0)
    assert not out.accepted and out.state.state == REJECTED and out.state.schedule == COMMAND
    assert c.state().state == RUNNING and c.state().schedule == "runup"


def test_rejection_keeps_the_last_valid_setpoint_and_is_reported_when_idle():
    c = controller()
    c.command([2000.0], now=0.0)
    c.update(100.0)
    before = c.update(100.0)
    out = c.command([float("inf")], now=100.0)
    assert not out.accepted
    assert c.update(101.0) == before
    st = c.state()
    assert st.state == REJECTED and st.message == out.message
    assert st.lp_setpoint_rpm == pytest.approx(2000.0)
    assert c.command([2500.0], now=101.0).accepted and c.state().state == RUNNING


def test_controller_parameters_are_validated():
    with pytest.raises(RigError, match=r"default_rate_rpm_s = 400.0: .*<= 300"):
        controller(default_rate_rpm_s=400.0)
    with pytest.raises(RigError, match=r"hp_ratio = 0.0: must not be 0"):
        controller(hp_ratio=0.0)
    with pytest.raises(RigError, match=r"hp_ratio = -11.0: must be a finite number >= -10"):
        controller(hp_ratio=-11.0)


def test_same_input_same_output():
    runs = []
    for _ in range(2):
        c = controller()
        c.run_named("dwell_steps", now=0.0)
        runs.append([c.update(0.37 * k) for k in range(400)])
    assert runs[0] == runs[1]


def test_a_counter_rotating_hp_follows_a_negative_ratio_within_its_limits():
    c = controller(hp_ratio=-1.5)
    out = c.command([2000.0], now=0.0)
    assert out.accepted, out.message
    c.update(1000.0)
    assert c.setpoint_rpm == pytest.approx((2000.0, -3000.0))
    # the limits bound |HP|: -10 000 r/min is beyond hp.max_speed_rpm = 9900
    out = c.command([6000.0, -10000.0, 100.0], now=1000.0)
    assert not out.accepted and "hp speed 10000 r/min exceeds speed limit hp.max_speed_rpm" \
        in out.message
    # the spool does not reverse: a positive HP from a counter-rotating state is refused
    out = c.command([2000.0, 3000.0, 100.0], now=1001.0)
    assert not out.accepted and "hp speed changes sign" in out.message
    assert c.setpoint_rpm == pytest.approx((2000.0, -3000.0))
