"""`rig schedule FILE|NAME`: run a speed schedule on the speed node.

NAME is a schedule under config/schedules on the node's side; FILE (a path to
a .yaml) is checked here and its text sent inline, read by the same reader
as the node's (rig_nodes/schedule/text.py), so both give the same verdict.
Prints the node's progress feedback; Ctrl-C cancels the run (the setpoints
hold where they are) and exits 130 with one line.
"""

from __future__ import annotations

import json
from pathlib import Path

from rig_nodes import contract
from rig_nodes.cli.speed import (
    Interrupted,
    add_ros_arguments,
    check_namespace,
    check_timeout,
    no_node_message,
    ros_session,
)
from rig_nodes.errors import RigError

#: How long the node may take to show up before `rig schedule` says it is waiting, s.
QUIET_WAIT_S = 2.0
EXIT_INTERRUPTED = 130


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "schedule", help="run a speed schedule (a name under config/schedules or a YAML file)",
        description="Send a RunSchedule goal to the speed node, print its progress, and wait "
                    "for the result. Ctrl-C cancels (aborts) the run.")
    p.add_argument("schedule", help="schedule name (e.g. runup) or path to a schedule .yaml")
    p.add_argument("--check", action="store_true",
                   help="only check the schedule against config/speed_limits.yaml and print "
                        "its summary; send nothing")
    add_ros_arguments(p)
    p.set_defaults(func=run)


def is_file_spec(spec: str) -> bool:
    return spec.endswith((".yaml", ".yml")) or "/" in spec


def goal_fields(spec: str) -> tuple[str, str, str]:
    """(name, yaml, label) of the goal.  A file is checked here and its own text sent
    inline (with its name added if it has none, so the state shows it); a name is
    checked for form here and resolved by the node in its schedules directory."""
    from rig_nodes.schedule import check_schedule_name, parse_schedule
    from rig_nodes.schedule.text import read_schedule_file
    if is_file_spec(spec):
        path = Path(spec)
        text = read_schedule_file(path)
        schedule = parse_schedule(text, path.stem, f"schedule file {str(path)!r}")
        return "", with_name(text, schedule.name), schedule.name
    return check_schedule_name(spec), "", spec


def with_name(text: str, name: str) -> str:
    """`text` with `name: NAME` as its first line if it has no name key and that keeps
    it the same schedule (a block mapping); else `text` unchanged."""
    from rig_nodes.errors import ConfigError
    from rig_nodes.schedule.bounds import MAX_NAME_CHARS
    from rig_nodes.schedule.text import schedule_data
    data = schedule_data(text, "")
    if "name" in data or not name or len(name) > MAX_NAME_CHARS or not name.isprintable():
        return text
    candidate = f"name: {json.dumps(name)}\n{text}"     # a JSON string is a YAML scalar
    try:
        labelled = schedule_data(candidate, "")
    except ConfigError:                                 # flow style, '---', directives
        return text
    return candidate if labelled == {**data, "name": name} else text


def run(args) -> int:
    """Ctrl-C anywhere (imports, start-up, waiting, running) ends in one line, exit 130."""
    sent: list = []                               # the goal, once it is on its way
    try:
        return _run(args, sent)
    except KeyboardInterrupt:
        # before the session's handler is in place, or a second Ctrl-C while canceling
        state_topic = contract.rig_name(contract.SCHEDULE_STATE)
        print("rig schedule: interrupted again before the cancel was confirmed; check "
              f"{state_topic}" if sent else "rig schedule: interrupted, nothing sent",
              flush=True)
        return EXIT_INTERRUPTED


def _run(args, on_the_way: list) -> int:
    timeout = check_timeout(args.timeout)
    check_namespace(args.namespace)
    if args.check:
        return check_only(args.schedule)
    name, text, label = goal_fields(args.schedule)
    ns = args.namespace.rstrip("/")
    with ros_session("rig_schedule") as session:
        from rclpy.action import ActionClient
        from rig_interfaces.action import RunSchedule
        client = ActionClient(session.node, RunSchedule, f"{ns}/{contract.RUN_SCHEDULE_ACTION}")
        try:
            ready = session.spin_until(client.server_is_ready, min(QUIET_WAIT_S, timeout))
            if not ready:
                action = f"{ns}/{contract.RUN_SCHEDULE_ACTION}"
                print(f"rig schedule: waiting for the speed node (action {action}, "
                      f"up to {timeout:g} s)", flush=True)
                ready = session.spin_until(client.server_is_ready, timeout)
        except Interrupted:
            print("rig schedule: interrupted, nothing sent", flush=True)
            return EXIT_INTERRUPTED
        if not ready:
            raise RigError(no_node_message(args.namespace, timeout,
                                           f"action server {ns}/{contract.RUN_SCHEDULE_ACTION}"))
        quiet = []                                # set once Ctrl-C: no more progress lines

        def on_feedback(msg) -> None:
            if not quiet:
                print_feedback(msg.feedback)
        sent = client.send_goal_async(RunSchedule.Goal(name=name, yaml=text),
                                      feedback_callback=on_feedback)
        on_the_way.append(sent)
        try:
            if not session.spin_until(sent.done, timeout):
                raise RigError(f"schedule {label!r}: the speed node did not answer the goal "
                               f"within {timeout:g} s")
            if not sent.result().accepted:
                print(f"rig schedule: goal for {label!r} was not accepted")
                return 1
            result = sent.result().get_result_async()
            session.spin_until(result.done, None)
        except Interrupted:
            quiet.append(True)
            print(f"rig schedule: interrupted: {cancel(session, sent, timeout)}", flush=True)
            return EXIT_INTERRUPTED
        outcome = result.result().result
        print(f"{'done' if outcome.success else 'failed'}: {outcome.message} "
              f"({outcome.duration_s:.1f} s)")
        return 0 if outcome.success else 1


def cancel(session, sent, timeout: float) -> str:
    """Cancel the goal after Ctrl-C; what became of it, in a few words."""
    if not session.spin_until(sent.done, timeout, interruptible=False):
        return (f"the goal was sent but the speed node did not answer within {timeout:g} s; "
                f"check {contract.rig_name(contract.SCHEDULE_STATE)}")
    handle = sent.result()
    if not handle.accepted:
        return "the goal was not accepted, nothing runs"
    result = handle.get_result_async()
    handle.cancel_goal_async()
    if not session.spin_until(result.done, timeout, interruptible=False):
        return (f"cancel sent, but the speed node did not confirm it within {timeout:g} s; "
                f"check {contract.rig_name(contract.SCHEDULE_STATE)}")
    return result.result().result.message


def print_feedback(fb) -> None:
    print(f"{100 * fb.progress:5.1f} %  t = {fb.elapsed_s:7.1f} s  LP {fb.lp_setpoint_rpm:7.1f} "
          f"r/min  HP {fb.hp_setpoint_rpm:7.1f} r/min  {fb.segment}", flush=True)


def check_only(spec: str) -> int:
    """The verdict the node would give (same reader, same limits file by default)."""
    from rig_nodes.schedule import IndependentHp, check_schedule, load_limits, load_schedule
    schedule = load_schedule(spec)
    check_schedule(schedule, load_limits())
    lp0, hp0 = schedule.start_rpm
    lp1, hp1 = schedule.end_rpm
    print(f"{schedule.label}: OK against the speed limits, {schedule.duration:g} s, "
          f"LP {lp0:g} -> {lp1:g} r/min, HP {hp0:g} -> {hp1:g} r/min "
          f"({schedule.hp_rule.describe()})")
    tracks = [schedule.lp] + ([schedule.hp] if isinstance(schedule.hp_rule, IndependentHp) else [])
    for track in tracks:
        for seg in track.segments:
            print(f"  {seg.start:8.2f} .. {seg.end:8.2f} s  {seg}")
    return 0
