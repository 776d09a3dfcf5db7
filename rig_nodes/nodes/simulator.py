"""Simulation node: integrates the rotor and publishes what the rig's sensors see.

Publishes (names relative to the node namespace, ``/rig`` by default):
  probes          rig_interfaces/SampleBlock   proximity probes <station>_x/_y, um
  bearing_forces  rig_interfaces/SampleBlock   B1_y ... B5_z, N (B4: force between the rotors)
  shaft_block     rig_interfaces/SampleBlock   lp_angle, lp_speed, hp_angle, hp_speed (rad, rad/s)
  shafts          sensor_msgs/JointState       lp, hp at the end of each block
  keyphasor       rig_interfaces/KeyphasorEvents  once-per-rev times per shaft
  /clock          rosgraph_msgs/Clock          sim time (end of each block)
  /diagnostics    diagnostic_msgs/DiagnosticArray  health, real-time factor, rejects
  faults          std_msgs/String (JSON)       fault labels, latched (rig_nodes/faults/labels.py)
Takes:
  speed_setpoint  sensor_msgs/JointState       names lp/hp, velocity rad/s
Serves:
  set_faults      rig_interfaces/SetFaults     add / change / clear faults (docs/faults.md)

Pacing: ``realtime: true`` keeps sim time with the wall clock (× realtime_rate);
``realtime: false`` runs as fast as reliable subscribers acknowledge (batch,
everyone on sim time). With ``schedule`` set, the node follows that speed
schedule itself (deterministic batch runs) instead of the setpoint topic.

Run: python -m rig_nodes.nodes.simulator --ros-args --params-file config/simulator.yaml
"""

from __future__ import annotations

import array
import sys
import threading
import time
from collections.abc import Mapping
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from rclpy._rclpy_pybind11 import RCLError
from rig_interfaces.msg import KeyphasorEvents, SampleBlock
from rig_interfaces.srv import SetFaults
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from rig_nodes import contract
from rig_nodes import validation as v
from rig_nodes.errors import RigError
from rig_nodes.faults.book import FaultBook, parse_fault_list
from rig_nodes.faults.labels import encode_fault_labels, labels_json
from rig_nodes.model.config import load_rotor_config
from rig_nodes.model.registry import build_model
from rig_nodes.model.unbalance import default_unbalances
from rig_nodes.msgs import SampleBlockEncoder, stamp_fields
from rig_nodes.nodes import runtime
from rig_nodes.nodes.readiness import Readiness
from rig_nodes.parameters import SIMULATOR
from rig_nodes.sim import BLOCK_PRECISION, SHAFT_CHANNELS, SHAFT_UNITS, Simulator, drive, sim_config
from rig_nodes.sim.config import PARAMS as SIM_PARAMS
from rig_nodes.units import RAD_S_PER_RPM, RPM_PER_RAD_S

NODE_NAME = contract.SIMULATOR
#: The simulator's own parameters (the core's are SIM_PARAMS).
NODE_PARAMS = tuple(name for name in SIMULATOR.names() if name not in SIM_PARAMS)


def stamp(t: float) -> Time:
    return Time(**stamp_fields(t))


class SimulatorNode(runtime.RigNode):
    def __init__(self, **kwargs: Any):
        super().__init__(SIMULATOR, NODE_NAME, **kwargs)
        raw = self.values
        self.cfg = sim_config({k: raw[k] for k in SIM_PARAMS})
        p = self.settings = {k: raw[k] for k in NODE_PARAMS}
        rotor_cfg = load_rotor_config(p["rotor_config"] or None)
        self.system = build_model(p["model"], rotor_cfg)
        self.schedule = None
        if p["schedule"]:
            from rig_nodes.schedule import load_schedule
            self.schedule = load_schedule(p["schedule"])
        # Faults: the schedule's faults: list, then the `faults` parameter (rig run --fault).
        self.book = FaultBook([*(self.schedule.faults if self.schedule else ()),
                               *parse_fault_list(p["faults"])])
        self.sim = Simulator(self.system, default_unbalances(rotor_cfg), self.cfg)
        self.sim.set_faults(self.book.specs, self.book.ids)
        self.labels: list[dict] | None = None
        self.max_speed = p["max_speed_rpm"] * RAD_S_PER_RPM
        self.end_time = drive.end_time(p["duration_s"], self.schedule, p["schedule_tail_s"])
        data_qos = runtime.ros_qos(contract.DATA_QOS)

        self.pub = {name: self.create_publisher(SampleBlock, name, data_qos)
                    for name in contract.BLOCK_TOPICS}
        self.joint_pub = self.create_publisher(JointState, contract.SHAFTS, data_qos)
        self.kp_pub = self.create_publisher(KeyphasorEvents, contract.KEYPHASOR, data_qos)
        # Flow-controlled like the data (wait_for_subscribers): a recorder keeps every tick.
        self.clock_pub = self.create_publisher(Clock, contract.CLOCK, data_qos)
        self.faults_pub = self.create_publisher(
            String, contract.FAULTS, runtime.ros_qos(contract.topic(contract.FAULTS).qos))
        self.create_service(SetFaults, contract.SET_FAULTS, self._on_set_faults)
        setpoint_sub = self.create_subscription(
            JointState, contract.SPEED_SETPOINT, self._on_setpoint,
            runtime.ros_qos(contract.topic(contract.SPEED_SETPOINT).qos))
        self.readiness = Readiness(self, p["peers"], {
            **{self.resolve_topic_name(name): pub for name, pub in self.pub.items()},
            self.resolve_topic_name(contract.SHAFTS): self.joint_pub,
            self.resolve_topic_name(contract.KEYPHASOR): self.kp_pub,
            contract.CLOCK: self.clock_pub,
            self.resolve_topic_name(contract.FAULTS): self.faults_pub,
            self.resolve_topic_name(contract.SPEED_SETPOINT): setpoint_sub})
        probes, forces = self.system.probe_channels, self.system.bearing_channels
        self.channels = {
            contract.PROBES: ([c.name for c in probes], ["um"] * len(probes)),
            contract.BEARING_FORCES: ([c.name for c in forces], ["N"] * len(forces)),
            contract.SHAFT_BLOCK: (list(SHAFT_CHANNELS), list(SHAFT_UNITS)),
        }
        # Serialized directly from the arrays (rig_nodes/msgs/sample_block.py): no message objects.
        self.encoders = {name: SampleBlockEncoder(self.get_name(), *chans,
                                                  precision=BLOCK_PRECISION[name])
                         for name, chans in self.channels.items()}
        self.sequence = {name: 0 for name in (*self.pub, "kp_lp", "kp_hp")}
        self.lock = threading.Lock()
        self.rejected = 0
        self.last_reject = ""
        self.wall_start = time.monotonic()
        self.sim_start = self.sim.time
        self._diag_wall = self.wall_start
        self._diag_sim = self.sim.time
        self.rtf = 0.0
        pacing = (f"real time x{p['realtime_rate']:g}" if p["realtime"] else
                  "batch (as fast as subscribers take)")
        # label: "schedule 'runup'" / "inline schedule" (rig info reads this line back)
        source = self.schedule.label if self.schedule else \
            f"{self.resolve_topic_name(contract.SPEED_SETPOINT)}"
        self.get_logger().info(
            f"ready: {p['model']} model, rotor config {rotor_cfg.source}, "
            f"{self.cfg.sample_rate_hz:g} Hz, blocks of "
            f"{self.cfg.block_size}, {pacing}, "
            f"speeds from {source}")

    # --- parameters ------------------------------------------------------------------
    def apply_parameters(self, changed: Mapping[str, Any]) -> None:
        """Pacing, the drive's hard limit and the diagnostics period: at once (a lower
        limit refuses the setpoints above it from the next one on)."""
        with self.lock:
            if "realtime_rate" in changed:
                # keep sim time continuous: pace from here at the new rate
                self.wall_start, self.sim_start = time.monotonic(), self.sim.time
            if "max_speed_rpm" in changed:
                self.max_speed = changed["max_speed_rpm"] * RAD_S_PER_RPM
            self.settings.update(changed)

    def wait_for_audience(self) -> None:
        """Sim time starts only when the rig is wired up: every publisher of this node
        matched with its takers among the peers, and every peer announced ready (so
        their own outputs, e.g. the analyzer's order tracks, are matched with the
        recorder too). Reliable volatile QoS gives late joiners nothing, so without
        this the start of the run would be lost to whoever was discovered late."""
        deadline = time.monotonic() + self.settings["subscriber_timeout_s"]
        while not self.stop.is_set():
            missing = self._not_wired()
            if not missing:
                break
            if time.monotonic() > deadline:
                self.get_logger().warning(
                    f"starting after {self.settings['subscriber_timeout_s']:g} s without: "
                    + "; ".join(missing))
                break
            time.sleep(0.02)
        if not self.stop.is_set():
            self.readiness.announce()

    def _not_wired(self) -> list[str]:
        missing = self.readiness.missing()
        missing += [f"{p} not ready" for p in self.readiness.peers_not_ready()]
        want = self.settings["min_subscribers"]    # a bare simulator started by hand or a test
        have = self.pub[contract.PROBES].get_subscription_count()
        if have < want:
            missing.append(f"{have} of {want} subscribers of "
                           f"{self.resolve_topic_name(contract.PROBES)}")
        return missing

    # --- inputs ----------------------------------------------------------------------
    def _on_setpoint(self, msg: JointState) -> None:
        if self.schedule is not None:
            return
        try:
            lp, hp = self._parse_setpoint(msg)
        except RigError as exc:
            self.rejected += 1
            self.last_reject = str(exc)
            self.get_logger().error(f"setpoint rejected, keeping the last valid one: {exc}")
            return
        with self.lock:
            self.sim.set_setpoint(lp, hp)

    def _parse_setpoint(self, msg: JointState) -> tuple[float, float]:
        if len(msg.velocity) != len(msg.name):
            raise v.fail("speed_setpoint.velocity", list(msg.velocity),
                         f"must have one value per name {list(msg.name)}")
        values = dict(zip(msg.name, msg.velocity))
        current = dict(zip(("lp", "hp"), self.sim.setpoint))
        unknown = [n for n in values if n not in current]
        if unknown:
            raise v.fail("speed_setpoint.name", unknown[0], "allowed names: lp, hp")
        out = []
        for name in ("lp", "hp"):
            value = values.get(name, current[name])
            # HP may turn backward (a counter-rotating spool); LP defines +x.
            low = -self.max_speed if name == "hp" else 0.0
            out.append(v.number(f"speed_setpoint.{name}", value, low=low, high=self.max_speed,
                                unit="rad/s"))
        return out[0], out[1]

    def _on_set_faults(self, request: Any, response: Any) -> Any:
        """Add / change / clear faults; a refusal names the field, the value and the range.
        Takes effect from the next block (a fault with a later START from then on)."""
        with self.lock:
            try:
                specs, ids = self.book.proposal(request.action, request.id, request.spec,
                                                self.sim.time)
                self.sim.set_faults(specs, ids)
            except RigError as exc:
                response.accepted = False
                response.message = str(exc)
                self.get_logger().error(f"set_faults refused: {exc}")
            else:
                self.book.commit(specs, ids)
                response.accepted = True
                response.message = f"{request.action}: {len(specs)} fault(s) set"
                self.get_logger().info(f"set_faults {request.action} {request.id or ''} "
                                       f"{request.spec}: accepted")
                self._publish_labels(force=True)
            response.faults = labels_json(self.sim.fault_labels(), self.sim.time)
        return response

    def _publish_labels(self, force: bool = False) -> None:
        """The fault labels, when they changed (a fault started or ended) or when told."""
        labels = self.sim.fault_labels()
        if force or labels != self.labels:
            self.labels = labels
            self.faults_pub.publish(encode_fault_labels(labels, self.sim.time))

    # --- the loop --------------------------------------------------------------------
    def step(self) -> bool:
        """Simulate and publish one block; False when the run is over."""
        n = self.cfg.block_size
        if drive.is_over(self.sim.time, self.end_time, self.cfg.dt):
            return False
        setpoints = drive.block_setpoints(self.schedule, self.sim.time, n, self.cfg.dt)
        with self.lock:
            block = self.sim.run(n, setpoints)
            self._publish(block)
            self._publish_labels()
        return True

    def _publish(self, block) -> None:
        head = stamp(block.t0)
        for name, data in zip(contract.BLOCK_TOPICS,
                              (block.probes_um, block.forces_n, block.shaft)):
            raw = self.encoders[name].encode(head.sec, head.nanosec, self.sequence[name],
                                             block.dt, data)
            self.pub[name].publish(raw)
            self.sequence[name] += 1
        t_end = block.t0 + block.n * block.dt
        js = JointState()
        js.header.stamp = stamp(t_end)
        js.name = ["lp", "hp"]
        js.position = [float(a) for a in self.sim.psi]
        js.velocity = [float(w) for w in self.sim.omega]
        self.joint_pub.publish(js)
        for shaft, (first, times) in block.keyphasor.items():
            if len(times):
                kp = KeyphasorEvents()
                kp.header.stamp = head
                kp.sequence = self.sequence[f"kp_{shaft}"]
                kp.shaft = shaft
                kp.first_revolution = first
                kp.times = array.array("d", times.tobytes())
                self.kp_pub.publish(kp)
                self.sequence[f"kp_{shaft}"] += 1
        self.clock_pub.publish(Clock(clock=stamp(t_end)))

    def wait_for_subscribers(self, timeout: float = 5.0) -> None:
        """Batch flow control: every reliable subscriber has acknowledged the data."""
        for pub in (*self.pub.values(), self.joint_pub, self.kp_pub, self.clock_pub):
            pub.wait_for_all_acked(rclpy.duration.Duration(seconds=timeout))

    def pace(self) -> None:
        if self.settings["realtime"]:
            rate = self.settings["realtime_rate"]
            due = self.wall_start + (self.sim.time - self.sim_start) / rate
            delay = due - time.monotonic()
            if delay > 0:
                time.sleep(delay)

    def diagnostics(self, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self._diag_wall < self.settings["diagnostics_period_s"]:
            return
        self.rtf = (self.sim.time - self._diag_sim) / max(now - self._diag_wall, 1e-9)
        self._diag_wall, self._diag_sim = now, self.sim.time
        message = (f"running, real-time factor {self.rtf:.1f}" if not self.rejected else
                   f"running; {self.rejected} setpoint(s) rejected, last: {self.last_reject}")
        values = {"sim_time_s": f"{self.sim.time:.6f}", "real_time_factor": f"{self.rtf:.3f}",
                  "lp_rpm": f"{self.sim.omega[0] * RPM_PER_RAD_S:.2f}",
                  "hp_rpm": f"{self.sim.omega[1] * RPM_PER_RAD_S:.2f}",
                  "blocks_published": self.sequence[contract.PROBES],
                  "rebases": self.sim.rebases, "setpoints_rejected": self.rejected}
        self.publish_diagnostics(runtime.WARN if self.rejected else runtime.OK, message, values,
                                 stamp=_stamp_pair(self.sim.time))


def _stamp_pair(t: float) -> tuple[int, int]:
    fields = stamp_fields(t)
    return fields["sec"], fields["nanosec"]


def run(node: SimulatorNode) -> int:
    """The sample loop (the main thread; callbacks spin in another): 0 when the run is
    over or stopped, 1 when it had to stop (e.g. SimulationDiverged: nothing absurd is
    published)."""
    try:
        return _run(node)
    except RigError as exc:
        node.get_logger().error(f"stopped: {exc}")
        return 1


def _run(node: SimulatorNode) -> int:
    node.wait_for_audience()
    node._publish_labels(force=True)
    node.wall_start, node.sim_start = time.monotonic(), node.sim.time
    blocks = 0
    try:
        while not node.stop.is_set() and node.step():
            blocks += 1
            if node.settings["realtime"]:
                node.pace()
            elif blocks % node.settings["ack_every_blocks"] == 0:
                node.wait_for_subscribers()
            node.diagnostics()
        if node.stop.is_set():
            return 0                # Ctrl-C / SIGTERM
        if not node.settings["realtime"]:
            node.wait_for_subscribers()
        node.diagnostics(force=True)
    except RCLError:
        if rclpy.ok() and not node.stop.is_set():
            raise
        return 0                    # the context went away between a check and a publish
    wall = time.monotonic() - node.wall_start
    node.get_logger().info(f"done: {node.sim.time:.3f} s of sim time, "
                           f"{node.sequence[contract.PROBES]} blocks, in {wall:.3f} s "
                           f"({(node.sim.time - node.sim_start) / max(wall, 1e-9):.1f}x real "
                           "time)")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run until the run is over or SIGINT/SIGTERM; 0 = done or stopped, 1 = stopped by an
    error of the simulation, 2 = bad arguments or parameters. Callbacks (setpoints) run on
    their own thread, so the sample loop never waits on the executor; the loop only reads
    the latest setpoint under a lock."""
    return runtime.run(NODE_NAME, argv, SimulatorNode, loop=run)


if __name__ == "__main__":
    sys.exit(main())
