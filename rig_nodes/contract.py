"""Who talks to whom on the rig: the data topics, their types, publishers and takers.

Declared once here, so that readiness (`rig_nodes.nodes.readiness`), the
launcher's "rig ready" and the tests agree on what "the rig is wired up" means:
a node is ready when each of its endpoints below is matched with every peer
of the same launch that takes or gives that topic.

Node names are the launch file's (`config/rig.launch.yaml`), all in
`NAMESPACE`. No ROS import here.
"""

from __future__ import annotations

from dataclasses import dataclass

NAMESPACE = "/rig"

#: The node names of the rig launch, in start order.
SIMULATOR, SPEED_COMMAND, ANALYZER, RECORDER, RERUN_BRIDGE = (
    "simulator", "speed_command", "analyzer", "recorder", "rerun_bridge")
RIG_NODES = (SIMULATOR, SPEED_COMMAND, ANALYZER, RECORDER, RERUN_BRIDGE)
#: Nodes that only take data: stopped after the others, so they keep their last words.
SINK_NODES = (RECORDER, RERUN_BRIDGE)

#: Each rig node announces its fully qualified name here once it is wired up
#: (std_msgs/String, reliable, transient local: late joiners get it too).
READY_TOPIC = f"{NAMESPACE}/ready"
READY_TYPE = "std_msgs/msg/String"
#: The simulator's service to add, change and clear faults (rig_interfaces/srv/SetFaults).
SET_FAULTS_SERVICE = f"{NAMESPACE}/set_faults"
SET_FAULTS_TYPE = "rig_interfaces/srv/SetFaults"


@dataclass(frozen=True)
class TopicWiring:
    name: str                         # absolute topic name
    type: str                         # ROS type, pkg/msg/Type
    publishers: tuple[str, ...]       # rig nodes that publish it
    subscribers: tuple[str, ...]      # rig nodes that must take it from the first message


def rig_name(relative: str) -> str:
    """A name in the rig's namespace: a topic ("probes") or a node ("simulator")."""
    return f"{NAMESPACE}/{relative}"


#: The data path of the rig. The recorder takes every topic; the bridge what it draws.
WIRING = (
    TopicWiring(rig_name("probes"), "rig_interfaces/msg/SampleBlock", (SIMULATOR,),
                (ANALYZER, RECORDER, RERUN_BRIDGE)),
    TopicWiring(rig_name("bearing_forces"), "rig_interfaces/msg/SampleBlock", (SIMULATOR,),
                (RECORDER, RERUN_BRIDGE)),
    TopicWiring(rig_name("shaft_block"), "rig_interfaces/msg/SampleBlock", (SIMULATOR,),
                (ANALYZER, RECORDER, RERUN_BRIDGE)),
    TopicWiring(rig_name("shafts"), "sensor_msgs/msg/JointState", (SIMULATOR,),
                (RECORDER, RERUN_BRIDGE)),
    TopicWiring(rig_name("keyphasor"), "rig_interfaces/msg/KeyphasorEvents", (SIMULATOR,),
                (RECORDER,)),
    TopicWiring("/clock", "rosgraph_msgs/msg/Clock", (SIMULATOR,), (RECORDER,)),
    TopicWiring(rig_name("order_tracks"), "rig_interfaces/msg/OrderTrackArray", (ANALYZER,),
                (RECORDER, RERUN_BRIDGE)),
    # The fault labels (rig_nodes/faults/labels.py): latched, so the bag has them from the
    # start and a late subscriber gets the current set.
    TopicWiring(rig_name("faults"), "std_msgs/msg/String", (SIMULATOR,), (RECORDER,)),
    TopicWiring(rig_name("speed_setpoint"), "sensor_msgs/msg/JointState", (SPEED_COMMAND,),
                (SIMULATOR, RECORDER)),
    TopicWiring(rig_name("schedule_state"), "rig_interfaces/msg/ScheduleState", (SPEED_COMMAND,),
                (RECORDER,)),
)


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


def parse_peers(text: object) -> tuple[str, ...]:
    """The `peers` parameter ("simulator analyzer recorder"): names of RIG_NODES only."""
    from rig_nodes.validation import fail
    allowed = f"must name rig nodes, separated by spaces: {', '.join(RIG_NODES)}"
    if not isinstance(text, str) or len(text) > 200:
        raise fail("peers", text, allowed)
    names = tuple(text.replace(",", " ").split())
    unknown = [n for n in names if n not in RIG_NODES]
    if unknown:
        raise fail("peers", text, f"{allowed} (unknown: {unknown[0]})")
    return names
