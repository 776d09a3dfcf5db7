"""The process manager: start a launch description, watch it, stop it cleanly.

    description = read_launch_file("config/rig.launch.yaml", {"record": "false"})
    with Launch(description, domain_id=42) as launch:   # start(); stop() at the end
        launch.wait_until_up(timeout=60)                # every named node in the graph
        ...
        results = launch.wait()                         # until all ended (policy below)

Policy (what ros2 launch does, plus failure handling):

* all processes start at once; a node counts as *up* when its fully
  qualified name appears in the ROS graph (`rig_nodes.launch.graph`); nodes
  without a ``name`` in the launch file and ``executable`` actions are not
  waited for;
* a process that ends with an error (non-zero exit code, or a signal the
  launcher did not send) makes the launcher stop all the others and the
  launch fails; one that exits 0 just ends, unless it has
  ``on_exit: shutdown``, which stops the others cleanly;
* stopping sends SIGINT to every process group at once (the rig's sinks,
  `contract.SINK_NODES`, only once the others have ended; a node still starting,
  not in the graph yet, gets SIGTERM instead, see `ManagedProcess.escalate`), SIGTERM to those
  still alive ``sigterm_timeout`` s later, SIGKILL ``sigkill_timeout`` s after
  that (per process: launch-file attribute, else the launcher's default);
  needing SIGKILL counts as a failure.

`run` is the command-line loop: signal handlers (Ctrl-C / SIGTERM stop
everything; a second one skips to the next signal), the wait for the nodes
to come up, supervision, and a summary; it returns the exit status.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Mapping
from pathlib import Path
from typing import TextIO

from rig_nodes.contract import RIG_NODES, SINK_NODES, rig_name
from rig_nodes.errors import ConfigError, RigError
from rig_nodes.launch.description import LaunchDescription, ProcessSpec
from rig_nodes.launch.output import LaunchOutput
from rig_nodes.launch.process import ManagedProcess, ProcessResult
from rig_nodes.ros_env import ros_environment, venv_python
from rig_nodes.validation import number

#: ros2 launch's defaults for the ExecuteProcess attributes of the same names, s.
DEFAULT_SIGTERM_TIMEOUT = 5.0
DEFAULT_SIGKILL_TIMEOUT = 5.0
#: How long `run` waits for every node to appear in the graph, s (a first run
#: compiles the simulator's numba kernels, which takes tens of seconds).
DEFAULT_UP_TIMEOUT = 120.0
#: Poll period of the supervision loops, s (exits and graph changes).
POLL_S = 0.05
#: Time given to the output readers to pass on a process's last lines, s.
OUTPUT_DRAIN_S = 2.0
#: The launcher's line when the whole launch is ready (`rig launch --wait-ready`).
READY_LINE = "rig ready"
#: Nodes that announce when they are wired up; any other node is ready when in the graph.
_RIG_FQNS = frozenset(rig_name(name) for name in RIG_NODES)
_SINK_FQNS = frozenset(rig_name(name) for name in SINK_NODES)


class LaunchError(RigError):
    """A launched process failed, or did not come up in time."""


class Launch:
    """Processes of one `LaunchDescription`, started and stopped together.

    Call `start` from a thread that lives as long as the launch (the main
    thread): on Linux the children are told to die with the thread that
    started them (see `rig_nodes.launch.process`).
    """

    def __init__(self, description: LaunchDescription, *,
                 env: Mapping[str, str] | None = None, domain_id: int | None = None,
                 sigterm_timeout: float = DEFAULT_SIGTERM_TIMEOUT,
                 sigkill_timeout: float = DEFAULT_SIGKILL_TIMEOUT,
                 stdout: TextIO | None = None, stderr: TextIO | None = None,
                 log_dir: str | Path | None | bool = None, python: str | None = None):
        """``env``: base environment of the children (default os.environ), completed by
        `ros_environment` (``domain_id`` overrides ROS_DOMAIN_ID). ``log_dir``: where
        ``launch.log`` (every line of every process) goes; None = a new directory under
        ROS_LOG_DIR, False = no log file."""
        self.description = description
        self.env = ros_environment(domain_id, base=os.environ if env is None else env)
        self.sigterm_timeout = number("sigterm_timeout", sigterm_timeout, low=0, high=3600,
                                      unit="s")
        self.sigkill_timeout = number("sigkill_timeout", sigkill_timeout, low=0, high=3600,
                                      unit="s")
        self.python = python or venv_python()
        self._streams = (stdout, stderr)
        self._log_dir = log_dir
        self.output: LaunchOutput | None = None
        self._processes: list[ManagedProcess] = []
        self._started = False
        self._stopping = False
        self._stop_reason: str | None = None      # set: the loops stop everything
        self._hurry = 0                           # extra Ctrl-Cs not acted on yet
        self._graph = None                        # GraphWatcher from start() to "all up"
        self._lock = threading.Lock()

    # --- context manager -----------------------------------------------------------------
    def __enter__(self) -> Launch:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Stop whatever still runs and close the launch log."""
        self._close_graph()
        self.stop()
        if self.output is not None:
            self.output.close()

    # --- API -----------------------------------------------------------------------------
    @property
    def processes(self) -> list[ManagedProcess]:
        return list(self._processes)

    def process(self, label: str) -> ManagedProcess:
        for proc in self._processes:
            if proc.label == label:
                return proc
        raise KeyError(label)

    @property
    def log_file(self) -> Path | None:
        return None if self.output is None else self.output.log_file

    def command_lines(self) -> list[tuple[ProcessSpec, list[str]]]:
        return [(spec, spec.argv(self.python)) for spec in self.description.processes]

    def process_env(self, spec: ProcessSpec) -> dict[str, str]:
        env = dict(self.env)
        for key, value in spec.env.items():
            if value is None:
                env.pop(key, None)
            else:
                env[key] = value
        return env

    def start(self) -> None:
        """Start every process; ConfigError if one could not even start (nothing started)."""
        if self._started:
            raise RigError("this launch has already been started")
        problems = self.description.problems()
        if problems:
            raise ConfigError("cannot launch " + str(self.description.file) + ":\n  "
                              + "\n  ".join(problems))
        self._started = True
        self.output = LaunchOutput(*self._streams, log_file=self._make_log_file())
        if self.output.log_file is not None:
            self.output.note(f"log file {self.output.log_file}")
        if any(self._expected_names()):
            # Join the graph before the nodes start: a short run could otherwise end
            # before this participant has even discovered it.
            from rig_nodes.launch.graph import GraphWatcher
            self._graph = GraphWatcher(self.env).__enter__()
        for spec, argv in self.command_lines():
            proc = ManagedProcess(
                spec, argv, self.process_env(spec), self.output,
                sigterm_timeout=_or(spec.sigterm_timeout, self.sigterm_timeout),
                sigkill_timeout=_or(spec.sigkill_timeout, self.sigkill_timeout))
            try:
                proc.start()
            except OSError as exc:
                self._close_graph()
                self.stop(f"{spec.label} could not be started")
                raise LaunchError(f"{spec.source}: {spec.label}: cannot start "
                                  f"{argv[0]!r}: {exc.strerror}") from None
            self._processes.append(proc)
            self.output.note(f"started {proc.label} (pid {proc.pid})")
            self.output.note(f"{proc.label} command: {' '.join(argv)}", to_screen=False)

    def wait_until_up(self, timeout: float) -> None:
        """Return when the launch is ready: every named node in the ROS graph, and every
        rig node (`rig_nodes.contract.RIG_NODES` in /rig) wired up with its peers, as it
        announces itself (`rig_nodes.nodes.readiness`). A node that already ended
        cleanly counts as ready (a short batch run).

        Raises LaunchError naming what did not appear when a process fails first or
        ``timeout`` s pass; returns early when a stop was requested. Nothing is stopped
        here. Prints "all nodes are up", then "rig ready: ..." (what `rig launch
        --wait-ready` waits for).
        """
        timeout = number("timeout", timeout, low=0, low_open=True, unit="s")
        named = [p for p in self._processes
                 if p.spec.node is not None and p.spec.node.fqn is not None]
        if not named or self._graph is None:
            for proc in self._processes:
                proc.up = proc.running()
            return
        t0 = time.monotonic()
        deadline = t0 + timeout
        in_graph = {p.label: p for p in named if not p.up}
        wired = {p.label: p for p in named if p.spec.node.fqn in _RIG_FQNS}
        try:
            while (in_graph or wired) and self._stop_reason is None:
                self._note_progress(in_graph, self._graph.node_names(), "up")
                if not in_graph:
                    self._note_progress(wired, self._graph.ready_names(), "wired up")
                self._supervise()
                for waiting in (in_graph, wired):
                    for label, proc in list(waiting.items()):
                        if proc.exit_seen:
                            result = proc.result()
                            if result.failed:
                                raise LaunchError(f"{label} ended before it was ready: "
                                                  f"{result.reason}")
                            del waiting[label]     # a short run that finished cleanly
                if not in_graph and not wired:
                    break
                if time.monotonic() > deadline:
                    raise LaunchError(self._not_ready_text(in_graph, wired, timeout))
                time.sleep(POLL_S)
        finally:
            self._close_graph()     # one DDS participant fewer on the domain
        if self._stop_reason is None:
            self.output.note("all nodes are up")
            self.output.note(f"{READY_LINE}: {', '.join(p.label for p in named)} "
                             f"({time.monotonic() - t0:.1f} s)")

    def _note_progress(self, waiting: dict, seen: set[str], what: str) -> None:
        for label, proc in list(waiting.items()):
            if proc.spec.node.fqn in seen:
                proc.up = True
                del waiting[label]
                self.output.note(f"{label} is {what} ({proc.spec.node.fqn}, "
                                 f"{time.monotonic() - proc.started_at:.1f} s after start)")

    def _not_ready_text(self, in_graph: dict, wired: dict, timeout: float) -> str:
        domain = self.env.get("ROS_DOMAIN_ID", "0")
        if in_graph:
            missing = ", ".join(f"{p.label} ({p.spec.node.fqn})" for p in in_graph.values())
            return f"not in the ROS graph after {timeout:g} s: {missing} (domain {domain})"
        missing = ", ".join(p.label for p in wired.values())
        return (f"not wired up with their peers after {timeout:g} s: {missing} (domain "
                f"{domain}; their logs say what they wait for)")

    def request_stop(self, reason: str) -> None:
        """Ask the supervision loop to stop everything (safe from a signal handler)."""
        if self._stop_reason is None:
            self._stop_reason = reason
        else:
            self._hurry += 1

    def wait(self, timeout: float | None = None) -> list[ProcessResult]:
        """Supervise until every process has ended; returns their results.

        Applies the policy (failure or on_exit: shutdown stops the others;
        `request_stop` too). With ``timeout``, TimeoutError if processes still
        run then (they are left running).
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        while any(p.alive() for p in self._processes):
            self._supervise()
            if self._stop_reason is not None:
                return self.stop()
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError(f"processes still running after {timeout:g} s: "
                                   + ", ".join(p.label for p in self._processes if p.alive()))
            time.sleep(POLL_S)
        self._supervise()
        return self._finish()

    def stop(self, reason: str | None = None) -> list[ProcessResult]:
        """Stop every process that still runs: SIGINT, then SIGTERM, then SIGKILL."""
        with self._lock:
            if self._stopping:
                return self.results()
            self._stopping = True
        if reason is not None and self._stop_reason is None:
            self._stop_reason = reason
        alive = [p for p in self._processes if p.alive()]
        if alive and self.output is not None:
            why = f" ({self._stop_reason})" if self._stop_reason else ""
            self.output.note(f"stopping {', '.join(p.label for p in alive)}{why}")
        # The rig's sinks (recorder, bridge) are asked last, once the rest has ended, so
        # that what the others publish while stopping (the analyzer's last estimates,
        # final diagnostics) is still recorded. Without such nodes all stop at once.
        sinks = [p for p in alive if p.spec.node is not None and
                 p.spec.node.fqn in _SINK_FQNS]
        while alive:
            now = time.monotonic()
            hurry, self._hurry = self._hurry > 0, 0
            producing = any(p.alive() for p in alive if p not in sinks)
            for proc in alive:
                if proc in sinks and producing and not hurry and not proc.signals_sent:
                    continue
                proc.escalate(now, hurry)
            self._supervise()
            stuck = [p for p in alive if p.given_up(now)]
            for proc in stuck:
                self.output.note(f"{proc.label} (pid {proc.pid}) survives SIGKILL; giving up "
                                 "on it")
            alive = [p for p in alive if p.alive() and p not in stuck]
            if alive:
                time.sleep(POLL_S / 2)
        return self._finish()

    def results(self) -> list[ProcessResult]:
        return [p.result() for p in self._processes]

    @property
    def failed(self) -> list[ProcessResult]:
        return [r for r in self.results() if r.failed]

    # --- command-line loop ---------------------------------------------------------------
    def run(self, up_timeout: float | None = DEFAULT_UP_TIMEOUT) -> int:
        """Start, wait until ready, supervise until the end; the exit status: 0 when the
        launch ended by itself and no process failed, 1 when one failed, 2 when it was
        not ready within ``up_timeout`` s, 128 + n when signal n stopped it cleanly (130
        for Ctrl-C, as a shell reports it).

        SIGINT/SIGTERM stop everything cleanly; each further one skips to the
        next stop signal. ``up_timeout`` None: do not wait for the graph.
        """
        stopped_by: list[int] = []
        not_ready = False

        def on_signal(signum, frame):   # only flags here; the loops act and print
            stopped_by.append(signum)
            self.request_stop(f"{signal.Signals(signum).name} received")

        previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT,
                                                                   signal.SIGTERM)}
        try:
            self.start()
            if up_timeout is None:
                self._close_graph()
            else:
                try:
                    self.wait_until_up(up_timeout)
                except LaunchError as exc:
                    self.output.note(f"error: {exc}")
                    not_ready = True
                    self.stop(str(exc))
            self.wait()
        finally:
            self.stop()
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        self._summary()
        self.close()
        if self.failed:
            return 1
        if not_ready:
            return 2
        return 128 + stopped_by[0] if stopped_by else 0

    # --- internals -----------------------------------------------------------------------
    def _expected_names(self) -> list[str]:
        return [s.node.fqn for s in self.description.processes
                if s.node is not None and s.node.fqn is not None]

    def _close_graph(self) -> None:
        if self._graph is not None:
            graph, self._graph = self._graph, None
            graph.__exit__(None, None, None)

    def _supervise(self) -> None:
        """Notice processes that ended; a failure (or on_exit: shutdown) requests a stop."""
        for proc in self._processes:
            if not proc.note_exit():
                continue
            proc.join_output(OUTPUT_DRAIN_S)
            result = proc.result()
            if self._stopping:
                self.output.note(f"{proc.label} stopped: {result.reason}")
            elif result.failed:
                self.output.note(f"{proc.label} (pid {proc.pid}) failed: {result.reason}")
                self.request_stop(f"{proc.label} failed: {result.reason}")
            elif proc.spec.on_exit_shutdown:
                self.output.note(f"{proc.label} ended ({result.reason}); on_exit: shutdown")
                self.request_stop(f"{proc.label} ended, on_exit: shutdown")
            else:
                self.output.note(f"{proc.label} ended ({result.reason})")

    def _finish(self) -> list[ProcessResult]:
        for proc in self._processes:
            proc.join_output(OUTPUT_DRAIN_S)
        self._supervise()
        return self.results()

    def _summary(self) -> None:
        if self.output is None:
            return
        results = self.results()
        width = max((len(r.label) for r in results), default=0)
        for r in results:
            mark = "FAILED" if r.failed else "ok"
            self.output.note(f"  {r.label:<{width}}  pid {r.pid}  {mark}: {r.reason}")
        failed = [r.label for r in results if r.failed]
        self.output.note(f"failed: {', '.join(failed)}" if failed else
                         f"all {len(results)} processes ended cleanly")

    def _make_log_file(self) -> Path | None:
        if self._log_dir is False:
            return None
        if self._log_dir is None or self._log_dir is True:
            stamp = time.strftime("%Y-%m-%d-%H-%M-%S")
            directory = Path(self.env["ROS_LOG_DIR"]) / f"rig_launch_{stamp}_{os.getpid()}"
        else:
            directory = Path(self._log_dir)
        return directory / "launch.log"


def _or(value: float | None, default: float) -> float:
    return default if value is None else value
