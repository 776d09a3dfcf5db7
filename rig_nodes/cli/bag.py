"""``rig bag info|reindex BAG``: what a bag holds; repair a killed, cut or stale bag."""

from __future__ import annotations

import json
import sys


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "bag", help="describe a bag (info) or repair it (reindex)",
        description="Works on rosbag2 MCAP bags, also damaged ones.")
    actions = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    info = actions.add_parser(
        "info", help="topics, message counts, rates, duration, state",
        description="Counts and times are read from the MCAP file itself. Exit code 0 for a "
                    "readable bag (also one whose recorder was killed), 2 for a damaged or "
                    "unreadable one.")
    info.add_argument("bag", help="bag directory (or .mcap file)")
    info.add_argument("--json", action="store_true", help="print JSON instead of a table")
    info.set_defaults(func=run_info)
    reindex = actions.add_parser(
        "reindex", help="rebuild metadata.yaml; rewrite an unclosed or cut MCAP file",
        description="As `ros2 bag reindex`: an MCAP file without an intact summary "
                    "(recorder killed, file cut, corrupt chunk) is rewritten with everything "
                    "readable and a summary; the original is kept as <name>.orig. "
                    "metadata.yaml is rebuilt from the files. Not for a bag still being "
                    "recorded.")
    reindex.add_argument("bag", help="bag directory")
    reindex.add_argument("--delete-original", action="store_true",
                         help="do not keep the damaged original next to the repaired file")
    reindex.set_defaults(func=run_reindex)


def run_info(args) -> int:
    from rig_nodes.bag.info import bag_info
    try:
        info = bag_info(args.bag)
    except _refusals() as exc:
        return _fail("info", exc)
    if args.json:
        json.dump(info.to_dict(), sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(info.text())
    if info.damaged:
        damage = next(d for d in info.damage if d.kind == "damage")
        print(f"rig bag info: error: bag {args.bag!r} is damaged: {damage}", file=sys.stderr)
        return 2
    return 0


def run_reindex(args) -> int:
    from rig_nodes.bag.reindex import reindex
    try:
        done = reindex(args.bag, keep_original=not args.delete_original)
    except _refusals() as exc:
        return _fail("reindex", exc)
    print(f"{args.bag}:")
    for line in done:
        print(f"  {line}")
    return 0


def _refusals() -> tuple[type[Exception], ...]:
    """Bad input (RigError) and the file system saying no (OSError: permissions, space)."""
    from rig_nodes.errors import RigError
    return RigError, OSError


def _fail(action: str, exc: Exception) -> int:
    text = str(exc) if not isinstance(exc, OSError) else \
        f"{exc.filename or 'bag'}: {exc.strerror or exc}"
    print(f"rig bag {action}: error: {text}", file=sys.stderr)
    return 2
