"""The fault labels of a run: which faults act, with their parameters, on /rig/faults.

The simulator publishes them (latched: transient local, depth 1, so a late
subscriber and the recorder get the current set) at start and whenever a fault
starts, ends, is added, changed or cleared; `rig simulate` writes the same
messages into its bag, so a bag carries its own labels. The payload is
std_msgs/String holding JSON:

    {"t": 2.1, "faults": [{"id": "rub", "kind": "rub", "params": {...},
                           "start_s": 2.0, "end_s": null, "active": true}, ...]}
"""

from __future__ import annotations

import json

from rig_nodes.bag import QosProfile
from rig_nodes.contract import FAULTS, WIRING, rig_name
from rig_nodes.errors import RigError
from rig_nodes.msgs.cdr import decode, encode

FAULTS_TOPIC = rig_name(FAULTS)
FAULTS_TYPE = next(w.type for w in WIRING if w.name == FAULTS_TOPIC)   # std_msgs/msg/String
LATCHED_QOS = QosProfile(history="keep_last", depth=1, reliability="reliable",
                         durability="transient_local")
STRING = (("data", "string"),)
MAX_LABEL_BYTES = 1 << 20


def labels_json(labels: list[dict], t: float) -> str:
    return json.dumps({"t": t, "faults": labels}, sort_keys=True)


def encode_fault_labels(labels: list[dict], t: float) -> bytes:
    return encode({"data": labels_json(labels, t)}, STRING)


def decode_fault_labels(raw: bytes, what: str = FAULTS_TOPIC) -> dict:
    """{"t": s, "faults": [...]}; RigError on anything else."""
    if len(raw) > MAX_LABEL_BYTES:
        raise RigError(f"{what}: {len(raw)} bytes: at most {MAX_LABEL_BYTES}")
    text = decode(raw, STRING, what)["data"]
    try:
        data = json.loads(text)
    except ValueError as exc:
        raise RigError(f"{what}.data: not JSON ({exc})") from None
    if not isinstance(data, dict) or not isinstance(data.get("faults"), list):
        raise RigError(f"{what}.data = {text[:80]!r}: must be {{t, faults: [...]}}")
    return data


def read_fault_labels(bag_path) -> dict:
    """What a bag says about its faults: every label message (``history``) and the
    faults that were set during the run (``faults``: each id with its last parameters,
    start and end, and whether it ever acted). A bag without /rig/faults: none."""
    from rig_nodes.bag import BagReader
    history: list[dict] = []
    faults: dict[str, dict] = {}
    with BagReader(bag_path) as reader:
        if FAULTS_TOPIC not in reader.topics:
            return {"faults": [], "history": []}
        for msg in reader.messages([FAULTS_TOPIC]):
            try:
                data = decode_fault_labels(msg.data)
            except RigError:
                continue
            history.append(data)
            for f in data["faults"]:
                if isinstance(f, dict) and "id" in f:
                    acted = faults.get(f["id"], {}).get("acted", False) or bool(f.get("active"))
                    faults[f["id"]] = {**{k: val for k, val in f.items() if k != "active"},
                                       "acted": acted}
    return {"faults": list(faults.values()), "history": history}
