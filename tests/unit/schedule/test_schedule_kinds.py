"""Every schedule kind against its closed-form trajectory on schedule time."""

import math

import pytest

from rig_nodes.schedule import (
    RAD_S_PER_RPM,
    IndependentHp,
    RatioLock,
    TableLock,
    check_schedule,
    linear_move,
    load_limits,
    load_schedule,
    parse_schedule,
)

RPM = 2 * math.pi / 60  # independent of the package's constant


def test_rpm_constant():
    assert RAD_S_PER_RPM == pytest.approx(RPM, rel=1e-15)
    assert 60 * RAD_S_PER_RPM / (2 * math.pi) == pytest.approx(1.0, rel=1e-15)


def doc(lp, hp="hp: {ratio: 1.5}"):
    return parse_schedule(f"lp:\n{lp}\n{hp}\n")


def test_runup_ramp_hits_its_target_at_the_formula_time():
    s = load_schedule("runup")
    # hold 2 s at 300, ramp 5700 r/min at 100 r/min/s = 57 s, hold 1 s
    assert s.lp.times == pytest.approx((0, 2, 59, 60), abs=1e-12)
    assert s.duration == pytest.approx(60.0, abs=1e-12)
    for n in (300.0, 1000.0, 3528.0, 4524.0, 5999.0, 6000.0):
        t = 2.0 + (n - 300.0) / 100.0          # closed-form crossing time
        lp, hp = s.setpoint(t)
        assert lp == pytest.approx(n * RPM, rel=1e-12)
        assert hp == pytest.approx(1.5 * n * RPM, rel=1e-12)
    assert s.setpoint(59.0)[0] == pytest.approx(6000 * RPM, rel=1e-15)
    assert s.setpoint(60.5) == s.setpoint(60.0) == s.setpoint(1e6)  # holds the end
    assert s.setpoint(-1.0) == s.setpoint(0.0)


def test_ramp_with_duration_and_coast_down():
    s = doc("  start: 6000\n  segments:\n  - {kind: ramp, to: 1000, duration: 40}")
    rate = 5000 / 40
    for t in (0.0, 0.1, 13.0, 39.9, 40.0):
        assert s.setpoint(t)[0] == pytest.approx((6000 - rate * t) * RPM, rel=1e-12)
    c = load_schedule("coastdown")
    assert c.lp.times == pytest.approx((0, 2, 59), abs=1e-12)
    assert c.setpoint(2 + 28.5)[0] == pytest.approx(3150 * RPM, rel=1e-12)


def test_ratio_lock_holds_to_rounding_everywhere():
    s = load_schedule("runup")
    for k in range(601):
        lp, hp = s.setpoint(k * 0.1)
        assert hp == pytest.approx(1.5 * lp, rel=1e-9)
    assert isinstance(s.hp_rule, RatioLock)


def test_dwell_steps_staircase():
    s = load_schedule("dwell_steps")
    # 1000 (dwell 10) ramp 10 s to 2000 (dwell 10) ... : knots every 10 s
    expected = [(0, 1000), (10, 1000)]
    for n in (2000, 3000, 4000, 5000, 6000):
        expected += [(expected[-1][0] + 10, n), (expected[-1][0] + 20, n)]
    assert s.lp.times == pytest.approx([t for t, _ in expected], abs=1e-12)
    assert s.lp.rpm == pytest.approx([n for _, n in expected], abs=1e-12)
    assert s.setpoint(55.0)[0] == pytest.approx(3500 * RPM, rel=1e-12)   # mid-ramp 3000->4000
    assert s.setpoint(45.0)[0] == pytest.approx(3000 * RPM, rel=1e-15)   # dwell at 3000
    assert s.segment_at(55.0)[0].where == "lp.segments[0].speeds[3]"
    assert s.segment_at(65.0)[0].detail == "dwell 4000 r/min for 10 s"


def test_steps_with_per_step_dwells_and_ramps():
    s = doc("  start: 0\n  segments:\n  - {kind: steps, speeds: [600, 300], dwell: [5, 2], "
            "rate: 60}")
    assert s.lp.times == pytest.approx((0, 10, 15, 20, 22), abs=1e-12)
    assert s.setpoint(12)[0] == pytest.approx(600 * RPM, rel=1e-15)
    assert s.setpoint(17.5)[0] == pytest.approx(450 * RPM, rel=1e-12)


def test_time_table_exact_at_knots_and_midpoints():
    s = load_schedule("table_hp")
    pts = [(0, 300), (2, 300), (59, 6000), (61, 6000)]
    for t, n in pts:
        assert s.setpoint(t)[0] == pytest.approx(n * RPM, rel=1e-15)
    for (t0, n0), (t1, n1) in zip(pts, pts[1:]):
        assert s.setpoint((t0 + t1) / 2)[0] == pytest.approx((n0 + n1) / 2 * RPM, rel=1e-12)


def test_hp_table_of_lp_exact_at_knots_and_midpoints():
    s = load_schedule("table_hp")
    table = [(0, 0), (1000, 2000), (3000, 5000), (6000, 8400)]
    assert isinstance(s.hp_rule, TableLock)
    for lp, hp in table[1:]:                 # time at which LP reaches the knot
        t = 2 + (lp - 300) / 100
        assert s.setpoint(t)[1] == pytest.approx(hp * RPM, rel=1e-12)
    for (l0, h0), (l1, h1) in zip(table[1:], table[2:]):
        t = 2 + ((l0 + l1) / 2 - 300) / 100
        assert s.setpoint(t)[1] == pytest.approx((h0 + h1) / 2 * RPM, rel=1e-12)
    # at LP = 300 r/min the table gives 600 r/min (between 0 and 2000)
    assert s.setpoint(0.0)[1] == pytest.approx(600 * RPM, rel=1e-15)


def test_compiled_hp_track_agrees_with_runtime_composition():
    """The HP track used by the limit checks equals HP evaluated from LP."""
    for name in ("table_hp", "runup", "dwell_steps"):
        s = load_schedule(name)
        for k in range(1001):
            t = s.duration * k / 1000
            assert s.hp.at(t) == pytest.approx(s.setpoint(t)[1], rel=1e-12, abs=1e-12)


def test_independent_hp_and_shorter_track_holds():
    s = load_schedule("hp_crossing")
    assert isinstance(s.hp_rule, IndependentHp)
    assert s.duration == pytest.approx(115.0, abs=1e-12)
    assert s.setpoint(26.25) == pytest.approx((2500 * RPM, (3750 + 2625) * RPM), rel=1e-12)
    assert s.setpoint(52.5)[1] == pytest.approx(9000 * RPM, rel=1e-15)
    assert s.setpoint(57.5 + 52.5)[1] == pytest.approx(3750 * RPM, rel=1e-12)
    short = parse_schedule("lp: {start: 1000, segments: [{kind: ramp, to: 2000, rate: 100}]}\n"
                           "hp: {start: 0, segments: [{kind: hold, duration: 30}]}")
    assert short.duration == 30.0
    assert short.setpoint(20.0)[0] == pytest.approx(2000 * RPM, rel=1e-15)  # LP held after 10 s
    assert short.segment_at(20.0)[0].detail.startswith("holds 2000")


def test_sequences_concatenate_continuously():
    s = doc("  start: 1000\n  segments:\n  - kind: sequence\n    repeat: 3\n    segments:\n"
            "    - {kind: ramp, to: 2000, rate: 100}\n    - {kind: hold, duration: 5}\n"
            "    - {kind: ramp, to: 1000, rate: 50}\n  - {kind: hold, duration: 1, speed: 1000}")
    assert s.duration == pytest.approx(3 * (10 + 5 + 20) + 1, abs=1e-12)
    for k in range(3):
        assert s.setpoint(35 * k + 10)[0] == pytest.approx(2000 * RPM, rel=1e-15)
        assert s.setpoint(35 * k + 25)[0] == pytest.approx(1500 * RPM, rel=1e-12)
    eps = 1e-9
    for t in s.lp.times[1:-1]:          # no jump at any joint: |Δ| <= rate · 2 eps
        jump = abs(s.setpoint(t + eps)[0] - s.setpoint(t - eps)[0])
        assert jump <= 100 * RPM * 2 * eps * 1.01
    assert s.segment_at(36.0)[0].where == "lp.segments[0](pass 2).segments[0]"


def test_then_joins_schedules_and_keeps_values():
    approach = linear_move("runup", (0.0, 0.0), (300.0, 450.0), 100.0, where="approach")
    run = load_schedule("runup")
    plan = approach.then(run)
    assert plan.duration == pytest.approx(3.0 + 60.0, abs=1e-12)
    for t in (0.0, 1.5, 3.0, 10.0, 40.0, 63.0):
        expect = approach.setpoint(t) if t <= 3 else run.setpoint(t - 3)
        assert plan.setpoint(t) == pytest.approx(expect, rel=1e-12)
    assert plan.name == "runup"
    assert plan.segment_at(1.0)[0].where == "approach lp"


def test_linear_move_semantics():
    # LP moves at the rate, HP arrives together: ratio 1.5 kept on the way
    m = linear_move("command", (2000.0, 3000.0), (3000.0, 4500.0), 100.0)
    assert m.duration == pytest.approx(10.0, abs=1e-12)
    for t in (0.0, 2.5, 5.0, 10.0):
        lp, hp = m.setpoint(t)
        assert lp == pytest.approx((2000 + 100 * t) * RPM, rel=1e-12)
        assert hp == pytest.approx(1.5 * lp, rel=1e-9)
    # only HP changes: the rate applies to HP
    h = linear_move("command", (2000.0, 3000.0), (2000.0, 2500.0), 50.0)
    assert h.duration == pytest.approx(10.0, abs=1e-12)
    # nothing changes: an empty move
    z = linear_move("command", (2000.0, 3000.0), (2000.0, 3000.0), 50.0)
    assert z.duration == 0.0 and z.setpoint(5.0) == pytest.approx((2000 * RPM, 3000 * RPM))


def test_all_shipped_schedules_pass_the_default_limits():
    limits = load_limits()
    from rig_nodes.schedule import available_schedules
    names = available_schedules()
    assert {"runup", "coastdown", "dwell_steps", "hp_crossing", "table_hp"} <= set(names)
    for name in names:
        s = load_schedule(name)
        check_schedule(s, limits)
        assert s.description, f"{name} has no description"


def test_runup_crosses_both_critical_speeds_and_hp_within_limit():
    s, limits = load_schedule("runup"), load_limits()
    lp_crit = (3528.0, 4524.0)
    assert s.lp.start_rpm < min(lp_crit) and s.lp.end_rpm > max(lp_crit)
    for c in lp_crit:
        assert limits.lp.band_containing(c) is not None   # each critical has a band
    assert max(s.hp.rpm) == pytest.approx(9000.0) and max(s.hp.rpm) <= limits.hp.max_speed_rpm
    assert 55.0 <= s.duration <= 65.0
