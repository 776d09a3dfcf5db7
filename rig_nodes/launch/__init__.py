"""`rig launch`: ros2-launch-compatible YAML launch files and a process manager.

There is no ros2cli/launch here (no wheels), yet the rig's launch file must
also work with ``ros2 launch rig_bringup rig.launch.yaml`` in a full ROS 2
install. So this package reads the same YAML frontend (a faithful subset,
`frontend`), resolves ``pkg``/``exec`` to ``python -m`` modules the way an
install would find them (`packages`), and runs, watches and stops the
processes (`manager`, `process`). Modules:

``yaml_tree``      YAML with the file:line of every value, for error messages
``substitutions``  ``$(var)``, ``$(env)``, ``$(find-pkg-share)``, ... parsed and evaluated
``frontend``       launch actions -> `LaunchDescription` (`read_launch_file`)
``description``    resolved processes, their command lines, parameter rendering
``packages``       find-pkg-share and rig_bringup's executables (its setup.cfg)
``process``        one child: output forwarding, signals, how it ended
``graph``          the ROS-graph check of "up" (the only rclpy import, lazy)
``manager``        `Launch`: start, wait_until_up, supervise, stop, results

Nothing here imports rclpy at import time.
"""

from rig_nodes.launch.description import (
                                          LaunchArgument,
                                          LaunchDescription,
                                          NodeSpec,
                                          ParamFile,
                                          ParamValue,
                                          ProcessSpec,
)
from rig_nodes.launch.frontend import parse_launch_arguments, read_launch_file
from rig_nodes.launch.manager import (
                                          DEFAULT_SIGKILL_TIMEOUT,
                                          DEFAULT_SIGTERM_TIMEOUT,
                                          DEFAULT_UP_TIMEOUT,
                                          Launch,
                                          LaunchError,
)
from rig_nodes.launch.process import ProcessResult

__all__ = [
    "DEFAULT_SIGKILL_TIMEOUT", "DEFAULT_SIGTERM_TIMEOUT", "DEFAULT_UP_TIMEOUT", "Launch",
    "LaunchArgument", "LaunchDescription", "LaunchError", "NodeSpec", "ParamFile",
    "ParamValue", "ProcessResult", "ProcessSpec", "parse_launch_arguments",
    "read_launch_file",
]
