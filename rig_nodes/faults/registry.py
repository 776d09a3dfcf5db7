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
    # (the order of the issue: `rig faults` lists them so)
    from rig_nodes.faults import unbalance_change  # noqa: F401
    from rig_nodes.faults import misalignment  # noqa: F401
    from rig_nodes.faults import rub  # noqa: F401
    from rig_nodes.faults import looseness  # noqa: F401


_load()
