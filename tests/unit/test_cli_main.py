"""The `rig` entry point's own endings: Ctrl-C before a command runs, a closed pipe."""

from __future__ import annotations

import subprocess
import sys

import rig_nodes.cli as cli


def test_ctrl_c_before_any_command_runs_is_one_line_and_130(monkeypatch, capsys):
    def interrupted():          # what a Ctrl-C during the imports of the commands does
        raise KeyboardInterrupt
    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert cli.main(["modal"]) == 130
    assert capsys.readouterr().err == "rig: interrupted\n"


def test_a_reader_that_closes_the_pipe_ends_the_command_quietly():
    # `rig modal --json | head -0`: the reader is gone before the first write.
    proc = subprocess.Popen([sys.executable, "-c", "import sys; from rig_nodes.cli import main;"
                             " sys.exit(main(['modal', '--json']))"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141            # 128 + SIGPIPE, as a shell reports it
    assert "Traceback" not in err and "BrokenPipeError" not in err, err
