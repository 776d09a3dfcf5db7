"""Every fault kind the rig knows, by name (`rig faults` lists them)."""

from __future__ import annotations

from rig_nodes.faults.model import FaultKind

KINDS: dict[str, FaultKind] = {}


def register(kind: FaultKind) -> FaultKind:
    if kind.name in KINDS or any(k.code == kind.code for k in KINDS.values()):
        raise ValueError(f"fault kind {kind.name!r} / code {kind.code}: registered twice")
    KINDS[kind.name] = kind
    return kind


def _load() -> None:
    # Each kind's module registers itself on import (13c: add yours here).
    from rig_nodes.faults import (looseness, misalignment, rub,  # noqa: F401
                                  unbalance_change)


_load()
