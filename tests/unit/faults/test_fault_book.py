"""The set_faults service's logic (rig_nodes/faults/book.py): add, change, clear; refusals
name the field and what is allowed; nothing changes on a refusal."""

import pytest

from rig_nodes.errors import RigError
from rig_nodes.faults.book import FaultBook, parse_fault_list


def test_add_change_clear():
    book = FaultBook(parse_fault_list("rub:clearance_um=40; coupling_misalignment@2"))
    assert book.ids == ["rub", "coupling_misalignment"]
    specs, ids = book.proposal("add", "", "rub:at=D1", now=3.25)
    assert ids == ["rub", "coupling_misalignment", "rub_2"]
    assert specs[-1].start_s == 3.25 and specs[-1].params["at"] == "D1"      # from now on
    book.commit(specs, ids)
    specs, ids = book.proposal("change", "rub", "friction=0.3", now=4.0)
    assert specs[0].params["friction"] == 0.3 and specs[0].params["clearance_um"] == 40.0
    specs, ids = book.proposal("change", "coupling_misalignment", "rub:at=D3", now=4.0)
    assert specs[1].kind == "rub" and specs[1].start_s == 2.0                 # keeps its time
    specs, ids = book.proposal("clear", "rub", "", now=5.0)
    assert ids == ["coupling_misalignment", "rub_2"]
    assert book.proposal("clear", "", "", now=5.0) == ([], [])
    assert book.ids == ["rub", "coupling_misalignment", "rub_2"]   # proposals change nothing


@pytest.mark.parametrize("action, fault_id, spec, field", [
    ("drop", "", "", "action = 'drop': must be one of add, change, clear"),
    ("add", "", "rub:friction=3", "friction = 3.0: must be a finite number >= 0 and <= 1"),
    ("add", "rub", "rub", "id = 'rub': is taken"),
    ("add", "a b", "rub", "id = 'a b'"),
    ("change", "nope", "friction=0.2", "id = 'nope': no such fault; set: rub"),
    ("change", "rub", "", "spec = ''"),
    ("change", "rub", "frction=0.2", "rub.frction"),
    ("clear", "nope", "", "no such fault"),
])
def test_refusals_name_the_field(action, fault_id, spec, field):
    book = FaultBook(parse_fault_list("rub"))
    with pytest.raises(RigError) as err:
        book.proposal(action, fault_id, spec, now=1.0)
    assert field in str(err.value)


def test_fault_list_bounds():
    assert parse_fault_list("") == [] and parse_fault_list(" ; ") == []
    with pytest.raises(RigError, match="at most 16"):
        parse_fault_list(";".join(["rub"] * 17))
    with pytest.raises(RigError, match=r"faults\[1\]"):
        parse_fault_list("rub; rub:clearance_um=-1")
