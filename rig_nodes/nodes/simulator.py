"""Simulation node: integrates the rotor and publishes what the rig's sensors see.

Publishes (names relative to the node namespace, ``/rig`` by default):
  probes          rig_interfaces/SampleBlock   proximity probes <station>_x/_y, um
  bearing_forces  rig_interfaces/SampleBlock   B1_y ... B5_z, N (B4: force between the rotors)
  shaft_block     rig_interfaces/SampleBlock   lp_angle, lp_speed, hp_angle, hp_speed (rad, rad/s)
  shafts          sensor_msgs/JointState       lp, hp at the end of each block
  keyphasor       rig_interfaces/KeyphasorEvents  once-per-rev times per shaft
  /clock          rosgraph_msgs/Clock          sim time (end of each block)
  /diagnostics    diagnostic_msgs/DiagnosticArray  health, real-time factor, rejects
  faults          std_msgs/String (JSON)       the fault labels, latched (rig_nodes/faults/labels.py)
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
import signal
import sys
import threading
import time

from rig_nodes.ros_env import ensure_ros_environment

ensure_ros_environment()

import rclpy  # noqa: E402
from builtin_interfaces.msg import Time  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue  # noqa: E402
from rcl_interfaces.msg import ParameterDescriptor  # noqa: E402
from rclpy._rclpy_pybind11 import RCLError  # noqa: E402
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy  # noqa: E402
from rig_interfaces.msg import KeyphasorEvents, SampleBlock  # noqa: E402
from rig_interfaces.srv import SetFaults  # noqa: E402
from rclpy.qos import DurabilityPolicy  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from rig_nodes import validation as v  # noqa: E402
from rig_nodes.errors import RigError  # noqa: E402
from rig_nodes.faults.book import FaultBook, parse_fault_list  # noqa: E402
from rig_nodes.faults.labels import encode_fault_labels, labels_json  # noqa: E402
from rig_nodes.model.config import load_rotor_config  # noqa: E402
from rig_nodes.model.modal import RAD_S_PER_RPM  # noqa: E402
from rig_nodes.model.registry import build_model, model_names  # noqa: E402
from rig_nodes.model.unbalance import default_unbalances  # noqa: E402
from rig_nodes.nodes import startup  # noqa: E402
from rig_nodes.nodes.readiness import Readiness  # noqa: E402
from rig_nodes.msgs import stamp_fields  # noqa: E402
from rig_nodes.msgs import SampleBlockEncoder  # noqa: E402
from rig_nodes.sim import SHAFT_CHANNELS, SHAFT_UNITS, Simulator, sim_config  # noqa: E402
from rig_nodes.sim import drive  # noqa: E402
from rig_nodes.sim.config import PARAMS as SIM_PARAMS  # noqa: E402

NODE_NAME = "simulator"
DEFAULT_NAMESPACE = "rig"
NODE_PARAMS = {
    "rotor_config": "",        # rotor YAML; "" = config/rotor.yaml
    "model": "lumped",         # lumped | fe
    "realtime": True,          # pace sim time with the wall clock
    "realtime_rate": 1.0,      # sim seconds per wall second when realtime
    "duration_s": 0.0,         # stop after this much sim time (0 = run until stopped)
    "schedule": "",            # follow this schedule (name or YAML path) instead of the topic
    "schedule_tail_s": 1.0,    # with a schedule and duration 0: keep running this long after it
    "max_speed_rpm": 20000.0,  # hard limit of the virtual drive; higher setpoints are refused
    "ack_every_blocks": 50,    # batch flow control: wait for subscribers' acks this often
    "min_subscribers": 0,      # batch: wait until this many subscribers took /rig/probes ...
    "subscriber_timeout_s": 30.0,  # ... but start anyway after this long (with a warning)
    "peers": "",               # the rig nodes launched with it: wait until wired up with them
    "diagnostics_period_s": 1.0,
    "faults": "",              # KIND[:key=value,...][@START[-END]]; ... (docs/faults.md)
}
# Reliable with room for a burst: in batch mode the node waits for acks every
# ack_every_blocks, so a block is never overwritten before it was delivered.
DATA_QOS = QoSProfile(depth=400, reliability=ReliabilityPolicy.RELIABLE,
                      history=HistoryPolicy.KEEP_LAST)
# The fault labels: the latest set, kept for late joiners (rig_nodes/faults/labels.py).
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         history=HistoryPolicy.KEEP_LAST,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


def stamp(t: float) -> Time:
    return Time(**stamp_fields(t))


class SimulatorNode(Node):
    def __init__(self, **kwargs):
        kwargs.setdefault("namespace", DEFAULT_NAMESPACE)
        super().__init__(NODE_NAME, **kwargs)
        raw = {name: self.declare_parameter(name, default,
                                            ParameterDescriptor(dynamic_typing=True)).value
               for name, default in {**{k: spec[0] for k, spec in SIM_PARAMS.items()},
                                     **NODE_PARAMS}.items()}
        self.cfg = sim_config({k: raw[k] for k in SIM_PARAMS})
        p = self._node_params({k: raw[k] for k in NODE_PARAMS})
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
        self.p = p
        self.max_speed = p["max_speed_rpm"] * RAD_S_PER_RPM
        self.end_time = drive.end_time(p["duration_s"], self.schedule, p["schedule_tail_s"])

        self.pub = {name: self.create_publisher(SampleBlock, name, DATA_QOS)
                    for name in ("probes", "bearing_forces", "shaft_block")}
        self.joint_pub = self.create_publisher(JointState, "shafts", DATA_QOS)
        self.kp_pub = self.create_publisher(KeyphasorEvents, "keyphasor", DATA_QOS)
        # Flow-controlled like the data (wait_for_subscribers): a recorder keeps every tick.
        self.clock_pub = self.create_publisher(Clock, "/clock", DATA_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.faults_pub = self.create_publisher(String, "faults", LATCHED_QOS)
        self.create_service(SetFaults, "set_faults", self._on_set_faults)
        setpoint_sub = self.create_subscription(JointState, "speed_setpoint", self._on_setpoint,
                                                10)
        self.readiness = Readiness(self, p["peers"], {
            **{self.resolve_topic_name(name): pub for name, pub in self.pub.items()},
            self.resolve_topic_name("shafts"): self.joint_pub,
            self.resolve_topic_name("keyphasor"): self.kp_pub,
            "/clock": self.clock_pub,
            self.resolve_topic_name("faults"): self.faults_pub,
            self.resolve_topic_name("speed_setpoint"): setpoint_sub})
        self.channels = {
            "probes": ([c.name for c in self.system.probe_channels], ["um"] * len(self.system.probe_channels)),
            "bearing_forces": ([c.name for c in self.system.bearing_channels], ["N"] * len(self.system.bearing_channels)),
            "shaft_block": (list(SHAFT_CHANNELS), list(SHAFT_UNITS)),
        }
        # Serialized directly from the arrays (rig_nodes/msgs/sample_block.py): no message objects.
        self.encoders = {name: SampleBlockEncoder(self.get_name(), *chans)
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
        source = f"schedule {self.schedule.label!r}" if self.schedule else \
            f"{self.resolve_topic_name('speed_setpoint')}"
        self.get_logger().info(
            f"ready: {p['model']} model, {self.cfg.sample_rate_hz:g} Hz, blocks of "
            f"{self.cfg.block_size}, {'real time x%g' % p['realtime_rate'] if p['realtime'] else 'batch (as fast as subscribers take)'}, "
            f"speeds from {source}")

    # --- parameters ------------------------------------------------------------------
    def _node_params(self, raw: dict) -> dict:
        p = dict(raw)
        for key in ("rotor_config", "schedule"):
            if not isinstance(p[key], str):
                raise v.fail(key, p[key], 'must be a string ("" for none/default)')
        p["model"] = v.choice("model", p["model"], model_names())
        if not isinstance(p["realtime"], bool):
            raise v.fail("realtime", p["realtime"], "must be true or false")
        p["realtime_rate"] = v.number("realtime_rate", p["realtime_rate"], low=1e-3, high=1e4)
        p["duration_s"] = v.non_negative("duration_s", p["duration_s"], "s")
        p["schedule_tail_s"] = v.number("schedule_tail_s", p["schedule_tail_s"], low=0.0,
                                        high=3600.0, unit="s")
        # The virtual drive's hard limit: no aero-engine shaft turns 100 000 r/min.
        p["max_speed_rpm"] = v.number("max_speed_rpm", p["max_speed_rpm"], low=0.0,
                                      low_open=True, high=100000.0, unit="r/min")
        p["ack_every_blocks"] = v.number("ack_every_blocks", p["ack_every_blocks"], low=1,
                                         high=DATA_QOS.depth // 2, integer=True)
        p["diagnostics_period_s"] = v.positive("diagnostics_period_s", p["diagnostics_period_s"], "s")
        p["min_subscribers"] = v.number("min_subscribers", p["min_subscribers"], low=0, high=100,
                                        integer=True)
        p["subscriber_timeout_s"] = v.number("subscriber_timeout_s", p["subscriber_timeout_s"],
                                             low=0.0, high=3600.0, unit="s")
        if not isinstance(p["faults"], str):
            raise v.fail("faults", p["faults"], "must be a string of fault specs separated by ;")
        if not isinstance(p["peers"], str):
            raise v.fail("peers", p["peers"], "must be a string of rig node names")
        return p

    def wait_for_audience(self) -> None:
        """Sim time starts only when the rig is wired up: every publisher of this node
        matched with its takers among the peers, and every peer announced ready (so
        their own outputs, e.g. the analyzer's order tracks, are matched with the
        recorder too). Reliable volatile QoS gives late joiners nothing, so without
        this the start of the run would be lost to whoever was discovered late."""
        deadline = time.monotonic() + self.p["subscriber_timeout_s"]
        while rclpy.ok():
            missing = self._not_wired()
            if not missing:
                break
            if time.monotonic() > deadline:
                self.get_logger().warning(
                    f"starting after {self.p['subscriber_timeout_s']:g} s without: "
                    + "; ".join(missing))
                break
            time.sleep(0.02)
        if rclpy.ok():
            self.readiness.announce()

    def _not_wired(self) -> list[str]:
        missing = self.readiness.missing()
        missing += [f"{p} not ready" for p in self.readiness.peers_not_ready()]
        want = self.p["min_subscribers"]          # a bare simulator started by hand or a test
        have = self.pub["probes"].get_subscription_count()
        if have < want:
            missing.append(f"{have} of {want} subscribers of {self.resolve_topic_name('probes')}")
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
            out.append(v.number(f"speed_setpoint.{name}", value, low=0.0, high=self.max_speed,
                                unit="rad/s"))
        return out[0], out[1]

    def _on_set_faults(self, request, response):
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
        for name, data in (("probes", block.probes_um), ("bearing_forces", block.forces_n),
                           ("shaft_block", block.shaft)):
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
        if self.p["realtime"]:
            due = self.wall_start + (self.sim.time - self.sim_start) / self.p["realtime_rate"]
            delay = due - time.monotonic()
            if delay > 0:
                time.sleep(delay)

    def diagnostics(self, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self._diag_wall < self.p["diagnostics_period_s"]:
            return
        self.rtf = (self.sim.time - self._diag_sim) / max(now - self._diag_wall, 1e-9)
        self._diag_wall, self._diag_sim = now, self.sim.time
        status = DiagnosticStatus(
            level=DiagnosticStatus.WARN if self.rejected else DiagnosticStatus.OK,
            name=f"{self.get_namespace().rstrip('/')}/{self.get_name()}",
            hardware_id="virtual_rig",
            message=(f"running, real-time factor {self.rtf:.1f}" if not self.rejected else
                     f"running; {self.rejected} setpoint(s) rejected, last: {self.last_reject}"))
        values = {"sim_time_s": f"{self.sim.time:.6f}", "real_time_factor": f"{self.rtf:.3f}",
                  "lp_rpm": f"{self.sim.omega[0] / RAD_S_PER_RPM:.2f}",
                  "hp_rpm": f"{self.sim.omega[1] / RAD_S_PER_RPM:.2f}",
                  "blocks_published": str(self.sequence["probes"]),
                  "rebases": str(self.sim.rebases), "setpoints_rejected": str(self.rejected)}
        status.values = [KeyValue(key=k, value=val) for k, val in values.items()]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = stamp(self.sim.time)
        self.diag_pub.publish(msg)


def run(node: SimulatorNode) -> None:
    node.wait_for_audience()
    node._publish_labels(force=True)
    node.wall_start, node.sim_start = time.monotonic(), node.sim.time
    blocks = 0
    try:
        while rclpy.ok() and node.step():
            blocks += 1
            if node.p["realtime"]:
                node.pace()
            elif blocks % node.p["ack_every_blocks"] == 0:
                node.wait_for_subscribers()
            node.diagnostics()
        if not rclpy.ok():
            return                  # Ctrl-C / SIGTERM: rclpy has shut the context down
        if not node.p["realtime"]:
            node.wait_for_subscribers()
        node.diagnostics(force=True)
    except RCLError:
        if rclpy.ok():
            raise
        return                      # the context went away between a check and a publish
    wall = time.monotonic() - node.wall_start
    node.get_logger().info(f"done: {node.sim.time:.3f} s of sim time, "
                           f"{node.sequence['probes']} blocks, in {wall:.3f} s "
                           f"({(node.sim.time - node.sim_start) / max(wall, 1e-9):.1f}x real "
                           "time)")


def spin_quietly(executor) -> None:
    """The callback thread; a shutdown while it waits is the normal way to end."""
    try:
        executor.spin()
    except (ExternalShutdownException, RCLError):
        pass


def main(argv=None) -> int:
    if not startup.init(NODE_NAME, argv):
        return 2
    node = executor = spinner = None
    try:
        node = startup.make_node(NODE_NAME, SimulatorNode)
        if node is None:
            return 2
        # Callbacks (setpoints) on their own thread, so the sample loop never waits
        # on the executor; the loop only reads the latest setpoint under a lock.
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        spinner = threading.Thread(target=spin_quietly, args=(executor,), daemon=True)
        spinner.start()
        try:
            run(node)
        except RigError as exc:     # e.g. SimulationDiverged: nothing absurd is published
            node.get_logger().error(f"stopped: {exc}")
            return 1
        return 0
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        # A second Ctrl-C must not interrupt the clean-up (half-destroyed nodes crash).
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if executor is not None:
            executor.shutdown()
            spinner.join(timeout=5)
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
