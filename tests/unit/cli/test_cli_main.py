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


def test_a_namespace_rclpy_would_refuse_is_one_line_before_any_ros(capsys):
    for command in (["speed", "--lp", "1000"], ["schedule", "runup"]):
        assert cli.main([*command, "--namespace", "bad ns!"]) == 2
        err = capsys.readouterr().err
        assert err == (f"rig {command[0]}: error: --namespace = 'bad ns!': must be a ROS "
                       "namespace such as /rig (letters, digits and _, parts separated by /)\n")


def test_absurd_view_and_analysis_limits_are_refused():
    import pytest

    from rig_nodes.analysis.bode import operating_range
    from rig_nodes.errors import RigError
    from rig_nodes.viz import parse_view_options
    with pytest.raises(RigError, match=r"operating_range_rpm\[1\] = 1000000000000.0: "
                                       r"must be <= 100000 r/min"):
        operating_range((1000.0, 1e12))
    with pytest.raises(RigError, match=r"waveform_rate_hz = 1000000000000.0: must be a finite "
                                       r"number >= 0 and <= 1e\+06 \(Hz"):
        parse_view_options({"waveform_rate_hz": 1e12})
