"""Benchmark of the model core: 200-speed Campbell and 500-speed unbalance sweep.

Goal: both under 0.1 s on one core. Also printed: the cost per speed relative
to one dense eigen-solve of the 32-state matrix, measured in the same run.
"""


import numpy as np
from _util import best_time, print_figures

from rig_nodes.model import (
    RAD_S_PER_RPM,
    build_lumped,
    campbell,
    default_unbalances,
    load_rotor_config,
    unbalance_response,
)
from rig_nodes.model.modal import state_matrix


def main():
    cfg = load_rotor_config()
    system = build_lumped(cfg)
    unb = default_unbalances(cfg)
    lp200 = np.linspace(0, 8000, 200) * RAD_S_PER_RPM
    lp500 = np.linspace(100, 8000, 500) * RAD_S_PER_RPM
    a = state_matrix(system, 400.0, 600.0)

    t_eig = best_time(lambda: np.linalg.eig(a), repeat=200)
    t_campbell = best_time(lambda: campbell(system, lp200))
    t_unb = best_time(lambda: unbalance_response(system, unb, lp500))
    n_crit = len(campbell(system, lp200).critical_speeds)
    print(f"one dense eigen-solve (32 states): {t_eig * 1e6:.1f} us")
    print(f"campbell: 200 speeds, 8 tracked branches, {n_crit} refined critical speeds")
    print_figures({
        "campbell_200_speeds_s": t_campbell,
        "unbalance_500_speeds_s": t_unb,
        "campbell_per_speed_over_eig": t_campbell / 200 / t_eig,
        "unbalance_per_speed_over_eig": t_unb / 500 / t_eig,
    })


if __name__ == "__main__":
    main()
