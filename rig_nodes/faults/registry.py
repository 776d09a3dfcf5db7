"""Every fault kind the rig knows, by name (`rig faults` lists them)."""

from __future__ import annotations

from rig_nodes.faults.model import FaultKind

KINDS: dict[str, FaultKind] = {}


def register(kind: FaultKind) -> FaultKind:
    if kind.name in KINDS or any(k.code == kind.code for k in KINDS.values()):
        raise ValueError(f"fault kind {kind.name!r} / code {kind.code}: registered twice")
    KINDS[kind.name] = kind
    return kind


#: The kinds' modules, in the issue's order (`rig faults` lists them so); each registers
#: itself on import. 13c: add yours here.
KIND_MODULES = ("unbalance_change", "misalignment", "rub", "looseness")


def _load() -> None:
    import importlib
    for name in KIND_MODULES:
        importlib.import_module(f"rig_nodes.faults.{name}")


_load()
