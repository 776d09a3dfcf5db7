"""``rig info BAG [--json]``: what a rig run's bag holds (as ``ros2 bag info``, plus the run)."""

from __future__ import annotations

import json
import sys


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "info", help="a bag's topics, types, counts, sim and wall duration, run, faults, gaps",
        description="As `rig bag info` (topics, types, message counts, rates, state, damage) "
                    "plus the wall-clock duration, the model, rotor config and schedule the "
                    "run was recorded with, the /rig/faults messages if recorded, and gaps in "
                    "the probe stream. Exit code 0 for a readable bag, 2 for a damaged or "
                    "unreadable one.")
    p.add_argument("bag", help="bag directory (or .mcap file)")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=run)


def run(args) -> int:
    from rig_nodes.bag.rig_info import rig_info
    from rig_nodes.cli.bag import _refusals
    try:
        info = rig_info(args.bag)
    except _refusals() as exc:
        text = str(exc) if not isinstance(exc, OSError) else \
            f"{exc.filename or 'bag'}: {exc.strerror or exc}"
        print(f"rig info: error: {text}", file=sys.stderr)
        return 2
    if args.json:
        json.dump(info.to_dict(), sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(info.text())
    if info.bag.damaged:
        damage = next(d for d in info.bag.damage if d.kind == "damage")
        print(f"rig info: error: bag {args.bag!r} is damaged: {damage}", file=sys.stderr)
        return 2
    return 0
