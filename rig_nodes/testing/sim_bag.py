"""A bag of a simulated run, written without a ROS graph (benchmarks, tests, demos).

The simulator core runs block by block and each block becomes the messages
the simulation node would publish (same topics, layouts, stamps = sim time),
CDR-encoded by `rig_nodes.msgs.encode` and stored with the project's `BagWriter`; log
times are the sim time plus `start_ns`, as a recorder keeping pace would have
seen them.  Speeds follow `setpoint(t)` (rad/s), held over each block -- the
drive's first-order lag smooths the steps.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from rig_nodes import contract
from rig_nodes import msgs as M
from rig_nodes.bag import BagWriter
from rig_nodes.model.system import RotorSystem
from rig_nodes.sim import (
    BLOCK_PRECISION,
    SHAFT_CHANNELS,
    SHAFT_UNITS,
    Simulator,
    sim_config,
)

DEFAULT_TOPICS = (*contract.BLOCK_TOPICS, contract.SHAFTS, contract.KEYPHASOR)
TOPIC_TYPES = {topic: contract.topic(topic).type for topic in DEFAULT_TOPICS}
START_NS = 1_700_000_000_000_000_000


@dataclass(frozen=True)
class SimulatedBag:
    path: Path
    blocks: int                  # blocks simulated (some may be left out: skip_blocks)
    seconds: float               # sim time simulated


def write_simulated_bag(path: str | Path, system: RotorSystem, unbalances, seconds: float, *,
                        sim_params: dict | None = None,
                        setpoint: Callable[[float], tuple[float, float]] | None = None,
                        topics: Sequence[str] = DEFAULT_TOPICS, namespace: str = "/rig",
                        skip_blocks: Collection[int] = (),
                        extra: Iterable[tuple[str, str, int, bytes]] = (),
                        start_ns: int = START_NS) -> SimulatedBag:
    """Simulate `seconds` and write the bag; `extra` adds (topic, type, log_ns, cdr) messages."""
    sim = Simulator(system, unbalances, sim_config(sim_params or {}))
    n = sim.config.block_size
    layout = {contract.PROBES: ([c.name for c in system.probe_channels],
                                ["um"] * len(system.probe_channels)),
              contract.BEARING_FORCES: ([c.name for c in system.bearing_channels],
                                        ["N"] * len(system.bearing_channels))}
    kp_sequence = {"lp": 0, "hp": 0}
    blocks = int(round(seconds / (n * sim.dt)))
    with BagWriter(path) as bag:
        ids = {t: bag.add_topic(f"{namespace}/{t}", TOPIC_TYPES[t]) for t in topics}
        for k in range(blocks):
            if setpoint is not None:
                sim.set_setpoint(*setpoint(sim.time + 0.5 * n * sim.dt))
            b = sim.run(n)
            if k in skip_blocks:
                continue
            log_ns = start_ns + int(round((b.t0 + b.n * b.dt) * 1e9))
            for t in topics:
                for raw in _messages(t, k, b, sim, layout, kp_sequence):
                    bag.write(ids[t], raw, log_ns)
        extra_ids: dict[str, int] = {}
        for topic, type_name, log_ns, raw in extra:
            if topic not in extra_ids:
                extra_ids[topic] = bag.add_topic(topic, type_name)
            bag.write(extra_ids[topic], raw, log_ns)
    return SimulatedBag(Path(path), blocks, blocks * n * sim.dt)


def _messages(topic: str, k: int, b, sim: Simulator, layout, kp_sequence) -> list[bytes]:
    if topic in layout or topic == contract.SHAFT_BLOCK:
        # the node's encoder and precision: the bytes the simulation node publishes
        names, units = layout.get(topic, (SHAFT_CHANNELS, SHAFT_UNITS))
        data = {contract.PROBES: b.probes_um, contract.BEARING_FORCES: b.forces_n}.get(topic,
                                                                                   b.shaft)
        stamp = M.stamp_fields(b.t0)
        return [M.SampleBlockEncoder("", names, units, BLOCK_PRECISION[topic])
                .encode(stamp["sec"], stamp["nanosec"], k, b.dt, data)]
    if topic == contract.SHAFTS:
        return [M.encode(M.joint_state_values(b.t0 + b.n * b.dt, ["lp", "hp"], sim.psi,
                                              sim.omega), M.JOINT_STATE)]
    out = []
    for shaft, (first, times) in b.keyphasor.items():
        if len(times):
            out.append(M.encode(M.keyphasor_values(b.t0, kp_sequence[shaft], shaft, first,
                                                   times), M.KEYPHASOR_EVENTS))
            kp_sequence[shaft] += 1
    return out
