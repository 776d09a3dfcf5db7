"""Rate gate and exact counts of direct speed commands (no ROS).

A command is a target, so only the newest one matters: the node evaluates at
most `max_rate_hz` commands per second of wall time, and a command that
arrives before the next evaluation is due replaces the one waiting, which is
counted as dropped.  The newest command is therefore always evaluated (a
flood ends with its last command in effect, if that one is valid), and the
counts add up exactly at every moment:

    received = accepted + rejected + dropped + pending      (pending: 0 or 1)

`lost` counts what the middleware reports it lost before the node saw it
(not part of `received`).
"""

from __future__ import annotations

from dataclasses import dataclass

from rig_nodes.validation import number

#: Bounds of the node's max_command_rate_hz, Hz.
MIN_RATE_HZ, MAX_RATE_HZ = 1.0, 1000.0


@dataclass
class CommandCounts:
    received: int = 0      # taken from the subscription by the node
    accepted: int = 0      # evaluated and in effect (until the next one)
    rejected: int = 0      # evaluated and refused (invalid, over a limit, schedule active)
    dropped: int = 0       # replaced by a newer command before it was evaluated
    lost: int = 0          # reported lost by the middleware (never received)

    def summary(self, rate_hz: float, pending: int = 0) -> str:
        waiting = f", {pending} waiting" if pending else ""
        return (f"commands received {self.received}, accepted {self.accepted}, rejected "
                f"{self.rejected}, dropped {self.dropped} (newer one within 1/{rate_hz:g} s), "
                f"lost {self.lost} (DDS){waiting}")


class CommandGate:
    """Holds the newest command until the gate is open; counts everything."""

    def __init__(self, max_rate_hz: float):
        self.max_rate_hz = number("max_command_rate_hz", max_rate_hz, low=MIN_RATE_HZ,
                                  high=MAX_RATE_HZ, unit="Hz; commands evaluated per second")
        self.interval_s = 1.0 / self.max_rate_hz
        self.counts = CommandCounts()
        self._pending = None
        self._next_s: float | None = None     # earliest wall time of the next evaluation

    @property
    def pending(self) -> int:
        return 0 if self._pending is None else 1

    def offer(self, data) -> None:
        """A command taken from the subscription; replaces (drops) one still waiting."""
        self.counts.received += 1
        if self._pending is not None:
            self.counts.dropped += 1
        self._pending = data

    def take_due(self, now_s: float):
        """The waiting command if one may be evaluated at wall time `now_s` (s), else None.

        Evaluations keep to a grid of `interval_s` (the next slot is one interval after
        the previous slot, not after the moment it was used), so a timer's jitter does
        not lower the rate; over any second at most max_rate_hz + 1 are evaluated.
        """
        if self._pending is None or (self._next_s is not None and now_s < self._next_s):
            return None
        behind = self._next_s is None or now_s - self._next_s >= self.interval_s
        self._next_s = (now_s if behind else self._next_s) + self.interval_s
        data, self._pending = self._pending, None
        return data

    def settled(self, accepted: bool) -> None:
        """The outcome of a command `take_due` handed out."""
        if accepted:
            self.counts.accepted += 1
        else:
            self.counts.rejected += 1

    def lost(self, count: int) -> None:
        self.counts.lost += max(0, int(count))
