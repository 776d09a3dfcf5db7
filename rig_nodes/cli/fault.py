"""``rig fault add|change|clear|list``: faults on the running simulator, from any shell.

The simulator serves ``<namespace>/set_faults`` (rig_interfaces/srv/SetFaults) and
publishes the faults it has on the latched ``<namespace>/faults``; this command is
their client, as ``rig speed`` is the speed node's (no ros2 CLI is needed).

A request is sent once, not resent: an ``add`` that was taken but whose answer was
lost would otherwise add the fault twice. Without an answer the command says so and
``rig fault list`` shows what the simulator has.
"""

from __future__ import annotations

import json
import re

from rig_nodes import contract
from rig_nodes.errors import RigError

#: Bounds of what is sent: a spec is a few key=value pairs, an id a short name.
MAX_SPEC_CHARS = 1000
_ID = re.compile(r"[A-Za-z][A-Za-z0-9_\-]{0,63}")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "fault", help="add, change, clear or list faults on the running simulator",
        description="Faults on the running simulator through its set_faults service "
                    "(docs/faults.md; `rig faults` lists the kinds and their parameters). "
                    "A refusal names the field, the value and what is allowed (exit 2).")
    actions = p.add_subparsers(dest="fault_action", metavar="ACTION", required=True)
    add = actions.add_parser("add", help="add a fault: KIND[:key=value,...][@START[-END]]")
    add.add_argument("spec", help="KIND[:key=value,...][@START[-END]] (START, END: s of sim "
                                  "time; without @START from the next block)")
    add.add_argument("--id", default="", help="its name (default: the kind, numbered if "
                                              "taken)")
    change = actions.add_parser("change", help="change a fault's parameters or replace it")
    change.add_argument("id", help="the fault's name (rig fault list)")
    change.add_argument("spec", help="key=value,... or a whole KIND[:...][@...]")
    clear = actions.add_parser("clear", help="clear one fault, or every fault")
    clear.add_argument("id", nargs="?", default="", help="the fault (default: every fault)")
    actions.add_parser("list", help="the faults the simulator has (its /rig/faults)")
    for sub in actions.choices.values():
        sub.add_argument("--namespace", default=contract.NAMESPACE,
                         help=f"namespace of the simulator (default {contract.NAMESPACE})")
        sub.add_argument("--timeout", type=float, default=10.0,
                         help="seconds to wait for the simulator (default 10)")
    p.set_defaults(func=run)


def _checked(args) -> tuple[str, str, str]:
    """(action, id, spec) of the request, bounded before any ROS start-up."""
    from rig_nodes.validation import fail
    action = args.fault_action
    fault_id = getattr(args, "id", "") or ""
    spec = getattr(args, "spec", "") or ""
    if fault_id and not _ID.fullmatch(fault_id):
        raise fail("id", fault_id, "must be a name of 1-64 letters, digits, _ or -, "
                                   "starting with a letter")
    if len(spec) > MAX_SPEC_CHARS:
        raise fail("spec", spec[:40] + "...", f"at most {MAX_SPEC_CHARS} characters")
    if action == "add":
        from rig_nodes.faults import parse_fault
        parse_fault(spec, "spec")   # the node checks again; this refuses before ROS starts
    return action, fault_id, spec


def run(args) -> int:
    from rig_nodes.cli.speed import Interrupted, check_namespace, check_timeout, ros_session
    timeout = check_timeout(args.timeout)
    namespace = check_namespace(args.namespace).rstrip("/") or "/"
    action, fault_id, spec = _checked(args)
    with ros_session("rig_fault") as session:
        try:
            if action == "list":
                labels = _latched_labels(session, namespace, timeout)
                print(_table(labels))
                return 0
            reply = _call(session, namespace, action, fault_id, spec, timeout)
        except Interrupted:
            print("rig fault: interrupted (a request already sent may have been taken: "
                  "rig fault list)")
            return 130
    if not reply.accepted:
        raise RigError(reply.message)
    print(f"{action}: accepted ({reply.message})")
    print(_table(json.loads(reply.faults)))
    return 0


def _name(namespace: str, relative: str) -> str:
    return f"{namespace.rstrip('/')}/{relative}" if namespace != "/" else f"/{relative}"


def _call(session, namespace: str, action: str, fault_id: str, spec: str, timeout: float):
    from rig_interfaces.srv import SetFaults
    service = _name(namespace, contract.SET_FAULTS)
    client = session.node.create_client(SetFaults, service)
    if not session.spin_until(client.service_is_ready, timeout):
        raise RigError(f"no simulator is running: found no service {service} within "
                       f"{timeout:g} s; start the rig with `rig launch`")
    future = client.call_async(SetFaults.Request(action=action, id=fault_id, spec=spec))
    if not session.spin_until(future.done, timeout):
        raise RigError(f"{service}: no answer within {timeout:g} s (the request may still "
                       "have been taken: rig fault list)")
    return future.result()


def _latched_labels(session, namespace: str, timeout: float) -> dict:
    from std_msgs.msg import String

    from rig_nodes.faults.labels import decode_fault_labels
    from rig_nodes.nodes.runtime import ros_qos
    topic = _name(namespace, contract.FAULTS)
    got: list[bytes] = []
    session.node.create_subscription(String, topic, got.append,
                                     ros_qos(contract.topic(contract.FAULTS).qos), raw=True)
    if not session.spin_until(lambda: bool(got), timeout):
        raise RigError(f"no simulator is running: nothing on {topic} within {timeout:g} s; "
                       "start the rig with `rig launch`")
    return decode_fault_labels(got[-1], topic)


def _table(labels: dict) -> str:
    faults = labels.get("faults", [])
    head = f"faults at sim time {float(labels.get('t', 0.0)):.3f} s: {len(faults) or 'none'}"
    lines = [head]
    for f in faults:
        end = "" if f.get("end_s") is None else f"-{f['end_s']:g}"
        params = ", ".join(f"{k}={v}" for k, v in f.get("params", {}).items())
        lines.append(f"  {f.get('id')}: {f.get('kind')} @{f.get('start_s', 0.0):g}{end} s, "
                     f"{'acting' if f.get('active') else 'not acting'}; {params}")
    return "\n".join(lines)
