"""Parameters of the rerun bridge node, validated without ROS (config/rerun_bridge.yaml).

Node parameters are flat: the ones below plus every `ViewOptions` field
(waveform_rate_hz, orbit_window_s, ...).  A bad value raises ConfigError
naming the parameter, the value and what is allowed.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from rig_nodes.parameters import RERUN_BRIDGE
from rig_nodes.paths import REPORTS_DIR
from rig_nodes.viz.options import ViewOptions, parse_view_options
from rig_nodes.viz.sink import RecordingTarget

#: The node's parameters (default, range, meaning): rig_nodes.parameters.RERUN_BRIDGE.
PARAM_DEFAULTS: dict[str, Any] = RERUN_BRIDGE.defaults()


@dataclass(frozen=True)
class BridgeConfig:
    target: RecordingTarget
    rotor_config: str
    model: str
    model_panels: bool
    reliable: bool
    queue_depth: int
    flush_period_s: float
    diagnostics_period_s: float
    view: ViewOptions
    peers: tuple[str, ...] = ()


def default_live_path(when: datetime | None = None) -> Path:
    when = when or datetime.now()
    return REPORTS_DIR / "rerun" / f"rig_live_{when:%Y%m%d-%H%M%S}.rrd"


def parse_bridge_config(values: dict[str, Any]) -> BridgeConfig:
    """Checked parameters (missing ones at their default); ConfigError naming a bad or
    unknown one."""
    p = RERUN_BRIDGE.validate(values)
    view_names = ViewOptions.names()
    view = parse_view_options({k: p[k] for k in view_names})
    path = p["path"]
    target = RecordingTarget(
        mode=p["mode"],
        path=(Path(path).expanduser() if path else default_live_path()) if p["mode"] == "save"
        else None,
        grpc_port=p["grpc_port"], web_viewer=p["web_viewer"], web_port=p["web_port"])
    return BridgeConfig(
        target=target, rotor_config=p["rotor_config"], model=p["model"],
        model_panels=p["model_panels"], reliable=p["reliable"], queue_depth=p["queue_depth"],
        flush_period_s=p["flush_period_s"], diagnostics_period_s=p["diagnostics_period_s"],
        view=view, peers=p["peers"])
