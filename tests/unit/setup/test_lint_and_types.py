"""The code passes the project's linters, as CI runs them (`./rig test` is CI): ruff
with the rules of pyproject.toml over the repository, and mypy over the files its
[tool.mypy] section names (the contract, the node runtime, the numerical cores).

Formatting is not checked: the code keeps its hand-aligned continuation lines (the
matrix and parameter tables read better so); ruff format would rewrite most files.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from rig_nodes.paths import REPO_ROOT

BIN = Path(sys.executable).parent


def run_tool(*argv: str) -> subprocess.CompletedProcess:
    tool = BIN / argv[0]
    if not tool.exists():
        pytest.fail(f"{tool} is missing: it is installed with the project's test extras")
    return subprocess.run([str(tool), *argv[1:]], cwd=REPO_ROOT, capture_output=True,
                          text=True, timeout=600, stdin=subprocess.DEVNULL)


def test_ruff_check_passes():
    done = run_tool("ruff", "check", "--no-cache", ".")
    assert done.returncode == 0, done.stdout + done.stderr


def test_mypy_passes_on_the_typed_modules():
    done = run_tool("mypy", "--no-incremental")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Success" in done.stdout
