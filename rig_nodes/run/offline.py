"""`rig simulate`: the rig's simulator and bag writer without ROS (batch work, campaigns).

    from rig_nodes.run.offline import SimulateRequest, simulate
    result = simulate(SimulateRequest(schedule="dwell_steps", duration_s=30.0,
                                      faults=[parse_fault("coupling_misalignment")],
                                      bag_dir=Path("bags/mis")))
    result.bag, result.sim_time_s, result.wall_time_s, result.faults

The simulator is the live node's: the same parameter file (config/simulator.yaml),
rotor config, schedule, block cut (rig_nodes/sim/drive.py) and seed, so the
samples are those of `rig run` (tests/unit/run/test_offline_simulate.py
compares the bags). The bag holds what the simulator publishes, byte for byte
as the node serialises it: /rig/probes, /rig/bearing_forces, /rig/shaft_block,
/rig/shafts, /rig/keyphasor, /clock and the fault labels /rig/faults, with log
times in sim time as the recorder writes them on sim time (a block is logged at
the /clock before it: its own start).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from rig_nodes import validation as v
from rig_nodes.errors import RigError
from rig_nodes.faults.spec import FaultSpec, check_faults
from rig_nodes.paths import CONFIG_DIR

SIMULATOR_PARAMS_FILE = CONFIG_DIR / "simulator.yaml"
#: Longest offline run, s of sim time (a day): every input has a bound.
MAX_DURATION_S = 86400.0


@dataclass
class SimulateRequest:
    rotor_config: str | Path | None = None       # None: config/rotor.yaml
    model: str = "lumped"
    schedule: str | Path = "runup"                # name in config/schedules or a YAML path
    duration_s: float | None = None               # None: the schedule's (+ its 1 s tail)
    seed: int = 0
    faults: list[FaultSpec] = field(default_factory=list)
    bag_dir: Path | None = None                   # None: bags/sim_<date>-<time>
    sim_params: dict | None = None                # overrides of config/simulator.yaml


@dataclass
class SimulateResult:
    bag: Path
    sim_time_s: float
    wall_time_s: float
    faults: list[dict]

    def to_dict(self) -> dict:
        return {"bag": str(self.bag), "sim_time_s": self.sim_time_s,
                "wall_time_s": self.wall_time_s, "faults": self.faults}


def node_sim_params(overrides: dict | None = None) -> dict:
    """The simulator node's parameters from config/simulator.yaml (its ros__parameters),
    with `overrides`; only the keys of the simulation core (rig_nodes/sim/config.py)."""
    from rig_nodes.sim.config import PARAMS
    data = v.load_yaml(SIMULATOR_PARAMS_FILE, "simulator parameter")
    params = dict(data.get("/**", {}).get("ros__parameters", {}))
    params.update(overrides or {})
    return {k: val for k, val in params.items() if k in PARAMS}


def simulate(request: SimulateRequest) -> SimulateResult:
    """Run the simulator over the schedule (or the duration) and write the bag."""
    from rig_nodes.bag import timestamped_bag_path
    from rig_nodes.model.config import load_rotor_config
    from rig_nodes.model.registry import build_model
    from rig_nodes.model.unbalance import default_unbalances
    from rig_nodes.paths import BAGS_DIR
    from rig_nodes.schedule import load_schedule
    from rig_nodes.sim import Simulator, drive, sim_config

    wall0 = time.monotonic()
    seed = v.number("seed", request.seed, low=0, high=2**31 - 1, integer=True)
    cfg = sim_config(node_sim_params({**(request.sim_params or {}), "seed": seed}))
    duration = 0.0 if request.duration_s is None else v.number(
        "duration", request.duration_s, low=0.0, low_open=True, high=MAX_DURATION_S, unit="s")
    rotor_cfg = load_rotor_config(str(request.rotor_config) if request.rotor_config else None)
    system = build_model(request.model, rotor_cfg)
    schedule = load_schedule(str(request.schedule))
    faults = check_faults(list(schedule.faults) + list(request.faults))
    bag = Path(request.bag_dir) if request.bag_dir else timestamped_bag_path(BAGS_DIR, prefix="sim")
    if bag.exists():
        raise RigError(f"bag = {str(bag)!r}: exists already; choose a new folder")
    sim = Simulator(system, default_unbalances(rotor_cfg), cfg, faults=faults)
    end = drive.end_time(duration, schedule)
    with SimulatorBag(bag, sim) as out:
        out.faults(0.0)
        while not drive.is_over(sim.time, end, cfg.dt):
            setpoints = drive.block_setpoints(schedule, sim.time, cfg.block_size, cfg.dt)
            block = sim.run(cfg.block_size, setpoints)
            out.block(block, sim)
            out.faults_if_changed(sim.time)
    return SimulateResult(bag, sim.time, time.monotonic() - wall0,
                          [f.to_dict() for f in faults])


class SimulatorBag:
    """The simulator node's topics, serialised as the node does, into a bag."""

    def __init__(self, path: Path, sim):
        from rig_nodes.bag import BagWriter, QosProfile
        from rig_nodes.contract import (
            BLOCK_TOPICS,
            CLOCK,
            KEYPHASOR,
            SHAFTS,
            SIMULATOR,
            WIRING,
            rig_name,
        )
        from rig_nodes.faults.labels import FAULTS_TOPIC, LATCHED_QOS
        from rig_nodes.msgs import SampleBlockEncoder
        from rig_nodes.sim import BLOCK_PRECISION, SHAFT_CHANNELS, SHAFT_UNITS
        self.sim = sim
        self.writer = BagWriter(path)
        offer = (QosProfile(history="keep_last", depth=10, reliability="reliable",
                            durability="volatile"),)
        names = {"probes": [c.name for c in sim.system.probe_channels],
                 "bearing_forces": [c.name for c in sim.system.bearing_channels],
                 "shaft_block": list(SHAFT_CHANNELS)}
        units = {"probes": ["um"] * len(names["probes"]),
                 "bearing_forces": ["N"] * len(names["bearing_forces"]),
                 "shaft_block": list(SHAFT_UNITS)}
        # the node's precision per topic (float32 samples, the shaft block as a line)
        self.encoders = {k: SampleBlockEncoder(SIMULATOR, names[k], units[k],
                                               precision=BLOCK_PRECISION[k]) for k in names}
        # The simulator's topics with their types as the wiring table declares them.
        types = {w.name: w.type for w in WIRING if SIMULATOR in w.publishers}
        topics = {k: rig_name(k) for k in (*BLOCK_TOPICS, SHAFTS, KEYPHASOR)}
        topics.update(clock=CLOCK, faults=FAULTS_TOPIC)
        self.ids = {k: self.writer.add_topic(
            name, types[name], (LATCHED_QOS,) if k == "faults" else offer)
            for k, name in topics.items()}
        self.sequence = {k: 0 for k in ("probes", "bearing_forces", "shaft_block", "lp", "hp",
                                        "faults")}
        self.log_ns = 0
        self.labels: list[dict] = []

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.writer.close()

    def _write(self, key: str, data: bytes, seq: int = 0) -> None:
        self.writer.write(self.ids[key], data, self.log_ns, self.log_ns, seq)

    def faults(self, t: float) -> None:
        from rig_nodes.faults.labels import encode_fault_labels
        self.labels = self.sim.fault_labels(t)
        self._write("faults", encode_fault_labels(self.labels, t), self.sequence["faults"])
        self.sequence["faults"] += 1

    def faults_if_changed(self, t: float) -> None:
        """Labels again when a fault started or ended (checked at each block's end)."""
        if self.sim.fault_labels(t) != self.labels:
            self.faults(t)

    def block(self, block, sim) -> None:
        from rig_nodes.msgs import (
            JOINT_STATE,
            KEYPHASOR_EVENTS,
            encode,
            joint_state_values,
            keyphasor_values,
            stamp_fields,
        )
        from rig_nodes.msgs.layouts import TIME
        from rig_nodes.msgs.stamps import stamp_ns
        head = stamp_fields(block.t0)
        for key, data in (("probes", block.probes_um), ("bearing_forces", block.forces_n),
                          ("shaft_block", block.shaft)):
            raw = self.encoders[key].encode(head["sec"], head["nanosec"], self.sequence[key],
                                            block.dt, data)
            self._write(key, bytes(raw), self.sequence[key])
            self.sequence[key] += 1
        t_end = block.t0 + block.n * block.dt
        self._write("shafts", encode(joint_state_values(
            t_end, ["lp", "hp"], [float(a) for a in sim.psi], [float(w) for w in sim.omega]),
            JOINT_STATE))
        for shaft, (first, times) in block.keyphasor.items():
            if len(times):
                self._write("keyphasor", encode(keyphasor_values(
                    block.t0, self.sequence[shaft], shaft, first, times), KEYPHASOR_EVENTS))
                self.sequence[shaft] += 1
        # The recorder on sim time logs a message at the last /clock it has seen (a
        # /clock at its own time).
        end = stamp_fields(t_end)
        self.log_ns = stamp_ns(end["sec"], end["nanosec"], "clock")
        self._write("clock", encode({"clock": stamp_fields(t_end)}, (("clock", TIME),)))
