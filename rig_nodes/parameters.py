"""Node parameters of the rig, each declared once: default, range, unit, meaning, live.

This is the parameter half of the rig's contract (`rig_nodes.contract` holds
the topics, services and actions). Every node's parameters are a `Schema` of
`Param`s; the same checks serve

* the node at start (``--params-file``, ``-p name:=value``, launch arguments),
* a change on the running node (``ros2 param set``: refused with the reason,
  or applied live when the parameter is ``live``; the others are read-only,
  a change needs a restart),
* the YAML files under ``config/`` (tests/unit/nodes/test_contract.py),
* ``ros2 param describe``: the ROS descriptor is built from the `Param`
  (`rig_nodes.nodes.runtime`).

A failed check raises `ConfigError` (a RigError from the few checks that are
another module's, e.g. the analyzer's orders) naming the parameter, the value
and what is allowed (`rig_nodes.validation`). No ROS import here.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rig_nodes import contract
from rig_nodes import validation as v
from rig_nodes.errors import ConfigError
from rig_nodes.schedule.bounds import clip
from rig_nodes.schedule.gate import MAX_RATE_HZ, MIN_RATE_HZ

#: Longest text parameter (a path: PATH_MAX), characters.
MAX_TEXT_CHARS = 4096

#: Kinds of parameter values.
NUMBER, FLAG, TEXT, CHOICE, CUSTOM = "number", "flag", "text", "choice", "custom"


@dataclass(frozen=True)
class Param:
    """One node parameter. ``check`` (kind CUSTOM) is ``(where, value) -> value``."""

    name: str
    default: Any
    meaning: str
    unit: str = ""
    kind: str = NUMBER
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    choices: Callable[[], Iterable[str]] | None = None
    check: Callable[[str, Any], Any] | None = None
    #: True: a change on the running node is applied at once; False: read-only.
    live: bool = False
    #: ROS has no empty-array value: ``-p orders:=[]`` arrives unset (None).
    allow_unset: bool = False

    def validate(self, value: Any, where: str | None = None) -> Any:
        """The checked value (numbers as float/int), or ConfigError naming ``where``."""
        where = where or self.name
        if value is None and not self.allow_unset and self.kind != CUSTOM:
            # ROS has no empty array: `-p name:=[]` arrives as "not set"
            raise v.fail(where, [], f"must be set: {self.allowed()}")
        if self.kind == NUMBER:
            return v.number(where, clip(value), low=self.low, high=self.high,
                            low_open=self.low_open, high_open=self.high_open,
                            unit=self.unit, integer=self.integer)
        if self.kind == FLAG:
            if not isinstance(value, bool):
                raise v.fail(where, clip(value), "must be true or false")
            return value
        if self.kind == TEXT:
            if not isinstance(value, str) or len(value) > MAX_TEXT_CHARS:
                raise v.fail(where, clip(value), f"must be a path (text of at most "
                                                 f'{MAX_TEXT_CHARS} characters); "" for the '
                                                 "default")
            return value
        if self.kind == CHOICE:
            assert self.choices is not None
            return v.choice(where, clip(value), self.choices())
        assert self.check is not None, self.name
        return self.check(where, value)

    def allowed(self) -> str:
        """What is allowed, as `ros2 param describe` shows it (additional_constraints)."""
        if self.kind == NUMBER:
            return v.range_text(self.low, self.high, self.low_open, self.high_open,
                                self.unit, self.integer)
        if self.kind == FLAG:
            return "true or false"
        if self.kind == CHOICE and self.choices is not None:
            return "one of " + ", ".join(self.choices())
        if self.kind == TEXT:
            return f"text of at most {MAX_TEXT_CHARS} characters"
        return ""

    def describe(self) -> str:
        """One line: meaning, unit, allowed values, default, live or restart."""
        unit = f" [{self.unit}]" if self.unit and self.kind == NUMBER else ""
        when = "live" if self.live else "read-only: a change needs a restart"
        allowed = self.allowed()
        return (f"{self.meaning}{unit}; default {self.default!r}"
                + (f"; {allowed}" if allowed else "") + f" ({when})")


class Schema:
    """The parameters of one node, in declaration order."""

    def __init__(self, node: str, params: Iterable[Param]):
        self.node = node
        self.params: dict[str, Param] = {}
        for param in params:
            if param.name in self.params:
                raise ValueError(f"{node}: parameter {param.name} declared twice")
            self.params[param.name] = param

    def __iter__(self) -> Iterator[Param]:
        return iter(self.params.values())

    def __contains__(self, name: object) -> bool:
        return name in self.params

    def __getitem__(self, name: str) -> Param:
        return self.params[name]

    def names(self) -> tuple[str, ...]:
        return tuple(self.params)

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self}

    def default(self, name: str) -> Any:
        return self.params[name].default

    def live(self) -> tuple[str, ...]:
        return tuple(p.name for p in self if p.live)

    def check_names(self, names: Iterable[str], where: str = "") -> None:
        """Every name is a parameter of this node, else one line listing the known ones."""
        for name in names:
            if name not in self.params:
                raise ConfigError(f"{where}{name}: unknown parameter of the {self.node} node; "
                                  f"known: {', '.join(self.params)}")

    def validate(self, values: Mapping[str, Any],
                 option: Callable[[str], str] = str) -> dict[str, Any]:
        """Every parameter checked (the missing ones at their default), unknown names
        refused; a failure is named as ``option(name)``."""
        self.check_names(values)
        return {p.name: p.validate(values.get(p.name, p.default), option(p.name))
                for p in self}


# --- checks shared by several nodes ---------------------------------------------------


def _peers(where: str, value: Any) -> tuple[str, ...]:
    from rig_nodes.contract import parse_peers
    return parse_peers(value, where)


def _model_names() -> tuple[str, ...]:
    from rig_nodes.model.registry import model_names
    return tuple(model_names())


def _orders(where: str, value: Any) -> tuple:
    from rig_nodes.analysis.orders import parse_orders
    if value is None:
        raise v.fail(where, [], "must list at least one order, e.g. [1xLP, 1xHP]")
    return parse_orders(value, where)


def _topics(where: str, value: Any) -> tuple[str, ...]:
    from rig_nodes.nodes.bag_ros import topic_names  # rclpy's rules for topic names
    return topic_names(where, value)


def _directory(where: str, value: Any) -> str:
    if not isinstance(value, str) or len(value) > MAX_TEXT_CHARS:
        raise v.fail(where, clip(value), f"must be a path (text of at most {MAX_TEXT_CHARS} "
                                   "characters); \"\" for the default")
    if value and not Path(value).is_dir():
        raise v.fail(where, value, "must be an existing directory; \"\" for config/schedules")
    return value


def _hp_ratio(where: str, value: Any) -> float:
    from rig_nodes.schedule.fields import hp_ratio_value
    return hp_ratio_value(value)


def _lag(where: str, value: Any) -> float:
    lag = v.number(where, value, low=-1.0, high=60.0, unit="s")
    if lag < 0 and lag != -1:
        raise v.fail(where, lag, "must be >= 0 s, or -1 for one settling time")
    return lag


PEERS = Param("peers", "", "the rig nodes launched with this one: ready once wired up with "
              "them (rig_nodes/contract.py)", kind=CUSTOM, check=_peers)


def _diagnostics(default: float, low: float, high: float, name: str = "diagnostics_period_s"
                 ) -> Param:
    return Param(name, default, "period of the /diagnostics report (wall clock)", "s",
                 low=low, high=high, live=True)


# --- the simulator ------------------------------------------------------------------------
# Why these ranges: sample rates of vibration DAQs run from trend logging (100 Hz) to
# transient recorders (1 MHz); a block is at most 1e5 samples (a few MB of output);
# shaft speeds up to 50,000 r/min (and at most sim.config.MAX_ANGLE_PER_SAMPLE per sample);
# drive lags up to 100 s and accelerations 1e-3..1e6 r/min/s cover a slow hydraulic
# turning gear to an instant step; probe gain errors of 1e-3..1e3 and noise or runout
# up to 1 mm exceed any eddy-current probe's linear range (~2 mm). Relations between
# them (cutoff vs Nyquist, initial speed vs sample rate, lag vs sample) are checked in
# rig_nodes.sim.config.sim_config.
SIM_CORE_PARAMS = (
    Param("sample_rate_hz", 20000.0, "probe / bearing-force sample rate", "Hz",
          low=100.0, high=1.0e6),
    Param("block_size", 2000, "samples per published block", "samples", low=1, high=100000,
          integer=True),
    Param("lp_initial_rpm", 0.0, "LP speed at t = 0", "r/min", low=0.0, high=50000.0),
    Param("hp_initial_rpm", 0.0, "HP speed at t = 0", "r/min", low=0.0, high=50000.0),
    Param("lp_time_constant_s", 0.2, "LP drive: first-order lag to the setpoint", "s",
          low=0.0, high=100.0),
    Param("hp_time_constant_s", 0.2, "HP drive: first-order lag to the setpoint", "s",
          low=0.0, high=100.0),
    Param("lp_max_accel_rpm_per_s", 500.0, "LP drive acceleration limit", "r/min/s",
          low=1e-3, high=1e6),
    Param("hp_max_accel_rpm_per_s", 750.0, "HP drive acceleration limit", "r/min/s",
          low=1e-3, high=1e6),
    Param("modal_cutoff_hz", 600.0, "modes above are quasi-static (0 = integrate every mode)",
          "Hz", low=0.0, high=1e7),
    # (below 0.1 r/min a run-up would re-diagonalise thousands of times per second)
    Param("rebase_speed_step_rpm", 15.0, "re-diagonalise when a shaft speed has moved this "
          "much", "r/min", low=0.1, high=1e4),
    Param("refresh_samples", 64, "how often speed-dependent coefficients update", "samples",
          low=1, high=100000, integer=True),
    Param("probe_gain", 1.0, "probe sensitivity relative to nominal", "1", low=1e-3, high=1e3),
    Param("probe_noise_um_rms", 0.0, "white noise on each probe, RMS", "um", low=0.0,
          high=1e3),
    Param("probe_runout_um_0pk", 0.0, "electrical runout (1x and 2x of the probe's shaft, "
          "0-pk each)", "um", low=0.0, high=1e3),
    Param("seed", 0, "seed of noise and runout phases", "1", low=0, high=2**31 - 1,
          integer=True),
)
#: Blocks the simulator's data publishers keep; batch flow control waits for
#: acknowledgements at most every half of it.
SIM_QUEUE_BLOCKS = contract.DATA_QOS.depth
SIMULATOR = Schema("simulator", (
    *SIM_CORE_PARAMS,
    Param("rotor_config", "", 'rotor YAML; "" = config/rotor.yaml', kind=TEXT),
    Param("model", "lumped", "rotor model", kind=CHOICE, choices=_model_names),
    Param("realtime", True, "pace sim time with the wall clock (false: batch, as fast as "
          "the reliable subscribers take)", kind=FLAG),
    Param("realtime_rate", 1.0, "sim seconds per wall second when realtime", "1",
          low=1e-3, high=1e4, live=True),
    Param("duration_s", 0.0, "stop after this much sim time (0 = run until stopped)", "s",
          low=0.0, high=86400.0),
    Param("schedule", "", "follow this speed schedule (name or YAML path) instead of the "
          "speed_setpoint topic", kind=TEXT),
    Param("schedule_tail_s", 1.0, "with a schedule and duration 0: keep running this long "
          "after it", "s", low=0.0, high=3600.0),
    # The virtual drive's hard limit: no aero-engine shaft turns 100 000 r/min.
    Param("max_speed_rpm", 20000.0, "hard limit of the virtual drive; higher setpoints are "
          "refused", "r/min", low=0.0, low_open=True, high=100000.0, live=True),
    Param("ack_every_blocks", 50, "batch flow control: wait for the subscribers' "
          "acknowledgements this often", "blocks", low=1, high=SIM_QUEUE_BLOCKS // 2,
          integer=True),
    Param("min_subscribers", 0, "batch: wait until this many subscribers took the probes",
          "1", low=0, high=100, integer=True),
    Param("subscriber_timeout_s", 30.0, "start anyway after this long without them (with a "
          "warning)", "s", low=0.0, high=3600.0),
    Param("faults", "", "faults set from the start, after the schedule's: "
          "KIND[:key=value,...][@START[-END]] separated by ; (docs/faults.md; the set_faults "
          "service changes them live)", kind=TEXT),
    PEERS,
    _diagnostics(1.0, 0.01, 3600.0),
))

# --- the speed-command node --------------------------------------------------------------

SPEED_COMMAND = Schema("speed_command", (
    Param("publish_rate_hz", 100.0, "speed_setpoint rate, Hz of the node clock", "Hz",
          low=1.0, high=1000.0, live=True),
    Param("state_rate_hz", 2.0, "schedule_state heartbeat, Hz of wall time", "Hz", low=0.1,
          high=100.0, live=True),
    Param("feedback_rate_hz", 2.0, "RunSchedule feedback rate, Hz of wall time", "Hz",
          low=0.1, high=100.0, live=True),
    # the speed limits bound it further once loaded (SpeedController)
    Param("default_rate_rpm_s", 100.0, "LP rate of commands without a rate and of the "
          "approach to a schedule (also within the LP limits: min_band_rate_rpm_s.."
          "max_acceleration_rpm_s)", "r/min/s", low=0.0, low_open=True, live=True),
    Param("hp_ratio", 1.5, "HP/LP ratio of a command that gives only LP: -10..10, not 0 "
          "(negative: counter-rotating HP)", "HP/LP speed ratio", kind=CUSTOM,
          check=_hp_ratio, live=True),
    Param("max_command_rate_hz", 50.0, "direct commands evaluated per second (wall time); a "
          "newer command replaces a waiting one (dropped)", "Hz", low=MIN_RATE_HZ,
          high=MAX_RATE_HZ),
    _diagnostics(1.0, 0.1, 60.0),
    Param("limits_file", "", 'speed limits YAML; "" = config/speed_limits.yaml', kind=TEXT),
    Param("schedules_dir", "", 'directory of the named schedules; "" = config/schedules',
          kind=CUSTOM, check=_directory),
    PEERS,
))

# --- the analyzer ----------------------------------------------------------------------------
# Every one has an upper bound as well: a value beyond what a shaft, a filter or an
# operator can use is a typo, not a wish (1e300 would otherwise be taken). The tracker's
# parameters are live: the tracker starts afresh with the next block.
ANALYZER = Schema("analyzer", (
    Param("orders", ["1xLP", "1xHP", "2xLP", "2xHP"], "orders to track (order_spec.py: n xLP, "
          "n xHP with n rational, a xLP +/- b xHP; at most 16)", kind=CUSTOM, check=_orders),
    Param("bandwidth_hz", 0.0, "tracking bandwidth; 0 = automatic from sweep_rate_rpm_per_s",
          "Hz", low=0.0, high=100.0, live=True),
    Param("sweep_rate_rpm_per_s", 150.0, "fastest shaft ramp expected (automatic bandwidth: "
          "sqrt of the top order's sweep rate)", "r/min/s", low=0.0, high=1e5, live=True),
    Param("lag_s", -1.0, "look-ahead of the estimates; -1 = one settling time 1/B, 0 = causal",
          "s", kind=CUSTOM, check=_lag, live=True),
    Param("output_rate_hz", 10.0, "estimates per second of data time (one message each)",
          "Hz", low=0.0, low_open=True, high=1000.0, live=True),
    Param("max_shaft_rpm", 12000.0, "highest shaft speed to track; orders above are LOW_SNR",
          "r/min", low=0.0, low_open=True, high=100000.0, live=True),
    Param("low_snr_phase_deg", 5.0, "LOW_SNR when the phase 1-sigma exceeds this", "deg",
          low=0.0, low_open=True, high=90.0, live=True),
    Param("idle_flush_s", 2.0, "publish the held-back estimates after this long without "
          "data (wall clock)", "s", low=0.0, low_open=True, high=3600.0, live=True),
    _diagnostics(1.0, 0.01, 3600.0),
    Param("queue_depth", 1000, "subscription depth", "blocks", low=1, high=100000,
          integer=True),
    PEERS,
))

def _compressions() -> tuple[str, ...]:
    from rig_nodes.bag.writer import COMPRESSIONS
    return tuple(COMPRESSIONS)


# --- the recorder ------------------------------------------------------------------------------
# Upper bounds: what a kill -9 may lose, how stale discovery and health may get.
RECORDER = Schema("recorder", (
    Param("output", "", 'bag directory; "" = bags/rig_<date>-<time> of the repository',
          kind=TEXT),
    Param("topics", None, "topics to record; [] = all (as ros2 bag record -a)", kind=CUSTOM,
          check=_topics, allow_unset=True),
    Param("compression", "none", "MCAP chunk compression", kind=CHOICE,
          choices=_compressions),
    Param("chunk_interval", 0.5, "a chunk is written at least this often (a kill -9 loses "
          "at most this)", "s", low=0.0, low_open=True, high=60.0),
    Param("fsync_interval", 1.0, "fsync at most this often (0: every chunk)", "s", low=0.0,
          high=60.0),
    Param("discovery_period", 0.5, "how often new topics are looked for", "s", low=0.01,
          high=60.0, live=True),
    _diagnostics(1.0, 0.01, 3600.0, name="diagnostics_period"),
    Param("queue_depth", 1000, "subscription depth, enough for bursts of blocks", "messages",
          low=1, high=1_000_000, integer=True),
    PEERS,
))

# --- the player ----------------------------------------------------------------------------------
#: Longest wait (delay, wait_timeout) accepted, s: more is a typo, not a plan.
MAX_WAIT_S = 3600.0
PLAYER = Schema("player", (
    Param("bag", "", "bag directory or .mcap file to play (required)", kind=TEXT),
    Param("rate", 1.0, "playback speed factor; gaps between messages are divided by it", "1",
          low=0.0, low_open=True, high=1000.0, live=True),
    Param("loop", False, "start over at the end", kind=FLAG),
    Param("topics", None, "only these topics; [] = all", kind=CUSTOM, check=_topics,
          allow_unset=True),
    Param("start", 0.0, "begin this long after the bag's first message", "s", low=0.0),
    Param("clock", False, "publish /clock (the recorded one, else one from the log time)",
          kind=FLAG),
    Param("clock_rate", 100.0, "rate of a synthesized /clock (wall time)", "Hz", low=0.0,
          low_open=True, high=10_000.0),
    Param("queue_depth", 1000, "publisher depth", "messages", low=1, high=1_000_000,
          integer=True),
    Param("wait_for_subscribers", 0, "before playing, wait until every publisher has this "
          "many subscriptions (0 = don't wait)", "1", low=0, high=1000, integer=True),
    Param("wait_timeout", 10.0, "longest wait for those subscribers", "s", low=0.0,
          low_open=True, high=MAX_WAIT_S),
    Param("delay", 0.0, "wait before the first message (discovery settles)", "s", low=0.0,
          high=MAX_WAIT_S),
))

# --- the rerun bridge ---------------------------------------------------------------------------


def _recording_modes() -> tuple[str, ...]:
    from rig_nodes.viz.sink import MODES
    return MODES


def _view_option(name: str) -> Callable[[str, Any], Any]:
    def check(where: str, value: Any) -> Any:
        from rig_nodes.viz.options import parse_view_options
        return getattr(parse_view_options({name: value}), name)
    return check


def _view_params() -> tuple[Param, ...]:
    from rig_nodes.viz.options import VIEW_OPTION_MEANINGS, ViewOptions
    defaults = ViewOptions()
    out = []
    for name in ViewOptions.names():
        default = getattr(defaults, name)
        out.append(Param(name, list(default) if isinstance(default, tuple) else default,
                         VIEW_OPTION_MEANINGS[name], kind=CUSTOM, check=_view_option(name)))
    return tuple(out)


RERUN_BRIDGE = Schema("rerun_bridge", (
    Param("mode", "save", "save (.rrd, no viewer) | spawn (local viewer) | serve (gRPC)",
          kind=CHOICE, choices=_recording_modes),
    Param("path", "", 'save: .rrd path; "" = reports/rerun/rig_live_<date>-<time>.rrd',
          kind=TEXT),
    Param("grpc_port", 9876, "serve: port of the gRPC server viewers connect to", "1", low=1,
          high=65535, integer=True),
    Param("web_viewer", False, "serve: also serve the web viewer", kind=FLAG),
    Param("web_port", 9090, "serve: port of the web viewer", "1", low=1, high=65535,
          integer=True),
    Param("rotor_config", "", 'rotor YAML for the model panels; "" = config/rotor.yaml',
          kind=TEXT),
    Param("model", "lumped", "rotor model of the panels", kind=CHOICE, choices=_model_names),
    Param("model_panels", True, "log the Campbell diagram and mode shapes at start-up",
          kind=FLAG),
    Param("reliable", False, "true: reliable keep-all (lossless; paces a batch simulator)",
          kind=FLAG),
    Param("queue_depth", 100, "messages per subscription kept while a flush runs",
          "messages", low=1, high=100000, integer=True),
    Param("flush_period_s", 0.2, "wall time between batched logging calls", "s", low=0.01,
          high=60.0, live=True),
    _diagnostics(1.0, 0.01, 3600.0),
    *_view_params(),
    PEERS,
))

#: Every node's parameters, by node name (`rig_nodes.contract` node names).
NODE_PARAMETERS: dict[str, Schema] = {s.node: s for s in (
    SIMULATOR, SPEED_COMMAND, ANALYZER, RECORDER, PLAYER, RERUN_BRIDGE)}
