"""Message definitions (rosbag2's concatenation), QoS records and the YAML they live in."""

from __future__ import annotations

import json
import math

import pytest
import yaml

from rig_nodes.bag import (
    QosProfile,
    adapt_offer_to_recorded,
    adapt_request_to_offers,
    load_definition,
    yaml_block,
)
from rig_nodes.bag.msgdefs import SEPARATOR, search_path
from rig_nodes.bag.qos import INFINITE_NS, dump_profiles, parse_profiles
from rig_nodes.errors import ConfigError


def share_text(type_name: str) -> str:
    """The installed .msg file, located independently of the module under test."""
    package, _, name = type_name.split("/")
    for prefix in search_path():
        path = f"{prefix}/share/{package}/msg/{name}.msg"
        try:
            with open(path, "rb") as f:
                return f.read().decode()
        except OSError:
            continue
    raise AssertionError(f"{type_name} not installed")


def part(header: str, type_name: str) -> str:
    return f"\n{SEPARATOR}MSG: {header}\n" + share_text(type_name)


def test_joint_state_is_concatenated_like_rosbag2():
    definition = load_definition("sensor_msgs/msg/JointState")
    expected = (share_text("sensor_msgs/msg/JointState")
                + part("std_msgs/Header", "std_msgs/msg/Header")
                + part("builtin_interfaces/Time", "builtin_interfaces/msg/Time"))
    assert definition.text == expected
    assert definition.encoding == "ros2msg"
    assert SEPARATOR == "=" * 80 + "\n"


def test_dependencies_are_sorted_depth_first_and_each_appears_once():
    text = load_definition("diagnostic_msgs/msg/DiagnosticArray").text
    headers = [line for line in text.splitlines() if line.startswith("MSG: ")]
    # DiagnosticStatus < std_msgs/Header (byte order); KeyValue comes under DiagnosticStatus.
    assert headers == ["MSG: diagnostic_msgs/DiagnosticStatus", "MSG: diagnostic_msgs/KeyValue",
                       "MSG: std_msgs/Header", "MSG: builtin_interfaces/Time"]
    imu = load_definition("sensor_msgs/msg/Imu").text   # Vector3 used twice, written once
    assert [line for line in imu.splitlines() if line.startswith("MSG: ")] == [
        "MSG: geometry_msgs/Quaternion", "MSG: geometry_msgs/Vector3", "MSG: std_msgs/Header",
        "MSG: builtin_interfaces/Time"]


def test_type_hash_is_the_installed_rihs01():
    definition = load_definition("rosgraph_msgs/msg/Clock")
    assert definition.type_hash.startswith("RIHS01_") and len(definition.type_hash) == 71
    short = load_definition("rosgraph_msgs/Clock")   # short form, same type
    assert (short.text, short.type_hash) == (definition.text, definition.type_hash)


def make_prefix(root, package: str, files: dict[str, str]) -> str:
    (root / "share/ament_index/resource_index/packages").mkdir(parents=True, exist_ok=True)
    (root / "share/ament_index/resource_index/packages" / package).write_text("")
    for name, text in files.items():
        path = root / "share" / package / "msg" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return str(root)


def test_idl_only_types_fall_back_to_ros2idl(tmp_path):
    prefix = make_prefix(tmp_path, "idl_pkg", {
        "Outer.idl": '#include "idl_pkg/msg/Inner.idl"\nmodule idl_pkg { };\n',
        "Inner.idl": "module idl_pkg { module msg { struct Inner { double x; }; }; };\n"})
    definition = load_definition("idl_pkg/msg/Outer", prefixes=[prefix])
    assert definition.encoding == "ros2idl"
    assert definition.text == (f"{SEPARATOR}IDL: idl_pkg/msg/Outer\n"
                               '#include "idl_pkg/msg/Inner.idl"\nmodule idl_pkg { };\n'
                               f"\n{SEPARATOR}IDL: idl_pkg/msg/Inner\n"
                               "module idl_pkg { module msg { struct Inner { double x; }; }; };\n")
    assert definition.type_hash == ""   # no type-description JSON installed


def test_local_types_and_hash_from_json(tmp_path):
    prefix = make_prefix(tmp_path, "my_pkg", {
        "Pair.msg": "Point a\nPoint b  # same type twice\nfloat64[<=3] w\nint32 N=3\n",
        "Point.msg": "float64 x\nfloat64 y\n",
        "Pair.json": json.dumps({"type_hashes": [
            {"type_name": "my_pkg/msg/Pair", "hash_string": "RIHS01_" + "ab" * 32}]})})
    definition = load_definition("my_pkg/msg/Pair", prefixes=[prefix])
    assert definition.text == ("Point a\nPoint b  # same type twice\nfloat64[<=3] w\nint32 N=3\n"
                               f"\n{SEPARATOR}MSG: my_pkg/Point\nfloat64 x\nfloat64 y\n")
    assert definition.type_hash == "RIHS01_" + "ab" * 32


def test_missing_dependency_names_it(tmp_path):
    prefix = make_prefix(tmp_path, "half_pkg", {"A.msg": "other_pkg/B b\n"})
    with pytest.raises(Exception, match=r"half_pkg/msg/A.*'other_pkg/B'"):
        load_definition("half_pkg/msg/A", prefixes=[prefix])


def test_qos_round_trips_and_reads_format_8_codes():
    profile = QosProfile(history="keep_all", depth=5, reliability="best_effort",
                         durability="transient_local", deadline_ns=1_500_000_000,
                         liveliness="manual_by_topic")
    text = dump_profiles([profile, QosProfile()])
    assert parse_profiles(text) == (profile, QosProfile())
    assert parse_profiles(yaml.safe_load(text)) == (profile, QosProfile())
    assert dump_profiles([]) == "[]" and parse_profiles("") == ()
    v8 = {**QosProfile().to_dict(), "history": 1, "reliability": 2, "durability": 1,
          "liveliness": 3}
    parsed = QosProfile.from_dict(v8)
    assert (parsed.history, parsed.reliability, parsed.durability, parsed.liveliness) == \
        ("keep_last", "best_effort", "transient_local", "manual_by_topic")
    # Fast DDS's Foxy-era "infinite" is read as infinite, as rosbag2 does.
    foxy = {**QosProfile().to_dict(), "deadline": {"sec": 2147483647, "nsec": 4294967295}}
    assert QosProfile.from_dict(foxy).deadline_ns == INFINITE_NS


def test_bad_qos_fields_are_named():
    bad = {**QosProfile().to_dict(), "reliability": "sometimes"}
    with pytest.raises(ConfigError, match=r"offered_qos_profiles\[0\]\.reliability = "
                                          r"'sometimes': must be one of"):
        parse_profiles([bad])


def test_subscription_qos_follows_rosbag2s_adaptation():
    reliable, best = QosProfile(), QosProfile(reliability="best_effort")
    latched = QosProfile(durability="transient_local")
    assert adapt_request_to_offers([reliable, reliable], 500).reliability == "reliable"
    assert adapt_request_to_offers([reliable, best], 500).reliability == "best_effort"
    assert adapt_request_to_offers([latched, latched], 500).durability == "transient_local"
    assert adapt_request_to_offers([latched, reliable], 500).durability == "volatile"
    assert adapt_request_to_offers([latched], 500).depth == 500


def test_player_qos_is_the_recorded_one_when_publishers_agreed():
    latched = QosProfile(history="unknown", depth=0, durability="transient_local")
    offer = adapt_offer_to_recorded([latched, latched], 100)
    assert (offer.durability, offer.history, offer.depth) == ("transient_local", "keep_last", 100)
    mixed = adapt_offer_to_recorded([latched, QosProfile(reliability="best_effort")], 100)
    assert (mixed.reliability, mixed.durability) == ("reliable", "volatile")


@pytest.mark.parametrize("value", [
    "", "true", "No", "~", "null", "123", "1e3", "0x1F", "a: b", "#hash", "- x", "[a]",
    "multi\nline", "µm 0-pk", "RIHS01_ab", "/rig/probes", "quote'and\"", " padded ",
    math.pi, 7, -3, True, None,
])
def test_yaml_block_round_trips_scalars(value):
    assert yaml.safe_load(yaml_block.dump({"key": value, "list": [value]})) == \
        {"key": value, "list": [value]}


def test_yaml_block_layout_is_yaml_cpps():
    text = yaml_block.dump({"a": {"b": [1, {"c": "", "d": None}], "e": []}, "f": {}})
    assert text == 'a:\n  b:\n    - 1\n    - c: ""\n      d: ~\n  e: []\nf: {}'
