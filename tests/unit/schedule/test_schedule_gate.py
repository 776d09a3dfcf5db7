"""The command rate gate on a hand-made wall clock: at most max_command_rate_hz commands
evaluated, the newest one always wins, and the counts add up exactly."""

import pytest

from rig_nodes.errors import RigError
from rig_nodes.schedule.gate import CommandGate


def flood(gate, n, rate_hz, evaluate, t0=0.0):
    """`n` commands at `rate_hz`, the gate polled at every arrival and every 1 ms between."""
    evaluated = []
    for i in range(n):
        t = t0 + i / rate_hz
        gate.offer([1000.0 + i])
        for k in range(int(1000 / rate_hz) or 1):
            data = gate.take_due(t + k * 1e-3)
            if data is not None:
                evaluated.append((t + k * 1e-3, data))
                gate.settled(evaluate(data))
    return evaluated


def test_a_1_khz_flood_evaluates_50_per_second_and_ends_with_the_last_command():
    gate = CommandGate(50.0)
    evaluated = flood(gate, 10_000, 1000.0, lambda data: True)      # 10 s at 1 kHz
    t_end = 10.0
    while gate.pending:                                             # the gate opens again
        data = gate.take_due(t_end)
        if data is not None:
            evaluated.append((t_end, data))
            gate.settled(True)
        t_end += 1e-3
    c = gate.counts
    assert c.received == 10_000 == c.accepted + c.rejected + c.dropped
    assert c.accepted == len(evaluated)
    assert 500 <= c.accepted <= 501                                 # 50 Hz over 10 s
    assert evaluated[-1][1] == [1000.0 + 9_999]                    # the last one is in effect
    for second in range(10):
        in_window = [t for t, _ in evaluated if second <= t < second + 1]
        assert len(in_window) <= 51


def test_counts_add_up_at_every_moment_with_rejections():
    gate = CommandGate(20.0)
    for i in range(1000):
        gate.offer([float(i)])
        data = gate.take_due(i * 1e-3)
        if data is not None:
            gate.settled(data[0] % 2 == 0)                          # odd ones are refused
        c = gate.counts
        assert c.received == c.accepted + c.rejected + c.dropped + gate.pending
    gate.lost(7)
    assert gate.counts.lost == 7 and gate.counts.received == 1000
    assert gate.counts.accepted + gate.counts.rejected == 20       # 1 s at 20 Hz


def test_a_single_command_is_evaluated_at_once():
    gate = CommandGate(50.0)
    gate.offer([600.0])
    assert gate.take_due(123.4) == [600.0]
    gate.offer([700.0])                                 # 1 ms later: waits its turn
    assert gate.take_due(123.401) is None and gate.pending == 1
    assert gate.take_due(123.42) == [700.0]


@pytest.mark.parametrize("rate", [0.0, 0.5, 1001.0, float("nan"), "fast", True])
def test_the_rate_is_bounded(rate):
    with pytest.raises(RigError, match=r"^max_command_rate_hz = .*: must be a finite number "
                                       r">= 1 and <= 1000 \(Hz"):
        CommandGate(rate)
