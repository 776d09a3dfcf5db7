"""Time-domain simulation of the dual rotor (no ROS import)."""

from rig_nodes.sim.config import SimConfig, sim_config
from rig_nodes.sim.simulator import (
    BLOCK_PRECISION,
    SHAFT_CHANNELS,
    SHAFT_UNITS,
    SimBlock,
    Simulator,
)

__all__ = ["BLOCK_PRECISION", "SHAFT_CHANNELS", "SHAFT_UNITS", "SimBlock", "SimConfig",
           "Simulator", "sim_config"]
