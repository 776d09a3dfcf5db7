"""Schedule files: one validated schema, named files and inline YAML text.

Schema (speeds r/min, rates r/min/s, times s)::

    name: runup                 # optional; defaults to the file name
    description: free text      # optional
    lp:
      start: 300                # optional if the first segment fixes the speed
      segments: [SEGMENT, ...]  # a sequence, run in order
    hp:                         # exactly one of:
      ratio: 1.5                #   HP = ratio x LP (negative: counter-rotating HP)
      table: [[lp, hp], ...]    #   HP(LP), linear between points, LP increasing, HP one sign
      start: 450                #   or an independent track (start optional
      segments: [SEGMENT, ...]  #   as for lp)

    SEGMENT (each a mapping with `kind`):
      {kind: hold, duration: s, speed: r/min}       speed optional (must be current)
      {kind: ramp, to: r/min, rate: r/min/s}        or duration: s instead of rate
      {kind: steps, speeds: [r/min, ...], dwell: s or [s, ...], rate: r/min/s}
      {kind: table, points: [[t, r/min], ...]}      t from 0, strictly increasing
      {kind: sequence, segments: [...], repeat: n}  repeat optional (default 1)

Segments join continuously: each starts at the speed the previous one ended.
Every size is bounded (rig_nodes/schedule/bounds.py): the text, each list,
the nesting of sequences, the expanded number of segments and linear pieces,
and the total duration.
"""

from __future__ import annotations

import re
from pathlib import Path

from rig_nodes.errors import ConfigError
from rig_nodes.paths import SCHEDULES_DIR
from rig_nodes.schedule.bounds import MAX_DESCRIPTION_CHARS, MAX_NAME_CHARS, MAX_NESTING, MAX_REPEAT
from rig_nodes.schedule.coupling import IndependentHp, RatioLock, TableLock
from rig_nodes.schedule.fields import (
    check_keys,
    choice,
    fail,
    items,
    non_negative,
    number,
    positive,
)
from rig_nodes.schedule.schedule import Schedule
from rig_nodes.schedule.text import read_schedule_file, schedule_data
from rig_nodes.schedule.track import SPEED_TOLERANCE_RPM, Track, TrackBuilder

SEGMENT_KINDS = ("hold", "ramp", "steps", "table", "sequence")
_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


# |HP/LP| of a ratio lock: the rotor config's bound (rig_nodes.model.config.SPEED_RATIO).
MAX_HP_RATIO = 10.0


def _speed(where: str, value) -> float:
    return non_negative(where, value, "r/min")


def _same_speed(where: str, value: float, current: float) -> None:
    if abs(value - current) > SPEED_TOLERANCE_RPM:
        raise fail(where, value, f"must equal the speed reached at this point, {current:g} r/min "
                                 "(segments join continuously; put a ramp in between)")


def _parse_hold(where: str, spec: dict, b: TrackBuilder) -> None:
    check_keys(where, spec, ("kind", "duration"), ("speed",))
    duration = positive(f"{where}.duration", spec["duration"], "s")
    if "speed" in spec:
        speed = _speed(f"{where}.speed", spec["speed"])
        if b.rpm is None:
            b.begin(speed)
        _same_speed(f"{where}.speed", speed, b.rpm)
    elif b.rpm is None:
        raise ConfigError(f"{where}.speed: missing key; the first segment must fix the start "
                          "speed (or give start: r/min)")
    seg = b.segment(where, "hold", f"hold {b.rpm:g} r/min for {duration:g} s")
    b.line_to(duration, b.rpm, seg)


def _parse_ramp(where: str, spec: dict, b: TrackBuilder) -> None:
    check_keys(where, spec, ("kind", "to"), ("rate", "duration"))
    _need_start(where, "ramp", b)
    target = _speed(f"{where}.to", spec["to"])
    if ("rate" in spec) == ("duration" in spec):
        raise ConfigError(f"{where}: give exactly one of rate (r/min/s) or duration (s)")
    if abs(target - b.rpm) <= SPEED_TOLERANCE_RPM:
        raise fail(f"{where}.to", spec["to"], f"must differ from the speed at the start of the "
                                              f"ramp, {b.rpm:g} r/min (use a hold to stay)")
    if "rate" in spec:
        rate = positive(f"{where}.rate", spec["rate"], "r/min/s")
        duration = abs(target - b.rpm) / rate
    else:
        duration = positive(f"{where}.duration", spec["duration"], "s")
        rate = abs(target - b.rpm) / duration
    seg = b.segment(where, "ramp", f"ramp {b.rpm:g} -> {target:g} r/min at {rate:g} r/min/s")
    b.line_to(duration, target, seg)


def _parse_steps(where: str, spec: dict, b: TrackBuilder) -> None:
    check_keys(where, spec, ("kind", "speeds", "dwell", "rate"))
    _need_start(where, "steps", b)
    speeds = items(f"{where}.speeds", spec["speeds"], "of speeds (r/min)")
    speeds = [_speed(f"{where}.speeds[{i}]", v) for i, v in enumerate(speeds)]
    dwell = spec["dwell"]
    if isinstance(dwell, list):
        if len(dwell) != len(speeds):
            raise fail(f"{where}.dwell", dwell, f"must be one time (s) or a list of "
                                                f"{len(speeds)} times, one per speed")
        dwells = [non_negative(f"{where}.dwell[{i}]", v, "s") for i, v in enumerate(dwell)]
    else:
        dwells = [non_negative(f"{where}.dwell", dwell, "s")] * len(speeds)
    rate = positive(f"{where}.rate", spec["rate"], "r/min/s")
    for i, (speed, hold) in enumerate(zip(speeds, dwells)):
        step = f"{where}.speeds[{i}]"
        if abs(speed - b.rpm) > SPEED_TOLERANCE_RPM:
            seg = b.segment(step, "steps", f"ramp {b.rpm:g} -> {speed:g} r/min at {rate:g} "
                                           f"r/min/s")
            b.line_to(abs(speed - b.rpm) / rate, speed, seg)
        if hold > 0.0:
            seg = b.segment(step, "steps", f"dwell {speed:g} r/min for {hold:g} s")
            b.line_to(hold, speed, seg)


def _parse_table(where: str, spec: dict, b: TrackBuilder) -> None:
    check_keys(where, spec, ("kind", "points"))
    points = items(f"{where}.points", spec["points"], "[time s, speed r/min]", minimum=2)
    rows = []
    for i, p in enumerate(points):
        at = f"{where}.points[{i}]"
        if not isinstance(p, list) or len(p) != 2:
            raise fail(at, p, "must be a pair [time s, speed r/min]")
        if rows:
            t = number(f"{at}[0]", p[0], low=rows[-1][0], low_open=True,
                       unit="s; times must increase strictly")
        else:
            t = number(f"{at}[0]", p[0], low=0.0, high=0.0, unit="s; a table starts at time 0")
        rows.append((t, _speed(f"{at}[1]", p[1])))
    if b.rpm is None:
        b.begin(rows[0][1])
    _same_speed(f"{where}.points[0][1]", rows[0][1], b.rpm)
    seg = b.segment(where, "table", f"table of {len(rows)} points over {rows[-1][0]:g} s")
    for (t0, _), (t1, n1) in zip(rows, rows[1:]):
        b.line_to(t1 - t0, n1, seg)


def _parse_sequence(where: str, spec: dict, b: TrackBuilder, depth: int) -> None:
    check_keys(where, spec, ("kind", "segments"), ("repeat",))
    repeat = number(f"{where}.repeat", spec.get("repeat", 1), low=1, high=MAX_REPEAT,
                    integer=True)
    if depth >= MAX_NESTING:
        raise ConfigError(f"{where}: sequences nested {depth + 1} deep; at most {MAX_NESTING}")
    # Expansion is bounded by the builder's count of segments and pieces (bounds.py).
    for r in range(repeat):
        label = f"{where}(pass {r + 1})" if repeat > 1 else where
        _parse_segments(f"{label}.segments", spec["segments"], b, depth + 1)


_PARSERS = {"hold": _parse_hold, "ramp": _parse_ramp, "steps": _parse_steps,
            "table": _parse_table}


def _need_start(where: str, kind: str, b: TrackBuilder) -> None:
    if b.rpm is None:
        raise ConfigError(f"{where}: a {kind} cannot open a track whose start speed is unknown; "
                          "give start: r/min or begin with a hold with speed or a table")


def _parse_segments(where: str, specs, b: TrackBuilder, depth: int = 0) -> None:
    items(where, specs, "of segments")
    for i, spec in enumerate(specs):
        at = f"{where}[{i}]"
        b.count_entry(at)
        if not isinstance(spec, dict):
            raise fail(at, spec, f"must be a mapping with kind: one of {', '.join(SEGMENT_KINDS)}")
        if "kind" not in spec:
            raise ConfigError(f"{at}.kind: missing key (one of {', '.join(SEGMENT_KINDS)})")
        kind = choice(f"{at}.kind", spec["kind"], SEGMENT_KINDS)
        if kind == "sequence":
            _parse_sequence(at, spec, b, depth)
        else:
            _PARSERS[kind](at, spec, b)


def _parse_track(where: str, spec: dict) -> Track:
    start = _speed(f"{where}.start", spec["start"]) if "start" in spec else None
    b = TrackBuilder(start)
    _parse_segments(f"{where}.segments", spec["segments"], b)
    return b.build(where)


def _parse_hp(spec, lp: Track):
    check_keys("hp", spec, (), ("ratio", "table", "start", "segments"))
    modes = [k for k in ("ratio", "table", "segments") if k in spec]
    if len(modes) != 1 or ("start" in spec and modes != ["segments"]):
        raise ConfigError(f"hp: has {', '.join(spec) or 'no keys'}; give exactly one of ratio "
                          "(HP = ratio x LP), table ([[lp r/min, hp r/min], ...]) or segments "
                          "(independent HP, with optional start)")
    if "ratio" in spec:
        ratio = number("hp.ratio", spec["ratio"], low=-MAX_HP_RATIO, high=MAX_HP_RATIO,
                       unit="HP/LP speed ratio; negative: counter-rotating HP")
        if ratio == 0.0:
            raise fail("hp.ratio", spec["ratio"], "must not be 0 (HP = ratio x LP; negative: "
                                                  "counter-rotating HP)")
        return RatioLock(ratio)
    if "table" in spec:
        rows = items("hp.table", spec["table"], "[lp r/min, hp r/min]", minimum=2)
        lp_rpm, hp_rpm = [], []
        for i, row in enumerate(rows):
            at = f"hp.table[{i}]"
            if not isinstance(row, list) or len(row) != 2:
                raise fail(at, row, "must be a pair [lp r/min, hp r/min]")
            low = lp_rpm[-1] if lp_rpm else 0.0
            lp_rpm.append(number(f"{at}[0]", row[0], low=low, low_open=bool(lp_rpm),
                                 unit="r/min; LP strictly increasing"))
            # HP may be negative (counter-rotating spool), one sign for the whole table
            hp_rpm.append(number(f"{at}[1]", row[1], unit="r/min"))
        if min(hp_rpm) < 0.0 < max(hp_rpm):
            raise fail("hp.table", spec["table"], "HP must not change sign: all >= 0 "
                                                 "(co-rotating) or all <= 0 (counter-rotating)")
        return TableLock(lp_rpm, hp_rpm)
    return IndependentHp(_parse_track("hp", spec))


def schedule_from_mapping(data, name: str) -> Schedule:
    """Build a Schedule from parsed YAML; errors name the field (``lp.segments[1].rate``)."""
    check_keys("", data, ("lp", "hp"), ("name", "description", "faults"))
    if "name" in data:
        name = _label(data["name"])
    description = data.get("description", "")
    if not isinstance(description, str) or len(description) > MAX_DESCRIPTION_CHARS:
        raise fail("description", description, f"must be text of at most "
                                               f"{MAX_DESCRIPTION_CHARS} characters")
    check_keys("lp", data["lp"], ("segments",), ("start",))
    lp = _parse_track("lp", data["lp"])
    rule = _parse_hp(data["hp"], lp)
    faults = ()
    if data.get("faults") is not None:
        from rig_nodes.faults.spec import faults_from_data
        faults = tuple(faults_from_data(data["faults"], "faults"))
    return Schedule(name, lp, rule, description.strip(), faults)


def _label(value) -> str:
    """The `name:` key: what ScheduleState.schedule and the messages show."""
    if (not isinstance(value, str) or not value.strip() or len(value) > MAX_NAME_CHARS
            or not value.isprintable()):
        raise fail("name", value, f"must be a printable name of 1 to {MAX_NAME_CHARS} "
                                  "characters")
    return value


def parse_schedule(text: str, name: str = "", source: str = "inline YAML") -> Schedule:
    """A schedule from YAML text (the RunSchedule goal's `yaml` field, or a file's text).

    Its name is the text's `name` key, else `name` ("" = inline, as in
    ScheduleState.schedule).  Files and goals share this one reader.
    """
    return _from_data(schedule_data(text, source), name, source)


def _from_data(data, name: str, source: str) -> Schedule:
    try:
        return schedule_from_mapping(data, name)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def available_schedules(schedules_dir: str | Path = SCHEDULES_DIR) -> list[str]:
    return sorted(p.stem for p in Path(schedules_dir).glob("*.yaml"))


def check_schedule_name(name: str) -> str:
    """A plain schedule name (no directories, no .yaml), as goals and the CLI take it."""
    if (not isinstance(name, str) or len(name) > MAX_NAME_CHARS or not _NAME_RE.match(name)
            or name.endswith((".yaml", ".yml"))):
        raise fail("schedule name", name, "must be a plain name such as runup (letters, digits, "
                                          f"_ . -, at most {MAX_NAME_CHARS} characters), the "
                                          "file's name without .yaml")
    return name


def resolve_schedule_path(name: str, schedules_dir: str | Path = SCHEDULES_DIR) -> Path:
    """`config/schedules/<name>.yaml`; names are plain (no directories).

    A name comes from anyone on the ROS graph, so it only ever reads a file
    inside the schedules directory: a symlink there that leads outside is
    refused (without reading it).
    """
    check_schedule_name(name)
    path = Path(schedules_dir) / f"{name}.yaml"
    if not path.is_file():
        known = ", ".join(available_schedules(schedules_dir)) or "none"
        raise fail("schedule name", name, f"no such schedule in {schedules_dir} "
                                          f"(available: {known})")
    home = Path(schedules_dir).resolve()
    if not path.resolve().is_relative_to(home):
        raise fail("schedule name", name, f"{path} leads outside {home} (a symlink); a named "
                                          "schedule must be a file in the schedules directory")
    return path


def load_schedule_file(path: str | Path) -> Schedule:
    """A schedule file, read by the same reader as inline goals (bounded, never echoed)."""
    path = Path(path)
    source = f"schedule file {str(path)!r}"
    return parse_schedule(read_schedule_file(path), path.stem, source)


def load_schedule(name_or_path: str, schedules_dir: str | Path = SCHEDULES_DIR) -> Schedule:
    """A named schedule (``runup``) or a path to a YAML file."""
    if isinstance(name_or_path, (str, Path)) and (str(name_or_path).endswith((".yaml", ".yml"))
                                                  or "/" in str(name_or_path)):
        return load_schedule_file(name_or_path)
    return load_schedule_file(resolve_schedule_path(name_or_path, schedules_dir))
