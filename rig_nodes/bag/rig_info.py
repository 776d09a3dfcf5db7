"""What a rig run's bag holds, for an engineer: ``rig info BAG`` (as ``ros2 bag info``).

On top of `bag_info` (files, state, topics with types, counts and rates, damage):

* sim and wall duration: the span of log times (sim time when the bag was recorded
  on sim time) and of the publishers' wall-clock send times;
* the run: model, rotor config and schedule from the simulator's ``ready:`` line in
  /rosout, the schedule also from /rig/schedule_state when it was recorded;
* faults: the messages on /rig/faults, if the bag has that topic (count, time span);
* gaps: stretches of the probe stream (/rig/probes) without blocks, longer than
  `GAP_FACTOR` x the median block interval.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rig_nodes.bag.info import BagInfo, bag_info
from rig_nodes.bag.reader import BagReader
from rig_nodes.contract import FAULTS, PROBES, ROSOUT, SCHEDULE_STATE, rig_name
from rig_nodes.errors import RigError

PROBES_TOPIC = rig_name(PROBES)
ROSOUT_TOPIC = ROSOUT
SCHEDULE_STATE_TOPIC = rig_name(SCHEDULE_STATE)
FAULTS_TOPIC = rig_name(FAULTS)
GAP_FACTOR = 1.5
_SCHEDULE_NAME = re.compile(r"schedule '([^']+)'")
_READY = re.compile(r"ready: (?P<model>\w+) model, (?:rotor config (?P<config>[^,]+), )?.*"
                    r"speeds from (?P<source>.+)$")


@dataclass
class RigInfo:
    bag: BagInfo
    wall_duration_s: float | None
    run: dict = field(default_factory=dict)        # model, rotor_config, schedule
    faults: dict | None = None
    gaps: list[tuple[float, float]] = field(default_factory=list)

    def to_dict(self) -> dict:
        d = self.bag.to_dict()
        d["sim_duration_s" if self.bag.sim_time else "log_duration_s"] = d.pop("duration_s")
        d.update({"wall_duration_s": self.wall_duration_s, "run": self.run,
                  "faults": self.faults, "gaps_s": [list(g) for g in self.gaps]})
        return d

    def text(self) -> str:
        lines = self.bag.text().splitlines()
        at = next((i for i, line in enumerate(lines) if line.startswith("duration:")),
                  len(lines))
        kind = "sim" if self.bag.sim_time else "log"
        wall = ("-" if self.wall_duration_s is None else f"{self.wall_duration_s:.3f} s")
        lines[at:at + 1] = [(f"duration:   {self.bag.duration_ns / 1e9:.3f} s ({kind} time), "
                             f"{wall} wall time")]
        run = [f"{k.replace('_', ' ')} {v}" for k, v in self.run.items() if v]
        said = ", ".join(run) if run else "not recorded (no simulator ready line)"
        extra = [f"run:        {said}"]
        if self.faults is None:
            extra.append(f"faults:     none ({FAULTS_TOPIC} not recorded)")
        else:
            f = self.faults
            extra.append(f"faults:     {f['message_count']} messages on {FAULTS_TOPIC}"
                         + (f", {f['first_s']:.3f} .. {f['last_s']:.3f} s"
                            if f["message_count"] else ""))
        extra.append("gaps:       " + (", ".join(f"{a:.3f}-{b:.3f} s" for a, b in self.gaps)
                                       if self.gaps else f"none in {PROBES_TOPIC}"))
        return "\n".join(lines[:at + 1] + extra + lines[at + 1:])


def rig_info(path: str | Path) -> RigInfo:
    """Describe a rig bag (module doc); RigError when it is not a readable bag."""
    info = bag_info(path)
    names = {t["name"] for t in info.topics}
    wall = None
    run: dict = {}
    faults = None
    gaps: list[tuple[float, float]] = []
    with BagReader(path, on_damage=lambda d: None) as reader:
        first = last = None
        probe_times = []
        fault_times = []
        for m in reader.messages():
            p = m.publish_time_ns
            if p:
                first = p if first is None else min(first, p)
                last = p if last is None else max(last, p)
            if m.topic == PROBES_TOPIC:
                probe_times.append(m.log_time_ns)
            elif m.topic == FAULTS_TOPIC:
                fault_times.append(m.log_time_ns)
            elif m.topic == ROSOUT_TOPIC and not run:
                run = _run_from_log(m.data)
            elif m.topic == SCHEDULE_STATE_TOPIC and "schedule" not in run:
                name = _schedule_name(m.data)
                if name:
                    run["schedule"] = name
        if first is not None and last is not None:
            wall = (last - first) / 1e9
        if FAULTS_TOPIC in names:
            faults = {"message_count": len(fault_times),
                      "first_s": fault_times[0] / 1e9 if fault_times else None,
                      "last_s": fault_times[-1] / 1e9 if fault_times else None}
        gaps = _gaps(np.asarray(probe_times, dtype=np.int64))
    return RigInfo(info, wall, run, faults, gaps)


def logged_run(path) -> dict:
    """model / rotor_config / schedule from the simulator's ready line in /rosout ({} if the
    bag has none): the schedule of a batch run, which publishes no /rig/schedule_state."""
    with BagReader(path, on_damage=lambda d: None) as reader:
        if ROSOUT_TOPIC not in reader.topics:
            return {}
        for m in reader.messages(topics=[ROSOUT_TOPIC]):
            run = _run_from_log(m.data)
            if run:
                return run
    return {}


def _run_from_log(data: bytes) -> dict:
    from rcl_interfaces.msg import Log
    from rclpy.serialization import deserialize_message
    log = deserialize_message(data, Log)
    if not log.name.endswith("simulator"):
        return {}
    match = _READY.search(log.msg)
    if not match:
        return {}
    source = match.group("source")
    named = _SCHEDULE_NAME.search(source)      # also the older "schedule \"schedule 'x'\""
    schedule = named.group(1) if named else ("inline" if "inline schedule" in source else None)
    return {"model": match.group("model"), "rotor_config": match.group("config"),
            "schedule": schedule, "speed_source": None if schedule else source}


def _schedule_name(data: bytes) -> str | None:
    try:
        from rig_nodes.msgs import decode_schedule_name
        return decode_schedule_name(data) or None
    except RigError:         # an older or foreign ScheduleState layout: not this field
        return None


def _gaps(log_ns: np.ndarray) -> list[tuple[float, float]]:
    if len(log_ns) < 3:
        return []
    steps = np.diff(log_ns)
    typical = float(np.median(steps))
    if typical <= 0:
        return []
    at = np.nonzero(steps > GAP_FACTOR * typical)[0]
    return [(log_ns[i] / 1e9, log_ns[i + 1] / 1e9) for i in at]
