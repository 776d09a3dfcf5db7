"""Starting a rig node: rclpy.init and node creation, whose bad input is one line, exit 2.

rcl refuses malformed ``--ros-args`` (a remap rule, a ``-p`` without a value, a
missing or unreadable ``--params-file``) with an RCLError whose text goes on
with C source locations, and logs a line of its own first; an unknown ROS
argument is refused by rclpy.init too. An operator needs one line that
says which argument, not a traceback.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

import rclpy
import rclpy.logging
from rclpy import _rclpy_pybind11 as _rclpy
from rclpy.exceptions import ParameterException

from rig_nodes.errors import RigError

#: Exceptions of a node's start that are the user's input, not a defect.
START_ERRORS = (RigError, ParameterException, _rclpy.RCLError, _rclpy.UnknownROSArgsError)
#: Characters of rcl's message kept (it can quote a whole parameter file).
MAX_ERROR_CHARS = 300


def start_error(exc: BaseException) -> str:
    """The one line for a bad start."""
    text = str(exc)
    if isinstance(exc, _rclpy.RCLError):
        text = text.split(", at /")[0]
    if isinstance(exc, _rclpy.UnknownROSArgsError):
        text = f"unknown ROS arguments {text}"
    text = " ".join(text.split())
    if isinstance(exc, RigError):
        return text           # the rig's own line: bounded where it is made
    return text if len(text) <= MAX_ERROR_CHARS else text[:MAX_ERROR_CHARS - 3] + "..."


def init(program: str, argv: list[str] | None, **options: Any) -> bool:
    """rclpy.init(args=argv, **options); False (after one line on stderr) if rcl refuses
    the arguments."""
    rclpy.logging.set_logger_level("rcl", rclpy.logging.LoggingSeverity.FATAL)
    try:
        rclpy.init(args=sys.argv if argv is None else argv, **options)
    except (_rclpy.RCLError, _rclpy.UnknownROSArgsError) as exc:
        print(f"{program}: error: {start_error(exc)}", file=sys.stderr, flush=True)
        return False
    finally:
        rclpy.logging.set_logger_level("rcl", rclpy.logging.LoggingSeverity.UNSET)
    return True


def make_node(program: str, factory: Callable[[], Any]) -> Any | None:
    """factory(); None (after one line on stderr) when the start's input is bad."""
    try:
        return factory()
    except START_ERRORS as exc:
        print(f"{program}: error: {start_error(exc)}", file=sys.stderr, flush=True)
        return None
