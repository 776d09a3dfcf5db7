"""Bad configs and bad options of the model commands: exit 2 with one line naming the
field, the value and what is allowed; never a traceback, never a hang.

A representative part runs the real `rig` as a process (`rig modal --config BAD.yaml`);
the full option corpus goes through `rig_nodes.cli.main` in this process (fast). The
full config corpus is test_rotor_config_ranges.py (the loader directly).
"""

import subprocess
import sys
from pathlib import Path

import pytest

from rig_nodes.cli import main
from rig_nodes.paths import DEFAULT_ROTOR_CONFIG

RIG = str(Path(sys.executable).parent / "rig")
TEXT = DEFAULT_ROTOR_CONFIG.read_text()


def edited(old, new):
    assert old in TEXT
    return TEXT.replace(old, new, 1).encode()


def scaled_stiff_light() -> bytes:
    """Every stiffness x 40, every mass and inertia x 1e-3: each value in range, the
    first mode at 11.6 kHz (200 x the default's 57.8 Hz)."""
    import re
    text = TEXT

    def times(factor, units):
        nonlocal text
        def sub(m):
            return f"value: {float(m[1]) * factor!r}, unit: {m[2]}"
        text = re.sub(r"value: ([0-9.e+-]+), unit: (" + units + r")(?=,)", sub, text)
    times(1e-3, r'kg|"kg\*m\^2"')
    times(40.0, r'N/m|"N\*m/rad"|"N\*m\^2"')
    return text.encode()


CONFIGS = {
    "binary": (bytes(range(256)) * 40, "binary data"),
    "empty": (b"", "empty; expected the sections"),
    "huge": (TEXT.encode() + b"#" * (5 << 20) + b"\n", "larger than 1024 KiB"),
    "latin-1": (TEXT.replace("Plausibility", "Plausibilit\u00e4t").encode(
        "latin-1", errors="replace"), "not UTF-8 text"),
    "list": (b"- discs\n- supports\n", "must be a mapping of the sections"),
    "stiffness 1e300": (edited("value: 2.0e8, unit: N/m", "value: 1.0e300, unit: N/m"),
                        "supports.B1.ky.value = 1e+300: must be a finite number >= 1000 and "
                        "<= 1e+10 (N/m)"),
    "mass 1e300": (edited("value: 12.0, unit: kg", "value: 1.0e300, unit: kg"),
                   "discs.D1.mass.value = 1e+300: must be a finite number >= 0.001 and <= "
                   "10000 (kg)"),
    "mass negative": (edited("value: 12.0, unit: kg", "value: -12.0, unit: kg"),
                      "discs.D1.mass.value = -12.0"),
    "stiffness nan": (edited("value: 1.39208e6, unit: N/m", "value: .nan, unit: N/m"),
                      "supports.B3.ky.value = nan"),
    "damping text": (edited('cy: {value: 200.0', 'cy: {value: "soft"'),
                     "supports.B1.cy.value = 'soft'"),
    "wrong unit": (edited('EI: {value: 8.0e3, unit: "N*m^2"', 'EI: {value: 8.0e3, unit: "N*mm^2"'),
                   "flexible_shafts.lpt_shaft.EI.unit = 'N*mm^2': must be 'N*m^2'"),
    "unknown key": (edited("    mass: {value: 12.0", "    masss: {value: 12.0"),
                    "discs.D1.masss: unknown key"),
    "missing key": (edited("    kz: {value: 2.8e5, unit: N/m, meaning: \"B2 stiffness in z\"}\n",
                           ""), "supports.B2.kz: missing key"),
    "absurd modes": (scaled_stiff_light(), "lowest natural frequency is 1.156e+04 Hz"),
}
COMMANDS = {"modal": ["modal"], "campbell": ["campbell", "--speeds", "20"],
            "unbalance": ["unbalance", "--speeds", "20"], "calibrate": ["calibrate"],
            "validate": ["validate"]}
# Every config through `rig modal`; every command with the two that used to crash
# (IndexError in campbell.py, 150-digit frequencies) and a binary file.
CASES = ([("modal", name) for name in CONFIGS]
         + [(cmd, name) for cmd in COMMANDS if cmd != "modal"
            for name in ("stiffness 1e300", "mass 1e300", "binary", "absurd modes")])


def one_error_line(proc, command, expected):
    assert proc.returncode == 2, (proc.returncode, proc.stdout[-500:], proc.stderr[-2000:])
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"rig {command}: error: "), proc.stderr
    assert expected in lines[0]


@pytest.mark.parametrize("command,name", CASES)
def test_bad_config_files_as_processes(tmp_path, command, name):
    content, expected = CONFIGS[name]
    bad = tmp_path / "BAD.yaml"
    bad.write_bytes(content)
    argv = [*COMMANDS[command], "--config", str(bad)]
    if command == "validate":
        argv += ["--output", str(tmp_path / "val")]
    proc = subprocess.run([RIG, *argv], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)
    one_error_line(proc, command, expected)
    assert str(bad) in proc.stderr or name == "absurd modes"


def test_a_directory_as_config(tmp_path):
    proc = subprocess.run([RIG, "modal", "--config", str(tmp_path)], capture_output=True,
                          text=True, timeout=300)
    one_error_line(proc, "modal", "not a regular file")


@pytest.mark.parametrize("argv,expected", [
    (["campbell", "--speeds", "1e9"],
     "--speeds = 1000000000.0: must be an integer >= 2 and <= 2000"),
    (["unbalance", "--speeds", "1e9"], "--speeds = 1000000000.0: must be an integer >= 1 and "
                                       "<= 10000"),
    (["modal", "--lp-rpm", "1e9"], "--lp-rpm = 1000000000.0: must be a finite number >= 0 "
                                   "and <= 100000 (r/min)"),
    (["unbalance", "--unbalance", "D2:1e300:0"], "--unbalance amount = 1e+300"),
    (["calibrate", "--targets", "1e9"], "--targets = 1000000000.0"),
])
def test_bad_options_as_processes(tmp_path, argv, expected):
    proc = subprocess.run([RIG, *argv], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)
    one_error_line(proc, argv[0], expected)


@pytest.mark.parametrize("argv,expected", [
    (["modal", "--lp-rpm", "inf"], "--lp-rpm = inf"),
    (["modal", "--lp-rpm", "-1"], "--lp-rpm = -1.0: must be a finite number >= 0"),
    (["modal", "--hp-rpm", "1e6"], "--hp-rpm = 1000000.0: must be a finite number >= -100000 and "
                                   "<= 100000 (r/min)"),
    (["modal", "--lp-rpm", "90000"], "(the HP speed) = 135000.0: must be"),
    (["modal", "--modes", "0"], "--modes = 0.0: must be an integer >= 1 and <= 16"),
    (["modal", "--modes", "1e9"], "--modes = 1000000000.0: must be an integer >= 1 and <= 16"),
    (["modal", "--modes", "2.5"], "--modes = 2.5: must be an integer"),
    (["modal", "--ratio", "0"], "--ratio = 0.0: must be -10..-0.1 or 0.1..10 (HP/LP"),
    (["modal", "--ratio", "nan"], "--ratio = nan"),
    (["campbell", "--ratio", "1e9"], "--ratio = 1000000000.0"),
    (["campbell", "--speeds", "1"], "--speeds = 1.0: must be an integer >= 2"),
    (["campbell", "--modes", "1e9"], "--modes = 1000000000.0: must be an integer >= 1 and "
                                     "<= 16"),
    (["campbell", "--model", "fe", "--modes", "33"], "--modes = 33.0: must be an integer >= 1 "
                                                     "and <= 32"),
    (["campbell", "--harmonics", "0"], "--harmonics = 0.0: must be an integer >= 1 and <= 20"),
    (["campbell", "--harmonics", "21"], "--harmonics = 21.0"),
    (["campbell", "--harmonics", "1", "1"], "--harmonics = [1, 1]: each harmonic once"),
    (["campbell", "--lp-max", "0"], "--lp-max = 0.0: must be a finite number >= 1"),
    (["campbell", "--lp-max", "1e9"], "--lp-max = 1000000000.0"),
    (["unbalance", "--lp-min", "-5"], "--lp-min = -5.0"),
    (["unbalance", "--lp-min", "5000", "--lp-max", "4000"], "--lp-max = 4000.0: must be greater"),
    (["unbalance", "--speeds", "0"], "--speeds = 0.0: must be an integer >= 1"),
    (["unbalance", "--unbalance", "D9:1e-4"], "--unbalance disc = 'D9': must be one of"),
    (["unbalance", "--unbalance", "D2:abc"], "amount and phase must be numbers"),
    (["unbalance", "--unbalance", "D2"], "must be DISC:AMOUNT_KG_M[:PHASE_DEG]"),
    (["unbalance", "--unbalance", "D2:nan"], "--unbalance amount = nan"),
    (["unbalance", "--unbalance", "D2:-1e-4"], "--unbalance amount = -0.0001"),
    (["unbalance", "--unbalance", "D2:1e-4:720"], "--unbalance phase = 720.0: must be a "
                                                  "finite number >= -360 and <= 360 (deg)"),
    # 0.2 kg*m on the 10 kg LPT disc is an eccentricity of 20 mm (> 10 mm).
    (["unbalance", "--unbalance", "D2:0.2"], "--unbalance amount = 0.2: is an eccentricity "
                                             "U/m = 0.02 m of the 10 kg disc D2"),
    (["unbalance", "--plot", "bode.txt"], "--plot = 'bode.txt': must be a .png file name"),
    (["modal", "--plot", "no/such/folder/modes.png"], "its folder 'no/such/folder' does not "
                                                      "exist"),
    (["calibrate", "--targets", "4524", "3528"], "must be ascending"),
    (["calibrate", "--targets", "3528", "3528"], "must be ascending"),
    (["calibrate", "--targets", "0"], "--targets = 0.0: must be a finite number >= 1"),
    (["calibrate", "--targets", "3000", "4000", "--params", "B3"],
     "need at least one distinct parameter per target"),
    (["calibrate", "--output", "no/such/folder/cal.yaml"], "does not exist"),
])
def test_bad_options(capsys, tmp_path, monkeypatch, argv, expected):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"rig {argv[0]}: error: ") and expected in err, err
    assert err.count("\n") == 1
    assert not any(tmp_path.iterdir())                 # refused before writing anything


def test_a_plot_path_that_is_a_folder_and_a_report_path_that_is_a_file(capsys, tmp_path):
    folder = tmp_path / "x.png"
    folder.mkdir()
    assert main(["modal", "--plot", str(folder)]) == 2
    assert "is a folder; give a file name" in capsys.readouterr().err
    report = tmp_path / "report"
    report.write_text("")
    assert main(["validate", "--output", str(report)]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err


def test_a_word_where_a_number_belongs_is_an_argparse_error(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["campbell", "--speeds", "many"])
    assert stop.value.code == 2
    assert "argument --speeds: 'many' is not a number" in capsys.readouterr().err
