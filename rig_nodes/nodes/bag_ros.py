"""ROS glue shared by the recorder and the player: message types, QoS, topic names.

Everything bag-related that needs rclpy lives here so that `rig_nodes.bag`
stays free of ROS and the two nodes stay thin.
"""

from __future__ import annotations

import importlib
from typing import Any

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from rig_nodes.bag import INFINITE_NS
from rig_nodes.bag import QosProfile as BagQos
from rig_nodes.bag.msgdefs import split_type_name
from rig_nodes.errors import RigError

_POLICIES = {
    "history": HistoryPolicy,
    "reliability": ReliabilityPolicy,
    "durability": DurabilityPolicy,
    "liveliness": LivelinessPolicy,
}


def message_class(type_name: str) -> type:
    """The Python class of ``pkg/msg/Type`` (needed even for raw subscriptions)."""
    package, kind, name = split_type_name(type_name)
    try:
        module = importlib.import_module(f"{package}.{kind}")
        if kind == "action" and not hasattr(module, name):
            # An action's topics carry generated types such as RunSchedule_FeedbackMessage,
            # which rclpy keeps inside the action class (RunSchedule.Impl.FeedbackMessage).
            action, _, part = name.rpartition("_")
            return getattr(getattr(module, action).Impl, part)
        return getattr(module, name)
    except (ImportError, AttributeError):
        raise RigError(f"message type {type_name!r}: no Python module {package}.{kind} with "
                       f"{name}; install the package that defines it in this venv") from None


def bag_qos(profile: QoSProfile) -> BagQos:
    """rclpy QoS (e.g. a publisher's, from discovery) -> the bag's record of it."""
    return BagQos(
        history=profile.history.short_key,
        depth=int(profile.depth),
        reliability=_key(profile.reliability),
        durability=_key(profile.durability),
        deadline_ns=_ns(profile.deadline),
        lifespan_ns=_ns(profile.lifespan),
        liveliness=_key(profile.liveliness),
        liveliness_lease_duration_ns=_ns(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions))


def rclpy_qos(profile: BagQos) -> QoSProfile:
    """The bag's QoS record -> an rclpy profile to create a publisher/subscription with."""
    def policy(kind: str, key: str):
        # "unknown" (what discovery reports when it cannot tell) cannot be requested.
        enum = _POLICIES[kind]
        for member in enum:
            if _key(member) == key and member.name != "UNKNOWN":
                return member
        return enum.SYSTEM_DEFAULT
    return QoSProfile(
        history=policy("history", profile.history),
        depth=max(1, profile.depth),
        reliability=policy("reliability", profile.reliability),
        durability=policy("durability", profile.durability),
        deadline=_duration(profile.deadline_ns),
        lifespan=_duration(profile.lifespan_ns),
        liveliness=policy("liveliness", profile.liveliness),
        liveliness_lease_duration=_duration(profile.liveliness_lease_duration_ns),
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions)


def type_hash_text(type_hash: Any) -> str:
    """``RIHS01_<hex>`` of an rclpy TypeHash (as discovery reports it), "" if unknown."""
    value = getattr(type_hash, "value", b"") or b""
    if not any(value):
        return ""
    return f"RIHS{getattr(type_hash, 'version', 1):02d}_{bytes(value).hex()}"


def string_list(where: str, value: Any) -> tuple[str, ...]:
    """A string-array parameter; unset or ``[]`` -> empty."""
    if value is None:
        return ()
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) and v for v in value):
        raise RigError(f"{where} = {value!r}: must be a list of topic names, e.g. [/a, /b]")
    return tuple(value)


def topic_names(where: str, value: Any) -> tuple[str, ...]:
    """`string_list` of full topic names (``/rig/probes``); a bad one is named with why."""
    from rclpy.exceptions import InvalidTopicNameException
    from rclpy.validate_full_topic_name import validate_full_topic_name
    names = string_list(where, value)
    for name in names:
        try:
            validate_full_topic_name(name)
        except InvalidTopicNameException as exc:
            why = str(exc).splitlines()[0].split(": ", 1)[-1].rstrip(":")
            raise RigError(f"{where} = {list(names)!r}: {name!r} is not a full topic name "
                           f"({why}), e.g. /rig/probes") from None
    return names


def ros_arguments(program: str, params: dict[str, Any]) -> list[str]:
    """argv for rclpy.init: ``[program, --ros-args, -p, name:=<YAML value>, ...]``.

    Strings are single-quoted so that a path like ``123`` or ``true`` stays a
    string; lists become YAML flow sequences.
    """
    def yaml_value(value: Any) -> str:
        if isinstance(value, bool):
            return "true" if value else "false"
        if isinstance(value, (int, float)):
            return repr(value)
        if isinstance(value, (list, tuple)):
            return "[" + ", ".join(yaml_value(v) for v in value) + "]"
        return "'" + str(value).replace("'", "''") + "'"
    argv = [program, "--ros-args"]
    for name, value in params.items():
        argv += ["-p", f"{name}:={yaml_value(value)}"]
    return argv


def _key(member) -> str:
    return member.short_key  # the rmw policy string, as rosbag2 writes it


def _ns(duration: Duration) -> int:
    ns = int(duration.nanoseconds)
    return INFINITE_NS if ns >= INFINITE_NS else max(0, ns)


def _duration(ns: int) -> Duration:
    return Duration(nanoseconds=ns)
