"""Benchmark of the FE model: 200-speed Campbell and 500-speed unbalance sweep.

Goal: the Campbell diagram under 1 s on one core (ROSS takes 2-4 s for 50
speeds on a 138-DOF co-axial rotor). The sweeps solve in the modal basis of
`model.reduction` (the default `fe.reduction_modes`); measured in the same run:
one full 2n-state eigen-solve vs one in the basis, and the FE sweeps relative
to the lumped model's.
"""

from dataclasses import replace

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
from rig_nodes.model.fe import build_fe, fe_config_of
from rig_nodes.model.modal import eigen


def main():
    cfg = load_rotor_config()
    fe = build_fe(cfg)
    full = build_fe(cfg, replace(fe_config_of(cfg), reduction_modes=0))
    lumped = build_lumped(cfg)
    unb = default_unbalances(cfg)
    lp200 = np.linspace(0, 8000, 200) * RAD_S_PER_RPM
    lp500 = np.linspace(100, 8000, 500) * RAD_S_PER_RPM

    t_eig_full = best_time(lambda: eigen(full, 400.0, 600.0), repeat=3)
    t_eig_red = best_time(lambda: eigen(fe, 400.0, 600.0), repeat=50)
    t_campbell = best_time(lambda: campbell(fe, lp200))
    t_unb = best_time(lambda: unbalance_response(fe, unb, lp500))
    t_campbell_lumped = best_time(lambda: campbell(lumped, lp200))
    t_unb_lumped = best_time(lambda: unbalance_response(lumped, unb, lp500))
    n_crit = len(campbell(fe, lp200).critical_speeds)
    print(f"FE model: {fe.n_dof} DOF ({2 * fe.n_dof} states); modal basis of "
          f"{fe.basis.shape[1]} vectors ({2 * fe.basis.shape[1]} states)")
    print(f"one eigen-solve: full {t_eig_full * 1e3:.1f} ms, in the basis {t_eig_red * 1e3:.2f} ms")
    print(f"campbell: 200 speeds, 8 tracked branches, {n_crit} refined critical speeds")
    print_figures({
        "fe_full_eig_over_basis_eig": t_eig_full / t_eig_red,
        "fe_campbell_over_lumped_campbell": t_campbell / t_campbell_lumped,
        "fe_unbalance_over_lumped_unbalance": t_unb / t_unb_lumped,
        "fe_campbell_200_speeds_s": t_campbell,
        "fe_unbalance_500_speeds_s": t_unb,
    })


if __name__ == "__main__":
    main()
