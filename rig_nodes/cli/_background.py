"""`rig launch --wait-ready`: the launch as a background process, returned from when ready.

The launcher itself runs unchanged in its own session (so the terminal's
Ctrl-C no longer reaches it, and closing the shell does not stop the rig);
its output goes to a file, and this process reads that file until the
launcher's "rig ready" line, or until the launcher exits or the time is up.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Mapping
from pathlib import Path

from rig_nodes.errors import RigError
from rig_nodes.launch.manager import READY_LINE

POLL_S = 0.05
#: After a timeout the half-started launch is stopped; it gets this long per signal, s.
STOP_GRACE_S = 15.0
#: Beyond --up-timeout, how long a launcher that neither gets ready nor ends is given, s.
SAFEGUARD_S = 60.0


def start_and_wait_ready(launch_argv: list[str], env: Mapping[str, str], timeout: float,
                         log_dir: str | None) -> int:
    directory = Path(log_dir) if log_dir else Path(env["ROS_LOG_DIR"]) / (
        f"rig_launch_{time.strftime('%Y-%m-%d-%H-%M-%S')}_{os.getpid()}")
    directory.mkdir(parents=True, exist_ok=True)
    screen = directory / "screen.log"
    if not log_dir:
        launch_argv = [launch_argv[0], "--log-dir", str(directory), *launch_argv[1:]]
    code = "import sys; from rig_nodes.cli import main; sys.exit(main())"
    with open(screen, "wb") as out:
        child = subprocess.Popen([sys.executable, "-c", code, *launch_argv], env=dict(env),
                                 stdin=subprocess.DEVNULL, stdout=out, stderr=out,
                                 start_new_session=True)
    # The launcher applies --up-timeout itself and exits saying what did not come up;
    # this deadline only guards against a launcher that hangs.
    deadline = time.monotonic() + timeout + SAFEGUARD_S
    while True:
        text = screen.read_text(errors="replace")
        if f"[launch] {READY_LINE}" in text:
            print(f"{READY_LINE}: launcher pid {child.pid}, output in {screen}\n"
                  f"stop it with: kill -INT {child.pid}", flush=True)
            return 0
        if child.poll() is not None:
            raise RigError(f"the launch ended (exit code {child.returncode}) before it was "
                           f"ready: {_last_error(text)} (output in {screen})")
        if time.monotonic() > deadline:
            _stop(child)
            raise RigError(f"the launch was not ready within {timeout:g} s (--up-timeout) "
                           f"and did not end by itself: {_last_error(text)}; stopped it "
                           f"(output in {screen})")
        time.sleep(POLL_S)


def _last_error(text: str) -> str:
    """The launcher's own account of what failed, else the last line it printed."""
    lines = [line for line in text.splitlines() if line.strip()]
    for line in reversed(lines):
        if line.startswith("[launch] error:") or "failed" in line or "not in the ROS" in line:
            return line
    return lines[-1] if lines else "no output"


def _stop(child: subprocess.Popen) -> None:
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(child.pid, sig)
        except ProcessLookupError:
            return
        try:
            child.wait(STOP_GRACE_S)
            return
        except subprocess.TimeoutExpired:
            continue
