"""The operator scenarios start the rig and the CLI as processes: the fixtures of
tests/ros_processes.py."""

from ros_processes import *  # noqa: F401,F403
