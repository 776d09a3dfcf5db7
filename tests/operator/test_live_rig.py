"""The live rig as an operator drives it, every part a process as the README writes it.

One rig for the module (`./rig launch`, the README's default: real time, recorder and
Rerun bridge included, the bag in this test's folder):

1. it becomes ready (the launcher's "rig ready" line);
2. it idles at 0 r/min for RIG_OPERATOR_IDLE_S of sim time (default 30 s: the idle rig
   used to die 18-20 s after start; the closing note of the operator issue reports a 600 s
   run), during which no node dies and the analyzer publishes nothing absurd;
3. every README form of `rig speed` runs RIG_OPERATOR_REPEATS times (default 3: with the
   four README forms, 12 commands, each from its own process, each acknowledged, and the rig
   follows the last one; the lossy discovery this guards against lost 4 of 18 and 6 of 6;
   the closing note reports 20 repeats);
4. Ctrl-C: exit 130, no traceback, no node left, a bag that rosbags opens, every rig
   topic in it from the start of sim time.

Timeouts are safeguards against hangs; every wait is for an observable state.
"""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
from pathlib import Path

import pytest

from rig_nodes.paths import REPO_ROOT
from rig_nodes.ros_env import ros_environment

from readme_commands import read_readme
from ros_processes import Spawner, launched_pids, still_running

RIG = str(REPO_ROOT / "rig")
IDLE_SIM_S = float(os.environ.get("RIG_OPERATOR_IDLE_S", "30"))
REPEATS = int(os.environ.get("RIG_OPERATOR_REPEATS", "3"))
SAFEGUARD_S = 180.0
#: No probe of this rig sees a millimetre of vibration: anything above is garbage.
ABSURD_UM = 1000.0
RPM = 2 * math.pi / 60


def readme_speed_commands() -> list[list[str]]:
    """Every `rig speed ...` line of the README, as argv after the program."""
    readme = read_readme((REPO_ROOT / "README.md").read_text())
    forms = [c.key.split()[1:] for c in readme.commands if c.key.startswith("rig speed ")]
    assert len(forms) >= 3, "the README shows how to command speeds"
    return forms


class LiveRig:
    def __init__(self, spawner: Spawner, folder: Path, domain: int):
        self.folder = folder
        self.bag = folder / "live_bag"
        self.env = ros_environment(domain)
        self.launch = spawner([RIG, "launch", f"bag:={self.bag}"], name="rig-launch")

    def logs(self) -> str:
        return self.launch.logs()

    def node_pids(self) -> dict[str, int]:
        return launched_pids(self.launch.stderr())

    def rig(self, *args: str, timeout: float = SAFEGUARD_S) -> subprocess.CompletedProcess:
        """A second shell: `./rig ARGS` as its own process on the rig's domain."""
        return subprocess.run([RIG, *args], env=self.env, capture_output=True, text=True,
                              timeout=timeout, stdin=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def live(tmp_path_factory, ros_domain_id):
    folder = tmp_path_factory.mktemp("live_rig")
    logs = folder / "process-logs"
    logs.mkdir()
    spawner = Spawner(logs, ros_environment(ros_domain_id))
    rig = LiveRig(spawner, folder, ros_domain_id)
    try:
        rig.launch.wait_for_output("[launch] rig ready", timeout=SAFEGUARD_S, stream="stderr")
        yield rig
    finally:
        spawner.stop_all()


@pytest.fixture
def watch(rclpy_node):
    """What a test node sees of the rig: sim time, shaft speeds, setpoints, order tracks."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rig_interfaces.msg import OrderTrackArray
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    class Seen:
        clock = -1.0
        shafts: tuple[float, ...] = ()
        setpoint: tuple[float, ...] = ()
        tracks: list = []

    seen = Seen()
    seen.tracks = []

    def on_clock(msg):
        seen.clock = msg.clock.sec + msg.clock.nanosec * 1e-9

    rclpy_node.create_subscription(Clock, "/clock", on_clock, 10)
    rclpy_node.create_subscription(
        JointState, "/rig/shafts", lambda m: setattr(seen, "shafts", tuple(m.velocity)), 10)
    rclpy_node.create_subscription(
        JointState, "/rig/speed_setpoint",
        lambda m: setattr(seen, "setpoint", tuple(m.velocity)), 10)
    rclpy_node.create_subscription(
        OrderTrackArray, "/rig/order_tracks",
        lambda m: seen.tracks.extend((m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, t)
                                     for t in m.tracks),
        QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    return seen


def test_the_idle_rig_stays_up_and_publishes_nothing_absurd(live, watch, spin_until):
    spin_until(lambda: watch.clock >= 0, timeout=60, what="/clock", watch=[live.launch])
    start = watch.clock
    spin_until(lambda: watch.clock >= start + IDLE_SIM_S, timeout=IDLE_SIM_S * 3 + 60,
               what=f"{IDLE_SIM_S:g} s of idle sim time", watch=[live.launch])
    assert live.launch.running(), live.logs()
    err = live.launch.stderr()
    assert "failed" not in err and "Traceback" not in err, live.logs()
    assert watch.shafts and max(abs(w) for w in watch.shafts) < 1.0 * RPM
    absurd = [(t, tr.channel, tr.order, tr.amplitude_pkpk) for t, tr in watch.tracks
              if not (math.isfinite(tr.amplitude_pkpk) and abs(tr.amplitude_pkpk) < ABSURD_UM)]
    assert not absurd[:5], f"{len(absurd)} absurd estimates at 0 r/min"


def test_every_readme_speed_command_is_acknowledged_every_time(live, watch, spin_until):
    outcomes = []
    for form in readme_speed_commands():
        for _ in range(REPEATS):
            done = live.rig(*form)
            outcomes.append((form, done.returncode, done.stdout.strip(), done.stderr.strip()))
    # The node's answer to this very command: accepted, or reached when the rig is
    # already at that speed (a repeat of the previous command).
    failed = [o for o in outcomes if o[1] != 0 or "Traceback" in o[3] or not
              re.match(r"speed command \[[\d., ]+\]: (accepted|reached)", o[2])]
    assert not failed[:3], f"{len(failed)} of {len(outcomes)} commands not acknowledged"
    # The last README form decides where the rig is (HP at the node's ratio 1.5 when
    # not given); `--wait` returned only when it was reached, so the shafts are there.
    last = readme_speed_commands()[-1]
    lp = float(last[last.index("--lp") + 1])
    hp = float(last[last.index("--hp") + 1]) if "--hp" in last else 1.5 * lp
    spin_until(lambda: len(watch.setpoint) == 2, timeout=10, what="a setpoint")
    assert watch.setpoint == pytest.approx((lp * RPM, hp * RPM), rel=1e-9)
    spin_until(lambda: watch.shafts and abs(watch.shafts[0] - lp * RPM) < 0.005 * lp * RPM,
               timeout=60, what=f"LP at {lp:g} r/min", watch=[live.launch])
    # The analyzer tracks the new speed: its 1xLP line is at the LP shaft speed.
    spin_until(lambda: any(tr.order == "1xLP" and abs(tr.speed_rpm - lp) < 0.01 * lp
                           for _, tr in watch.tracks[-200:]),
               timeout=60, what=f"1xLP tracked at {lp:g} r/min", watch=[live.launch])


def test_ctrl_c_stops_the_rig_cleanly_with_a_readable_bag(live):
    pids = live.node_pids()
    assert set(pids) == {"simulator", "speed_command", "analyzer", "recorder",
                         "rerun_bridge"}, live.logs()
    os.killpg(live.launch.pid, signal.SIGINT)     # what a terminal's Ctrl-C does
    code = live.launch.wait_exit(SAFEGUARD_S)
    err = live.launch.stderr()
    assert code == 130, live.logs()
    assert "Traceback" not in err + live.launch.stdout(), live.logs()
    assert not still_running(pids)

    from rosbags.rosbag2 import Reader
    with Reader(live.bag) as reader:
        firsts = {}
        for connection, stamp, _ in reader.messages():
            firsts.setdefault(connection.topic, stamp)
        start = reader.start_time
    for topic in ("/clock", "/rig/probes", "/rig/shaft_block", "/rig/shafts",
                  "/rig/speed_setpoint", "/rig/schedule_state"):
        assert topic in firsts, sorted(firsts)
    # Every data topic from the first block of sim time on (blocks are 0.1 s).
    late = {t: (firsts[t] - start) * 1e-9 for t in ("/clock", "/rig/probes", "/rig/shafts")
            if (firsts[t] - start) * 1e-9 > 0.15}
    assert not late, late

