"""Faults and nonlinear forces of the rotor (no ROS): kinds, specs, physical points.

    from rig_nodes.faults import KINDS, FaultSpec, parse_fault
    spec = parse_fault("coupling_misalignment:parallel_um=200")
    sim = Simulator(system, unbalances, cfg, faults=[spec])

docs/faults.md: each kind's equations, source, parameters and signature, and
the interface a new kind implements (rig_nodes/faults/model.py).
"""

from rig_nodes.faults.registry import KINDS
from rig_nodes.faults.spec import (
    MAX_FAULTS,
    FaultSpec,
    Param,
    check_faults,
    check_spec,
    faults_from_data,
    parse_fault,
)

__all__ = [
    "KINDS",
    "MAX_FAULTS",
    "FaultSpec",
    "Param",
    "check_faults",
    "check_spec",
    "faults_from_data",
    "kinds_table",
    "parse_fault",
]


def kinds_table() -> list[dict]:
    """What `rig faults --json` prints."""
    return [k.to_dict() for k in KINDS.values()]
