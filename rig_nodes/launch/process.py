"""One launched process: start, forward its output, signal it, judge how it ended.

Each child runs in its own process group, so a Ctrl-C in the terminal
reaches only the launcher, which then stops the children in order (SIGINT,
then SIGTERM, then SIGKILL); signals go to the whole group, so anything a
node starts stops with it. On Linux a child also gets SIGTERM if the
launcher dies without stopping it (PR_SET_PDEATHSIG), so a killed launcher
leaves no nodes behind.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from rig_nodes.launch.description import ProcessSpec
from rig_nodes.launch.output import LaunchOutput

#: Seconds to wait for the kernel to reap a process after SIGKILL before giving up on it.
KILL_REAP_S = 5.0
_PR_SET_PDEATHSIG = 1


@dataclass(frozen=True)
class ProcessResult:
    """How one process ended (or that it still runs: ``returncode`` None)."""

    label: str
    pid: int | None
    returncode: int | None
    signals_sent: tuple[str, ...]      # by the launcher, before the process ended
    seen_up: bool
    failed: bool
    reason: str                        # one line for people

    def describe(self) -> str:
        pid = f"pid {self.pid}" if self.pid is not None else "not started"
        return f"{self.label} ({pid}): {self.reason}"


def describe_returncode(returncode: int | None) -> str:
    if returncode is None:
        return "still running"
    if returncode < 0:
        try:
            return f"killed by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"killed by signal {-returncode}"
    return f"exit code {returncode}"


def judge(returncode: int | None, signals_sent: Sequence[str]) -> tuple[bool, str]:
    """(failed, reason) for a process that ended with ``returncode`` after ``signals_sent``.

    Exiting 0 is success. Without a stop signal any other ending is a failure.
    After the launcher's SIGINT/SIGTERM, dying of that signal (or its shell
    code 128+n) is a clean stop too; needing SIGKILL, or exiting with an error
    code when asked to stop (a recorder that lost data exits 1), is a failure.
    """
    how = describe_returncode(returncode)
    if returncode is None:
        return False, how
    after = f" after {'/'.join(signals_sent)}" if signals_sent else ""
    if returncode == 0:
        return False, how + after
    if not signals_sent:
        return True, how
    if "SIGKILL" in signals_sent:
        return True, f"{how}: did not stop on {'/'.join(signals_sent[:-1])} within the timeouts"
    for name in signals_sent:
        number = signal.Signals[name].value
        if returncode in (-number, 128 + number):
            return False, f"stopped by {name}" + (f" ({how})" if returncode > 0 else "")
    return True, how + after


class ManagedProcess:
    def __init__(self, spec: ProcessSpec, argv: list[str], env: Mapping[str, str],
                 output: LaunchOutput, sigterm_timeout: float, sigkill_timeout: float):
        self.spec = spec
        self.label = spec.label
        self.argv = argv
        self.env = dict(env)
        self.output = output
        self.sigterm_timeout = sigterm_timeout
        self.sigkill_timeout = sigkill_timeout
        self.popen: subprocess.Popen | None = None
        self.signals_sent: list[str] = []
        self.last_signal_at = 0.0
        self.up = False
        self.started_at = 0.0
        self.exit_seen = False               # the launcher has noticed the exit
        self._signals_at_exit: tuple[str, ...] = ()
        self._readers: list[threading.Thread] = []

    # --- life cycle ----------------------------------------------------------------------
    def start(self) -> None:
        self.popen = subprocess.Popen(
            self.argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, env=self.env, cwd=self.spec.cwd, process_group=0,
            preexec_fn=_die_with_parent())
        self.started_at = time.monotonic()
        screen_stdout = self.spec.output in ("screen", "both")
        for stream, pipe, to_screen in (("stdout", self.popen.stdout, screen_stdout),
                                        ("stderr", self.popen.stderr, True)):
            reader = threading.Thread(target=self._forward, args=(stream, pipe, to_screen),
                                      name=f"{self.label}-{stream}", daemon=True)
            reader.start()
            self._readers.append(reader)

    @property
    def pid(self) -> int | None:
        return None if self.popen is None else self.popen.pid

    @property
    def returncode(self) -> int | None:
        return None if self.popen is None else self.popen.poll()

    def running(self) -> bool:
        """The process itself runs (not yet reaped)."""
        return self.popen is not None and self.popen.poll() is None

    def alive(self) -> bool:
        """The process or anything left in its process group still runs."""
        if self.popen is None:
            return False
        if self.popen.poll() is None:
            return True
        try:   # the group id stays reserved while a member lives: no unrelated group is hit
            os.killpg(self.popen.pid, 0)
        except (ProcessLookupError, PermissionError):
            return False
        return True

    def note_exit(self) -> bool:
        """True once, when the launcher first sees that the process has ended."""
        if self.exit_seen or self.running() or self.popen is None:
            return False
        self.exit_seen = True
        self._signals_at_exit = tuple(self.signals_sent)
        return True

    # --- stopping ------------------------------------------------------------------------
    def send(self, sig: signal.Signals) -> None:
        if self.popen is None:
            return
        try:
            os.killpg(self.popen.pid, sig)
        except ProcessLookupError:
            return
        self.signals_sent.append(sig.name)
        self.last_signal_at = time.monotonic()

    def escalate(self, now: float, hurry: bool = False) -> None:
        """Send the next stop signal if the current one's timeout ran out (at once if hurried).

        Signals go to the process group, so a group whose leader has exited but
        whose other members live on is stopped the same way.
        """
        last = self.signals_sent[-1] if self.signals_sent else None
        waited = now - self.last_signal_at
        if last is None and self.starting():
            # Still importing (not in the graph yet): Python would turn SIGINT into a
            # KeyboardInterrupt traceback from inside some import. SIGTERM ends such a
            # process silently, and one that already installed its handlers (rclpy's,
            # runtime.StopSignal) stops on it as cleanly as on SIGINT.
            self.send(signal.SIGTERM)
        elif last is None:
            self.send(signal.SIGINT)
        elif last == "SIGINT" and (hurry or waited >= self.sigterm_timeout):
            self.send(signal.SIGTERM)
        elif last == "SIGTERM" and (hurry or waited >= self.sigkill_timeout):
            self.send(signal.SIGKILL)

    def starting(self) -> bool:
        """A node the launcher waits for that has not appeared in the graph yet."""
        return (not self.up and self.spec.node is not None and self.spec.node.fqn is not None
                and self.running())

    def given_up(self, now: float) -> bool:
        """SIGKILL was sent long enough ago: the process is stuck in the kernel."""
        return self.signals_sent[-1:] == ["SIGKILL"] and now - self.last_signal_at > KILL_REAP_S

    # --- results -------------------------------------------------------------------------
    def result(self) -> ProcessResult:
        returncode = self.returncode
        signals = self._signals_at_exit if self.exit_seen else tuple(self.signals_sent)
        failed, reason = judge(returncode, signals)
        if self.popen is None:
            reason = "not started"
        elif returncode is None and "SIGKILL" in signals:
            failed, reason = True, "survives SIGKILL (stuck in the kernel?)"
        return ProcessResult(self.label, self.pid, returncode, signals, self.up, failed, reason)

    def join_output(self, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        for reader in self._readers:
            reader.join(max(0.0, deadline - time.monotonic()))

    def _forward(self, stream: str, pipe, to_screen: bool) -> None:
        with pipe:
            for raw in iter(pipe.readline, b""):
                text = raw.decode("utf-8", errors="replace").rstrip("\r\n")
                self.output.line(self.label, stream, text, to_screen)


def _die_with_parent():
    """A preexec function giving the child SIGTERM when the launcher dies (Linux), else None.

    PR_SET_PDEATHSIG fires when the *thread* that started the child ends, so
    processes must be started from a thread that lives as long as the launch
    (the main thread, in `rig launch`).
    """
    if not sys.platform.startswith("linux"):
        return None
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    parent = os.getpid()

    def preexec() -> None:   # runs in the child between fork and exec: keep it minimal
        prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM))
        if os.getppid() != parent:     # the launcher died before prctl took effect
            os.kill(os.getpid(), signal.SIGTERM)

    return preexec
