"""rig_nodes.ros_env: the environment ROS processes of the rig get (no ROS import here)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from rig_nodes import ros_env
from rig_nodes.errors import ConfigError
from rig_nodes.ros_env import ensure_ros_environment, ros_environment, venv_python


@pytest.fixture
def home(tmp_path) -> dict[str, str]:
    return {"HOME": str(tmp_path / "home"), "PATH": "/usr/bin"}


def test_module_imports_no_ros():
    """It must run before rclpy is imported (and in processes that never import it)."""
    code = "import sys, rig_nodes.ros_env; print(sorted(m for m in sys.modules if 'rcl' in m))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


def test_prefix_first_existing_paths_kept_once(home):
    prefix = str(ros_env.ros_prefix())
    env = ros_environment(base={**home, "AMENT_PREFIX_PATH": f"/opt/other{os.pathsep}{prefix}"})
    assert env["AMENT_PREFIX_PATH"].split(os.pathsep) == [prefix, "/opt/other"]
    again = ros_environment(base=env)
    assert again["AMENT_PREFIX_PATH"] == env["AMENT_PREFIX_PATH"]


def test_prefix_is_the_venv_holding_the_ament_index():
    prefix = ros_env.ros_prefix()
    assert (prefix / "share" / "ament_index").is_dir()
    assert prefix == Path(sys.prefix)      # the tests run with the venv's interpreter
    assert venv_python() == sys.executable


def test_discovery_stays_local_unless_the_caller_chose(home):
    assert ros_environment(base=home)["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    chosen = {**home, "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}
    assert ros_environment(base=chosen)["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"


def test_domain_id_only_when_given_and_checked(home):
    assert "ROS_DOMAIN_ID" not in ros_environment(base=home)
    assert ros_environment(0, base=home)["ROS_DOMAIN_ID"] == "0"
    assert ros_environment(232, base={**home, "ROS_DOMAIN_ID": "7"})["ROS_DOMAIN_ID"] == "232"
    for bad in (-1, 233, 1.5, float("nan"), True, "5"):
        with pytest.raises(ConfigError, match=r"ROS_DOMAIN_ID = .*integer >= 0 and <= 232"):
            ros_environment(bad, base=home)


def test_log_dir_under_home_else_temp_and_explicit_kept(home, tmp_path, monkeypatch):
    env = ros_environment(base=home)
    assert env["ROS_LOG_DIR"] == str(Path(home["HOME"]) / ".ros" / "log")
    assert Path(env["ROS_LOG_DIR"]).is_dir()

    monkeypatch.setattr(ros_env.tempfile, "gettempdir", lambda: str(tmp_path / "tmp"))
    no_home = ros_environment(base={"PATH": "/usr/bin"})
    assert no_home["ROS_LOG_DIR"] == str(tmp_path / "tmp" / f"rig-ros-log-{os.getuid()}")
    assert Path(no_home["ROS_LOG_DIR"]).is_dir()

    unwritable = tmp_path / "ro-home"
    unwritable.mkdir(mode=0o500)
    if os.access(unwritable, os.W_OK):     # root ignores permission bits
        (unwritable / ".ros").write_text("a file where the directory should be")
    falls_back = ros_environment(base={"HOME": str(unwritable)})
    assert falls_back["ROS_LOG_DIR"] == no_home["ROS_LOG_DIR"]

    explicit = ros_environment(base={**home, "ROS_LOG_DIR": "/var/log/rig"})
    assert explicit["ROS_LOG_DIR"] == "/var/log/rig"


def test_unbuffered_and_base_left_untouched(home):
    base = dict(home)
    env = ros_environment(3, base=base)
    assert env["PYTHONUNBUFFERED"] == "1"
    assert base == home
    assert {k: env[k] for k in home} == home


def test_ensure_sets_this_process_and_is_idempotent(monkeypatch, tmp_path):
    monkeypatch.setattr(os, "environ", os.environ.copy())   # os._Environ copy: a plain dict
    monkeypatch.setitem(os.environ, "HOME", str(tmp_path))
    monkeypatch.delitem(os.environ, "ROS_LOG_DIR", raising=False)
    ensure_ros_environment(42)
    first = dict(os.environ)
    ensure_ros_environment(42)
    assert dict(os.environ) == first
    assert first["ROS_DOMAIN_ID"] == "42"
    assert first["AMENT_PREFIX_PATH"].split(os.pathsep)[0] == str(ros_env.ros_prefix())
    assert first["ROS_LOG_DIR"] == str(tmp_path / ".ros" / "log")
