"""The faults of a running simulator, as the set_faults service changes them (no ROS).

    book = FaultBook(parse_fault_list("rub:clearance_um=40"))
    specs, ids = book.proposal("add", "", "coupling_misalignment", now=3.2)
    sim.set_faults(specs, ids)          # may refuse (ConfigError), then nothing changes
    book.commit(specs, ids)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from rig_nodes import validation as v
from rig_nodes.faults.spec import MAX_FAULTS, FaultSpec, check_spec, parse_fault

ACTIONS = ("add", "change", "clear")
MAX_ID_CHARS = 64


def parse_fault_list(text: str, where: str = "faults") -> list[FaultSpec]:
    """The node's `faults` parameter / `rig run --fault`s: specs separated by ';'."""
    if not isinstance(text, str) or len(text) > 20000:
        raise v.fail(where, text, "must be a string of KIND[:key=value,...][@START[-END]] "
                                  "separated by ';'")
    items = [s for s in (p.strip() for p in text.split(";")) if s]
    if len(items) > MAX_FAULTS:
        raise v.fail(where, f"{len(items)} faults", f"at most {MAX_FAULTS}")
    return [parse_fault(s, f"{where}[{i}]") for i, s in enumerate(items)]


class FaultBook:
    def __init__(self, specs: Sequence[FaultSpec] = (), ids: list[str] | None = None):
        self.specs = list(specs)
        self.ids = list(ids) if ids is not None else _numbered([s.kind for s in self.specs])

    def proposal(self, action: str, fault_id: str, spec: str,
                 now: float) -> tuple[list[FaultSpec], list[str]]:
        """The fault list after the request; ConfigError naming the field if refused."""
        action = v.choice("action", action, ACTIONS)
        if not isinstance(fault_id, str) or len(fault_id) > MAX_ID_CHARS or (
                fault_id and not fault_id.replace("_", "").replace("-", "").isalnum()):
            raise v.fail("id", fault_id, f"must be a name of letters, digits, _ and - (at most "
                                         f"{MAX_ID_CHARS} characters)")
        specs, ids = list(self.specs), list(self.ids)
        if action == "clear":
            if not fault_id:
                return [], []
            i = self._index("id", fault_id)
            return specs[:i] + specs[i + 1:], ids[:i] + ids[i + 1:]
        if action == "add":
            if len(specs) >= MAX_FAULTS:
                raise v.fail("action", action, f"at most {MAX_FAULTS} faults at once; clear "
                                               "one first")
            new = parse_fault(spec, "spec")
            if "@" not in spec:
                new = replace(new, start_s=now)            # from the next block on
            name = fault_id or _numbered(ids + [new.kind])[-1]
            if name in ids:
                raise v.fail("id", name, f"is taken (faults: {', '.join(ids)}); change or "
                                         "clear it, or give another id")
            return specs + [new], ids + [name]
        i = self._index("id", fault_id)
        old = specs[i]
        if not isinstance(spec, str) or not spec.strip():
            raise v.fail("spec", spec, "must give key=value,... or a whole KIND[:...] spec")
        head = spec.split(":", 1)[0].split("@", 1)[0]
        if "=" not in head:
            new = parse_fault(spec, "spec")               # a whole spec replaces the fault
            if "@" not in spec:
                new = replace(new, start_s=old.start_s, end_s=old.end_s)
        else:
            changes = parse_fault(f"{old.kind}:{spec}", "spec")
            given = {k.split("=", 1)[0].strip() for k in spec.split("@")[0].split(",")}
            params = {**old.params, **{k: changes.params[k] for k in given}}
            new = check_spec(FaultSpec(old.kind, params, old.start_s, old.end_s), "spec")
        specs[i] = new
        return specs, ids

    def commit(self, specs: list[FaultSpec], ids: list[str]) -> None:
        self.specs, self.ids = list(specs), list(ids)

    def _index(self, field: str, fault_id: str) -> int:
        if fault_id not in self.ids:
            raise v.fail(field, fault_id, f"no such fault; set: {', '.join(self.ids) or 'none'}")
        return self.ids.index(fault_id)


def _numbered(kinds: list[str]) -> list[str]:
    out: list[str] = []
    for k in kinds:
        name, n = k, 1
        while name in out:
            n += 1
            name = f"{k}_{n}"
        out.append(name)
    return out
