"""Bad commands, schedules and limit files: each rejected with a message naming
the field, the value and what is allowed; the setpoint never moves."""

import math

import pytest

from rig_nodes.errors import ConfigError
from rig_nodes.paths import SCHEDULES_DIR
from rig_nodes.schedule import REJECTED, limits_from_mapping, load_schedule, parse_schedule

RPM = 2 * math.pi / 60
RUNUP = "lp: {{start: 300, segments: [{{kind: ramp, to: 6000, rate: 100}}]}}\nhp: {hp}\n"




BAD_COMMANDS = [
    ([math.nan], ["speed command [nan]: rejected", "data[0] (lp) = nan",
                  "must be a finite number >= 0 (r/min)"]),
    ([3000.0, math.inf], ["data[1] (hp) = inf", "must be a finite number (r/min)"]),
    ([-100.0], ["data[0] (lp) = -100.0", ">= 0 (r/min)"]),
    ([7000.0, 9000.0], ["lp speed 7000 r/min exceeds speed limit lp.max_speed_rpm = 6600 r/min"]),
    ([3000.0, 10500.0], ["hp speed 10500 r/min exceeds speed limit hp.max_speed_rpm = 9900"]),
    ([3000.0, 4500.0, 500.0], ["lp rate 500 r/min/s exceeds speed limit "
                               "lp.max_acceleration_rpm_s = 300 r/min/s"]),
    # LP +100 r/min at 300 r/min/s takes 1/3 s; HP +3000 r/min in step is 9000 r/min/s
    ([2100.0, 6000.0, 300.0], ["hp rate 9000 r/min/s exceeds speed limit "
                               "hp.max_acceleration_rpm_s = 450 r/min/s"]),
    ([3500.0], ["lp ends at 3500 r/min inside forbidden band [3350, 3705] r/min",
                "the final speed is held"]),
    ([4000.0, 6000.0, 20.0], ["lp crosses at 20 r/min/s inside forbidden band [3350, 3705]",
                              ">= 50 r/min/s"]),
    ([3000.0, 4500.0, 0.0], ["data[2] (rate) = 0.0", "must be a finite number > 0 (r/min/s)"]),
    # Already at LP 2000 / HP 3000: nothing to ramp, the absurd rate is refused all the same.
    ([2000.0, 3000.0, 1e12], ["data[2] (rate) = 1000000000000.0", "must be <= 300 r/min/s"]),
    ([1.0, 2.0, 3.0, 4.0], ["data has 4 elements", "[lp, hp, rate r/min/s]"]),
    ([], ["data has 0 elements"]),
]


@pytest.mark.parametrize("data, fragments", BAD_COMMANDS)
def test_bad_command_rejected_and_setpoint_kept(settled, data, fragments):
    before = settled.update(100.0)
    out = settled.command(data, now=100.0)
    assert not out.accepted and out.state.state == REJECTED
    for f in fragments:
        assert f in out.message
    assert settled.update(200.0) == before          # the last valid setpoint stays
    assert settled.state().message == out.message


BAD_SCHEDULES = [
    (RUNUP.format(hp="{ratio: 0}"), ["hp.ratio = 0", "must not be 0"]),
    # A counter-rotating schedule is valid, but not from a rig whose HP turns forward.
    (RUNUP.format(hp="{ratio: -1.5}"), ["hp speed changes sign", "the HP spool turns one way"]),
    (RUNUP.format(hp="{ratio: -11}"), ["hp.ratio = -11", ">= -10 and <= 10"]),
    (RUNUP.format(hp="{ratio: 2.0}"),
     ["hp (= 2 x lp, lp.segments[0]: ramp 300 -> 6000 r/min at 100 r/min/s)",
      "hp speed 12000 r/min exceeds speed limit hp.max_speed_rpm = 9900 r/min"]),
    (RUNUP.format(hp="{ratio: 1.5, table: [[0, 0], [6000, 9000]]}"),
     ["hp: has ratio, table; give exactly one of ratio"]),
    (RUNUP.format(hp="{table: [[0, 0], [3000, 4500]]}"),
     ["hp.table covers LP 0..3000 r/min, but the LP schedule reaches 6000 r/min at t = 57 s"]),
    (RUNUP.format(hp="{table: [[0, 0], [3000, 4500], [2000, 9000]]}"),
     ["hp.table[2][0] = 2000", "must be a finite number > 3000 (r/min; LP strictly increasing)"]),
    ("lp: {start: 300, segments: [{kind: ramp, to: 6000, rat: 100}]}\nhp: {ratio: 1.5}",
     ["lp.segments[0].rat: unknown key; allowed keys here: kind, to, rate, duration"]),
    ("lp: {start: 300, segments: []}\nhp: {ratio: 1.5}\nspeed: 3",
     ["speed: unknown key; allowed keys here: lp, hp, name, description"]),
    ("lp: {start: 300, segments: [{kind: ramp, to: 3500, rate: 100}, "
     "{kind: hold, duration: 10}, {kind: ramp, to: 300, rate: 100}]}\nhp: {ratio: 1.5}",
     ["lp.segments[1] (hold 3500 r/min for 10 s), t = 32..42 s",
      "lp dwells at 3500 r/min inside forbidden band [3350, 3705] r/min",
      "ramps must cross it at >= 50 r/min/s"]),
    ("lp: {start: 3000, segments: [{kind: steps, speeds: [4000, 4500], dwell: 5, rate: 100}]}\n"
     "hp: {ratio: 1.5}",
     ["lp.segments[0].speeds[1] (dwell 4500 r/min for 5 s)", "inside forbidden band [4295, 4750]"]),
    ("lp: {start: 300, segments: [{kind: ramp, to: 6000, rate: 400}]}\nhp: {ratio: 1.5}",
     ["lp rate 400 r/min/s exceeds speed limit lp.max_acceleration_rpm_s = 300 r/min/s"]),
    ("lp: {start: 300, segments: [{kind: ramp, to: 9000, rate: 100}]}\nhp: {ratio: 1.0}",
     ["lp speed 9000 r/min exceeds speed limit lp.max_speed_rpm = 6600 r/min"]),
    ("lp:\n  segments:\n  - kind: table\n    points: [[0, 300], [10, 1000], [5, 2000]]\n"
     "hp: {ratio: 1.5}",
     ["lp.segments[0].points[2][0] = 5", "must be a finite number > 10 (s; times must increase "
                                         "strictly)"]),
    ("lp:\n  segments:\n  - kind: table\n    points: [[1, 300], [10, 1000]]\nhp: {ratio: 1.5}",
     ["lp.segments[0].points[0][0] = 1", "a table starts at time 0"]),
    ("lp: {start: 300, segments: [{kind: ramp, to: 1000, rate: 100, duration: 7}]}\n"
     "hp: {ratio: 1.5}", ["lp.segments[0]: give exactly one of rate (r/min/s) or duration (s)"]),
    ("lp: {start: 300, segments: [{kind: hold, duration: 5, speed: 1000}]}\nhp: {ratio: 1.5}",
     ["lp.segments[0].speed = 1000", "must equal the speed reached at this point, 300 r/min"]),
    ("lp: {start: 300, segments: [{kind: ramp, to: 300, rate: 100}]}\nhp: {ratio: 1.5}",
     ["lp.segments[0].to = 300", "must differ from the speed at the start of the ramp"]),
    ("lp: {start: 300, segments: [{kind: jump, to: 1000}]}\nhp: {ratio: 1.5}",
     ["lp.segments[0].kind = 'jump': must be one of hold, ramp, steps, table, sequence"]),
    ("lp: {segments: [{kind: ramp, to: 1000, rate: 100}]}\nhp: {ratio: 1.5}",
     ["lp.segments[0]: a ramp cannot open a track whose start speed is unknown"]),
    ("lp: {start: .nan, segments: [{kind: hold, duration: 1}]}\nhp: {ratio: 1.5}",
     ["lp.start = nan", "must be a finite number >= 0 (r/min)"]),
    ("lp: {start: 300, segments: [{kind: hold, duration: -1}]}\nhp: {ratio: 1.5}",
     ["lp.segments[0].duration = -1", "must be a finite number > 0 (s)"]),
    ("lp: {start: 300, segments: [{kind: sequence, repeat: 0, segments: []}]}\nhp: {ratio: 1.5}",
     ["lp.segments[0].repeat = 0", "must be an integer >= 1"]),
    ("lp: {start: 300, segments: [{kind: hold, duration: 5}\nhp: {ratio: 1.5}",
     ["inline YAML: malformed YAML at line 2"]),
    ("- just\n- a list\n", ["inline YAML: not a schedule: the YAML is a list, expected a "
                           "mapping with lp and hp"]),
    ("   \n", ["inline YAML: empty"]),
]


@pytest.mark.parametrize("text, fragments", BAD_SCHEDULES)
def test_bad_schedule_rejected_with_reason(settled, text, fragments):
    before = settled.update(100.0)
    out = settled.run_yaml(text, now=100.0)
    assert not out.accepted and out.state.state == REJECTED
    for f in fragments:
        assert f in out.message
    assert settled.update(150.0) == before


def test_unknown_and_unsafe_schedule_names(settled):
    out = settled.run_named("nosuch", now=100.0)
    assert not out.accepted
    assert "schedule name = 'nosuch': no such schedule in" in out.message
    assert "available: coastdown, dwell_steps, hp_crossing, runup, table_hp" in out.message
    out = settled.run_named("../speed_limits", now=100.0)
    assert "schedule name = '../speed_limits': must be a plain name" in out.message


def test_truncated_schedule_file_names_file_and_line(tmp_path):
    full = (SCHEDULES_DIR / "runup.yaml").read_text()
    cut = tmp_path / "cut.yaml"
    cut.write_text(full[: full.index("rate: 100") + 4] + "\n  - {kind: hold, duration:")
    with pytest.raises(ConfigError, match=r"schedule file '.*cut.yaml': malformed YAML at line"):
        load_schedule(str(cut))
    with pytest.raises(ConfigError, match=r"schedule file '.*missing.yaml': cannot be read"):
        load_schedule(str(tmp_path / "missing.yaml"))


def test_schedule_errors_name_the_source():
    with pytest.raises(ConfigError, match=r"^inline YAML: hp.ratio = 0: must not be 0"):
        parse_schedule(RUNUP.format(hp="{ratio: 0}"))


LIMITS = {"max_speed_rpm": 6600, "max_acceleration_rpm_s": 300,
          "forbidden_bands_rpm": [[3350, 3705]], "min_band_rate_rpm_s": 50}


@pytest.mark.parametrize("change, fragment", [
    ({"forbidden_bands_rpm": [[3705, 3350]]},
     "lp.forbidden_bands_rpm[0][1] = 3350: must be a finite number > 3705"),
    ({"forbidden_bands_rpm": [[3350]]}, "lp.forbidden_bands_rpm[0] = [3350]: must be a pair"),
    ({"min_band_rate_rpm_s": 400}, "lp.min_band_rate_rpm_s = 400: must be a finite number "
                                   ">= 0 and <= 300"),
    ({"max_speed_rpm": 0}, "lp.max_speed_rpm = 0: must be a finite number > 0 (r/min)"),
    ({"max_accel": 3}, "lp.max_accel: unknown key"),
])
def test_bad_limits_rejected(change, fragment):
    data = {"lp": {**LIMITS, **change}, "hp": dict(LIMITS)}
    with pytest.raises(ConfigError) as err:
        limits_from_mapping(data)
    assert fragment in str(err.value)
