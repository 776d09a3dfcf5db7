"""``rig record``: record topics into a rosbag2-layout MCAP bag until Ctrl-C."""

from __future__ import annotations

import signal


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "record", help="record topics into a bag (MCAP, rosbag2 layout) until Ctrl-C",
        description="Runs the recorder node in the foreground; it prints a line starting "
                    "with 'ready: recording' once it is subscribed. Ctrl-C (or SIGTERM) "
                    "closes the bag whole and exits with 130 (143); a killed recorder loses "
                    "at most ~0.5 s, and `rig replay`, `ros2 bag` and rosbags still read "
                    "the bag (`rig bag reindex` gives it a summary).")
    p.add_argument("-o", "--output", help="bag directory to create (default: "
                                          "bags/rig_<date>-<time> in the repository)")
    p.add_argument("--topics", nargs="+", metavar="TOPIC",
                   help="full topic names to record (default: all topics: the rig's from "
                        "the start, others as they appear)")
    p.add_argument("--use-sim-time", action="store_true",
                   help="stamp the bag in sim time (log time = /clock at receipt), for a rig "
                        "running on sim time (batch runs)")
    p.add_argument("--compression", choices=("none", "lz4", "zstd"), default="none",
                   help="MCAP chunk compression (default none: block data barely "
                        "compresses and compression halves the recorder's throughput)")
    p.set_defaults(func=run)


def option(name: str) -> str:
    """The command-line spelling of a recorder parameter, for error messages."""
    return "--" + name.replace("_", "-")


def run(args) -> int:
    try:
        from rig_nodes.nodes import recorder
        from rig_nodes.nodes.bag_ros import ros_arguments
        params = {"compression": args.compression, "use_sim_time": args.use_sim_time}
        if args.output:
            params["output"] = args.output
        if args.topics:
            params["topics"] = args.topics
        return recorder.main(ros_arguments("rig record", params), program="rig record",
                             option=option, exit_by_signal=True)
    except KeyboardInterrupt:   # Ctrl-C before the recorder took over the signal: no bag yet
        return 128 + signal.SIGINT
