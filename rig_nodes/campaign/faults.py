"""Faults of run cases (kind + parameters), checked by the fault registry of rig_nodes.faults."""

from __future__ import annotations

from typing import Any

from rig_nodes.errors import ConfigError


def check_fault(where: str, raw: Any) -> dict:
    raise ConfigError(f"{where}: faults need the fault registry (rig_nodes.faults), which this "
                      "installation does not have")


def fault_specs(faults: list[dict]) -> list:
    if faults:
        raise ConfigError("faults need the fault registry (rig_nodes.faults)")
    return []


def fault_columns(faults: list[dict]) -> dict[str, Any]:
    return {"fault_kind": "healthy", "fault_count": 0}
