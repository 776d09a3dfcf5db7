"""Fixtures of the tests that start ROS 2 processes: see tests/ros_processes.py (shared
with tests/operator)."""

from ros_processes import *  # noqa: F401,F403
