"""Every command of README.md, run as written, so that a README drifting from the code fails.

tests/readme_commands.py reads the README's command blocks (fenced bash blocks and
indented blocks; lines starting with rig, ./rig, .venv/bin/rig or ros2). `COMMANDS`
below says for each what it needs; a README command it does not list fails
`test_every_readme_command_is_classified`, so a new README command must be classified
here. Each command runs as its own process exactly as written (``rig X`` as the venv's
console script, the program an activated venv or ``./rig`` gives), in a scratch
directory so that relative outputs (campbell.png, bags/mytest, ...) stay out of the
working tree. Optional ``[...]`` parts: once without them, once with every concrete one.
Placeholders: BAG is a short simulated run-up bag written by this module, DIR a scratch
folder; S (``--start S``) and ``...`` have no value, so their optional parts are left out.

* runs standalone: run to the end; exit status 0, no Traceback, and where cheap a check
  of what it printed or wrote (JSON is JSON, Table 1's 3528/4524 r/min, ...);
* needs a live rig: one rig for the module (``rig launch record:=false viz:=false`` as a
  process on this run's ROS domain, ready when it prints "rig ready"); each command must
  exit 0 and leave the rig running; the last test stops the rig with SIGINT (Ctrl-C)
  and checks that it ends cleanly (exit status 130);
* until Ctrl-C (``rig record``, ``rig replay --loop``): started, watched until it does
  its job (recorded probes in its diagnostics, a replayed message received), then
  stopped with SIGINT; it must exit 0;
* long-running, not available here, the test command itself: reported as skipped with
  the reason (pytest -ra lists them), never silently left out.
"""

from __future__ import annotations

import contextlib
import enum
import json
import os
import re
import shutil
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from readme_commands import Command, forms, read_readme

# The ROS fixtures' process handling (own process group, logs to files, stopped on
# teardown), reused for the module's rig: tests/ros_processes.py, or tests/ros/conftest.py
# where it has not been factored out (yet).
try:
    from ros_processes import ChildProcess, Spawner
except ImportError:
    from conftest import ChildProcess, Spawner

from rig_nodes.launch.manager import READY_LINE
from rig_nodes.paths import BAGS_DIR, REPO_ROOT, REPORTS_DIR
from rig_nodes.ros_env import ros_environment, venv_python

README = REPO_ROOT / "README.md"
VENV_RIG = Path(venv_python()).parent / "rig"
#: How each program the README writes is run.
PROGRAMS = {"rig": VENV_RIG, "./rig": REPO_ROOT / "rig",
            ".venv/bin/rig": REPO_ROOT / ".venv" / "bin" / "rig"}
#: Safeguards against hanging (never speed assertions), s.
RUN_SAFEGUARD_S = 300.0
LIVE_SAFEGUARD_S = 600.0          # `rig schedule runup` takes a minute of real time
RIG_UP_SAFEGUARD_S = 240.0
STOP_SAFEGUARD_S = 60.0

BAG_NAME = f"readme_bag_{os.getpid()}"        # unique: `rig analyze BAG` writes reports/<name>
MARKER_TOPIC = "/readme/replayed"             # a topic only the test's bag has
MY_TEST_YAML = """name: my_test
description: the README's example file; holds where `rig schedule runup` ends
lp: {start: 6000, segments: [{kind: hold, duration: 1}]}
hp: {ratio: 1.5}
"""
TABLE1_RPM = (3528, 4524)
SECTION3_CHARACTERS = ("LPT bending + HP translation", "LPT bending + HP pitch",
                       "fan pitch + LPT bending + HP pitch")


class Kind(enum.Enum):
    RUNS = "runs standalone"
    RUNS_UNTIL_CTRL_C = "runs standalone until Ctrl-C"
    LIVE = "needs a live rig"
    LIVE_UNTIL_CTRL_C = "needs a live rig, until Ctrl-C"
    LONG_RUNNING = "long-running"
    NOT_HERE = "not available here"
    SELF = "the test command itself"


RUN_HERE = {Kind.RUNS, Kind.RUNS_UNTIL_CTRL_C}
RUN_LIVE = {Kind.LIVE, Kind.LIVE_UNTIL_CTRL_C}


@dataclass
class Result:
    """A finished README command: what the output checks look at."""

    argv: list[str]
    stdout: str
    stderr: str
    cwd: Path
    bag: Path


@dataclass(frozen=True)
class How:
    kind: Kind
    why: str = ""                        # for the kinds not run here, and for `omit`
    full_kind: Kind | None = None        # of the form with the optional parts, if different
    omit: tuple[str, ...] = ()           # optional parts never run here (see `why`)
    check: Callable[[Result], None] | None = None


# --- output checks -------------------------------------------------------------------

def printed(*texts: str) -> Callable[[Result], None]:
    def check(result: Result) -> None:
        for text in texts:
            assert text in result.stdout, f"{text!r} not in the output"
    return check


def wrote(path: str, when: str) -> Callable[[Result], None]:
    """The form with option ``when`` writes ``path`` (relative to the scratch folder)."""
    def check(result: Result) -> None:
        if when in result.argv:
            assert (result.cwd / path).is_file(), f"{path} was not written"
    return check


def all_of(*checks: Callable[[Result], None]) -> Callable[[Result], None]:
    def check(result: Result) -> None:
        for c in checks:
            c(result)
    return check


def check_modal(result: Result) -> None:
    if "--json" in result.argv:
        data = json.loads(result.stdout)
        assert (data["lp_rpm"], data["hp_rpm"]) == (pytest.approx(3000), pytest.approx(4500))
        assert data["modes"]
        return
    # At rest the first three modes (forward/backward pairs) have Section 3's characters.
    characters = re.findall(r"(?:backward|forward)\s+(.+?)\s*$", result.stdout, re.M)
    assert list(dict.fromkeys(characters))[:3] == list(SECTION3_CHARACTERS), characters


def check_campbell(result: Result) -> None:
    if "--json" in result.argv:
        crossings = [round(c["rpm"]) for c in json.loads(result.stdout)["critical_speeds"]
                     if c["excitation"] == "LP" and c["order"] == 1 and c["whirl"] == "forward"]
    else:
        crossings = [round(float(m.group(1))) for m in
                     re.finditer(r"^\s*([\d.]+)\s+[\d.]+\s+1xLP\s+forward", result.stdout, re.M)]
    assert list(TABLE1_RPM) == crossings[:2], crossings


def readme_launch_arguments() -> list[str]:
    sentence = re.search(r"^Launch arguments: (.*?)\.\s", README.read_text(), re.M | re.S)
    assert sentence, "README: no 'Launch arguments: ...' sentence"
    return re.findall(r"`(\w+)`", sentence.group(1))


def check_launch_arguments(result: Result) -> None:
    shown = re.findall(r"^  (\w+):=", result.stdout, re.M)
    assert shown == readme_launch_arguments(), "the README's launch arguments are not " \
                                               "the launch file's"


def readme_nodes() -> list[str]:
    rows = re.findall(r"^\| (\w+)[^|]*\| .*\|$", README.read_text().split("| node |", 1)[1]
                      .split("\n\n", 1)[0], re.M)
    return rows


def check_launch_print(result: Result) -> None:
    labels = re.findall(r"^\[(\w+)\] ", result.stdout, re.M)
    assert labels == readme_nodes(), "the README's node table is not the launch file's"


def check_analyze(result: Result) -> None:
    if "--json" in result.argv:
        summary = json.loads(result.stdout)
        assert isinstance(summary, dict)
        out = result.cwd / "DIR"
    else:
        assert "report: " in result.stdout
        out = REPORTS_DIR / BAG_NAME
    assert (out / "summary.json").is_file()


def check_campaign(result: Result) -> None:
    out = REPORTS_DIR / "campaigns" / "b4_sensitivity"
    if "--json" in result.argv:
        data = json.loads(result.stdout)
        assert data["cases"] == data["succeeded"] == 21 and data["engine"] == "dask"
    else:
        assert "21 cases, 21 succeeded" in result.stdout
    assert (out / "dataset.parquet").is_file()
    assert "Table 1: 3528 r/min" in (out / "summary.md").read_text()


def check_compare(result: Result) -> None:
    if "--json" in result.argv:
        assert json.loads(result.stdout)["critical_speeds"]
    else:
        assert "critical speeds" in result.stdout
    assert (REPORTS_DIR / "compare" / "bode_1xLP.png").is_file()


def check_view(result: Result) -> None:
    rrd = result.cwd / "run.rrd" if "-o" in result.argv else result.bag / f"{BAG_NAME}.rrd"
    assert rrd.is_file() and rrd.stat().st_size > 0


def check_played(result: Result) -> None:
    played = re.search(r"played (\d+) messages", result.stderr)
    assert played and int(played.group(1)) > 0, "the player did not say what it played"


def check_recorded(result: Result) -> None:
    closed = re.search(r"bag (\S+) closed, (\d+) messages", result.stderr)
    assert closed and int(closed.group(2)) > 0, "the recorder did not close a bag with data"
    assert (result.cwd / closed.group(1) / "metadata.yaml").is_file()


# --- the table -------------------------------------------------------------------------
# Keys: the README's command with its program spelt `rig` (rig X, ./rig X and
# .venv/bin/rig X all run `rig X`), comment removed, blanks collapsed.

COMMANDS: dict[str, How] = {
    # first screen, Tests
    "rig run": How(Kind.LONG_RUNNING, "a whole run-up with report; tests/ros/"
                   "test_rig_integration.py runs `rig run` on a short schedule"),
    "rig test": How(Kind.SELF, "the test command: it is what runs this test (.ci/run)"),
    # The model
    "rig modal [--lp-rpm 3000] [--json]": How(Kind.RUNS, check=check_modal),
    "rig campbell [--json] [--plot campbell.png]": How(
        Kind.RUNS, check=all_of(check_campbell, wrote("campbell.png", when="--plot"))),
    "rig unbalance [--unbalance D2:1e-4:0] [--plot bode.png]": How(
        Kind.RUNS, check=wrote("bode.png", when="--plot")),
    # any rotor (docs/rotor_description.md): an HP unbalance of the counter-rotating
    # example drives backward modes (marked *), the three-disc example has an FE model
    "rig campbell --config config/rotors/counter_rotating.yaml": How(
        Kind.RUNS, check=printed("HP counter-rotating", "1xHP  backward *")),
    "rig modal --config config/rotors/three_disc_two_bearings.yaml --model fe": How(
        Kind.RUNS, check=printed("Modes of the fe model at LP 0 r/min")),
    "rig calibrate --targets 3528 4524 --params B3 B4 [--output calibrated.yaml]": How(
        Kind.RUNS, check=all_of(printed("3528", "4524"),
                                wrote("calibrated.yaml", when="--output"))),
    # Without --output it writes the repository's reports/validation (git-ignored), as
    # documented.
    "rig validate [--output reports/validation]": How(
        Kind.RUNS, check=all_of(printed("acceptance met"),
                                wrote("reports/validation/validation.md", when="--output"))),
    # Running the rig
    "rig launch": How(Kind.LONG_RUNNING, "the whole rig in real time until Ctrl-C (Rerun, a "
                      "bag in bags/); the live commands here run against `rig launch "
                      "record:=false viz:=false`"),
    "rig launch schedule:=runup realtime:=false": How(
        Kind.LONG_RUNNING, "a whole batch run-up; tests/ros/test_rig_integration.py runs "
                           "the rig's launch file on short schedules"),
    "rig launch --print": How(Kind.RUNS, check=check_launch_print),
    "rig launch --show-args": How(Kind.RUNS, check=check_launch_arguments),
    # Commanding speeds (in README order: each starts where the previous one left the rig)
    "rig speed --lp 3000 --hp 4500 --rate 100": How(Kind.LIVE, check=printed(
        "speed command [3000, 4500, 100]: accepted")),
    "rig speed --lp 3000": How(Kind.LIVE, check=printed("speed command [3000]: accepted")),
    "rig speed --lp 2000 --wait": How(Kind.LIVE, check=printed(
        "speed command [2000]: accepted", "speed command [2000]: reached")),
    'ros2 topic pub --once /rig/speed_command std_msgs/msg/Float64MultiArray '
    '"{data: [3000, 4500]}"': How(Kind.NOT_HERE, "needs the ros2 command line of a full ROS 2 "
                                  "install; the venv has rclpy only (rig speed is the same "
                                  "message, run above)"),
    "rig schedule runup": How(Kind.LIVE, check=printed("done: ")),
    "rig schedule my_test.yaml": How(Kind.LIVE, check=printed("done: ")),
    "rig schedule --check dwell_steps": How(Kind.RUNS, check=printed(
        "OK against the speed limits")),
    # Recording, replay, analysis, visualisation
    "rig record [-o bags/mytest] [--topics /rig/probes /rig/shaft_block]": How(
        Kind.LIVE_UNTIL_CTRL_C, check=check_recorded),
    "rig replay BAG [--rate 2] [--loop] [--topics ...] [--start S] [--clock]": How(
        Kind.RUNS, full_kind=Kind.RUNS_UNTIL_CTRL_C, check=check_played),
    "rig analyze BAG [--output DIR] [--json]": How(Kind.RUNS, check=check_analyze),
    "rig view BAG [-o run.rrd] [--spawn]": How(
        Kind.RUNS, omit=("--spawn",), why="--spawn opens the Rerun viewer: not headless",
        check=check_view),
    # Faults
    "rig faults [--json]": How(Kind.RUNS, check=printed("coupling_misalignment", "rub")),
    "rig simulate --schedule dwell_steps --duration 30 --fault coupling_misalignment --bag "
    "bags/mis": How(Kind.LONG_RUNNING, "writes bags/mis in the repository; tests/unit/run/"
                    "test_offline_simulate.py and test_misalignment_done_when.py run it"),
    "rig run --fault rub:at=D2,clearance_um=30@5 --fault "
    "unbalance_change:disc=D1,amount_g_mm=300@20": How(
        Kind.LONG_RUNNING, "a whole run-up with report; tests/ros/test_fault_service.py "
                           "injects faults into a live rig"),
    # Campaigns (they write reports/campaigns/b4_sensitivity and reports/compare)
    "rig campaign b4_sensitivity [--workers 2] [--json]": How(Kind.RUNS, check=check_campaign),
    "rig compare BAG BAG [--probe D2_x] [--json]": How(Kind.RUNS, check=check_compare),
}
#: Lines of the README's shell blocks that are not rig/ros2 commands, and where they are run.
OTHER_LINES = {"bash setup.sh": "run by ./rig when needed; tests/unit/setup/test_setup_files.py "
                                "checks the Setup section"}
#: What the README's placeholders become: a value at run time (here: the name itself,
#: replaced in `argv_of`), or None when there is none (that optional part is left out).
PLACEHOLDERS = {"BAG": "BAG", "DIR": "DIR", "S": None}


# --- what to run -----------------------------------------------------------------------

@dataclass(frozen=True)
class Form:
    command: Command
    argv: list[str]
    kind: Kind
    how: How = field(repr=False)

    @property
    def id(self) -> str:
        return f"L{self.command.line}:{' '.join(self.argv)}"


def readme_forms() -> list[Form]:
    out = []
    for command in read_readme(README.read_text()).commands:
        how = COMMANDS.get(command.key)
        if how is None:
            continue                    # test_every_readme_command_is_classified fails
        if how.kind not in RUN_HERE | RUN_LIVE:
            out.append(Form(command, command.text.split(), how.kind, how))
            continue
        for i, argv in enumerate(forms(command.text, PLACEHOLDERS, how.omit)):
            kind = how.full_kind if i and how.full_kind else how.kind
            out.append(Form(command, argv, kind, how))
    return out


FORMS = readme_forms()


def params(kinds) -> list:
    return [pytest.param(f, id=f.id) for f in FORMS if f.kind in kinds]


def argv_of(form: Form, bag: Path, work: Path) -> list[str]:
    values = {"BAG": str(bag), "DIR": str(work / "DIR")}
    return [str(PROGRAMS[form.argv[0]]), *(values.get(a, a) for a in form.argv[1:])]


def interrupt(child: ChildProcess) -> int:
    """Ctrl-C: SIGINT to the process group, as a terminal sends it; its exit status."""
    os.killpg(child.pid, signal.SIGINT)
    child.signals_sent.append("SIGINT")
    return child.wait_exit(STOP_SAFEGUARD_S)


def check_result(form: Form, child: ChildProcess, code: int, work: Path, bag: Path) -> None:
    # A command the test stopped with Ctrl-C ends as a shell reports it: 128 + SIGINT.
    expected = 130 if "SIGINT" in child.signals_sent else 0
    assert code == expected, f"{form.command.text!r} (README line {form.command.line}): " \
                             f"exit status {code}, expected {expected}"
    assert "Traceback" not in child.stderr(), f"{form.command.text!r}: a Traceback"
    result = Result(form.argv, child.stdout(), child.stderr(), work, bag)
    if "--json" in form.argv:
        json.loads(result.stdout)
    if form.how.check is not None:
        form.how.check(result)


# --- fixtures ----------------------------------------------------------------------------

def write_bag(path: Path) -> Path:
    """A short simulated run-up, as the recorder stores it: /rig/probes and /rig/shaft_block
    (5 kHz, blocks of 500), and `MARKER_TOPIC` for the replay checks."""
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String

    from rig_nodes.bag import BagWriter
    from rig_nodes.model import RAD_S_PER_RPM, build_lumped, default_unbalances, load_rotor_config
    from rig_nodes.msgs import SampleBlockEncoder
    from rig_nodes.sim import SHAFT_CHANNELS, SHAFT_UNITS, SimConfig, Simulator

    fs, block, ratio = 5000.0, 500, 1.5
    lp0, lp1, rate, hold = 2000.0, 2600.0, 300.0, 0.5
    cfg = load_rotor_config()
    w0 = lp0 * RAD_S_PER_RPM
    sim = Simulator(build_lumped(cfg), default_unbalances(cfg),
                    SimConfig(sample_rate_hz=fs, initial_speed=(w0, ratio * w0), seed=1,
                              probe_noise_um_rms=0.05))
    t = np.arange(int((2 * hold + (lp1 - lp0) / rate) * fs)) / fs
    lp = lp0 + np.clip(rate * (t - hold), 0.0, lp1 - lp0)
    run = sim.run(len(t), np.column_stack([lp, ratio * lp]) * RAD_S_PER_RPM)
    probes = SampleBlockEncoder("simulator", sim.probe_names, ["um"] * len(sim.probe_names))
    shafts = SampleBlockEncoder("simulator", SHAFT_CHANNELS, SHAFT_UNITS)
    with BagWriter(path) as bag:
        ids = {name: bag.add_topic(name, "rig_interfaces/msg/SampleBlock")
               for name in ("/rig/probes", "/rig/shaft_block")}
        marker = bag.add_topic(MARKER_TOPIC, "std_msgs/msg/String")
        for seq, i0 in enumerate(range(0, len(t), block)):
            sec, nsec = divmod(int(round(i0 / fs * 1e9)), 10**9)
            log = sec * 10**9 + nsec + 1_000_000
            i1 = i0 + block
            bag.write(ids["/rig/probes"], probes.encode(sec, nsec, seq, 1 / fs,
                                                       run.probes_um[i0:i1]), log)
            bag.write(ids["/rig/shaft_block"], shafts.encode(sec, nsec, seq, 1 / fs,
                                                            run.shaft[i0:i1]), log)
            bag.write(marker, serialize_message(String(data=f"block {seq}")), log + 1)
    return path


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    """The scratch folder the commands run in, with the README's example files."""
    path = tmp_path_factory.mktemp("readme")
    (path / "my_test.yaml").write_text(MY_TEST_YAML)
    return path


@pytest.fixture(scope="module")
def bag(tmp_path_factory) -> Path:
    return write_bag(tmp_path_factory.mktemp("readme-bag") / BAG_NAME)


@pytest.fixture
def repo_outputs():
    """Outputs that README commands write into the repository by design (bags/, reports/):
    the test adds what it made; they are removed at teardown."""
    made: list[Path] = []
    yield made
    for path in made:
        path = path.resolve()
        if any(path.is_relative_to(root) and path != root for root in (BAGS_DIR, REPORTS_DIR)):
            shutil.rmtree(path, ignore_errors=True)


@pytest.fixture(scope="module")
def rig(tmp_path_factory, ros_domain_id):
    """One rig for the module's live commands: `rig launch record:=false viz:=false` as a
    process on this run's domain (localhost discovery), returned once it is ready."""
    log_dir = tmp_path_factory.mktemp("readme-rig-logs")
    spawner = Spawner(log_dir, ros_environment(ros_domain_id, base=os.environ))
    try:
        child = spawner([VENV_RIG, "launch", "record:=false", "viz:=false"], name="rig_launch")
        deadline = time.monotonic() + RIG_UP_SAFEGUARD_S
        while READY_LINE not in child.stderr() + child.stdout():
            if not child.running():
                pytest.fail(f"{child.describe()} exited before {READY_LINE!r}\n{child.logs()}")
            if time.monotonic() > deadline:
                pytest.fail(f"{child.describe()}: no {READY_LINE!r} within "
                            f"{RIG_UP_SAFEGUARD_S} s (safeguard)\n{child.logs()}")
            time.sleep(0.05)
        yield child
    finally:
        spawner.stop_all()


@contextlib.contextmanager
def rig_logs_on_failure(rig: ChildProcess):
    try:
        yield
    except (AssertionError, pytest.fail.Exception) as exc:
        raise AssertionError(f"{exc}\n{rig.logs()}") from None


# --- the tests ---------------------------------------------------------------------------

def test_every_readme_command_is_classified():
    readme = read_readme(README.read_text())
    unknown = [f"README line {c.line}: {c.text}" for c in readme.commands
               if c.key not in COMMANDS]
    assert not unknown, ("README commands that tests/ros/test_readme_commands.py does not "
                         "know; add them to COMMANDS with what they need:\n"
                         + "\n".join(unknown))
    gone = sorted(set(COMMANDS) - {c.key for c in readme.commands})
    assert not gone, f"COMMANDS lists commands the README no longer has: {gone}"
    others = [f"README line {c.line}: {c.text}" for c in readme.other_lines
              if c.text not in OTHER_LINES]
    assert not others, "README code-block lines that are neither rig/ros2 commands nor " \
                       "known (OTHER_LINES):\n" + "\n".join(others)
    assert {f.kind for f in FORMS} >= {Kind.RUNS, Kind.LIVE}


@pytest.mark.parametrize("form", params({Kind.LONG_RUNNING, Kind.NOT_HERE, Kind.SELF}))
def test_not_run_here(form: Form):
    pytest.skip(f"README line {form.command.line} `{form.command.text}`: {form.kind.value}: "
                f"{form.how.why}")


@pytest.mark.parametrize("form", params(RUN_HERE))
def test_runs_standalone(form: Form, request, spawn, work, bag, repo_outputs):
    if form.argv[1] == "analyze" and "--output" not in form.argv:
        repo_outputs.append(REPORTS_DIR / BAG_NAME)
    if form.argv[1] == "campaign":
        repo_outputs.append(REPORTS_DIR / "campaigns" / "b4_sensitivity")
    if form.argv[1] == "compare":
        repo_outputs.append(REPORTS_DIR / "compare")
    child = spawn(argv_of(form, bag, work), cwd=work, name=form.argv[1])
    if form.kind is Kind.RUNS_UNTIL_CTRL_C:        # rig replay ... --loop
        from rclpy.qos import qos_profile_sensor_data
        from std_msgs.msg import String
        heard = []
        request.getfixturevalue("rclpy_node").create_subscription(
            String, MARKER_TOPIC, heard.append, qos_profile_sensor_data)
        request.getfixturevalue("spin_until")(
            lambda: heard, timeout=RUN_SAFEGUARD_S, what=f"a message on {MARKER_TOPIC}",
            watch=[child])
        code = interrupt(child)
    else:
        code = child.wait_exit(RUN_SAFEGUARD_S)
    check_result(form, child, code, work, bag)


@pytest.mark.parametrize("form", params(RUN_LIVE))
def test_runs_on_the_live_rig(form: Form, request, rig, spawn, work, bag, repo_outputs):
    with rig_logs_on_failure(rig):
        assert rig.running(), "the rig has stopped"
        child = spawn(argv_of(form, bag, work), cwd=work, name=form.argv[1])
        if form.kind is Kind.LIVE_UNTIL_CTRL_C:        # rig record [...]
            try:
                has_probes = recording(request.getfixturevalue("rclpy_node"), "/rig/probes")
                request.getfixturevalue("spin_until")(
                    has_probes, timeout=LIVE_SAFEGUARD_S,
                    what="the recorder's diagnostics to count /rig/probes", watch=[child])
                code = interrupt(child)
            finally:
                target = re.search(r"recording .* to (\S+)$", child.stderr(), re.M)
                if target and "-o" not in form.argv:     # bags/rig_<date>-<time>
                    repo_outputs.append(Path(target.group(1)))
        else:
            code = child.wait_exit(LIVE_SAFEGUARD_S)
        check_result(form, child, code, work, bag)
        assert rig.running(), f"the rig stopped during {form.command.text!r}"


def recording(node, topic: str) -> Callable[[], bool]:
    """True once a recorder's /diagnostics counts messages of ``topic`` in its bag."""
    from diagnostic_msgs.msg import DiagnosticArray
    counts = []

    def on_diagnostics(msg) -> None:
        for status in msg.status:
            for kv in status.values:
                if kv.key == f"count {topic}":
                    counts.append(int(kv.value))

    node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 50)
    return lambda: any(n > 0 for n in counts)


def test_the_rig_stops_on_ctrl_c(rig):
    code = interrupt(rig)
    # 128 + 2: every node stopped cleanly after the SIGINT (rig_nodes.launch.manager).
    assert code == 128 + signal.SIGINT, f"rig launch ended with exit status {code} after " \
                                        f"SIGINT\n{rig.logs()}"
    assert "Traceback" not in rig.stderr() + rig.stdout(), rig.logs()
