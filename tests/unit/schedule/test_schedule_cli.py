"""`rig speed` / `rig schedule` refuse bad arguments before any ROS traffic."""

import pytest

from rig_nodes.cli import main


@pytest.mark.parametrize("argv, fragment", [
    (["speed", "--lp", "nan"], "--lp = nan: must be a finite number"),
    (["speed", "--lp", "3000", "--hp", "inf"], "--hp = inf: must be a finite number"),
    (["speed", "--lp", "-100"], "--lp = -100.0: must be a finite number >= 0 (r/min)"),
    (["speed", "--lp", "3000", "--hp", "4500", "--rate", "0"],
     "--rate = 0.0: must be a finite number > 0 (r/min/s)"),
    (["speed", "--lp", "3000", "--timeout", "0"], "--timeout = 0.0: must be a finite number > 0"),
    (["schedule", "../speed_limits"], "schedule file '../speed_limits': cannot be read"),
    (["schedule", "run up!"], "schedule name = 'run up!': must be a plain name"),
    (["schedule", "--check", "nosuch"], "schedule name = 'nosuch': no such schedule"),
])
def test_bad_arguments_exit_2_with_the_reason(argv, fragment, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"rig {argv[0]}: error: ") and fragment in err


def test_bad_schedule_file_is_refused_locally(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("lp: {start: 300, segments: [{kind: hold, duration: 5}]}\nhp: {ratio: 0}\n")
    assert main(["schedule", str(bad)]) == 2
    assert "hp.ratio = 0: must not be 0" in capsys.readouterr().err


def test_check_prints_the_segments(capsys):
    assert main(["schedule", "--check", "runup"]) == 0
    out = capsys.readouterr().out
    assert "schedule 'runup': OK against the speed limits, 60 s" in out
    assert "2.00 ..    59.00 s  lp.segments[1] (ramp 300 -> 6000 r/min at 100 r/min/s)" in out
