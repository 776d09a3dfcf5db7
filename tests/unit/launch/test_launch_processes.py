"""The process manager with plain (non-ROS) processes: output, failures, stop signals.

Children are small Python scripts (``executable`` actions), so these tests
need no DDS. Timeouts given to `wait` / `communicate` are safeguards against
a hanging test, never speed assertions.
"""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rig_nodes.errors import ConfigError
from rig_nodes.launch import Launch, read_launch_file
from rig_nodes.launch.process import judge

PY = sys.executable
SAFEGUARD_S = 60.0
# Scripts the processes run; each prints "ready" once its signal handlers are set.
TICKER = "import sys, time\nfor i in range(3): print('tick', i, flush=True)\n" \
         "print('to stderr', file=sys.stderr, flush=True)\ntime.sleep(60)"
EXIT_3 = "import time; print('ready', flush=True); time.sleep(0.3); raise SystemExit(3)"
QUICK = "print('done quickly', flush=True)"
SLEEPER = "import time; print('ready', flush=True); time.sleep(60)"
IGNORE_INT = ("import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); "
              "print('ready', flush=True); time.sleep(60)")
IGNORE_INT_TERM = ("import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); "
                   "signal.signal(signal.SIGTERM, signal.SIG_IGN); print('ready', flush=True); "
                   "time.sleep(60)")


def executable(name: str, script: str, **attrs) -> str:
    lines = ["- executable:", f"    name: {name}", f"    cmd: {PY} {script}"]
    lines += [f"    {key}: {value}" for key, value in attrs.items()]
    return "\n".join(lines) + "\n"


def launch_file(tmp_path: Path, *scripts: tuple[str, str, dict]) -> Path:
    """A launch file running each (name, code, attributes) as ``python file.py``."""
    body = "launch:\n"
    for name, code, attrs in scripts:
        script = tmp_path / f"{name}.py"
        script.write_text(code)
        body += executable(name, script, **attrs)
    path = tmp_path / "procs.launch.yaml"
    path.write_text(body)
    return path


class Screen:
    def __init__(self):
        self.out, self.err = io.StringIO(), io.StringIO()


def start(tmp_path: Path, *scripts, **kw) -> tuple[Launch, Screen]:
    screen = Screen()
    launch = Launch(read_launch_file(launch_file(tmp_path, *scripts)), stdout=screen.out,
                    stderr=screen.err, log_dir=tmp_path / "log", **kw)
    launch.start()
    return launch, screen


def wait_for(predicate, what: str) -> None:
    deadline = time.monotonic() + SAFEGUARD_S
    while not predicate():
        assert time.monotonic() < deadline, f"safeguard timeout waiting for {what}"
        time.sleep(0.02)


def printed(screen: Screen, text: str) -> bool:
    return text in screen.out.getvalue() or text in screen.err.getvalue()


@pytest.fixture
def launches():
    """Launches a test starts; all stopped at teardown, also on failure."""
    started: list[Launch] = []
    yield started
    for launch in started:
        launch.stop()


def test_output_is_forwarded_line_by_line_with_prefix_on_its_own_stream(tmp_path, launches):
    launch, screen = start(tmp_path, ("ticker", TICKER, {"output": "screen"}),
                           ("quiet", TICKER, {"output": "log"}))
    launches.append(launch)
    wait_for(lambda: screen.err.getvalue().count("to stderr") == 2, "both tickers")
    results = launch.stop()
    out = screen.out.getvalue().splitlines()
    assert out == ["[ticker] tick 0", "[ticker] tick 1", "[ticker] tick 2"]
    err = screen.err.getvalue().splitlines()
    assert "[ticker] to stderr" in err and "[quiet] to stderr" in err   # stderr always shown
    assert all(line.startswith(("[ticker] ", "[quiet] ", "[launch] ")) for line in err)
    log = (tmp_path / "log" / "launch.log").read_text()
    assert "[quiet] [stdout] tick 2" in log and "[ticker] [stderr] to stderr" in log
    assert [(r.label, r.signals_sent, r.failed) for r in results] == [
        ("ticker", ("SIGINT",), False), ("quiet", ("SIGINT",), False)]


def test_a_failing_process_stops_the_others_and_fails_the_launch(tmp_path, launches):
    launch, screen = start(tmp_path, ("sleeper", SLEEPER, {}), ("failer", EXIT_3, {}))
    launches.append(launch)
    results = {r.label: r for r in launch.wait(timeout=SAFEGUARD_S)}
    assert results["failer"].returncode == 3 and results["failer"].failed
    assert results["failer"].signals_sent == ()
    assert results["sleeper"].signals_sent == ("SIGINT",) and not results["sleeper"].failed
    assert results["sleeper"].reason == "stopped by SIGINT"     # Python dies of SIGINT
    assert [r.label for r in launch.failed] == ["failer"]
    assert "[launch] failer (pid" in screen.err.getvalue()
    assert "failed: exit code 3" in screen.err.getvalue()


def test_on_exit_shutdown_stops_the_rest_cleanly(tmp_path):
    screen = Screen()
    path = launch_file(tmp_path, ("sleeper", SLEEPER, {}),
                       ("quick", QUICK, {"on_exit": "shutdown", "output": "screen"}))
    with Launch(read_launch_file(path), stdout=screen.out, stderr=screen.err,
                log_dir=False) as launch:
        results = {r.label: r for r in launch.wait(timeout=SAFEGUARD_S)}
    assert results["quick"].returncode == 0 and not results["quick"].failed
    assert results["sleeper"].signals_sent == ("SIGINT",) and not launch.failed
    assert "[quick] done quickly" in screen.out.getvalue()
    assert "quick ended (exit code 0); on_exit: shutdown" in screen.err.getvalue()


def test_escalation_sigint_sigterm_sigkill_with_per_process_timeouts(tmp_path, launches):
    launch, screen = start(
        tmp_path, ("polite", SLEEPER, {}),
        ("deaf_to_int", IGNORE_INT, {"sigterm_timeout": 0.2}),
        ("stubborn", IGNORE_INT_TERM, {"sigterm_timeout": 0.2, "sigkill_timeout": 0.2}))
    launches.append(launch)
    wait_for(lambda: (tmp_path / "log" / "launch.log").read_text().count("ready") == 3,
             "all three to set their signal handlers")
    results = {r.label: r for r in launch.stop()}
    assert "ready" not in screen.out.getvalue()      # output: log keeps stdout off the screen
    assert results["polite"].signals_sent == ("SIGINT",)
    assert results["deaf_to_int"].signals_sent == ("SIGINT", "SIGTERM")
    assert results["deaf_to_int"].reason == "stopped by SIGTERM"
    assert not results["deaf_to_int"].failed
    assert results["stubborn"].signals_sent == ("SIGINT", "SIGTERM", "SIGKILL")
    assert results["stubborn"].returncode == -signal.SIGKILL and results["stubborn"].failed
    assert "did not stop on SIGINT/SIGTERM within the timeouts" in results["stubborn"].reason
    assert not any(launch.process(label).alive() for label in results)


def test_nothing_starts_when_a_process_cannot(tmp_path):
    path = tmp_path / "bad.launch.yaml"
    path.write_text("launch:\n- node: {pkg: rig_bringup, exec: simulator, param: "
                    "[{from: /nonexistent.yaml}]}\n")
    launch = Launch(read_launch_file(path), log_dir=False)
    with pytest.raises(ConfigError, match="parameter file '/nonexistent.yaml' does not exist"):
        launch.start()
    assert launch.processes == []


@pytest.mark.parametrize("returncode, sent, failed, reason", [
    (None, (), False, "still running"),
    (0, (), False, "exit code 0"),
    (0, ("SIGINT",), False, "exit code 0 after SIGINT"),
    (1, (), True, "exit code 1"),
    (-9, (), True, "killed by SIGKILL"),
    (-2, ("SIGINT",), False, "stopped by SIGINT"),
    (130, ("SIGINT",), False, "stopped by SIGINT (exit code 130)"),
    (-15, ("SIGINT", "SIGTERM"), False, "stopped by SIGTERM"),
    (1, ("SIGINT",), True, "exit code 1 after SIGINT"),       # e.g. a recorder that lost data
    (-9, ("SIGINT", "SIGTERM", "SIGKILL"), True,
     "killed by SIGKILL: did not stop on SIGINT/SIGTERM within the timeouts"),
    (-9, ("SIGINT",), True, "killed by SIGKILL after SIGINT"),  # someone else killed it
])
def test_how_an_ending_is_judged(returncode, sent, failed, reason):
    assert judge(returncode, sent) == (failed, reason)


# --- the command line: Ctrl-C, a second Ctrl-C, a killed launcher -------------------------

RIG = ["-c", "import sys; from rig_nodes.cli import main; sys.exit(main())"]


def rig_launch(path: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen([PY, *RIG, "launch", str(path), "--log-dir",
                             str(path.parent / "cli-log"), *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            process_group=0)


def wait_for_log(proc: subprocess.Popen, path: Path, text: str, count: int = 1) -> str:
    log = path.parent / "cli-log" / "launch.log"

    def found() -> bool:
        assert proc.poll() is None, f"rig launch ended early: {proc.communicate()}"
        return log.exists() and log.read_text().count(text) >= count
    wait_for(found, repr(text))
    return log.read_text()


def pid_of(log: str, label: str) -> int:
    marker = f"started {label} (pid "
    return int(log[log.index(marker) + len(marker):].split(")")[0])


def gone(pid: int) -> bool:
    """Ended: no such process, or a zombie waiting for its new parent to reap it."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] == "Z"
    except FileNotFoundError:
        return True


@pytest.fixture
def cli(request):
    """`rig launch` processes of a test; killed (with any children left) at teardown."""
    procs: list[tuple[subprocess.Popen, Path]] = []
    yield lambda path, *args: procs.append((rig_launch(path, *args), path)) or procs[-1][0]
    for proc, path in procs:
        log = path.parent / "cli-log" / "launch.log"
        pids = []
        if log.exists():
            text = log.read_text()
            pids = [int(chunk.split(")")[0]) for chunk in text.split("(pid ")[1:]
                    if chunk.split(")")[0].isdigit()]
        for pid in [proc.pid, *pids]:
            try:
                os.killpg(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        proc.wait(timeout=SAFEGUARD_S)


def test_ctrl_c_stops_everything_cleanly_and_exits_130(tmp_path, cli):
    path = launch_file(tmp_path, ("a", SLEEPER, {}), ("b", SLEEPER, {"output": "screen"}))
    proc = cli(path)
    wait_for_log(proc, path, "ready", 2)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=SAFEGUARD_S)
    assert proc.returncode == 130, err          # 128 + SIGINT, as a shell reports Ctrl-C
    assert out.splitlines() == ["[b] ready"]
    assert "[launch] stopping a, b (SIGINT received)" in err
    assert "[launch] all 2 processes ended cleanly" in err
    log = (tmp_path / "cli-log" / "launch.log").read_text()
    assert gone(pid_of(log, "a")) and gone(pid_of(log, "b"))


def test_a_second_ctrl_c_skips_to_the_next_signal(tmp_path, cli):
    # sigterm_timeout 3600 s: only the second Ctrl-C can bring SIGTERM before the safeguard.
    path = launch_file(tmp_path, ("deaf", IGNORE_INT, {"sigterm_timeout": 3600}))
    proc = cli(path)
    wait_for_log(proc, path, "ready")
    proc.send_signal(signal.SIGINT)
    wait_for_log(proc, path, "stopping deaf")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=SAFEGUARD_S)
    assert proc.returncode == 130, err
    assert "deaf  pid" in err and "ok: stopped by SIGTERM" in err


def test_nodes_do_not_outlive_a_killed_launcher(tmp_path, cli):
    path = launch_file(tmp_path, ("orphan", SLEEPER, {}))
    proc = cli(path)
    child = pid_of(wait_for_log(proc, path, "ready"), "orphan")
    proc.kill()                         # no chance to stop its children
    proc.wait(timeout=SAFEGUARD_S)
    wait_for(lambda: gone(child), "the orphan to get SIGTERM from PR_SET_PDEATHSIG")


def test_a_failed_process_makes_the_exit_status_1(tmp_path, cli):
    path = launch_file(tmp_path, ("sleeper", SLEEPER, {}), ("failer", EXIT_3, {}))
    proc = cli(path)
    _, err = proc.communicate(timeout=SAFEGUARD_S)
    assert proc.returncode == 1
    assert "[launch]   sleeper  pid" in err and "ok: stopped by SIGINT" in err
    assert "[launch] failed: failer" in err


def test_children_get_the_rig_ros_environment_and_their_own_variables(tmp_path):
    path = tmp_path / "env.launch.yaml"
    path.write_text("launch:\n- set_env: {name: RIG_X, value: '1'}\n"
                    "- executable: {cmd: env, env: [{name: RIG_Y, value: '2'}]}\n"
                    "- unset_env: {name: RIG_X}\n- executable: {cmd: env}\n")
    description = read_launch_file(path)
    base = {"HOME": str(tmp_path), "PATH": "/usr/bin"}
    local = Launch(description, env=base, domain_id=17, log_dir=False)
    first, second = (local.process_env(spec) for spec in description.processes)
    assert first["ROS_DOMAIN_ID"] == "17"
    assert first["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"   # DDS stays on this machine
    assert (first["RIG_X"], first["RIG_Y"]) == ("1", "2")
    assert "RIG_X" not in second and "RIG_Y" not in second
    # A range the user set explicitly is kept.
    subnet = Launch(description, env={**base, "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"},
                    log_dir=False)
    assert subnet.env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    assert "ROS_DOMAIN_ID" not in subnet.env
