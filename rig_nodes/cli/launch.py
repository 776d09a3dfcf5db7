"""``rig launch [FILE | PKG FILE] [name:=value ...]``: run a YAML launch file.

The same files as ``ros2 launch`` (YAML frontend, see rig_nodes.launch.frontend);
the default is the whole rig, config/rig.launch.yaml. Each node is its own
process; their output is prefixed ``[node]``; Ctrl-C stops them all (SIGINT,
then SIGTERM, then SIGKILL); a node that fails stops the others and makes the
exit status 1.
"""

from __future__ import annotations

import shlex
import sys

from rig_nodes.errors import RigError


def register(subparsers) -> None:
    from rig_nodes.paths import CONFIG_DIR
    p = subparsers.add_parser(
        "launch", help="run a launch file (ros2 launch YAML): the whole rig by default",
        usage="rig launch [options] [FILE | PKG FILE] [name:=value ...]",
        description="Starts every node of a YAML launch file as its own process (python -m "
                    "rig_nodes.nodes.<exec> for pkg rig_bringup), waits until each appears in "
                    "the ROS graph, forwards their output prefixed with [name], and stops them "
                    "all on Ctrl-C or when one fails. $(find-pkg-share rig_bringup) is the "
                    "repository here, so the same file also runs with ros2 launch "
                    "rig_bringup FILE in a ROS 2 install. Options go before the file or after "
                    "the last name:=value.")
    p.add_argument("targets", nargs="*", metavar="FILE | PKG FILE | name:=value",
                   help=f"launch file (default {CONFIG_DIR / 'rig.launch.yaml'}), or a package "
                        "and a launch file name as for ros2 launch, then launch arguments")
    p.add_argument("--domain-id", type=int, metavar="N",
                   help="ROS_DOMAIN_ID for every node (default: the environment's)")
    p.add_argument("--print", action="store_true", dest="dry_run",
                   help="print the resolved command lines and exit (dry run)")
    p.add_argument("--show-args", action="store_true",
                   help="print the launch file's arguments and exit")
    p.add_argument("--sigterm-timeout", type=float, metavar="S",
                   help="s from SIGINT to SIGTERM when stopping (default 5; a node's "
                        "sigterm_timeout attribute wins)")
    p.add_argument("--sigkill-timeout", type=float, metavar="S",
                   help="s from SIGTERM to SIGKILL (default 5; a node's sigkill_timeout wins)")
    p.add_argument("--up-timeout", type=float, metavar="S",
                   help="s to wait for every named node to appear in the ROS graph before "
                        "giving up (default 120; 0 = do not wait)")
    p.add_argument("--log-dir", metavar="DIR",
                   help="directory for launch.log (default: a new one under ROS_LOG_DIR)")
    p.add_argument("--wait-ready", action="store_true",
                   help="start the launch in the background and return (exit 0) once it "
                        "prints 'rig ready', with its pid and log file; exit 2 naming what "
                        "did not come up within --up-timeout")
    p.set_defaults(func=run)


def run(args) -> int:
    from rig_nodes.launch import (
        DEFAULT_SIGKILL_TIMEOUT,
        DEFAULT_SIGTERM_TIMEOUT,
        DEFAULT_UP_TIMEOUT,
        Launch,
        parse_launch_arguments,
        read_launch_file,
    )
    from rig_nodes.ros_env import ros_environment
    from rig_nodes.validation import number

    files = [t for t in args.targets if ":=" not in t]
    launch_args = parse_launch_arguments([t for t in args.targets if ":=" in t])
    domain = None if args.domain_id is None else number(
        "--domain-id", args.domain_id, low=0, high=232, integer=True)
    env = ros_environment(domain)
    path = launch_file_path(files, env)
    description = read_launch_file(path, launch_args, environ=env)

    if args.show_args:
        print_arguments(description)
        return 0
    timeouts = {
        "sigterm_timeout": number("--sigterm-timeout", _or(args.sigterm_timeout,
                                  DEFAULT_SIGTERM_TIMEOUT), low=0, high=3600, unit="s"),
        "sigkill_timeout": number("--sigkill-timeout", _or(args.sigkill_timeout,
                                  DEFAULT_SIGKILL_TIMEOUT), low=0, high=3600, unit="s")}
    up_timeout = number("--up-timeout", _or(args.up_timeout, DEFAULT_UP_TIMEOUT), low=0,
                        high=86400, unit="s")
    launch = Launch(description, env=env, log_dir=args.log_dir, **timeouts)
    if args.dry_run:
        return print_commands(launch)
    if args.wait_ready:
        from rig_nodes.cli._background import start_and_wait_ready
        return start_and_wait_ready(_foreground_argv(args), env, up_timeout or
                                    DEFAULT_UP_TIMEOUT, args.log_dir)
    return launch.run(up_timeout=up_timeout or None)


def _foreground_argv(args) -> list[str]:
    """The same launch without --wait-ready: what the background process runs."""
    argv = ["launch"]
    for flag, value in (("--domain-id", args.domain_id), ("--sigterm-timeout",
                        args.sigterm_timeout), ("--sigkill-timeout", args.sigkill_timeout),
                        ("--up-timeout", args.up_timeout), ("--log-dir", args.log_dir)):
        if value is not None:
            argv += [flag, str(value)]
    return argv + list(args.targets)


def launch_file_path(files: list[str], env) -> str:
    from pathlib import Path

    from rig_nodes.launch.packages import find_launch_file
    from rig_nodes.paths import CONFIG_DIR
    if not files:
        return str(CONFIG_DIR / "rig.launch.yaml")
    if len(files) == 1:
        return files[0]
    if len(files) == 2:
        if Path(files[0]).suffix in (".yaml", ".yml"):
            raise RigError(f"launch target {files[1]!r}: after a launch file only name:=value "
                           "arguments may follow")
        try:
            return str(find_launch_file(files[0], files[1], env))
        except ValueError as exc:
            raise RigError(f"rig launch {files[0]} {files[1]}: {exc}") from None
    raise RigError(f"launch targets {files!r}: give FILE or PKG FILE, then name:=value "
                   "arguments")


def print_commands(launch) -> int:
    """The dry run: every process's command line, environment changes, readiness check."""
    env = launch.env
    print(f"# {launch.description.file}: {len(launch.description.processes)} processes, "
          f"ROS_DOMAIN_ID={env.get('ROS_DOMAIN_ID', '(unset: 0)')}, "
          f"ROS_AUTOMATIC_DISCOVERY_RANGE={env.get('ROS_AUTOMATIC_DISCOVERY_RANGE')}")
    for spec, argv in launch.command_lines():
        print(f"[{spec.label}] {shlex.join(argv)}")
        extra = [f"{k}={v}" if v is not None else f"-{k}" for k, v in spec.env.items()]
        fqn = spec.node.fqn if spec.node is not None else None
        notes = [f"from {spec.source}", f"output {spec.output}",
                 f"up when {fqn} is in the graph" if fqn else "not waited for"]
        if extra:
            notes.append("env " + " ".join(extra))
        if spec.on_exit_shutdown:
            notes.append("on_exit shutdown")
        print("    # " + "; ".join(notes))
    problems = launch.description.problems()
    for problem in problems:
        print(f"rig launch: would fail: {problem}", file=sys.stderr)
    return 2 if problems else 0


def print_arguments(description) -> None:
    print(f"Arguments of {description.file}:")
    for arg in description.arguments:
        default = "(required)" if arg.default is None else repr(arg.default)
        print(f"  {arg.name}:={arg.value!r}   default {default}")
        if arg.description:
            print(f"      {arg.description}")
        if arg.choices:
            print(f"      choices: {', '.join(arg.choices)}")


def _or(value, default):
    return default if value is None else value
