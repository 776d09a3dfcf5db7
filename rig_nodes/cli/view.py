"""``rig view BAG``: a recorded bag -> a rerun .rrd with the rig's blueprint.

Default output: ``<bag>/<bag name>.rrd`` inside the bag directory, beside the
.mcap (``<file>.rrd`` for a bare .mcap file), so a run and its view stay
together; ``-o`` puts it elsewhere.  ``--spawn`` then opens it in the rerun
viewer.  Warnings (damaged bag, undecodable messages, parts without shaft
angles) go to stderr; the conversion carries on past them.
"""

from __future__ import annotations

import sys


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "view", help="turn a bag into a rerun .rrd (probes, orbits, Bode, Campbell, modes)",
        description="Converts the rig topics of a bag (probes, bearing_forces, shaft_block, "
                    "shafts, order_tracks, keyphasor under --namespace) into a rerun recording "
                    "with the rig's default blueprint. Without recorded order tracks, 1x/2x "
                    "orders are computed offline from the probes.")
    p.add_argument("bag", help="bag directory (or .mcap file)")
    p.add_argument("-o", "--output", metavar="OUT.rrd",
                   help="where to write (default: <bag>/<bag name>.rrd)")
    p.add_argument("--spawn", action="store_true", help="open the result in the rerun viewer")
    p.add_argument("--verify", action="store_true",
                   help="check the written file with `rerun rrd verify`")
    p.add_argument("--namespace", default="/rig", help="topic namespace (default /rig)")
    p.add_argument("--config", help="rotor config YAML for the model panels "
                                    "(default: config/rotor.yaml)")
    p.add_argument("--model", default="lumped", help="model for the Campbell/mode panels: "
                                                     "lumped or fe (default lumped)")
    p.add_argument("--no-model", action="store_true",
                   help="leave out the Campbell diagram and mode shapes")
    p.add_argument("--waveform-rate", type=float, metavar="HZ",
                   help="probe/force samples kept per second (default 5000; 0 = all)")
    p.add_argument("--orders", nargs="+", metavar="ORDER",
                   help="orders to track offline (default 1xLP 1xHP 2xLP 2xHP)")
    p.set_defaults(func=run)


def run(args) -> int:
    import subprocess

    from rig_nodes.viz import export_bag, parse_view_options
    from rig_nodes.viz.rrd_read import rerun_cli, verify_rrd
    values = {}
    if args.waveform_rate is not None:
        values["waveform_rate_hz"] = args.waveform_rate
    if args.orders:
        values["orders"] = args.orders
    options = parse_view_options(values)
    if args.spawn:
        require_display("--spawn")        # before the conversion, not after it
    system = None
    if not args.no_model:
        from rig_nodes.cli._common import load_system
        _, system = load_system(args)

    def warn(text: str) -> None:
        print(f"rig view: warning: {text}", file=sys.stderr, flush=True)

    summary = export_bag(args.bag, args.output, namespace=args.namespace, options=options,
                         system=system, warn=warn)
    print(summary.text())
    code = 0
    if args.verify:
        result = verify_rrd(summary.output)
        print(f"rerun rrd verify: {result.output}")
        code = 0 if result.ok else 1
    if args.spawn:
        subprocess.Popen([*rerun_cli(), str(summary.output)], stdin=subprocess.DEVNULL,
                         start_new_session=True)
        print(f"rerun viewer started on {summary.output}")
    return code


def require_display(option: str) -> None:
    """A viewer needs a display: say so instead of a viewer that dies unseen."""
    import os

    from rig_nodes.errors import RigError
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise RigError(f"{option}: no display to open the rerun viewer on (DISPLAY and "
                       "WAYLAND_DISPLAY are unset); leave out --spawn and open the .rrd with "
                       "`rerun FILE.rrd` where there is a display")
