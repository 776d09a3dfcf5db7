"""The rig's ROS 2 nodes (thin: the work is in the ROS-free cores).

Importing this package comes first when a node starts (``python -m
rig_nodes.nodes.<name>``), before rclpy, numpy or numba, which take a second or
more to import. A Ctrl-C in that time (the launcher stops a rig that is still
starting) would end in a KeyboardInterrupt traceback from deep inside some
import; until the node installs its own handling (rclpy's or
`bag_ros.StopSignal`), SIGINT ends the process quietly with the shell's status.
"""

import signal
import sys


def _stop_while_starting(signum, frame):
    sys.stderr.write(f"stopped by {signal.Signals(signum).name} while starting\n")
    raise SystemExit(128 + signum)


if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
    signal.signal(signal.SIGINT, _stop_while_starting)
