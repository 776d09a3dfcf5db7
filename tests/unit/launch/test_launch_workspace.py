"""ros_ws/src: what `colcon build` needs from rig_interfaces and rig_bringup, checked here.

colcon itself is not installed; what it relies on is: package.xml files that
catkin_pkg accepts (format 3, a build type), and for the ament_python package
a setup.py/setup.cfg that installs the Python package, the console scripts
into lib/<package>/, the ament index marker and the share/ files. The last
test runs setup.py the way colcon's ament_python build does (egg_info, build,
install into a staging root) and inspects what was installed.
"""

from __future__ import annotations

import configparser
import os
import runpy
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import setuptools
from catkin_pkg.package import parse_package

from rig_nodes.launch.packages import BRINGUP_DIR, bringup_executables
from rig_nodes.paths import CONFIG_DIR, REPO_ROOT

SRC = REPO_ROOT / "ros_ws" / "src"
PACKAGES = {"rig_interfaces": "ament_cmake", "rig_bringup": "ament_python"}
#: The node executables the rig's docs and launch file use.
EXECUTABLES = ["simulator", "speed_command", "analyzer", "recorder", "player", "rerun_bridge"]
#: Order of the leading elements in package format 3 (package_format3.xsd).
HEAD = ["name", "version", "description"]


@pytest.fixture(scope="module")
def setup_kwargs() -> dict:
    """What rig_bringup's setup.py passes to setuptools.setup (run in its directory)."""
    captured: dict = {}
    real, cwd = setuptools.setup, os.getcwd()
    setuptools.setup = lambda **kw: captured.update(kw)
    try:
        os.chdir(BRINGUP_DIR)
        runpy.run_path(str(BRINGUP_DIR / "setup.py"), run_name="__main__")
    finally:
        setuptools.setup = real
        os.chdir(cwd)
    return captured


@pytest.mark.parametrize("name, build_type", PACKAGES.items())
def test_package_xml_is_format_3_and_catkin_pkg_accepts_it(name, build_type):
    path = SRC / name / "package.xml"
    text = path.read_text()
    assert 'href="http://download.ros.org/schema/package_format3.xsd"' in text
    root = ET.fromstring(text)
    assert root.tag == "package" and root.get("format") == "3"
    children = [child.tag for child in root]
    assert children[:3] == HEAD, "name, version, description come first, in this order"
    assert children[-1] == "export", "export comes last"
    assert all(children.count(tag) == 1 for tag in HEAD)
    for maintainer in root.findall("maintainer"):
        assert maintainer.get("email") and maintainer.text.strip()

    package = parse_package(path)
    warnings: list[str] = []
    package.validate(warnings=warnings)
    assert warnings == []
    assert package.name == name == path.parent.name
    assert package.package_format == 3
    assert [e.content for e in package.exports if e.tagname == "build_type"] == [build_type]
    assert package.maintainers and package.licenses


def test_rig_bringup_depends_on_what_its_nodes_import():
    package = parse_package(BRINGUP_DIR / "package.xml")
    depends = {d.name for d in package.exec_depends}
    imported = set()
    for path in (REPO_ROOT / "rig_nodes" / "nodes").glob("*.py"):
        for line in path.read_text().splitlines():
            words = line.split()
            if len(words) >= 2 and words[0] in ("from", "import"):
                top = words[1].split(".")[0]
                if top.endswith(("_msgs", "_srvs", "_interfaces")) or top == "rclpy":
                    imported.add(top)
    assert imported, "the nodes import ROS packages"
    assert imported <= depends, f"missing <exec_depend>: {sorted(imported - depends)}"


def test_setup_metadata_matches_package_xml(setup_kwargs):
    package = parse_package(BRINGUP_DIR / "package.xml")
    assert setup_kwargs["name"] == package.name
    assert setup_kwargs["version"] == package.version


def test_setup_installs_every_rig_nodes_package(setup_kwargs):
    packages = set(setup_kwargs["packages"])
    source = REPO_ROOT / "rig_nodes"
    with_code = {".".join(p.relative_to(REPO_ROOT).parts) for p in [source, *source.rglob("*")]
                 if p.is_dir() and "__pycache__" not in p.parts and any(p.glob("*.py"))}
    assert with_code == packages, "a folder with .py files but no __init__.py is not installed"
    assert {"rig_nodes", "rig_nodes.nodes", "rig_nodes.launch", "rig_nodes.model"} <= packages


def test_setup_installs_launch_config_and_index_files(setup_kwargs):
    data = dict(setup_kwargs["data_files"])
    for sources in data.values():
        for source in sources:
            assert (BRINGUP_DIR / source).is_file(), source
    assert data["share/ament_index/resource_index/packages"] == ["resource/rig_bringup"]
    assert (BRINGUP_DIR / "resource" / "rig_bringup").read_text() == ""
    assert data["share/rig_bringup"] == ["package.xml"]
    assert data["share/rig_bringup/launch"] == ["config/rig.launch.yaml"]
    installed = {Path(target, Path(s).name) for target, sources in data.items()
                 for s in sources if s.startswith("config/")}
    shipped = {p.relative_to(CONFIG_DIR) for p in CONFIG_DIR.rglob("*") if p.is_file()}
    expected = {Path("share/rig_bringup/launch" if p.name.endswith(".launch.yaml") else
                     Path("share/rig_bringup/config", p.parent), p.name) for p in shipped}
    assert installed == expected


def test_symlinks_bring_the_repository_into_the_package():
    for name in ("rig_nodes", "config"):
        link = BRINGUP_DIR / name
        assert link.is_symlink() and not os.path.isabs(os.readlink(link)), \
            f"{link} must be a relative symlink (committed as a git symlink)"
        assert link.resolve() == (REPO_ROOT / name).resolve()


def test_console_scripts_are_the_nodes_and_run_their_main():
    scripts = bringup_executables()
    assert sorted(scripts) == sorted(EXECUTABLES)
    for name, entry in scripts.items():
        assert (entry.module, entry.function) == (f"rig_nodes.nodes.{name}", "main")
    cfg = configparser.ConfigParser()
    cfg.read(BRINGUP_DIR / "setup.cfg")
    # Where ros2 run / ros2 launch look for a package's executables.
    assert cfg.get("develop", "script_dir") == "$base/lib/rig_bringup"
    assert cfg.get("install", "install_scripts") == "$base/lib/rig_bringup"


def test_colcon_style_install_lays_out_the_package(tmp_path):
    """setup.py as colcon's ament_python build runs it, into a staging root."""
    egg = tmp_path / "egg"
    egg.mkdir()
    root, prefix = tmp_path / "root", "/opt/rig"
    before = sorted(p.name for p in BRINGUP_DIR.iterdir())
    subprocess.run(
        [sys.executable, "setup.py", "-q", "egg_info", "--egg-base", str(egg), "build",
         "--build-base", str(tmp_path / "build"), "install", "--root", str(root), "--prefix",
         prefix, "--single-version-externally-managed", "--record", str(tmp_path / "files")],
        cwd=BRINGUP_DIR, check=True, capture_output=True, text=True)
    base = root / prefix.lstrip("/")
    share = base / "share" / "rig_bringup"
    assert (base / "share/ament_index/resource_index/packages/rig_bringup").is_file()
    assert (share / "package.xml").read_text() == (BRINGUP_DIR / "package.xml").read_text()
    assert (share / "launch" / "rig.launch.yaml").read_text() == \
        (CONFIG_DIR / "rig.launch.yaml").read_text()
    for name in ("simulator.yaml", "speed_node.yaml", "rotor.yaml", "schedules/runup.yaml"):
        assert (share / "config" / name).read_text() == (CONFIG_DIR / name).read_text()
    (site,) = base.glob("lib/python3*/site-packages")
    assert (site / "rig_nodes" / "nodes" / "simulator.py").is_file()
    assert (site / "rig_nodes" / "launch" / "frontend.py").is_file()
    for name in EXECUTABLES:
        script = base / "lib" / "rig_bringup" / name
        assert os.access(script, os.X_OK)
        assert f"'console_scripts', '{name}'" in script.read_text()
    # The source folder stays clean (no build/ or *.egg-info next to setup.py).
    assert sorted(p.name for p in BRINGUP_DIR.iterdir()) == before
