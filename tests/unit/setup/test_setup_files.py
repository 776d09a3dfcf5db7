"""The entry points cannot drift apart: the README's commands, ./rig, .ci/run, setup.sh,
and the interface package.

The ./rig launcher is exercised on a fake checkout (a copy of the script next to a fake
setup.sh and a fake venv), so its set-up-when-needed logic, stdout/stderr split, exit
statuses and exec are checked without a real setup.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from rig_nodes.paths import REPO_ROOT

from readme_commands import forms, read_readme, section_commands, strip_comment

README = REPO_ROOT / "README.md"
CI_RUN = REPO_ROOT / ".ci" / "run"
SETUP = REPO_ROOT / "setup.sh"
LAUNCHER = REPO_ROOT / "rig"
INTERFACES = REPO_ROOT / "ros_ws" / "src" / "rig_interfaces"

MAIN_JOB = "./rig run"
TEST_COMMAND = "./rig test"
#: Lines of .ci/run that prepare the shell rather than run a README command.
CI_PREAMBLE = re.compile(r"^(set -[A-Za-z]+( pipefail)?|cd .*)$")
#: Safeguard for the launcher's processes (never a speed assertion), s.
SAFEGUARD_S = 30.0


def shell_commands(script: str) -> list[str]:
    """Non-blank, non-comment lines of a shell script, without the shebang."""
    return [line.strip() for line in script.splitlines()
            if line.strip() and not line.lstrip().startswith("#")]


# --- the README extractor (tests/readme_commands.py) ------------------------------------

EXAMPLE = """# Title

```bash
./rig run     # the main job
./rig test
```

## Setup

prose `not a command`

```bash
# comment
bash a.sh

make b
```

### Detail

```
still setup
```

## Tests

```yaml
not: a command block
```

    rig speed --lp 3000   # an indented block after a blank line
    ros2 topic pub /x std_msgs/msg/String "{data: '# not a comment'}"

### Sub
    rig schedule runup
text right after
    rig not-a-block   (a paragraph's continuation line)

## Setup notes
```bash
other
```
"""


def test_extractor_reads_commands_of_fenced_and_indented_blocks():
    readme = read_readme(EXAMPLE)
    assert [(c.line, c.chapter, c.key) for c in readme.commands] == [
        (4, "", "rig run"), (5, "", "rig test"),
        (31, "Tests", "rig speed --lp 3000"),
        (32, "Tests", "ros2 topic pub /x std_msgs/msg/String \"{data: '# not a comment'}\""),
        (35, "Tests", "rig schedule runup")]
    assert [c.text for c in readme.other_lines] == ["bash a.sh", "make b", "still setup", "other"]
    assert strip_comment("rig modal#x # y") == "rig modal#x"


def test_extractor_reads_only_the_code_blocks_of_a_section():
    assert section_commands(EXAMPLE, None) == ["./rig run", "./rig test"]
    assert section_commands(EXAMPLE, "Setup") == ["bash a.sh", "make b", "still setup"]
    assert section_commands(EXAMPLE, "Tests")[0] == "rig speed --lp 3000"
    with pytest.raises(AssertionError, match="no '## Usage' section"):
        section_commands(EXAMPLE, "Usage")


def test_forms_leave_out_optional_parts_then_keep_the_concrete_ones():
    assert forms("rig modal [--lp-rpm 3000] [--json]") == [
        ["rig", "modal"], ["rig", "modal", "--lp-rpm", "3000", "--json"]]
    assert forms("rig launch --print") == [["rig", "launch", "--print"]]
    holes = {"BAG": "/tmp/b", "S": None}
    assert forms("rig replay BAG [--rate 2] [--topics ...] [--start S] [--clock]", holes) == [
        ["rig", "replay", "/tmp/b"], ["rig", "replay", "/tmp/b", "--rate", "2", "--clock"]]
    assert forms("rig view BAG [-o run.rrd] [--spawn]", holes, omit={"--spawn"}) == [
        ["rig", "view", "/tmp/b"], ["rig", "view", "/tmp/b", "-o", "run.rrd"]]
    assert forms('ros2 x "{data: [1, 2]}" [-r 1]') == [
        ["ros2", "x", "{data: [1, 2]}"], ["ros2", "x", "{data: [1, 2]}", "-r", "1"]]
    with pytest.raises(ValueError, match=r"\['S'\] must be given"):
        forms("rig replay BAG --start S", holes)
    with pytest.raises(ValueError, match="unbalanced"):
        forms("rig modal [--json")


# --- the README, .ci/run, setup.sh ------------------------------------------------------

def test_readme_first_screen_shows_the_main_job_and_the_tests_and_ci_runs_the_tests():
    readme = README.read_text()
    assert section_commands(readme, None) == [MAIN_JOB, TEST_COMMAND]
    assert section_commands(readme, "Setup") == ["bash setup.sh"]
    tests = section_commands(readme, "Tests")
    assert tests == [TEST_COMMAND]

    ci_lines = shell_commands(CI_RUN.read_text())
    assert "set -euo pipefail" in ci_lines, ".ci/run must stop at the first failing command"
    assert [line for line in ci_lines if not CI_PREAMBLE.match(line)] == tests


def test_ci_script_is_an_executable_bash_script_run_from_the_repo_root():
    text = CI_RUN.read_text()
    assert text.startswith("#!/usr/bin/env bash\n")
    assert os.access(CI_RUN, os.X_OK)
    # The README's commands are relative to the repository root.
    assert 'cd "$(dirname "${BASH_SOURCE[0]}")/.."' in shell_commands(text)


@pytest.mark.parametrize("script", [SETUP, LAUNCHER], ids=lambda p: p.name)
def test_scripts_fail_loudly(script):
    text = script.read_text()
    assert text.startswith("#!/usr/bin/env bash\n")
    strict = [line for line in shell_commands(text) if line.startswith("set -")]
    assert strict and all(flag in strict[0] for flag in ("e", "u", "o pipefail")), strict


def test_launcher_is_executable_and_owns_the_test_command():
    assert os.access(LAUNCHER, os.X_OK)
    from rig_nodes.cli import build_parser
    commands = next(a for a in build_parser()._actions if a.dest == "command").choices
    assert "run" in commands
    assert "test" not in commands, "./rig handles `test` itself: rig_nodes' `rig test` " \
                                   "would never be reached through ./rig"


def test_setup_stamps_only_a_completed_setup_dated_from_its_start():
    lines = shell_commands(SETUP.read_text())
    new = lines.index('touch "$VENV/.rig-setup-stamp.new"')
    done = lines.index('mv -f "$VENV/.rig-setup-stamp.new" "$VENV/.rig-setup-stamp"')
    pip = next(i for i, line in enumerate(lines) if "-m pip install" in line)
    warmup = lines.index('"$PY" -m rig_nodes.warmup')
    assert new < pip < warmup < done


# --- ./rig on a fake checkout -----------------------------------------------------------

FAKE_SETUP = """#!/usr/bin/env bash
set -euo pipefail
cd "$(dirname "$0")"
echo "[setup] fake setup, run $(( $(cat setups 2>/dev/null || echo 0) + 1 ))"
echo $(( $(cat setups 2>/dev/null || echo 0) + 1 )) > setups
[ -z "${FAKE_SETUP_FAIL:-}" ] || exit "$FAKE_SETUP_FAIL"
mkdir -p .venv/bin
cp fake-rig .venv/bin/rig
cp fake-python .venv/bin/python
touch .venv/.rig-setup-stamp
"""
# Prints one JSON line on stdout: what it was called with, from where, as which pid.
FAKE_RIG = """#!/usr/bin/env bash
set -euo pipefail
if [ "${1:-}" = wait ]; then
  trap 'echo "got SIGINT"; exit 130' INT
  echo "waiting"
  while :; do sleep 0.05; done
fi
printf '{"pid": %s, "cwd": "%s", "argv": "%s"}\\n' "$$" "$PWD" "$*"
exit "${FAKE_RC:-0}"
"""
FAKE_PYTHON = """#!/usr/bin/env bash
printf '{"pid": %s, "cwd": "%s", "argv": "%s"}\\n' "$$" "$PWD" "$*"
exit "${FAKE_RC:-0}"
"""


@pytest.fixture
def checkout(tmp_path: Path) -> Path:
    repo = tmp_path / "repo"
    (repo / "ros_ws" / "src" / "rig_interfaces" / "msg").mkdir(parents=True)
    (repo / "ros_ws" / "src" / "rig_interfaces" / "msg" / "A.msg").write_text("int32 a\n")
    (repo / "pyproject.toml").write_text("[project]\n")
    shutil.copy2(LAUNCHER, repo / "rig")
    for name, text in (("setup.sh", FAKE_SETUP), ("fake-rig", FAKE_RIG),
                       ("fake-python", FAKE_PYTHON)):
        (repo / name).write_text(text)
        (repo / name).chmod(0o755)
    return repo


def launch(launcher: Path, *args: str, cwd: Path, env: dict | None = None):
    return subprocess.run([str(launcher), *args], cwd=cwd, capture_output=True, text=True,
                          env={**os.environ, **(env or {})}, timeout=SAFEGUARD_S)


def setups(repo: Path) -> int:
    path = repo / "setups"
    return int(path.read_text()) if path.exists() else 0


def age_setup(repo: Path) -> None:
    """Date the inputs two hours back and the stamp one hour back (no waiting for the clock)."""
    inputs = [repo / "pyproject.toml", repo / "setup.sh", repo / "ros_ws",
              *(repo / "ros_ws").rglob("*")]
    for path, age in [*((p, 7200) for p in inputs), (repo / ".venv" / ".rig-setup-stamp", 3600)]:
        os.utime(path, (time.time() - age,) * 2)


def test_launcher_sets_up_on_first_use_with_setup_output_on_stderr(checkout, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    first = launch(checkout / "rig", "modal", "--json", cwd=elsewhere)
    assert first.returncode == 0, first.stderr
    called = json.loads(first.stdout)                      # stdout is the rig's alone
    assert called["argv"] == "modal --json" and called["cwd"] == str(elsewhere)
    assert "[rig] setting up (first use: no set-up" in first.stderr
    assert "[setup] fake setup, run 1" in first.stderr
    assert setups(checkout) == 1

    again = launch(checkout / "rig", "modal", cwd=elsewhere)
    assert (again.returncode, again.stderr, setups(checkout)) == (0, "", 1)


@pytest.mark.parametrize("changed", ["pyproject.toml", "setup.sh",
                                     "ros_ws/src/rig_interfaces/msg/A.msg",
                                     "ros_ws/src/rig_interfaces/msg/B.msg"])
def test_launcher_sets_up_again_when_an_input_is_newer_than_the_stamp(checkout, changed):
    assert launch(checkout / "rig", "--help", cwd=checkout).returncode == 0
    age_setup(checkout)
    assert launch(checkout / "rig", "--help", cwd=checkout).stderr == ""   # still current
    path = checkout / changed
    if path.exists():
        os.utime(path)                                  # now: newer than the stamp
        reason = changed
    else:
        path.write_text("int32 b\n")                    # a new interface: its folder changed
        reason = str(Path(changed).parent)
    result = launch(checkout / "rig", "--help", cwd=checkout)
    assert result.returncode == 0, result.stderr
    assert f"[rig] setting up ({reason} changed since the last setup)" in result.stderr
    assert setups(checkout) == 2


def test_launcher_sets_up_when_a_setup_did_not_complete(checkout):
    assert launch(checkout / "rig", "x", cwd=checkout).returncode == 0
    (checkout / ".venv" / ".rig-setup-stamp").unlink()
    result = launch(checkout / "rig", "x", cwd=checkout)
    assert "has no completed setup" in result.stderr and setups(checkout) == 2


def test_launcher_stops_when_setup_fails(checkout):
    result = launch(checkout / "rig", "run", cwd=checkout, env={"FAKE_SETUP_FAIL": "7"})
    assert result.returncode == 1
    assert result.stdout == ""
    assert ("[rig] ERROR: bash setup.sh failed (exit status 7, reason above); fix that and "
            "run ./rig again") in result.stderr


def test_launcher_passes_exit_statuses_through(checkout):
    assert launch(checkout / "rig", "speed", cwd=checkout, env={"FAKE_RC": "3"}).returncode == 3
    # ./rig test runs pytest in the repository root; a run that collects nothing (5) fails.
    sub = checkout / "ros_ws"
    result = launch(checkout / "rig", "test", "-k", "nothing", cwd=sub, env={"FAKE_RC": "5"})
    assert result.returncode == 5
    called = json.loads(result.stdout)
    assert called["argv"] == "-m pytest -q -k nothing" and called["cwd"] == str(checkout)


def test_launcher_execs_so_signals_reach_the_rig(checkout, tmp_path):
    assert launch(checkout / "rig", "x", cwd=checkout).returncode == 0     # set up
    link = tmp_path / "bin" / "rig"
    link.parent.mkdir()
    link.symlink_to(checkout / "rig")                    # also through a symlink
    result = launch(link, "x", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    proc = subprocess.Popen([str(link), "wait"], cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, process_group=0)
    try:
        assert proc.stdout.readline() == "waiting\n"
        os.kill(proc.pid, signal.SIGINT)                 # this pid only: it is the rig
        out, err = proc.communicate(timeout=SAFEGUARD_S)
        assert (proc.returncode, out, err) == (130, "got SIGINT\n", "")
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


# --- the interface package --------------------------------------------------------------

def _listed_interfaces(cmakelists: str) -> list[str]:
    block = re.search(r"rosidl_generate_interfaces\((.*?)\)", cmakelists, re.S)
    assert block, "CMakeLists.txt has no rosidl_generate_interfaces(...)"
    return re.findall(r'"((?:msg|srv|action)/[^"]+)"', block.group(1))


def test_every_interface_file_is_generated_and_every_generated_file_exists():
    listed = _listed_interfaces((INTERFACES / "CMakeLists.txt").read_text())
    on_disk = sorted(str(p.relative_to(INTERFACES)) for kind in ("msg", "srv", "action")
                     for p in (INTERFACES / kind).glob(f"*.{kind}"))
    assert sorted(listed) == on_disk
    assert on_disk == ["action/RunSchedule.action", "msg/KeyphasorEvents.msg",
                       "msg/OrderTrack.msg", "msg/OrderTrackArray.msg",
                       "msg/SampleBlock.msg", "msg/ScheduleState.msg",
                       "srv/SetFaults.srv"]


def test_package_xml_declares_an_interface_package_with_the_cmake_dependencies():
    root = ET.parse(INTERFACES / "package.xml").getroot()
    assert root.get("format") == "3"
    assert root.findtext("name") == "rig_interfaces"
    assert root.findtext("member_of_group") == "rosidl_interface_packages"
    assert root.findtext("export/build_type") == "ament_cmake"
    buildtool = {e.text for e in root.findall("buildtool_depend")}
    assert {"ament_cmake", "rosidl_default_generators"} <= buildtool
    assert "rosidl_default_runtime" in {e.text for e in root.findall("exec_depend")}

    cmake = (INTERFACES / "CMakeLists.txt").read_text()
    deps = re.search(r"DEPENDENCIES\s+([^)]*)\)", cmake).group(1).split()
    assert set(deps) <= {e.text for e in root.findall("depend")}
    # Every package a .msg/.action refers to (pkg/Type) is among the dependencies.
    used = set()
    for path in INTERFACES.glob("*/*.*"):
        if path.suffix in (".msg", ".action"):
            used |= set(re.findall(r"^\s*([a-z][a-z0-9_]*)/[A-Z]\w*", path.read_text(), re.M))
    assert used <= set(deps), used - set(deps)
