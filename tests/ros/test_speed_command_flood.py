"""A flood of direct commands: the node evaluates at most max_command_rate_hz of them,
counts every one (received = accepted + rejected + dropped, plus what DDS reports lost
= what was sent), reports the counts on /diagnostics and /rig/schedule_state, and ends
with the last command in effect."""

from __future__ import annotations

import time

import pytest

from speed_rig import FAST, NODE, RPM, Rig

SENT = 2000
RATE_HZ = 1000.0           # the flood's pace (as in the report: 1 kHz)
MAX_RATE_HZ = 20.0         # the node's max_command_rate_hz in this test
LAST = [1200.0, 1800.0, 300.0]


def flood_commands():
    """Distinct commands (so each acknowledgement is recognisable), every 10th invalid,
    the last one valid."""
    out = []
    for i in range(SENT - 1):
        if i % 10 == 9:                                       # negative or over speed
            out.append([-1.0 - i] if i % 20 == 9 else [7000.0 + i])
        else:
            lp = 600.0 + 0.25 * i
            out.append([lp, 1.5 * lp, 300.0])
    return out + [LAST]


@pytest.fixture
def rig(spawn, rclpy_node, spin_until):
    child = spawn.module(NODE, "--ros-args", *FAST, "-p", f"max_command_rate_hz:={MAX_RATE_HZ}",
                         "-p", "diagnostics_period_s:=0.2", name="speed_command")
    r = Rig(rclpy_node, spin_until, child)
    r.ready()
    r.diagnostics_where(lambda d: True, "a first /diagnostics report")
    return r


def test_a_flood_is_counted_exactly_and_the_last_command_is_in_effect(rig):
    commands = flood_commands()
    t0 = time.monotonic()
    for i, data in enumerate(commands):          # paced like a 1 kHz sender (not asserted)
        rig.command(data)
        delay = t0 + (i + 1) / RATE_HZ - time.monotonic()
        if delay > 0:
            time.sleep(delay)

    def settled(d):
        return (int(d["commands_received"]) + int(d["commands_lost"]) == SENT
                and d["commands_waiting"] == "0")
    d = rig.diagnostics_where(settled, f"all {SENT} commands accounted for", timeout=60.0)
    received, accepted, rejected, dropped, lost = (
        int(d[f"commands_{k}"]) for k in ("received", "accepted", "rejected", "dropped", "lost"))
    assert received == accepted + rejected + dropped
    assert received + lost == SENT
    assert dropped > 0 and accepted > 0            # the gate refused the surplus
    assert d["max_command_rate_hz"] == "20"

    # the last command is the one in effect
    tag = "speed command [1200, 1800, 300]"
    rig.state_with(f"{tag}: accepted")
    rig.wait(lambda: rig.setpoints[-1][1:] == pytest.approx((1200 * RPM, 1800 * RPM),
                                                            rel=1e-12), "LP 1200, HP 1800 r/min")
    final = rig.state_with(f"{tag}: reached")
    assert final.lp_setpoint_rpm == pytest.approx(1200.0, rel=1e-12)
    assert final.hp_setpoint_rpm == pytest.approx(1800.0, rel=1e-12)

    # every evaluated command was answered once on schedule_state, no more often than the
    # gate allows on the node's own stamps
    first_ack = {}
    for s in rig.states:
        if s.message.startswith("speed command [") and (": accepted" in s.message or
                                                         ": rejected" in s.message):
            key = s.message.split(":")[0]
            first_ack.setdefault(key, s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec)
    assert len(first_ack) == accepted + rejected
    stamps = sorted(first_ack.values())
    for k, t in enumerate(stamps):
        in_second = sum(1 for u in stamps[k:] if u < t + 1.0)
        assert in_second <= MAX_RATE_HZ + 1

    # the counts are on schedule_state too, and the diagnostics warn
    note = (f"[commands received {received}, accepted {accepted}, rejected {rejected}, "
            f"dropped {dropped} (newer one within 1/20 s), lost {lost} (DDS)]")
    assert rig.state_with(note).message.endswith(note)
    assert d["level"] == 1                          # WARN while drops are recent
    assert rig.child.running()
