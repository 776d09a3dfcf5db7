"""Environment for ROS 2 processes of the rig (this process and the ones it starts).

The ROS 2 Jazzy PyPI wheels live in the project's venv, not in /opt/ros, so no
`setup.bash` is sourced. What a sourced workspace would provide is set here:

* ``AMENT_PREFIX_PATH`` -- the venv prefix, so the ament index (message
  packages, type supports, rig_interfaces) is found;
* ``ROS_LOG_DIR`` -- rclpy refuses to start without HOME or ROS_LOG_DIR;
* ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` -- DDS traffic stays on this
  machine unless the caller's environment explicitly says otherwise;
* ``ROS_DOMAIN_ID`` -- only when asked for (tests give each run its own);
* ``FASTRTPS_DEFAULT_PROFILES_FILE`` -- config/fastdds.xml (short heartbeat
  period, so reliable publishers can wait for acknowledgements), unless set;
* ``PYTHONUNBUFFERED=1`` -- child logs reach their files as they happen.

``LD_LIBRARY_PATH`` is not handled here: the venv's ros_wheels_bootstrapper
re-executes every interpreter of the venv once with it set.

This module imports no ROS module, so it can run before rclpy is imported.
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Mapping
from pathlib import Path

from rig_nodes.paths import REPO_ROOT
from rig_nodes.validation import number

FASTDDS_PROFILE = REPO_ROOT / "config" / "fastdds.xml"

#: Domain IDs that map to valid DDS ports on Linux (ROS 2 "domain ID" docs: 0-101, 215-232).
MAX_DOMAIN_ID = 232


def ros_prefix() -> Path:
    """The install prefix holding the ROS wheels and rig_interfaces.

    The running interpreter's prefix when it has an ament index (the normal
    case: everything runs with the venv's python), else the repository's
    ``.venv`` if that has one, else the running prefix anyway.
    """
    for prefix in (Path(sys.prefix), REPO_ROOT / ".venv"):
        if (prefix / "share" / "ament_index").is_dir():
            return prefix
    return Path(sys.prefix)


def venv_python() -> str:
    """Interpreter to start rig nodes with (it must see rclpy and rig_interfaces)."""
    prefix = ros_prefix()
    if prefix == Path(sys.prefix):
        return sys.executable
    return str(prefix / "bin" / "python")


def default_log_dir(base: Mapping[str, str]) -> Path:
    """``~/.ros/log`` when HOME is set and writable, otherwise a per-user temp dir."""
    home = base.get("HOME")
    if home:
        candidate = Path(home) / ".ros" / "log"
        if _writable_dir(candidate):
            return candidate
    candidate = Path(tempfile.gettempdir()) / f"rig-ros-log-{os.getuid()}"
    if _writable_dir(candidate):
        return candidate
    raise OSError(f"ROS_LOG_DIR: no writable log directory ({candidate} is not writable)")


def ros_environment(domain_id: int | None = None,
                    base: Mapping[str, str] | None = None) -> dict[str, str]:
    """A copy of ``base`` (default: os.environ) completed for running ROS 2 processes.

    Variables the caller set explicitly in ``base`` win, except
    ``AMENT_PREFIX_PATH``, which always gets the ROS prefix in front (kept
    once), and ``ROS_DOMAIN_ID``, which ``domain_id`` overrides when given.
    """
    env = dict(os.environ if base is None else base)

    prefix = str(ros_prefix())
    ament = [p for p in env.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p and p != prefix]
    env["AMENT_PREFIX_PATH"] = os.pathsep.join([prefix, *ament])

    if not env.get("ROS_LOG_DIR"):
        env["ROS_LOG_DIR"] = str(default_log_dir(env))
    # Explicitly set (even to another value such as SUBNET) means the caller decided.
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(
            number("ROS_DOMAIN_ID", domain_id, low=0, high=MAX_DOMAIN_ID, integer=True))
    # Fast DDS profile of the rig (heartbeat period: see config/fastdds.xml).
    profiles = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
    if not any(env.get(name) for name in profiles):
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(FASTDDS_PROFILE)
    env["PYTHONUNBUFFERED"] = "1"
    return env


def ensure_ros_environment(domain_id: int | None = None) -> None:
    """Apply `ros_environment` to os.environ of this process (idempotent).

    Call it before ``import rclpy`` / ``rclpy.init``: the domain ID and log
    directory are read at init, and the ament prefix when type supports load.
    """
    env = ros_environment(domain_id, base=os.environ)
    for key, value in env.items():
        if os.environ.get(key) != value:
            os.environ[key] = value


def _writable_dir(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(path, os.W_OK | os.X_OK)
