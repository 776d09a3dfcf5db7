"""rig_interfaces on the wire: pub/sub across processes, CDR round trips, the action.

Run as a script, this file is also the child process the tests start:
``python test_interfaces.py publish-blocks TOPIC COUNT`` publishes known
SampleBlocks, ``python test_interfaces.py schedule-server ACTION`` is a
throwaway RunSchedule server (the real one belongs to the schedule node).
"""

from __future__ import annotations

import array
import os
import struct
import sys
import time
from pathlib import Path

import numpy as np
import pytest

INTERFACES_DIR = Path(__file__).resolve().parents[2] / "ros_ws" / "src" / "rig_interfaces"

# --- known data shared by the publisher child and the test -------------------------------

CHANNELS = ["S1_x", "S1_y", "S2_x", "S2_y"]
UNITS = ["um"] * len(CHANNELS)
N_SAMPLES = 2000                     # 64 kB of float64 per block: large enough to fragment
SAMPLE_PERIOD_NS = 100_000           # 10 kHz
AMPLITUDE_UM = np.array([40.0, 40.0, 25.0, 25.0])      # 0-pk
PHASE_RAD = np.array([0.3, 0.3 - np.pi / 2, 1.1, 1.1 - np.pi / 2])  # y lags x by 90 deg
FREQUENCY_HZ = 97.0
BLOCK_COUNT = 12


def block_start_ns(k: int) -> int:
    return k * N_SAMPLES * SAMPLE_PERIOD_NS


def expected_block(k: int) -> np.ndarray:
    """Block k of a forward 1x orbit, (N_SAMPLES, n_channels) in um (sample-major)."""
    t = (block_start_ns(k) + np.arange(N_SAMPLES) * SAMPLE_PERIOD_NS) * 1e-9
    return AMPLITUDE_UM * np.cos(2 * np.pi * FREQUENCY_HZ * t[:, None] + PHASE_RAD)


# --- throwaway schedule server behaviour -------------------------------------------------

SEGMENTS = 5
SEGMENT_S = 0.5                      # sim seconds per feedback step
HOLD_SCHEDULE = "hold"               # a schedule that never ends: only a cancel stops it


def expected_feedback(k: int) -> tuple[float, float, float, float, str]:
    """(progress, elapsed_s, lp_setpoint_rpm, hp_setpoint_rpm, segment) of step k."""
    lp = 1000.0 + 500.0 * k
    return ((k + 1) / SEGMENTS, (k + 1) * SEGMENT_S, lp, 1.6 * lp, f"ramp-{k}")


# --- child processes ----------------------------------------------------------------------

def _run_node(node, executor) -> int:
    """Spin until SIGINT; a clean shutdown exits 0."""
    from rclpy.executors import ExternalShutdownException

    executor.add_node(node)
    print("ready", flush=True)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    return 0


def publish_blocks(topic: str, count: int) -> int:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rig_interfaces.msg import SampleBlock

    rclpy.init()
    node = rclpy.create_node("sample_block_publisher")
    qos = QoSProfile(depth=count, reliability=ReliabilityPolicy.RELIABLE)
    pub = node.create_publisher(SampleBlock, topic, qos)

    def publish_when_subscribed():
        if pub.get_subscription_count() == 0:
            return
        timer.cancel()
        for k in range(count):
            msg = SampleBlock()
            start = block_start_ns(k)
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(start, 1_000_000_000)
            msg.header.frame_id = node.get_name()
            msg.sequence = k
            msg.sample_period = SAMPLE_PERIOD_NS * 1e-9
            msg.channel_names = CHANNELS
            msg.units = UNITS
            msg.n_samples = N_SAMPLES
            msg.data = array.array("d", expected_block(k).tobytes())
            pub.publish(msg)
        print(f"published {count}", flush=True)

    timer = node.create_timer(0.05, publish_when_subscribed)
    return _run_node(node, SingleThreadedExecutor())


def schedule_server(action_name: str) -> int:
    import rclpy
    from rclpy.action import ActionServer, CancelResponse, GoalResponse
    from rclpy.callback_groups import ReentrantCallbackGroup
    from rclpy.executors import MultiThreadedExecutor
    from rig_interfaces.action import RunSchedule

    rclpy.init()
    node = rclpy.create_node("throwaway_schedule_server")

    def on_goal(goal: RunSchedule.Goal) -> GoalResponse:
        return GoalResponse.ACCEPT if (goal.name or goal.yaml) else GoalResponse.REJECT

    def execute(goal_handle) -> RunSchedule.Result:
        holding = goal_handle.request.name == HOLD_SCHEDULE
        k = 0
        while holding or k < SEGMENTS:
            if goal_handle.is_cancel_requested:
                goal_handle.canceled()
                return RunSchedule.Result(success=False, message=f"cancelled in step {k}",
                                          duration_s=k * SEGMENT_S)
            progress, elapsed, lp, hp, segment = expected_feedback(k % SEGMENTS)
            goal_handle.publish_feedback(RunSchedule.Feedback(
                progress=progress, elapsed_s=elapsed, lp_setpoint_rpm=lp,
                hp_setpoint_rpm=hp, segment=segment))
            time.sleep(0.05)
            k += 1
        goal_handle.succeed()
        return RunSchedule.Result(success=True, message="done", duration_s=SEGMENTS * SEGMENT_S)

    ActionServer(node, RunSchedule, action_name, execute_callback=execute,
                 goal_callback=on_goal, cancel_callback=lambda _request: CancelResponse.ACCEPT,
                 callback_group=ReentrantCallbackGroup())
    return _run_node(node, MultiThreadedExecutor(num_threads=2))


if __name__ == "__main__":
    mode, *args = sys.argv[1:]
    if mode == "publish-blocks":
        sys.exit(publish_blocks(args[0], int(args[1])))
    if mode == "schedule-server":
        sys.exit(schedule_server(args[0]))
    sys.exit(f"unknown mode {mode!r}")


# --- pub/sub across processes -------------------------------------------------------------

def test_sample_blocks_arrive_intact_across_processes(spawn, rclpy_node, spin_until):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rig_interfaces.msg import SampleBlock

    topic = "/rig_test/probes"
    received: list[SampleBlock] = []
    qos = QoSProfile(depth=BLOCK_COUNT, reliability=ReliabilityPolicy.RELIABLE)
    rclpy_node.create_subscription(SampleBlock, topic, received.append, qos)
    publisher = spawn.script(__file__, "publish-blocks", topic, str(BLOCK_COUNT),
                             name="publisher")

    spin_until(lambda: len(received) >= BLOCK_COUNT, timeout=60.0,
               what=f"{BLOCK_COUNT} SampleBlocks", watch=[publisher])

    assert [m.sequence for m in received] == list(range(BLOCK_COUNT))
    for k, msg in enumerate(received):
        assert list(msg.channel_names) == CHANNELS
        assert list(msg.units) == UNITS
        assert msg.n_samples == N_SAMPLES
        assert msg.sample_period == SAMPLE_PERIOD_NS * 1e-9
        assert msg.header.frame_id == "sample_block_publisher"
        assert msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec \
            == block_start_ns(k)
        data = np.asarray(msg.data).reshape(msg.n_samples, len(msg.channel_names))
        np.testing.assert_array_equal(data, expected_block(k))
    # The orbit survived the trip: y = x delayed by a quarter period at 97 Hz,
    # 0-pk amplitudes 40 um and 25 um (max over 2000 samples ~ 19 periods).
    last = np.asarray(received[-1].data).reshape(N_SAMPLES, len(CHANNELS))
    np.testing.assert_allclose(np.abs(last).max(axis=0), AMPLITUDE_UM, rtol=1e-3)
    assert publisher.stop() == 0, publisher.logs()   # SIGINT is a clean shutdown


def test_a_node_runs_with_nothing_but_the_rig_ros_environment(spawn, ros_domain_id):
    """No HOME, no LD_LIBRARY_PATH, no sourced setup file: ros_environment() is enough."""
    from rig_nodes.ros_env import ros_environment, venv_python

    env = ros_environment(ros_domain_id, base={"PATH": os.environ["PATH"]})
    assert "HOME" not in env
    code = ("import rclpy; from rig_interfaces.msg import SampleBlock; rclpy.init(); "
            "node = rclpy.create_node('bare_env'); node.create_publisher(SampleBlock, 'x', 1); "
            "print('domain', node.context.get_domain_id()); rclpy.shutdown()")
    child = spawn([venv_python(), "-c", code], name="bare_env", env=env, inherit_env=False)
    assert child.popen.wait(timeout=60) == 0, child.logs()
    assert child.stdout().split() == ["domain", str(ros_domain_id)]
    # rclpy's file logger wrote into the fallback ROS_LOG_DIR (named after the pid)
    assert any(str(child.pid) in p.name for p in Path(env["ROS_LOG_DIR"]).iterdir())


# --- CDR round trips, checked against an independent implementation (rosbags) ----------

def _rosbags_typestore():
    """A rosbags type store that knows rig_interfaces from the .msg/.action source text."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted((INTERFACES_DIR / "msg").glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"rig_interfaces/msg/{path.stem}"))
    for path in sorted((INTERFACES_DIR / "action").glob("*.action")):
        goal, result, feedback = path.read_text().split("\n---\n")
        for part, text in (("Goal", goal), ("Result", result), ("Feedback", feedback)):
            types.update(get_types_from_msg(text, f"rig_interfaces/action/{path.stem}_{part}"))
    store.register(types)
    return store


def _sample_messages():
    """One message of every type, every field set to a value that is not the default."""
    from builtin_interfaces.msg import Time
    from rig_interfaces.action import RunSchedule
    from rig_interfaces.msg import (
        KeyphasorEvents,
        OrderTrack,
        OrderTrackArray,
        SampleBlock,
        ScheduleState,
    )
    from std_msgs.msg import Header

    header = Header(stamp=Time(sec=12, nanosec=345_000_000), frame_id="rig_sim")
    block = expected_block(3)[:7]
    track = OrderTrack(channel="S1_x", order="1xLP", speed_rpm=6000.0, frequency_hz=100.0,
                       amplitude_0pk=40.0, amplitude_pkpk=80.0, unit="um",
                       phase_lag_deg=342.8, math_phase_deg=17.2,
                       quality=OrderTrack.QUALITY_LOW_SNR | OrderTrack.QUALITY_SETTLING)
    track_hp = OrderTrack(channel="S2_y", order="2xHP", speed_rpm=11000.0,
                          frequency_hz=366.6666666666667, amplitude_0pk=0.5,
                          amplitude_pkpk=1.0, unit="um", phase_lag_deg=90.0,
                          math_phase_deg=-90.0, quality=OrderTrack.QUALITY_OK)
    return {
        "msg/SampleBlock": SampleBlock(
            header=header, sequence=2**40 + 3, sample_period=1e-4, channel_names=CHANNELS,
            units=UNITS, n_samples=7, data=array.array("d", block.tobytes())),
        "msg/KeyphasorEvents": KeyphasorEvents(
            header=header, sequence=9, shaft="hp", first_revolution=1234,
            times=[12.3451, 12.3506, 12.3561]),
        "msg/OrderTrack": track,
        "msg/OrderTrackArray": OrderTrackArray(header=header, lag_s=0.125, bandwidth_hz=2.5,
                                               tracks=[track, track_hp]),
        "msg/ScheduleState": ScheduleState(
            header=header, schedule="runup", state=ScheduleState.STATE_ABORTED, progress=0.42,
            elapsed_s=31.5, lp_setpoint_rpm=4200.0, hp_setpoint_rpm=9100.0,
            message="cancelled by operator"),
        "action/RunSchedule_Goal": RunSchedule.Goal(name="", yaml="segments: []\n"),
        "action/RunSchedule_Result": RunSchedule.Result(success=True, message="done",
                                                        duration_s=60.0),
        "action/RunSchedule_Feedback": RunSchedule.Feedback(
            progress=0.5, elapsed_s=30.0, lp_setpoint_rpm=3000.0, hp_setpoint_rpm=8000.0,
            segment="dwell"),
    }


def _fields(msg) -> dict:
    """Field values of an rclpy or a rosbags message, nested, as plain Python values."""
    names = msg.get_fields_and_field_types() if hasattr(msg, "get_fields_and_field_types") \
        else [f for f in msg.__dataclass_fields__ if not f.isupper() and f != "__msgtype__"]
    out = {}
    for name in names:
        value = getattr(msg, name)
        if hasattr(value, "get_fields_and_field_types") or hasattr(value, "__msgtype__"):
            value = _fields(value)
        elif isinstance(value, (list, tuple)) and value and (
                hasattr(value[0], "get_fields_and_field_types") or hasattr(value[0], "__msgtype__")):
            value = [_fields(v) for v in value]
        elif isinstance(value, (array.array, np.ndarray, list, tuple)):
            value = [v.item() if hasattr(v, "item") else v for v in value]
        out[name] = value
    return out


@pytest.mark.parametrize("kind", list(_sample_messages()))
def test_cdr_round_trip_agrees_with_rosbags(kind):
    from rclpy.serialization import deserialize_message, serialize_message

    msg = _sample_messages()[kind]
    typename = f"rig_interfaces/{kind}"
    raw = serialize_message(msg)

    # rclpy's own round trip
    assert _fields(deserialize_message(raw, type(msg))) == _fields(msg)
    # an independent CDR implementation built from the .msg text reads the same values ...
    store = _rosbags_typestore()
    decoded = store.deserialize_cdr(raw, typename)
    assert _fields(decoded) == _fields(msg)
    # ... and writes bytes that rclpy reads back to the same values. (The bytes
    # themselves may differ: Fast CDR leaves alignment padding uninitialised.)
    written = bytes(store.serialize_cdr(decoded, typename))
    assert len(written) == len(raw)
    assert _fields(deserialize_message(written, type(msg))) == _fields(msg)


def test_sample_block_data_is_raw_little_endian_float64_then_an_empty_data32():
    """Decoders may slice data out of the CDR bytes without deserializing: check the layout
    (data, 8-aligned, then data32's count: 0 when data holds the samples)."""
    from rclpy.serialization import serialize_message

    msg = _sample_messages()["msg/SampleBlock"]
    raw = serialize_message(msg)
    values = expected_block(3)[:7].astype("<f8").tobytes()   # 7 samples x 4 channels
    assert raw[:4] == b"\x00\x01\x00\x00"                   # CDR little-endian encapsulation
    assert raw.endswith(values + bytes(4))                  # data, then data32's count 0
    data_start = len(raw) - 4 - len(values)
    assert struct.unpack_from("<I", raw, data_start - 4)[0] == 7 * len(CHANNELS)
    assert (data_start - 4) % 8 == 0        # 8-aligned relative to the payload after the header


def test_sample_block_data32_is_raw_little_endian_float32_at_the_end():
    from rclpy.serialization import serialize_message

    msg = _sample_messages()["msg/SampleBlock"]
    block = expected_block(3)[:7].astype("<f4")
    msg.data = array.array("d")
    msg.data32 = array.array("f", block.tobytes())
    raw = serialize_message(msg)
    values = block.tobytes()
    end = raw.rindex(values) + len(values)                  # rclpy may add <= 4 slack bytes
    assert len(raw) - end <= 4                              # (slack bytes left unset)
    assert struct.unpack_from("<I", raw, end - len(values) - 4)[0] == 7 * len(CHANNELS)
    assert struct.unpack_from("<I", raw, end - len(values) - 8)[0] == 0      # data empty


def test_constants_match_the_documented_values():
    from rig_interfaces.msg import OrderTrack, ScheduleState

    flags = [OrderTrack.QUALITY_ORDERS_TOO_CLOSE, OrderTrack.QUALITY_LOW_SNR,
             OrderTrack.QUALITY_SETTLING, OrderTrack.QUALITY_DROPPED_INPUT]
    assert OrderTrack.QUALITY_OK == 0
    assert flags == [1, 2, 4, 8]                             # distinct bits: any set is decodable
    assert [ScheduleState.STATE_IDLE, ScheduleState.STATE_RUNNING, ScheduleState.STATE_PAUSED,
            ScheduleState.STATE_DONE, ScheduleState.STATE_ABORTED,
            ScheduleState.STATE_REJECTED] == ["idle", "running", "paused", "done", "aborted",
                                              "rejected"]


# --- action across processes --------------------------------------------------------------

@pytest.fixture
def schedule_client(spawn, rclpy_node, spin_until):
    from rclpy.action import ActionClient
    from rig_interfaces.action import RunSchedule

    name = "/rig_test/run_schedule"
    server = spawn.script(__file__, "schedule-server", name, name="schedule_server")
    client = ActionClient(rclpy_node, RunSchedule, name)
    spin_until(client.server_is_ready, timeout=30.0, what="the RunSchedule server",
               watch=[server])
    # "Ready" means the server's endpoints are in the graph; the server's response
    # writers may still be matching this client's readers, and a response sent
    # before that is dropped by the rmw ("failed to send response (timeout)", seen
    # on a loaded machine). Give discovery a moment before the first request.
    settle = time.monotonic() + 1.0
    spin_until(lambda: time.monotonic() > settle, timeout=5.0, what="discovery to settle")
    yield client, server
    client.destroy()


def _send(client, spin_until, server, goal, feedback: list):
    future = client.send_goal_async(goal, feedback_callback=lambda f: feedback.append(f.feedback))
    spin_until(future.done, timeout=30.0, what="goal response", watch=[server])
    return future.result()


def test_action_goal_feedback_result(schedule_client, spin_until):
    from action_msgs.msg import GoalStatus
    from rig_interfaces.action import RunSchedule

    client, server = schedule_client
    feedback: list = []
    handle = _send(client, spin_until, server, RunSchedule.Goal(name="runup"), feedback)
    assert handle.accepted
    result_future = handle.get_result_async()
    spin_until(result_future.done, timeout=30.0, what="result", watch=[server])
    spin_until(lambda: len(feedback) >= SEGMENTS, timeout=10.0, what="all feedback",
               watch=[server])

    response = result_future.result()
    assert response.status == GoalStatus.STATUS_SUCCEEDED
    assert (response.result.success, response.result.message, response.result.duration_s) \
        == (True, "done", SEGMENTS * SEGMENT_S)
    got = [(f.progress, f.elapsed_s, f.lp_setpoint_rpm, f.hp_setpoint_rpm, f.segment)
           for f in feedback]
    assert got == [expected_feedback(k) for k in range(SEGMENTS)]


def test_action_cancel(schedule_client, spin_until):
    from action_msgs.msg import GoalStatus
    from action_msgs.srv import CancelGoal
    from rig_interfaces.action import RunSchedule

    client, server = schedule_client
    feedback: list = []
    handle = _send(client, spin_until, server, RunSchedule.Goal(name=HOLD_SCHEDULE), feedback)
    assert handle.accepted
    spin_until(lambda: len(feedback) >= 2, timeout=30.0, what="feedback of the held goal",
               watch=[server])

    cancel_future = handle.cancel_goal_async()
    spin_until(cancel_future.done, timeout=30.0, what="cancel response", watch=[server])
    cancel = cancel_future.result()
    assert cancel.return_code == CancelGoal.Response.ERROR_NONE
    assert [bytes(g.goal_id.uuid) for g in cancel.goals_canceling] == [bytes(handle.goal_id.uuid)]

    result_future = handle.get_result_async()
    spin_until(result_future.done, timeout=30.0, what="result after cancel", watch=[server])
    response = result_future.result()
    assert response.status == GoalStatus.STATUS_CANCELED
    assert response.result.success is False
    assert response.result.message.startswith("cancelled in step ")
    steps = int(response.result.message.rsplit(" ", 1)[1])
    assert steps >= 2 and response.result.duration_s == steps * SEGMENT_S


def test_action_rejects_an_empty_goal(schedule_client, spin_until):
    from rig_interfaces.action import RunSchedule

    client, server = schedule_client
    handle = _send(client, spin_until, server, RunSchedule.Goal(name="", yaml=""), [])
    assert not handle.accepted
