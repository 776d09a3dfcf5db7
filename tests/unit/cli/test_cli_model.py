"""The model commands: JSON contracts, PNG output and error exits."""

import json

import pytest

from rig_nodes.cli import main


def run_json(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_campbell_json_lists_critical_speeds(capsys):
    data = run_json(capsys, "campbell", "--speeds", "60")
    crit = data["critical_speeds"]
    assert {"rpm", "excitation", "whirl", "mode"} <= set(crit[0])
    fwd_lp = [c for c in crit if c["excitation"] == "LP" and c["whirl"] == "forward"]
    assert [round(c["rpm"]) for c in fwd_lp[:2]] == [3528, 4524]
    assert {c["excitation"] for c in crit} == {"LP", "HP"}
    assert {c["whirl"] for c in crit} == {"forward", "backward"}


def test_modal_json_lists_modes(capsys):
    data = run_json(capsys, "modal", "--lp-rpm", "3000", "--modes", "6")
    assert len(data["modes"]) == 6
    assert {"frequency_hz", "whirl", "character"} <= set(data["modes"][0])
    assert data["hp_rpm"] == pytest.approx(4500.0)


def test_unbalance_json_and_plots(capsys, tmp_path):
    png = tmp_path / "bode.png"
    data = run_json(capsys, "unbalance", "--speeds", "50", "--plot", str(png),
                    "--unbalance", "D1:1e-4:0")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert set(data["probes_um"]) == {"1xLP", "1xHP"}
    assert max(data["probes_um"]["1xHP"]["D3_x"]["amplitude_0pk"]) == 0.0   # no HP unbalance
    for cmd in ("campbell", "modal"):
        out = tmp_path / f"{cmd}.png"
        assert main([cmd, "--plot", str(out)]) == 0
        assert out.stat().st_size > 10_000


@pytest.mark.parametrize("argv,msg", [
    (["modal", "--lp-rpm", "nan"], "--lp-rpm = nan"),
    (["campbell", "--speeds", "1"], "--speeds = 1"),
    (["unbalance", "--lp-min", "5000", "--lp-max", "4000"], "--lp-max = 4000.0: must be greater"),
    (["modal", "--model", "magic"], "model = 'magic': allowed"),
    # a negative ratio is a counter-rotating HP (valid); too close to 0 or too far is not
    (["campbell", "--ratio", "-0.05"], "--ratio = -0.05: must be -10..-0.1 or 0.1..10"),
    (["campbell", "--ratio", "-15"], "--ratio = -15.0: must be a finite number >= -10"),
])
def test_bad_arguments_exit_2_with_a_reason(capsys, argv, msg):
    assert main(argv) == 2
    assert msg in capsys.readouterr().err


def test_unbalance_plot_without_json_prints_the_peak_table(capsys, tmp_path):
    # Used to write the PNG and then fail: 'UnbalanceResponse' object has no attribute 'table'.
    png = tmp_path / "bode.png"
    assert main(["unbalance", "--plot", str(png), "--speeds", "400"]) == 0
    out = capsys.readouterr().out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.startswith(f"plot: {png}\n") and "um 0-pk / pk-pk" in out
    row = next(line.split() for line in out.splitlines() if line.split()[:2] == ["D4_x", "1xLP"])
    # The HPT probe peaks at Table 1's first critical speed, 3528 r/min (20 r/min grid).
    assert float(row[4]) == pytest.approx(3528.0, abs=20.0)
    assert float(row[3]) == pytest.approx(2 * float(row[2]), abs=0.01)    # pk-pk = 2 x 0-pk


def test_campbell_below_the_first_critical_says_so(capsys):
    assert main(["campbell", "--lp-max", "2000", "--speeds", "40"]) == 0
    out = capsys.readouterr().out
    # 1xHP at 3000 r/min is 50 Hz, below the first mode (57.8 Hz): no crossing at all.
    assert "no critical speed in range" in out and "reaches 50.0 Hz" in out
