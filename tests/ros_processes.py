"""Fixtures for tests that start ROS 2 processes (tests/ros, tests/operator).

* Every test run gets its own ``ROS_DOMAIN_ID`` (from the pid, 1..100) and
  ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, so parallel runs on the machine
  do not see each other and nothing leaves it. The environment of this
  process is set at import, before any test module imports rclpy.
* ``spawn`` starts child processes in their own process groups, logs their
  output to files and always stops them (SIGINT, then SIGTERM, then SIGKILL),
  also when the test fails; a failed test's report shows the children's logs.
* ``rclpy_node`` and ``spin_until`` give the test a node on the same domain.

Timeouts here are safeguards against hanging tests, never speed assertions.
"""

from __future__ import annotations

import os
import re
import shlex
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from rig_nodes.ros_env import ensure_ros_environment, ros_environment, venv_python

TEST_DOMAIN_ID = 1 + os.getpid() % 100
# Tests never talk beyond this machine, whatever the developer's shell says.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
ensure_ros_environment(TEST_DOMAIN_ID)

#: Seconds granted to each stop signal before the next, harsher one.
STOP_GRACE_S = {signal.SIGINT: 5.0, signal.SIGTERM: 3.0, signal.SIGKILL: 3.0}
#: Characters of each log shown in a failure report (the end of the log).
LOG_TAIL_CHARS = 20_000


@dataclass
class ChildProcess:
    """A process started by `spawn`; its stdout/stderr go to files."""

    name: str
    argv: list[str]
    popen: subprocess.Popen
    stdout_path: Path
    stderr_path: Path
    signals_sent: list[str] = field(default_factory=list)

    @property
    def pid(self) -> int:
        return self.popen.pid

    @property
    def returncode(self) -> int | None:
        return self.popen.poll()

    def running(self) -> bool:
        return self.popen.poll() is None

    def stdout(self) -> str:
        return self.stdout_path.read_text(errors="replace")

    def stderr(self) -> str:
        return self.stderr_path.read_text(errors="replace")

    def wait_for_output(self, text: str, timeout: float = 30.0, stream: str = "stdout") -> None:
        """Wait until ``text`` appears in the log; fail with the logs if it exits first."""
        read = self.stdout if stream == "stdout" else self.stderr
        deadline = time.monotonic() + timeout
        while text not in read():
            if not self.running():
                if text in read():  # written just before exiting
                    return
                pytest.fail(f"{self.describe()} exited before printing {text!r}\n{self.logs()}")
            if time.monotonic() > deadline:
                pytest.fail(f"{self.describe()} did not print {text!r} within {timeout} s "
                            f"(safeguard timeout)\n{self.logs()}")
            time.sleep(0.02)

    def wait_exit(self, timeout: float = 60.0) -> int:
        """Wait for the process to exit by itself; its exit code (fails the test with the
        logs after the safeguard ``timeout``, never a speed assertion)."""
        deadline = time.monotonic() + timeout
        while self.running():
            if time.monotonic() > deadline:
                pytest.fail(f"{self.describe()} did not exit within {timeout} s (safeguard)"
                            f"\n{self.logs()}")
            time.sleep(0.02)
        return self.returncode

    def stop(self) -> int:
        """SIGINT, then SIGTERM, then SIGKILL to the whole process group; returns the exit code.

        Each signal gets `STOP_GRACE_S` seconds for every process of the group
        (the child and anything it started) to exit.
        """
        for sig, grace in STOP_GRACE_S.items():
            if not self._group_alive():
                break
            self._signal_group(sig)
            self.signals_sent.append(sig.name)
            deadline = time.monotonic() + grace
            while self._group_alive() and time.monotonic() < deadline:
                time.sleep(0.02)
        return self.popen.wait(timeout=STOP_GRACE_S[signal.SIGKILL])

    def describe(self) -> str:
        code = self.returncode
        state = "running" if code is None else f"exit code {code}"
        sent = f", stopped with {'/'.join(self.signals_sent)}" if self.signals_sent else ""
        return f"process {self.name!r} (pid {self.pid}, {state}{sent})"

    def logs(self) -> str:
        return "\n".join(f"--- {title} ---\n{text}" for title, text in self.log_sections())

    def log_sections(self) -> list[tuple[str, str]]:
        sections = []
        for stream, path in (("stdout", self.stdout_path), ("stderr", self.stderr_path)):
            text = path.read_text(errors="replace") if path.exists() else ""
            if len(text) > LOG_TAIL_CHARS:
                text = f"[... {len(text) - LOG_TAIL_CHARS} characters cut ...]\n" \
                       + text[-LOG_TAIL_CHARS:]
            command = shlex.join(self.argv)
            if len(command) > 200:
                command = command[:197] + "..."
            sections.append((f"{stream} of {self.describe()}: {command}", text or "(empty)"))
        return sections

    def _group_alive(self) -> bool:
        if self.popen.poll() is None:
            return True
        # The leader has exited and been reaped; grandchildren may still run.
        # A group ID stays reserved while any member lives, so this cannot hit
        # an unrelated process group.
        try:
            os.killpg(self.pid, 0)
        except (ProcessLookupError, PermissionError):
            return False
        return True

    def _signal_group(self, sig: signal.Signals) -> None:
        try:
            os.killpg(self.pid, sig)
        except ProcessLookupError:
            pass


def alive(pid: int) -> bool:
    """The process runs (a zombie, exited but not reaped, does not count)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def still_running(pids: Mapping[str, int], grace: float = 15.0) -> list[str]:
    """The labels of `pids` whose processes still run after up to `grace` s."""
    deadline = time.monotonic() + grace
    while any(alive(p) for p in pids.values()) and time.monotonic() < deadline:
        time.sleep(0.05)
    return [label for label, pid in pids.items() if alive(pid)]


def launched_pids(launcher_output: str) -> dict[str, int]:
    """{node label: pid} from the launcher's "[launch] started NAME (pid N)" lines."""
    return {m.group(1): int(m.group(2)) for m in
            re.finditer(r"\[launch\] started (\w+) \(pid (\d+)\)", launcher_output)}


class Spawner:
    """Starts child processes for one test and stops them all at teardown."""

    def __init__(self, log_dir: Path, env: Mapping[str, str]):
        self.log_dir = log_dir
        self.env = dict(env)
        self.children: list[ChildProcess] = []

    def __call__(self, argv: Sequence[str], *, name: str | None = None,
                 env: Mapping[str, str] | None = None, inherit_env: bool = True,
                 cwd: str | Path | None = None) -> ChildProcess:
        """Start ``argv`` with the test's ROS environment plus ``env`` overrides.

        With ``inherit_env=False`` the child gets ``env`` alone.
        """
        argv = [str(a) for a in argv]
        name = name or Path(argv[0]).name
        index = len(self.children)
        stdout_path = self.log_dir / f"{index:02d}-{name}.stdout.log"
        stderr_path = self.log_dir / f"{index:02d}-{name}.stderr.log"
        child_env = {**(self.env if inherit_env else {}), **(env or {})}
        with open(stdout_path, "wb") as out, open(stderr_path, "wb") as err:
            popen = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=out, stderr=err,
                                     env=child_env, cwd=cwd, process_group=0)
        child = ChildProcess(name, argv, popen, stdout_path, stderr_path)
        self.children.append(child)
        return child

    def module(self, module: str, *args: str, name: str | None = None,
               env: Mapping[str, str] | None = None) -> ChildProcess:
        """Start ``python -m module args`` with the venv's interpreter."""
        return self([venv_python(), "-m", module, *args], name=name or module, env=env)

    def script(self, path: str | Path, *args: str, name: str | None = None,
               env: Mapping[str, str] | None = None) -> ChildProcess:
        """Start ``python path args`` with the venv's interpreter."""
        return self([venv_python(), str(path), *args], name=name or Path(path).stem, env=env)

    def stop_all(self) -> None:
        for child in reversed(self.children):
            child.stop()


_SPAWNER = pytest.StashKey[Spawner]()


@pytest.fixture(scope="session")
def ros_domain_id() -> int:
    """The ROS_DOMAIN_ID of this test run (1..100, from the pid of pytest)."""
    return TEST_DOMAIN_ID


@pytest.fixture
def ros_env(ros_domain_id: int) -> dict[str, str]:
    """Environment for child processes: this run's domain, localhost discovery."""
    return ros_environment(ros_domain_id, base=os.environ)


@pytest.fixture
def spawn(request: pytest.FixtureRequest, tmp_path: Path,
          ros_env: dict[str, str]) -> Iterator[Spawner]:
    """Factory: ``spawn(argv)``, ``spawn.module("pkg.mod", *args)``, ``spawn.script(path)``."""
    log_dir = tmp_path / "process-logs"
    log_dir.mkdir()
    spawner = Spawner(log_dir, ros_env)
    request.node.stash[_SPAWNER] = spawner
    try:
        yield spawner
    finally:
        spawner.stop_all()


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    """On failure, stop the test's children first so their logs are complete, then attach them."""
    report = yield
    spawner = item.stash.get(_SPAWNER, None)
    if spawner is not None and report.failed and report.when in ("setup", "call"):
        spawner.stop_all()
        for child in spawner.children:
            for title, text in child.log_sections():
                report.sections.append((title, text))
    return report


@pytest.fixture
def rclpy_node(ros_domain_id: int):
    """An rclpy node in the test process on this run's domain, in its own context.

    rclpy's signal handlers are not installed, so Ctrl-C still stops pytest.
    """
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain_id,
               signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(f"test_node_{os.getpid()}", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)  # also sets node.executor, which spin_until uses
    try:
        yield node
    finally:
        executor.remove_node(node)
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


@pytest.fixture
def spin_until(rclpy_node) -> Callable[..., None]:
    """``spin_until(predicate, timeout=10, what="...", watch=(child, ...))``.

    Spins the ``rclpy_node``'s executor until ``predicate()`` is true. Fails
    the test when the safeguard ``timeout`` (s) runs out or when one of the
    ``watch`` processes exits, with their logs.
    """
    executor = rclpy_node.executor

    def spin(predicate: Callable[[], bool], timeout: float = 10.0, what: str = "condition",
             watch: Sequence[ChildProcess] = ()) -> None:
        deadline = time.monotonic() + timeout
        while not predicate():
            for child in watch:
                if not child.running():
                    pytest.fail(f"{child.describe()} exited while waiting for {what}\n"
                                f"{child.logs()}")
            if time.monotonic() > deadline:
                logs = "\n".join(child.logs() for child in watch)
                pytest.fail(f"timed out after {timeout} s (safeguard) waiting for {what}\n{logs}")
            executor.spin_once(timeout_sec=0.05)

    return spin


def pytest_report_header(config: pytest.Config) -> str:
    return (f"ROS_DOMAIN_ID={TEST_DOMAIN_ID} ROS_AUTOMATIC_DISCOVERY_RANGE="
            f"{os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')} python={sys.executable}")
