"""Rotor models and their analyses (no ROS import).

    system = build_lumped(load_rotor_config())
    modal_analysis(system, omega_lp, omega_hp)   -> ModalResult
    campbell(system, lp_speeds)                  -> CampbellResult
    unbalance_response(system, unbalances, lp)   -> UnbalanceResponse
"""

from rig_nodes.model.campbell import CampbellResult, CriticalSpeed, campbell
from rig_nodes.model.config import RotorConfig, load_rotor_config
from rig_nodes.model.lumped import build_lumped
from rig_nodes.model.modal import RAD_S_PER_RPM, ModalResult, Mode, mac, modal_analysis
from rig_nodes.model.system import RotorSystem
from rig_nodes.model.unbalance import (
                                       Unbalance,
                                       UnbalanceResponse,
                                       default_unbalances,
                                       unbalance_response,
)

__all__ = ["CampbellResult", "CriticalSpeed", "campbell", "RotorConfig", "load_rotor_config",
           "build_lumped", "RAD_S_PER_RPM", "ModalResult", "Mode", "mac", "modal_analysis",
           "RotorSystem", "Unbalance", "UnbalanceResponse", "default_unbalances",
           "unbalance_response"]
