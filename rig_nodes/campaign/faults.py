"""Faults of run cases, written as in a schedule file's `faults:` list.

    faults:
      - {kind: rub, start_s: 20, at: D2, clearance_um: 60}

Each entry is checked by the fault registry (rig_nodes.faults.spec, the same
checks as `rig simulate --fault` and schedule files); `start_s` defaults to 0
(the whole run). The dataset gets the labels: `fault_kind` (the kinds joined
by '+', or "healthy"), `fault_count`, and each fault's parameters as
`fault.<kind>.<parameter>` columns.
"""

from __future__ import annotations

from typing import Any

from rig_nodes import validation as v


def check_fault(where: str, raw: Any) -> dict:
    """One fault entry, checked, as a plain mapping (defaults filled in)."""
    from rig_nodes.faults.spec import faults_from_data
    if not isinstance(raw, dict) or "kind" not in raw:
        raise v.fail(where, raw, "must be a mapping {kind: KIND, start_s: S (default 0), "
                                 "end_s: S (optional), parameters...}; rig faults lists them")
    item = {"start_s": 0.0, **raw}
    try:
        (spec,) = faults_from_data([item], where="faults")
    except ValueError as exc:     # the registry names faults[0]: say which entry it was
        raise type(exc)(str(exc).replace("faults[0]", where)) from None
    return _plain(spec)


def _plain(spec) -> dict:
    out = {"kind": spec.kind, "start_s": spec.start_s, **spec.params}
    if spec.end_s is not None:
        out["end_s"] = spec.end_s
    return out


def fault_specs(faults: list[dict]) -> list:
    from rig_nodes.faults.spec import faults_from_data
    return faults_from_data([dict(f) for f in faults], where="faults")


def fault_columns(faults: list[dict]) -> dict[str, Any]:
    out: dict[str, Any] = {"fault_kind": "+".join(f["kind"] for f in faults) or "healthy",
                           "fault_count": len(faults)}
    for f in faults:
        for key, value in f.items():
            if key != "kind":
                out[f"fault.{f['kind']}.{key}"] = value
    return out
