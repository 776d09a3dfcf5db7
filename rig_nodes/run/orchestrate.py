"""`rig run`: the main job of the virtual rig, start to report.

1. launch the rig (config/rig.launch.yaml) on sim time in batch mode: the
   simulator follows the schedule itself (deterministic), the analyzer tracks
   orders live, the recorder writes a bag; the simulator waits for its
   subscribers before the first block, so nothing is lost;
2. show progress (sim time, speeds, real-time factor) from /clock and
   /rig/shafts until the simulator has run the schedule, then stop the rig
   (SIGINT: the recorder closes the bag whole);
3. analyse the bag offline (zero-phase order tracking, Bode, critical speeds);
4. compare with the model (Campbell forward crossings; Table 1) and write the
   report folder: summary.md, result.json, PNGs;
5. start a detached process that writes the bag's .rrd (run/background_rrd.py):
   off the critical path, `<name>.rrd` appears when complete.
"""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np

from rig_nodes import contract
from rig_nodes.errors import RigError
from rig_nodes.paths import BAGS_DIR, CONFIG_DIR, REPORTS_DIR
from rig_nodes.run.report import (
    CriticalComparison,
    compare,
    model_predictions,
    steady_state_peaks,
    summary_markdown,
    write_json,
)

RIG_LAUNCH_FILE = CONFIG_DIR / "rig.launch.yaml"
UP_TIMEOUT_S = 120.0          # first runs compile numba kernels
STATUS_PERIOD_S = 0.5
ANALYZER_HELD_BACK_S = 1.5    # the analyzer's lag (~0.45 s) plus its batching (~1 s)
ANALYZER_CATCH_UP_S = 60.0


@dataclass
class RunOptions:
    schedule: str = "runup"
    rotor_config: str | None = None
    model: str = "lumped"
    duration_s: float = 0.0          # 0: the schedule's length (+ its tail)
    realtime: bool = False
    viewer: bool = False
    seed: int = 0
    report_dir: Path | None = None
    bag: Path | None = None
    domain_id: int | None = None
    faults: list = field(default_factory=list)    # FaultSpec (rig run --fault), checked


@dataclass
class RunResult:
    name: str
    report_dir: Path
    bag: Path
    rrd: Path
    comparisons: list[CriticalComparison]
    sim_time_s: float
    wall_time_s: float
    files: dict[str, Path] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    partial: str | None = None       # why the run ended early (Ctrl-C), None: complete
    rrd_writer_pid: int | None = None   # the background process writing `rrd` (appears whole)

    def to_dict(self) -> dict:
        return {"report_dir": str(self.report_dir), "bag": str(self.bag), "rrd": str(self.rrd),
                "rrd_writer_pid": self.rrd_writer_pid, "partial": self.partial,
                "critical_speeds": [c.to_dict() for c in self.comparisons],
                "sim_time_s": self.sim_time_s, "wall_time_s": self.wall_time_s,
                "real_time_factor": self.sim_time_s / max(self.wall_time_s, 1e-9),
                "files": {k: str(p) for k, p in self.files.items()},
                "warnings": self.warnings}


class RunInterrupted(BaseException):
    """Ctrl-C (or SIGTERM) ended `rig run` before it had a report to give.

    A BaseException, as KeyboardInterrupt is: raised from the signal handler in the
    middle of the analysis, it must not be taken for an error of the code it
    interrupts (e.g. the bag reader's "damaged metadata" handling of Exception)."""


class Interrupts:
    """Ctrl-C / SIGTERM during `rig run`.

    While the rig runs, the first one asks the launch to stop (the recorder closes
    the bag whole) and the run goes on to report what was recorded; later ones
    hurry the stop (SIGTERM, then SIGKILL to the nodes). From `raise_from_now`
    on (the analysis: pure computation, nothing to close) one raises
    `RunInterrupted` at once.
    """

    def __init__(self):
        self.count = 0
        self.launch = None
        self._raise: str | None = None
        self._pid = os.getpid()
        self._held = False
        self._pending = False

    def handler(self, signum, frame) -> None:
        if os.getpid() != self._pid:
            return      # a forked report child, before it ignores SIGINT: the parent acts
        self.count += 1
        if self._raise is not None:
            if self._held:
                self._pending = True
                return
            raise RunInterrupted(self._raise)
        if self.launch is not None:
            self.launch.request_stop(f"{signal.Signals(signum).name} received")

    @contextmanager
    def held(self):
        """A Ctrl-C meanwhile acts when the block ends: raised inside a fork's at-fork
        hooks (logging has some) the exception would be swallowed."""
        self._held = True
        try:
            yield
        finally:
            self._held = False
        if self._pending:
            self._pending = False
            raise RunInterrupted(self._raise)

    def raise_from_now(self, why: str) -> None:
        self._raise = why

    @contextmanager
    def installed(self):
        previous = {sig: signal.signal(sig, self.handler)
                    for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield self
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)


class Progress:
    """Sim time and shaft speeds seen from this process (its own rclpy context)."""

    def __init__(self, domain_id: int):
        import rclpy
        from rclpy.signals import SignalHandlerOptions
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState
        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(f"_rig_run_{os.getpid()}", context=self.context)
        from rclpy.executors import SingleThreadedExecutor
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.sim_time = 0.0
        self.last_clock_wall = 0.0
        self.first_clock: tuple[float, float] | None = None   # (sim s, wall s) first seen
        self.speeds_rpm: tuple[float, float] | None = None
        self.track_time = -1.0        # stamp of the latest order-track estimate
        self.node.create_subscription(Clock, contract.CLOCK, self._on_clock, 10)
        self.node.create_subscription(JointState, contract.rig_name(contract.SHAFTS),
                                      self._on_shafts, 10)
        from rig_interfaces.msg import OrderTrackArray
        self.node.create_subscription(OrderTrackArray, contract.rig_name(contract.ORDER_TRACKS),
                                      self._on_tracks,
                                      100, raw=True)

    def _on_clock(self, msg) -> None:
        self.sim_time = msg.clock.sec + msg.clock.nanosec * 1e-9
        self.last_clock_wall = time.monotonic()
        if self.first_clock is None:
            self.first_clock = (self.sim_time, self.last_clock_wall)

    def real_time_factor(self, now: float | None = None) -> float | None:
        """Sim seconds per wall second over the /clock seen here (None before two ticks):
        from this process's first tick, since it may join after the simulator started."""
        if self.first_clock is None or self.sim_time <= self.first_clock[0]:
            return None
        end = self.last_clock_wall if now is None else now
        return (self.sim_time - self.first_clock[0]) / max(end - self.first_clock[1], 1e-9)

    def line(self, sim_seconds: float) -> str | None:
        """The progress line, once sim time has been seen to advance (None before):
        the real-time factor counts from this process's first /clock, since it may
        join after the simulator started."""
        rtf = self.real_time_factor(time.monotonic())
        if rtf is None:
            return None
        speeds = "LP       - r/min   HP       - r/min" if self.speeds_rpm is None else \
            f"LP {self.speeds_rpm[0]:7.1f} r/min   HP {self.speeds_rpm[1]:7.1f} r/min"
        return (f"  sim {self.sim_time:6.1f} / {sim_seconds:.1f} s   {speeds}   "
                f"{rtf:5.1f}x real time")

    def _on_shafts(self, msg) -> None:
        if len(msg.velocity) >= 2:
            self.speeds_rpm = tuple(v * 60 / (2 * math.pi) for v in msg.velocity[:2])

    def _on_tracks(self, raw: bytes) -> None:
        from rig_nodes.msgs import decode_order_track_array
        self.track_time = max(self.track_time, decode_order_track_array(raw).t)

    def spin(self, timeout: float) -> None:
        self.executor.spin_once(timeout_sec=timeout)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


def _say(text: str, stream, same_line: bool = False) -> None:
    if same_line and stream.isatty():
        stream.write("\r\x1b[K" + text)
    else:
        stream.write(text + "\n")
    stream.flush()


def run_rig(opts: RunOptions, stream=sys.stdout) -> RunResult:
    """Run the rig once and write its report; RigError on bad input or a failed node."""
    from rig_nodes.faults.spec import check_faults
    from rig_nodes.launch import read_launch_file
    from rig_nodes.model.config import load_rotor_config, rotor_config_path
    from rig_nodes.model.registry import build_model
    from rig_nodes.schedule import load_schedule

    wall0 = time.monotonic()
    # Everything the run needs is checked before any process starts.
    cfg = load_rotor_config(opts.rotor_config)
    system = build_model(opts.model, cfg)
    schedule = load_schedule(opts.schedule)
    duration = opts.duration_s or 0.0
    if not (math.isfinite(duration) and duration >= 0):
        raise RigError(f"--duration = {duration!r}: must be a finite number >= 0 (s)")
    sim_seconds = duration or schedule.duration + 1.0           # the node's schedule tail
    name = datetime.now().strftime("run_%Y_%m_%d-%H_%M_%S")
    bag = Path(opts.bag) if opts.bag else BAGS_DIR / name
    if bag.exists():
        raise RigError(f"--bag = {str(bag)!r}: exists already; choose a new folder")
    report_dir = Path(opts.report_dir) if opts.report_dir else REPORTS_DIR / name
    report_dir.mkdir(parents=True, exist_ok=True)
    domain = opts.domain_id if opts.domain_id is not None else \
        int(os.environ.get("ROS_DOMAIN_ID") or 1 + os.getpid() % 100)

    description = read_launch_file(RIG_LAUNCH_FILE, {
        "schedule": opts.schedule, "realtime": "true" if opts.realtime else "false",
        "model": opts.model, "record": "true", "bag": str(bag), "viz": "false",
        # The simulator follows the schedule itself: no operator commands to turn into
        # setpoints, so the speed node would only cost start-up time.
        "speed_command": "false",
        "rotor_config": str(rotor_config_path(opts.rotor_config).resolve())
        if opts.rotor_config else "",
        "duration": f"{duration:g}", "seed": str(opts.seed),
        "faults": ";".join(f.label() for f in check_faults(list(opts.faults), "--fault"))})
    log_path = report_dir / "rig.log"
    _say(f"rig run {name}: {schedule.label}, {sim_seconds:.0f} s of sim time, "
         f"{opts.model} model, ROS_DOMAIN_ID={domain}; node logs in {log_path}", stream)
    interrupts = Interrupts()
    run = _Run(opts, name, bag, report_dir, schedule, system, cfg, wall0, stream, interrupts)
    with interrupts.installed():
        with open(log_path, "w") as log:
            run.sim_wall, run.sim_time = _run_launch(description, domain, log, stream,
                                                     sim_seconds, interrupts)
        if interrupts.count:
            if run.sim_wall == 0.0:
                raise RunInterrupted("Ctrl-C during start-up: the rig was stopped before sim "
                                     "time started, so there is nothing to analyse")
            run.partial = f"stopped by Ctrl-C at {run.sim_time:.1f} s of sim time"
            _say(f"  {run.partial}; the bag is closed: {bag}. Analysing what was recorded "
                 "(Ctrl-C again to skip)", stream)
        interrupts.raise_from_now("Ctrl-C during the analysis: the bag is complete; "
                                  f"analyse it with `rig analyze {bag}`")
        return _report(run)


@dataclass
class _Run:
    """One `rig run`: what it was asked, where its files go, what it measured."""

    opts: RunOptions
    name: str
    bag: Path
    report_dir: Path
    schedule: Any
    system: Any
    cfg: Any
    wall0: float
    stream: Any
    interrupts: Interrupts
    sim_time: float = 0.0
    sim_wall: float = 0.0
    partial: str | None = None

    @property
    def rrd(self) -> Path:
        return self.report_dir / f"{self.name}.rrd"


def _report(run: _Run) -> RunResult:
    from rig_nodes.analysis.bag_analysis import analyze_bag  # after the run: start-up
    _say(f"analysing the bag ... ({time.monotonic() - run.wall0:.1f} s)", run.stream)
    children: list = []
    try:
        try:
            analysis = analyze_bag(run.bag, None, schedule=run.schedule)
        except RigError as exc:
            if run.partial is None:
                raise
            result = _unanalysed(run, str(exc))      # too little recorded to analyse
            result.rrd_writer_pid = _start_rrd_writer(run).pid     # the .rrd of what there is
            return result
        # The analysis plots are the slowest part of the report: draw them on the other
        # core, while this process does the model's side.
        with run.interrupts.held():
            children.append((_in_child(analysis.write, run.report_dir / "analysis", True),
                             "writing the analysis report"))
        result = _compare_and_write(run, analysis, children)
    except BaseException:
        for child, _ in children:     # interrupted or failed: no orphan left drawing
            if child.is_alive():
                child.terminate()
            child.join()
        raise
    writer = _start_rrd_writer(run)
    result.rrd_writer_pid = writer.pid
    if run.opts.viewer:
        writer.wait()                 # asked for: the viewer needs the whole recording
        _spawn_viewer(run.rrd, run.stream)
    return result


def _start_rrd_writer(run: _Run) -> subprocess.Popen:
    """The bag's .rrd, written by a detached process (background_rrd) after the report:
    converting the bag is never on the run's critical path. `<name>.rrd` appears when
    it is complete; its log is rrd.log in the report folder."""
    log = open(run.report_dir / "rrd.log", "w")         # noqa: SIM115 -- the child's
    from rig_nodes.run.background_rrd import waveform_rate_hz
    top_rpm = max(max(run.schedule.setpoint_rpm(run.schedule.duration * k / 200))
                  for k in range(201))
    args = [sys.executable, "-m", "rig_nodes.run.background_rrd", str(run.bag), str(run.rrd),
            run.opts.model, f"{waveform_rate_hz(top_rpm):g}"]
    if run.opts.rotor_config:
        args.append(str(Path(run.opts.rotor_config).resolve()))
    with log:
        proc = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
    _say(f"writing the Rerun recording {run.rrd} in the background (pid {proc.pid}, log "
         f"{run.report_dir / 'rrd.log'})", run.stream)
    return proc


def _unanalysed(run: _Run, why: str) -> RunResult:
    """The report of a partial run whose bag could not be analysed: what, and why."""
    result = RunResult(run.name, run.report_dir, run.bag, run.rrd, [], run.sim_time,
                       time.monotonic() - run.wall0, {}, [f"not analysed: {why}"], run.partial)
    (run.report_dir / "summary.md").write_text(
        f"# Rig run {run.name}\n\n**Partial run: {run.partial}.** The bag `{run.bag}` holds "
        f"what was recorded until then; it could not be analysed: {why}\n")
    write_json(run.report_dir / "result.json", result.to_dict())
    return result


def _compare_and_write(run: _Run, analysis, children) -> RunResult:
    from rig_nodes.model.modal import modal_analysis
    from rig_nodes.model.plotting import plot_critical_mode_shapes
    from rig_nodes.model.unbalance import default_unbalances
    schedule, system, report_dir = run.schedule, run.system, run.report_dir
    lp_max = max(schedule.setpoint_rpm(t)[0] for t in
                 [schedule.duration * k / 200 for k in range(201)])
    law = _schedule_law(schedule)
    predictions = model_predictions(system, lp_max, **law)
    peaks = steady_state_peaks(system, default_unbalances(run.cfg),
                               np.linspace(0.02, 1.1, 4000) * lp_max, **law)
    comparisons = compare(analysis.critical_speed_dicts(), predictions, peaks)
    files = {"campbell": predictions.plot(report_dir / "campbell.png"),
             "modes": modal_analysis(system).plot(report_dir / "modes.png"),
             "modes_at_criticals": plot_critical_mode_shapes(
                 system, sorted(predictions.critical("LP", "forward")
                                + predictions.critical("HP", "forward"),
                                key=lambda c: c.lp_rpm),
                 report_dir / "modes_at_criticals.png")}
    for child, what in children:
        child.join()
        if child.exitcode != 0:
            raise RigError(f"{what} failed (exit code {child.exitcode})")
    analysis_files = sorted((report_dir / "analysis").iterdir())
    files.update({f"analysis/{p.name}": p for p in analysis_files})
    wall = time.monotonic() - run.wall0
    result = RunResult(run.name, report_dir, run.bag, run.rrd, comparisons, run.sim_time,
                       wall, files, list(analysis.warnings), run.partial)
    images = {"Campbell diagram (model)": "campbell.png", "Mode shapes (model)": "modes.png",
              "Mode shapes at the critical speeds (model)": "modes_at_criticals.png"}
    images.update({f"Analyzer: {p.stem}": f"analysis/{p.name}" for p in analysis_files
                   if p.suffix == ".png"})
    run_info = {"name": run.name, "schedule": schedule.name or "inline", "model": run.opts.model,
                "rotor_config": run.opts.rotor_config or str(CONFIG_DIR / "rotor.yaml"),
                "sim_time_s": run.sim_time, "wall_time_s": wall, "bag": str(run.bag),
                "rrd": str(run.rrd), "sim_wall_s": run.sim_wall, "partial": run.partial}
    (report_dir / "summary.md").write_text(summary_markdown(run_info, comparisons, predictions,
                                                           images))
    write_json(report_dir / "result.json", result.to_dict())
    return result


def _in_child(target, *args):
    """Run target(*args) in a forked process (the report has two CPU-bound parts)."""
    import multiprocessing
    proc = multiprocessing.get_context("fork").Process(target=_quiet_child,
                                                       args=(target, *args))
    proc.start()
    return proc


def _quiet_child(target, *args) -> None:
    # The terminal's Ctrl-C reaches the whole foreground group: the parent decides and
    # terminates its children; a child must not print a traceback of its own.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    target(*args)


def _schedule_law(schedule):
    """HP(LP) of the schedule for the Campbell diagram: its ratio or its table;
    an independent HP schedule has no such law (the model's ratio stands)."""
    rule = schedule.hp_rule
    if rule.kind == "ratio":
        return {"ratio": rule.ratio}
    if rule.kind == "table":
        import numpy as np
        return {"hp_law": lambda w: np.interp(w, rule._lp, rule._hp)}
    return {}


def _run_launch(description, domain: int, log, stream, sim_seconds: float,
                interrupts: Interrupts) -> tuple[float, float]:
    """Launch, show progress until the simulator is done (or a Ctrl-C), stop the rig;
    (wall s, sim s) of the simulation."""
    from rig_nodes.launch import Launch
    progress = None
    wall = sim_time = 0.0
    with Launch(description, domain_id=domain, stdout=log, stderr=log, log_dir=False) as launch:
        interrupts.launch = launch
        try:
            progress = Progress(domain)
            t_up = time.monotonic()
            launch.wait_until_up(UP_TIMEOUT_S)
            if interrupts.count:
                return 0.0, progress.sim_time       # wall 0: sim time never started
            _say(f"  rig ready in {time.monotonic() - t_up:.1f} s", stream)
            start, last = time.monotonic(), 0.0
            sim = launch.process("simulator")
            while sim.returncode is None and not interrupts.count:
                _check_processes(launch)
                progress.spin(0.05)
                now = time.monotonic()
                line = progress.line(sim_seconds)
                if line is not None and now - last >= STATUS_PERIOD_S:
                    last = now
                    _say(line, stream, same_line=True)
            wall, sim_time = time.monotonic() - start, progress.sim_time
            if interrupts.count:
                _say(f"\n  Ctrl-C: stopping the rig at {sim_time:.1f} s of sim time", stream)
                return wall, sim_time
            if sim.returncode != 0:
                raise RigError(f"the simulator failed (exit code {sim.returncode}); see the "
                               f"node logs")
            # The simulator's own account (a batch run can be over before this process
            # has even discovered /clock), else what this process saw of it.
            done = _simulator_done(log)
            if done is not None:
                sim_time, wall = done
            else:
                sim_time = sim_time or sim_seconds
                rtf = progress.real_time_factor()
                wall = sim_time / rtf if rtf else wall
            _say(f"  sim {sim_time:.1f} s done in {wall:.1f} s "
                 f"({sim_time / max(wall, 1e-9):.1f}x real time)", stream)
            _wait_for_analyzer(launch, progress, sim_time, stream, interrupts)
            _say("  stopping the rig", stream)
        finally:
            if progress is not None:
                progress.close()
            results = launch.stop("the run is over")
            interrupts.launch = None
    failed = [r for r in results if r.label != "simulator" and r.failed]
    if failed and not interrupts.count:
        raise RigError("; ".join(f"{r.label} {r.reason}" for r in failed))
    return wall, sim_time


_SIM_DONE = re.compile(r"\[simulator\] .*: done: ([\d.]+) s of sim time, \d+ blocks, "
                       r"in ([\d.]+) s")


def _simulator_done(log) -> tuple[float, float] | None:
    """(sim s, wall s) from the simulator's "done:" line in the rig log, if it is there."""
    log.flush()
    for line in reversed(Path(log.name).read_text(errors="replace").splitlines()):
        match = _SIM_DONE.search(line)
        if match:
            return float(match.group(1)), float(match.group(2))
    return None


def _wait_for_analyzer(launch, progress, sim_time: float, stream,
                       interrupts: Interrupts) -> None:
    """The live analyzer may still be working through queued blocks (it lags by
    design, and more on a machine under load): let it reach the end of the run
    before stopping, so the bag holds its estimates for the whole run. What its
    lag holds back it publishes when stopped."""
    deadline = time.monotonic() + ANALYZER_CATCH_UP_S
    while progress.track_time < sim_time - ANALYZER_HELD_BACK_S and not interrupts.count:
        _check_processes(launch)
        if time.monotonic() > deadline:
            _say(f"  the analyzer is {sim_time - progress.track_time:.1f} s of sim time behind "
                 f"after {ANALYZER_CATCH_UP_S:g} s; stopping anyway", stream)
            return
        progress.spin(0.05)


def _check_processes(launch) -> None:
    for proc in launch.processes:
        code = proc.returncode
        if code not in (None, 0) and proc.label != "simulator":
            raise RigError(f"{proc.label} stopped with exit code {code} during the run; see "
                           f"the node logs")


def _spawn_viewer(rrd: Path, stream) -> None:
    import subprocess
    viewer = Path(sys.executable).parent / "rerun"
    try:
        subprocess.Popen([str(viewer), str(rrd)], start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _say(f"Rerun viewer started on {rrd}", stream)
    except OSError as exc:
        _say(f"could not start the Rerun viewer ({exc}); open {rrd} with `rerun`", stream)
