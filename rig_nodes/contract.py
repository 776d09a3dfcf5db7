"""The rig's contract: topics (name, type, QoS, nominal rate, who publishes and takes
each), services, actions and node names, declared once; every node's parameters are its
other half, `rig_nodes.parameters` (`NODE_PARAMETERS`).

Nodes, the CLI, the recorder, the bridge, the analysis and the tests import names
from here and never write them. Readiness (`rig_nodes.nodes.readiness`), the
launcher's "rig ready" and the tests agree on what "the rig is wired up" means:
a node is ready when each of its endpoints in `WIRING` is matched with every
peer of the same launch that takes or gives that topic.

Topic names are relative to the node namespace (``probes``: the nodes create
them so, and a namespace remap moves them all) and absolute in `WIRING`
(``/rig/probes``: what readiness, the recorder and the bags see). Node names
are the launch file's (`config/rig.launch.yaml`), all in `NAMESPACE`. No ROS
import here.
"""

from __future__ import annotations

from dataclasses import dataclass

NAMESPACE = "/rig"

#: The node names of the rig launch, in start order.
SIMULATOR, SPEED_COMMAND, ANALYZER, RECORDER, RERUN_BRIDGE = (
    "simulator", "speed_command", "analyzer", "recorder", "rerun_bridge")
RIG_NODES = (SIMULATOR, SPEED_COMMAND, ANALYZER, RECORDER, RERUN_BRIDGE)
#: The module of each node (`python -m MODULE`; the launch file's exec names it).
NODE_MODULES = {f"rig_nodes.nodes.{n}": n for n in
                (SIMULATOR, SPEED_COMMAND, ANALYZER, RECORDER, RERUN_BRIDGE, "player")}
#: Nodes that only take data: stopped after the others, so they keep their last words.
SINK_NODES = (RECORDER, RERUN_BRIDGE)

#: Each rig node announces its fully qualified name here once it is wired up
#: (std_msgs/String, reliable, transient local: late joiners get it too).
READY_TOPIC = f"{NAMESPACE}/ready"
READY_TYPE = "std_msgs/msg/String"
#: The simulator's service to add, change and clear faults (rig_interfaces/srv/SetFaults).
SET_FAULTS = "set_faults"
SET_FAULTS_SERVICE = f"{NAMESPACE}/{SET_FAULTS}"
SET_FAULTS_TYPE = "rig_interfaces/srv/SetFaults"


#: Topic names relative to the node namespace (and /clock, /diagnostics: absolute).
PROBES = "probes"
BEARING_FORCES = "bearing_forces"
SHAFT_BLOCK = "shaft_block"
SHAFTS = "shafts"
KEYPHASOR = "keyphasor"
ORDER_TRACKS = "order_tracks"
SPEED_SETPOINT = "speed_setpoint"
SCHEDULE_STATE = "schedule_state"
FAULTS = "faults"
SPEED_COMMAND_TOPIC = "speed_command"
CLOCK = "/clock"
DIAGNOSTICS = "/diagnostics"
ROSOUT = "/rosout"
#: The SampleBlock topics of the simulator, in publishing order.
BLOCK_TOPICS = (PROBES, BEARING_FORCES, SHAFT_BLOCK)

#: Services (std_srvs/srv/Trigger) and the action of the speed-command node, relative.
PAUSE_SERVICE, RESUME_SERVICE, ABORT_SERVICE = ("schedule/pause", "schedule/resume",
                                                "schedule/abort")
SERVICE_TYPE = "std_srvs/srv/Trigger"
RUN_SCHEDULE_ACTION = "run_schedule"
RUN_SCHEDULE_TYPE = "rig_interfaces/action/RunSchedule"

SAMPLE_BLOCK_TYPE = "rig_interfaces/msg/SampleBlock"
JOINT_STATE_TYPE = "sensor_msgs/msg/JointState"
KEYPHASOR_TYPE = "rig_interfaces/msg/KeyphasorEvents"
ORDER_TRACK_ARRAY_TYPE = "rig_interfaces/msg/OrderTrackArray"
SCHEDULE_STATE_TYPE = "rig_interfaces/msg/ScheduleState"
CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
DIAGNOSTICS_TYPE = "diagnostic_msgs/msg/DiagnosticArray"
SPEED_COMMAND_TYPE = "std_msgs/msg/Float64MultiArray"
STRING_TYPE = "std_msgs/msg/String"


@dataclass(frozen=True)
class Qos:
    """A QoS profile as plain data (rig_nodes.nodes.runtime.ros_qos makes it rclpy's)."""

    reliability: str = "reliable"     # reliable | best_effort
    history: str = "keep_last"        # keep_last | keep_all
    depth: int = 10
    durability: str = "volatile"      # volatile | transient_local


#: Blocks a simulator publisher keeps: in batch mode the node waits for acknowledgements
#: every ack_every_blocks (at most half of it), so a block is never overwritten before it
#: was delivered.
DATA_QOS = Qos(depth=400)
#: Every other publisher of the rig: reliable, volatile.
RELIABLE_QOS = Qos()
#: Direct speed commands: every sample is kept until the node takes it (a busy node holds
#: the sender back rather than letting DDS overwrite; the node decides what is dropped).
COMMAND_QOS = Qos(history="keep_all", depth=1)
#: /rig/ready: late joiners get the announcements (a keyless topic is one instance:
#: listeners keep many, see rig_nodes.nodes.readiness).
READY_QOS = Qos(depth=1, durability="transient_local")
#: Latched state (the fault labels): the last message, to late joiners too.
LATCHED_QOS = Qos(depth=1, durability="transient_local")


@dataclass(frozen=True)
class TopicWiring:
    name: str                         # absolute topic name
    type: str                         # ROS type, pkg/msg/Type
    publishers: tuple[str, ...]       # rig nodes that publish it
    subscribers: tuple[str, ...]      # rig nodes that must take it from the first message
    qos: Qos = RELIABLE_QOS           # what its publisher offers
    rate_hz: float | None = None      # nominal message rate at the default parameters
    meaning: str = ""

    @property
    def relative(self) -> str:
        """The name a node in NAMESPACE creates it with."""
        prefix = NAMESPACE + "/"
        return self.name[len(prefix):] if self.name.startswith(prefix) else self.name


def rig_name(relative: str) -> str:
    """A name in the rig's namespace: a topic ("probes") or a node ("simulator")."""
    return f"{NAMESPACE}/{relative}"


#: The data path of the rig. The recorder takes every topic; the bridge what it draws.
#: Rates at the defaults: 20 kHz in blocks of 2000 (10 blocks/s of sim time), the analyzer's
#: output_rate_hz, the speed node's publish_rate_hz and its 2 Hz state heartbeat.
WIRING = (
    TopicWiring(rig_name(PROBES), SAMPLE_BLOCK_TYPE, (SIMULATOR,),
                (ANALYZER, RECORDER, RERUN_BRIDGE), DATA_QOS, 10.0,
                "proximity probes <station>_x/_y, um"),
    TopicWiring(rig_name(BEARING_FORCES), SAMPLE_BLOCK_TYPE, (SIMULATOR,),
                (RECORDER, RERUN_BRIDGE), DATA_QOS, 10.0,
                "bearing forces B1_y ... B5_z, N (B4: between the rotors)"),
    TopicWiring(rig_name(SHAFT_BLOCK), SAMPLE_BLOCK_TYPE, (SIMULATOR,),
                (ANALYZER, RECORDER, RERUN_BRIDGE), DATA_QOS, 10.0,
                "lp_angle, lp_speed, hp_angle, hp_speed (rad, rad/s)"),
    TopicWiring(rig_name(SHAFTS), JOINT_STATE_TYPE, (SIMULATOR,), (RECORDER, RERUN_BRIDGE),
                DATA_QOS, 10.0, "lp, hp angle and speed at the end of each block"),
    TopicWiring(rig_name(KEYPHASOR), KEYPHASOR_TYPE, (SIMULATOR,), (RECORDER,), DATA_QOS,
                20.0, "once-per-revolution times, one message per shaft and block"),
    TopicWiring(CLOCK, CLOCK_TYPE, (SIMULATOR,), (RECORDER,), DATA_QOS, 10.0,
                "sim time at the end of each block"),
    TopicWiring(rig_name(ORDER_TRACKS), ORDER_TRACK_ARRAY_TYPE, (ANALYZER,),
                (RECORDER, RERUN_BRIDGE), Qos(depth=1000), 10.0,
                "1xLP, 1xHP, 2xLP, 2xHP amplitude (0-pk, pk-pk) and phase per probe"),
    # The fault labels (rig_nodes/faults/labels.py): latched, so the bag has them from the
    # start and a late subscriber gets the current set.
    TopicWiring(rig_name(FAULTS), STRING_TYPE, (SIMULATOR,), (RECORDER,), LATCHED_QOS, None,
                "the faults set on the simulator and whether each acts (JSON)"),
    TopicWiring(rig_name(SPEED_SETPOINT), JOINT_STATE_TYPE, (SPEED_COMMAND,),
                (SIMULATOR, RECORDER), RELIABLE_QOS, 100.0, "lp, hp setpoints, rad/s"),
    TopicWiring(rig_name(SCHEDULE_STATE), SCHEDULE_STATE_TYPE, (SPEED_COMMAND,),
                (RECORDER,), RELIABLE_QOS, 2.0, "schedule state, progress, setpoints in r/min"),
)
#: Topics outside the data path: the operator's commands, health, readiness.
OTHER_TOPICS = (
    TopicWiring(rig_name(SPEED_COMMAND_TOPIC), SPEED_COMMAND_TYPE, (), (SPEED_COMMAND,),
                COMMAND_QOS, None, "data [lp] | [lp, hp] | [lp, hp, rate] in r/min, r/min/s"),
    TopicWiring(DIAGNOSTICS, DIAGNOSTICS_TYPE, RIG_NODES, (), RELIABLE_QOS, 1.0,
                "each node's health every diagnostics period"),
    TopicWiring(READY_TOPIC, READY_TYPE, RIG_NODES, (), READY_QOS, None,
                "a node's fully qualified name once it is wired up"),
)


def topic(name: str) -> TopicWiring:
    """The contract's entry of a topic (absolute name, or relative to NAMESPACE)."""
    for entry in (*WIRING, *OTHER_TOPICS):
        if name in (entry.name, entry.relative):
            return entry
    raise KeyError(f"{name}: not a topic of the rig contract")


@dataclass(frozen=True)
class Endpoint:
    """One endpoint a node must have matched before it counts as ready."""

    topic: str
    role: str                         # "publisher" | "subscription" (of this node)
    peers: tuple[str, ...]            # the nodes on the other side, in this launch


def endpoints_of(node: str, launched: tuple[str, ...] | list[str]) -> list[Endpoint]:
    """What `node` must have matched when the nodes `launched` run together."""
    out = []
    for wiring in WIRING:
        if node in wiring.publishers:
            peers = tuple(p for p in wiring.subscribers if p in launched and p != node)
            if peers:
                out.append(Endpoint(wiring.name, "publisher", peers))
        if node in wiring.subscribers:
            peers = tuple(p for p in wiring.publishers if p in launched and p != node)
            if peers:
                out.append(Endpoint(wiring.name, "subscription", peers))
    return out


def parse_peers(text: object, where: str = "peers") -> tuple[str, ...]:
    """The `peers` parameter ("simulator analyzer recorder"): names of RIG_NODES only."""
    from rig_nodes.validation import fail
    allowed = f"must name rig nodes, separated by spaces: {', '.join(RIG_NODES)}"
    if isinstance(text, (tuple, list)) and all(isinstance(n, str) for n in text):
        text = " ".join(text)          # already split (a checked value checked again)
    if not isinstance(text, str) or len(text) > 200:
        raise fail(where, text, allowed)
    names = tuple(text.replace(",", " ").split())
    unknown = [n for n in names if n not in RIG_NODES]
    if unknown:
        raise fail(where, text, f"{allowed} (unknown: {unknown[0]})")
    return names
