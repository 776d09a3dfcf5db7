"""The hand-written CDR layouts of rig_nodes/msgs/layouts.py are the .msg definitions,
field by field: each layout is derived here from the installed definition text (the
same text rig_nodes/bag/msgdefs.py puts into a bag's schema) and compared.

The layouts stay written out (the fast numpy codecs are built from them at import,
without reading files); this test is what keeps them equal to the definitions.
"""

from __future__ import annotations

import pytest

from rig_nodes import contract
from rig_nodes.bag.msgdefs import load_definition
from rig_nodes.msgs import layouts as L

PRIMITIVES = {"bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32",
              "int64", "uint64", "float32", "float64", "string"}
#: Every layout the rig's codecs use, by the message type it encodes.
LAYOUTS = {
    L.SAMPLE_BLOCK_TYPE: L.SAMPLE_BLOCK,
    L.KEYPHASOR_EVENTS_TYPE: L.KEYPHASOR_EVENTS,
    L.ORDER_TRACK_ARRAY_TYPE: L.ORDER_TRACK_ARRAY,
    L.SCHEDULE_STATE_TYPE: L.SCHEDULE_STATE,
    L.JOINT_STATE_TYPE: L.JOINT_STATE,
}


def sections(text: str, root: str) -> dict[str, list[str]]:
    """{pkg/Type: field lines} of a concatenated ros2msg definition (root first)."""
    out: dict[str, list[str]] = {root: []}
    current = root
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if line.startswith("====="):
            continue
        if line.startswith("MSG: "):
            current = line[5:].strip()
            out[current] = []
        elif line and "=" not in line.split()[-1] and "=" not in line:   # not a constant
            out[current].append(line)
    return out


def derive(type_name: str, msgs: dict[str, list[str]]):
    package = type_name.split("/")[0]
    fields = []
    for line in msgs[type_name]:
        kind, name = line.split()[:2]
        array = kind.endswith("[]")
        base = kind[:-2] if array else kind
        if base in PRIMITIVES:
            fields.append((name, kind))
            continue
        nested = base if "/" in base else f"{package}/{base}"
        layout = derive(nested, msgs)
        fields.append((name, [layout] if array else layout))
    return tuple(fields)


def short(type_name: str) -> str:
    package, _, name = type_name.split("/")
    return f"{package}/{name}"


@pytest.mark.parametrize("type_name", list(LAYOUTS))
def test_each_layout_is_its_msg_definition_field_by_field(type_name):
    definition = load_definition(type_name)
    assert definition.encoding == "ros2msg" and definition.text
    derived = derive(short(type_name), sections(definition.text, short(type_name)))
    assert derived == LAYOUTS[type_name]


def test_the_contract_and_the_codecs_name_the_same_types():
    types = {t.relative: t.type for t in contract.WIRING}
    assert types[contract.PROBES] == L.SAMPLE_BLOCK_TYPE
    assert types[contract.KEYPHASOR] == L.KEYPHASOR_EVENTS_TYPE
    assert types[contract.ORDER_TRACKS] == L.ORDER_TRACK_ARRAY_TYPE
    assert types[contract.SCHEDULE_STATE] == L.SCHEDULE_STATE_TYPE
    assert types[contract.SHAFTS] == L.JOINT_STATE_TYPE


def test_a_changed_definition_is_noticed():
    """The comparison can fail: a field the layout lacks shows."""
    text = load_definition(L.SAMPLE_BLOCK_TYPE).text + ""
    root = short(L.SAMPLE_BLOCK_TYPE)
    msgs = sections(text, root)
    msgs[root] = [*msgs[root], "float64 gain"]
    assert derive(root, msgs) != L.SAMPLE_BLOCK
