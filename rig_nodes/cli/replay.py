"""``rig replay``: play a bag back onto the ROS graph with its recorded timing."""

from __future__ import annotations

import signal


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "replay", help="republish a bag's messages with the recorded timing",
        description="Publishes the recorded bytes of every (or the selected) topic; gaps "
                    "between messages are divided by --rate. A recorded /clock is replayed "
                    "with the data (sim time consistent with the block stamps); --clock "
                    "makes sure /clock is published, synthesizing it from the log time "
                    "only when the bag has none. A damaged bag plays up to the damage. "
                    "It prints a line starting with 'ready: playing' once its publishers "
                    "exist; Ctrl-C stops it at once (exit 130).")
    p.add_argument("bag", help="bag directory (or .mcap file)")
    p.add_argument("--rate", type=float, default=1.0,
                   help="speed factor, > 0 and <= 1000 (default 1)")
    p.add_argument("--loop", action="store_true", help="start over at the end")
    p.add_argument("--topics", nargs="+", metavar="TOPIC",
                   help="only these topics (full names, as in the bag)")
    p.add_argument("--start", type=float, default=0.0, metavar="S",
                   help="begin S seconds after the bag's first message (0 .. its duration)")
    p.add_argument("--clock", action="store_true", help="publish /clock (see above)")
    p.add_argument("--clock-rate", type=float, default=100.0, metavar="HZ",
                   help="rate of a synthesized /clock, > 0 and <= 10000 (default 100 Hz)")
    p.add_argument("--wait-for-subscribers", type=int, default=0, metavar="N",
                   help="before playing, wait (up to 10 s) until every topic has N "
                        "subscribers (0 .. 1000)")
    p.add_argument("--delay", type=float, default=0.0, metavar="S",
                   help="wait S seconds before the first message (0 .. 3600)")
    p.set_defaults(func=run)


def option(name: str) -> str:
    """The command-line spelling of a player parameter, for error messages."""
    return "--" + name.replace("_", "-")


def run(args) -> int:
    try:
        from rig_nodes.nodes import player
        from rig_nodes.nodes.bag_ros import ros_arguments
        params = {"bag": args.bag, "rate": args.rate, "loop": args.loop, "start": args.start,
                  "clock": args.clock, "clock_rate": args.clock_rate,
                  "wait_for_subscribers": args.wait_for_subscribers, "delay": args.delay}
        if args.topics:
            params["topics"] = args.topics
        return player.main(ros_arguments("rig replay", params), program="rig replay",
                           option=option, exit_by_signal=True)
    except KeyboardInterrupt:   # Ctrl-C before the player took over the signal
        return 128 + signal.SIGINT
