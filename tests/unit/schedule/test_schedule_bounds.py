"""Every input bound of the speed node (rig_nodes/schedule/bounds.py): refused with the
size and the limit, never echoing more than an excerpt, and the setpoint stays."""

import math

import pytest
import yaml

from rig_nodes.errors import ConfigError, RigError
from rig_nodes.schedule import REJECTED, parse_command, parse_schedule, schedule_from_mapping
from rig_nodes.schedule.bounds import (
    EXCERPT_CHARS,
    MAX_DURATION_S,
    MAX_LIST_ITEMS,
    MAX_MESSAGE_CHARS,
    MAX_NAME_CHARS,
    MAX_NESTING,
    MAX_PIECES,
    MAX_REPEAT,
    MAX_SCHEDULE_BYTES,
    MAX_YAML_NODES,
    bounded,
    excerpt,
)

RPM = 2 * math.pi / 60
MB5 = 5 * 1024 * 1024
GOOD = "name: pad\nlp: {start: 300, segments: [{kind: hold, duration: 5}]}\nhp: {ratio: 1.5}\n"
#: Longest message a refusal may have: the reason plus an 80-character excerpt.
SHORT = 400




def refused(c, out, *fragments):
    assert not out.accepted and out.state.state == REJECTED
    for f in fragments:
        assert f in out.message, out.message
    assert len(out.message) < SHORT and len(out.state.schedule) <= 2 * MAX_NAME_CHARS
    assert c.update(200.0) == pytest.approx((2000 * RPM, 3000 * RPM), rel=1e-12)


def lp(segments, start=300):
    return {"lp": {"start": start, "segments": segments}, "hp": {"ratio": 1.5}}


HOLD = {"kind": "hold", "duration": 1}


# --- schedule text ------------------------------------------------------------------
def test_a_5_mb_goal_is_refused_unparsed_with_its_size_and_the_limit(settled, monkeypatch):
    def no_parsing(*args):
        raise AssertionError("parsed a text over the size bound")
    # Every YAML parse of the rig goes through a SafeLoader (rig_nodes/yaml_text.py).
    monkeypatch.setattr(yaml.SafeLoader, "get_single_node", no_parsing)
    out = settled.run_yaml("x" * MB5, now=100.0)
    refused(settled, out, f"inline YAML: {MB5} bytes; a schedule is at most 65536 bytes "
                          "(64 KiB), refused unread")
    assert settled.state().message == out.message           # what the 2 Hz heartbeat repeats


def test_the_size_bound_is_in_utf8_bytes_and_exact():
    pad = MAX_SCHEDULE_BYTES - len(GOOD.encode()) - len("#\n")
    assert parse_schedule(GOOD + "#" + "x" * pad + "\n").name == "pad"      # 65536 bytes
    with pytest.raises(ConfigError, match="65537 bytes; a schedule is at most 65536"):
        parse_schedule(GOOD + "#" + "x" * (pad + 1) + "\n")
    with pytest.raises(ConfigError, match="65538 bytes"):                  # é is 2 bytes
        parse_schedule(GOOD + "#" + "é" + "x" * pad + "\n")


def test_billion_laughs_is_refused_by_its_expanded_size():
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for k in range(1, 10):                                 # 9^10 values once expanded
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]")
    bomb = "\n".join(lines) + "\n" + GOOD
    assert len(bomb.encode()) < 1000
    with pytest.raises(ConfigError, match=f"more than {MAX_YAML_NODES} YAML values"):
        parse_schedule(bomb)


def test_deep_nesting_and_binary_text_are_one_clear_error():
    with pytest.raises(ConfigError, match="inline YAML: nested too deeply to be a schedule"):
        parse_schedule("lp: " + "[" * 5000 + "]" * 5000)
    with pytest.raises(ConfigError, match=r"not a schedule: binary data \(control character "
                                          r"0x00 at character 4\)"):
        parse_schedule("lp: \x00\x01\x02")


# --- names --------------------------------------------------------------------------
def test_goal_names_are_bounded_and_quoted_short(settled):
    refused(settled, settled.run_named("n" * (MAX_NAME_CHARS + 1), now=100.0),
            "at most 64 characters")
    out = settled.run_named("n" * MB5, now=100.0)
    refused(settled, out, f"({MB5} characters)", "must be a plain name")
    assert out.state.schedule.startswith("'nnnn")


def test_the_name_key_and_description_are_bounded():
    with pytest.raises(ConfigError, match="name = 'nnnn.*: must be a printable name of 1 to 64"):
        schedule_from_mapping({**lp([HOLD]), "name": "n" * 65}, "")
    with pytest.raises(ConfigError, match="description = .*at most 1000 characters"):
        schedule_from_mapping({**lp([HOLD]), "description": "d" * 1001}, "")


# --- lists, nesting, expansion, duration -----------------------------------------------
@pytest.mark.parametrize("where, data", [
    ("lp.segments", lp([HOLD] * (MAX_LIST_ITEMS + 1))),
    ("lp.segments[0].speeds", lp([{"kind": "steps", "speeds": [1000] * (MAX_LIST_ITEMS + 1),
                                   "dwell": 1, "rate": 100}])),
    ("lp.segments[0].points", lp([{"kind": "table", "points": [[i, 300] for i in
                                                               range(MAX_LIST_ITEMS + 1)]}])),
    ("hp.table", {**lp([HOLD]), "hp": {"table": [[i, i] for i in range(MAX_LIST_ITEMS + 1)]}}),
])
def test_every_list_is_bounded(where, data):
    with pytest.raises(ConfigError, match=rf"^{where.replace('[', '.').replace(']', '.')}: "
                                          rf"10001 entries; at most 10000$"):
        schedule_from_mapping(data, "")


def test_repeat_and_nesting_are_bounded():
    seq = {"kind": "sequence", "repeat": MAX_REPEAT + 1, "segments": [HOLD]}
    with pytest.raises(ConfigError, match="repeat = 10001: must be an integer >= 1 and <= 10000"):
        schedule_from_mapping(lp([seq]), "")
    nested = HOLD
    for _ in range(MAX_NESTING + 1):
        nested = {"kind": "sequence", "segments": [nested]}
    with pytest.raises(ConfigError, match="sequences nested 9 deep; at most 8"):
        schedule_from_mapping(lp([nested]), "")


def test_a_repeat_bomb_stops_at_the_piece_bound():
    # 10000 passes of 2 steps (ramp + dwell each): 40000 pieces
    steps = {"kind": "steps", "speeds": [1000, 2000], "dwell": 1, "rate": 300}
    seq = {"kind": "sequence", "repeat": MAX_REPEAT, "segments": [steps]}
    with pytest.raises(ConfigError, match=r"^lp.segments\[0\]\(pass 2501\).segments\[0\]"
                                          rf".speeds\[0\]: more than {MAX_PIECES} linear pieces"):
        schedule_from_mapping(lp([seq]), "")
    # 10000 x 10000 holds of 1 s: 1e8 entries, stopped at the 10001st
    inner = {"kind": "sequence", "repeat": MAX_REPEAT, "segments": [HOLD]}
    outer = {"kind": "sequence", "repeat": MAX_REPEAT, "segments": [inner]}
    with pytest.raises(ConfigError, match=f"more than {MAX_PIECES} segments once sequences"):
        schedule_from_mapping(lp([outer]), "")
    # entries that add no piece (a step to the speed it is at, no dwell) are counted too
    idle = {"kind": "steps", "speeds": [300], "dwell": 0, "rate": 100}
    bomb = {"kind": "sequence", "repeat": MAX_REPEAT,
            "segments": [{"kind": "sequence", "repeat": MAX_REPEAT, "segments": [idle]}]}
    with pytest.raises(ConfigError, match=f"more than {MAX_PIECES} segments once sequences"):
        schedule_from_mapping(lp([bomb]), "")


def test_total_duration_is_bounded_to_24_hours():
    s = schedule_from_mapping(lp([{"kind": "hold", "duration": MAX_DURATION_S}]), "")
    assert s.duration == 86400.0
    with pytest.raises(ConfigError, match="run past 86401 s; a schedule lasts at most 86400 s "
                                          r"\(24 h\)"):
        schedule_from_mapping(lp([{"kind": "hold", "duration": MAX_DURATION_S},
                                  {"kind": "hold", "duration": 1}]), "")


def test_an_hp_table_cannot_multiply_the_pieces():
    # 600 LP ramps 300 <-> 6000 r/min, each crossing 20 table points: 12600 HP pieces
    ramps = [{"kind": "ramp", "to": 6000 if i % 2 == 0 else 300, "rate": 300}
             for i in range(600)]
    table = [[300 * i, 450 * i] for i in range(22)]
    with pytest.raises(ConfigError, match="hp.table: the HP track would have more than 10000 "
                                          "linear pieces"):
        schedule_from_mapping({"lp": {"start": 300, "segments": ramps},
                               "hp": {"table": table}}, "")


# --- echoed values ----------------------------------------------------------------------
@pytest.mark.parametrize("data, field", [
    (lp([{"kind": "ramp", "to": "9" * MB5, "rate": 100}]), "lp.segments[0].to = '9999"),
    (lp([{"kind": "k" * MB5}]), "lp.segments[0].kind = 'kkkk"),
    ({**lp([HOLD]), "x" * MB5: 1}, "<top level>: unknown key 'xxxx"),
    (lp([{"kind": "hold", "duration": [1.0] * 100000}]), "lp.segments[0].duration = [1.0, 1.0"),
])
def test_refusals_quote_an_excerpt_of_the_value(data, field):
    with pytest.raises(ConfigError) as err:
        schedule_from_mapping(data, "")
    message = str(err.value)
    assert message.startswith(field) and len(message) < SHORT


def test_excerpt_is_short_for_any_value():
    assert excerpt("abc") == "'abc'"
    assert excerpt("a" * 1000) == repr("a" * EXCERPT_CHARS) + "... (1000 characters)"
    shared = [1, 2, 3]
    for _ in range(60):                                    # 2^60 leaves once expanded
        shared = [shared, shared]
    assert len(excerpt(shared)) <= EXCERPT_CHARS + 20


# --- commands -------------------------------------------------------------------------
def test_a_huge_command_array_is_refused_by_its_length(settled):
    out = settled.command([1000.0] * 1_000_000, now=100.0)
    refused(settled, out, "speed command [1000, 1000, 1000, ... (1000000 values)]: rejected: "
                          "data has 1000000 elements")
    with pytest.raises(RigError, match="data has 4 elements"):
        parse_command([1.0, 2.0, 3.0, 4.0])


def test_messages_are_cut_to_the_safety_net():
    cut = bounded("m" * 10 * MAX_MESSAGE_CHARS)
    assert len(cut) <= MAX_MESSAGE_CHARS and cut.endswith("... (10000 characters)")
    assert bounded("short") == "short"


def test_a_too_long_ramp_is_named_by_its_speeds_and_rate():
    # 1000 -> 2000 r/min at 1e-300 r/min/s would take 1e303 s: the message must say which
    # numbers make it so, not only that it is long.
    with pytest.raises(ConfigError, match=r"lp\.segments\[0\] \(ramp 300 -> 2000 r/min at "
                                          r"1e-300 r/min/s\): the schedule would run past"):
        schedule_from_mapping(lp([{"kind": "ramp", "to": 2000, "rate": 1e-300}]), "")
