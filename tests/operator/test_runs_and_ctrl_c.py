"""Short, steady and interrupted runs as an operator makes them, each command a process.

* `./rig run` of 1 s, 5 s, a dwell at constant speed and a coast-down only, each
  analysed with default options: exit 0, a report, and no critical speed where
  nothing was swept;
* Ctrl-C of `./rig run` at start-up, mid-run and in the analysis, and of
  `./rig launch` at start-up and mid-run: exit 130, no traceback, no node left,
  the bag (where one was started) opens in rosbags, a partial report mid-run;
* `./rig launch schedule:=runup realtime:=false` ends by itself with 0.

Every wait is for an observable line or state; timeouts are safeguards.
"""

from __future__ import annotations

import json
import os
import re
import signal
import time
from pathlib import Path

import pytest

from rig_nodes.paths import REPO_ROOT

from ros_processes import alive, launched_pids, still_running

RIG = str(REPO_ROOT / "rig")
SAFEGUARD_S = 240.0
DWELL_YAML = """\
description: LP held at 2000 r/min, HP at 1.5 x LP (a dwell at constant speed)
lp:
  start: 2000
  segments:
    - kind: hold
      duration: 8
hp:
  ratio: 1.5
"""


def rig_run(spawn, tmp_path: Path, name: str, *args: str):
    out = tmp_path / name
    child = spawn([RIG, "run", "--output", str(out / "report"), "--bag", str(out / "bag"),
                   "--json", *args], name=f"run-{name}")
    return child, out


def json_result(child) -> dict:
    text = child.stdout()
    return json.loads(text[text.index("{"):])


def assert_no_node_left(pids: dict[str, int]) -> None:
    assert not still_running(pids)


def assert_bag_opens(bag: Path) -> int:
    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        return sum(c.msgcount for c in reader.connections)


def ctrl_c(child) -> int:
    os.killpg(child.pid, signal.SIGINT)           # what a terminal's Ctrl-C does
    return child.wait_exit(SAFEGUARD_S)


@pytest.mark.parametrize("case", ["1s", "5s", "dwell", "coastdown"])
def test_short_and_steady_runs_are_analysed_with_default_options(spawn, tmp_path, case):
    args = {"1s": ["--duration", "1"], "5s": ["--duration", "5"],
            "coastdown": ["--schedule", "coastdown"]}.get(case)
    if case == "dwell":
        (tmp_path / "dwell.yaml").write_text(DWELL_YAML)
        args = ["--schedule", str(tmp_path / "dwell.yaml")]
    child, out = rig_run(spawn, tmp_path, case, *args)
    code = child.wait_exit(SAFEGUARD_S)
    assert code == 0, child.logs()
    assert "Traceback" not in child.stderr()
    result = json_result(child)
    assert result["partial"] is None
    assert (Path(result["report_dir"]) / "summary.md").is_file()
    expected_s = {"1s": 1.0, "5s": 5.0, "dwell": 9.0}.get(case)
    if expected_s is not None:                      # the schedule's 8 s + its 1 s tail
        assert result["sim_time_s"] == pytest.approx(expected_s, abs=0.1)
    if case in ("1s", "5s", "dwell"):
        # Nothing was swept through a critical speed (LP <= 2000 r/min, the first
        # critical is 3528): a critical speed reported here would be made up.
        assert result["critical_speeds"] == [], result["critical_speeds"]
    assert assert_bag_opens(out / "bag") > 0


@pytest.mark.parametrize("phase", ["start-up", "mid-run", "analysis"])
def test_ctrl_c_of_rig_run(spawn, tmp_path, phase):
    child, out = rig_run(spawn, tmp_path, phase.replace("-", "_"), "--realtime")
    log = out / "report" / "rig.log"
    if phase == "start-up":
        child.wait_for_output("rig run ", timeout=SAFEGUARD_S, stream="stderr")
        deadline = time.monotonic() + SAFEGUARD_S     # a node has started, none is ready
        while "[launch] started" not in (log.read_text() if log.exists() else ""):
            assert time.monotonic() < deadline and child.running(), child.logs()
            time.sleep(0.02)
    elif phase == "mid-run":
        child.wait_for_output("  sim ", timeout=SAFEGUARD_S, stream="stderr")
    else:
        # The analysis of a partial run: Ctrl-C mid-run first, then again in the analysis.
        child.wait_for_output("  sim ", timeout=SAFEGUARD_S, stream="stderr")
        os.killpg(child.pid, signal.SIGINT)
        child.wait_for_output("analysing the bag", timeout=SAFEGUARD_S, stream="stderr")
    code = ctrl_c(child)
    err = child.stderr()
    assert code == 130, child.logs()
    assert "Traceback" not in err + child.stdout(), child.logs()
    assert_no_node_left(launched_pids(log.read_text()))
    if phase == "start-up":
        assert "rig run: interrupted: Ctrl-C during start-up" in err
        return
    assert assert_bag_opens(out / "bag") > 0
    if phase == "mid-run":
        result = json_result(child)
        assert result["partial"].startswith("stopped by Ctrl-C at ")
        summary = (Path(result["report_dir"]) / "summary.md").read_text()
        assert "**Partial run: stopped by Ctrl-C" in summary
    else:
        assert "rig run: interrupted: Ctrl-C during the analysis" in err


@pytest.mark.parametrize("phase", ["start-up", "mid-run"])
def test_ctrl_c_of_rig_launch(spawn, tmp_path, phase):
    bag = tmp_path / "bag"
    child = spawn([RIG, "launch", f"bag:={bag}", "viz:=false"], name="rig-launch")
    child.wait_for_output("[launch] started recorder" if phase == "start-up" else
                          "[launch] rig ready", timeout=SAFEGUARD_S, stream="stderr")
    pids = launched_pids(child.stderr())
    code = ctrl_c(child)
    assert code == 130, child.logs()
    assert "Traceback" not in child.stderr() + child.stdout(), child.logs()
    assert_no_node_left(launched_pids(child.stderr()) | pids)
    if phase == "mid-run":
        assert assert_bag_opens(bag) > 0


def test_a_batch_launch_ends_by_itself(spawn, tmp_path):
    bag = tmp_path / "bag"
    child = spawn([RIG, "launch", "schedule:=runup", "realtime:=false", f"bag:={bag}",
                   "viz:=false"], name="rig-launch")
    code = child.wait_exit(SAFEGUARD_S)
    err = child.stderr()
    assert code == 0, child.logs()
    assert "simulator ended (exit code 0); on_exit: shutdown" in err
    assert "Traceback" not in err
    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    # The run-up is 60 s plus the simulator's 1 s tail: 610 blocks of 0.1 s, all recorded.
    assert counts["/rig/probes"] == 610 and counts["/clock"] == 610, counts


def test_launch_wait_ready_returns_when_ready_and_the_rig_answers(tmp_path, ros_env):
    import subprocess
    done = subprocess.run([RIG, "launch", "--wait-ready", "--log-dir", str(tmp_path / "log"),
                           "record:=false", "viz:=false"], env=ros_env, capture_output=True,
                          text=True, timeout=SAFEGUARD_S, stdin=subprocess.DEVNULL)
    assert done.returncode == 0, done.stderr
    pid = int(re.search(r"launcher pid (\d+)", done.stdout).group(1))
    try:
        # Ready means wired up: a command from another shell lands at once.
        speed = subprocess.run([RIG, "speed", "--lp", "1000"], env=ros_env,
                               capture_output=True, text=True, timeout=SAFEGUARD_S)
        assert speed.returncode == 0 and "accepted" in speed.stdout, speed.stderr
    finally:
        os.kill(pid, signal.SIGINT)
        deadline = time.monotonic() + SAFEGUARD_S
        while alive(pid) and time.monotonic() < deadline:
            time.sleep(0.05)
    screen = (tmp_path / "log" / "screen.log").read_text()
    assert not alive(pid)
    assert_no_node_left(launched_pids(screen))
    assert "[launch] all 3 processes ended cleanly" in screen


def test_launch_wait_ready_names_what_did_not_come_up(tmp_path, ros_env):
    import subprocess
    # 0.5 s is less than any node takes to start: the launch cannot be ready in time.
    done = subprocess.run([RIG, "launch", "--wait-ready", "--up-timeout", "0.5", "--log-dir",
                           str(tmp_path / "log"), "record:=false", "viz:=false"],
                          env=ros_env, capture_output=True, text=True, timeout=SAFEGUARD_S,
                          stdin=subprocess.DEVNULL)
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    assert "not in the ROS graph after 0.5 s: simulator (/rig/simulator)" in done.stderr \
        or "not wired up" in done.stderr, done.stderr
    screen = (tmp_path / "log" / "screen.log").read_text()
    assert_no_node_left(launched_pids(screen))
