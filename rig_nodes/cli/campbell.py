"""`rig campbell`: Campbell diagram and critical speeds per excitation."""

from rig_nodes.cli._common import (
    MAX_CAMPBELL_SPEEDS,
    MAX_HARMONICS,
    add_model_options,
    add_speed_law_options,
    count,
    emit,
    load_system,
    number_arg,
    ratio_of,
    rpm,
)

# Branches tracked: each is matched at every speed and refined at every crossing;
# 32 covers every oscillatory mode of the lumped model and the FE model's basis.
MAX_BRANCHES = 32


def register(sub):
    p = sub.add_parser("campbell", help="Campbell diagram and critical speeds")
    add_model_options(p)
    add_speed_law_options(p)
    p.add_argument("--lp-max", type=number_arg, default=8000.0, help="highest LP speed, r/min")
    p.add_argument("--speeds", type=number_arg, default=200,
                   help=f"number of speeds (default 200, at most {MAX_CAMPBELL_SPEEDS})")
    p.add_argument("--modes", type=number_arg, default=8, help="branches to track (default 8)")
    p.add_argument("--harmonics", type=number_arg, nargs="+", default=[1],
                   help="excitation harmonics n of n x LP and n x HP (default 1)")
    p.set_defaults(func=run)


def run(args):
    import numpy as np

    from rig_nodes import validation as v
    from rig_nodes.model.campbell import campbell
    from rig_nodes.units import RAD_S_PER_RPM
    lp_max = rpm("--lp-max", args.lp_max, low=1.0)
    n = count("--speeds", args.speeds, 2, MAX_CAMPBELL_SPEEDS)
    harmonics = [count("--harmonics", h, 1, MAX_HARMONICS) for h in args.harmonics]
    if len(set(harmonics)) != len(harmonics):
        raise v.fail("--harmonics", harmonics, "each harmonic once")
    ratio = ratio_of(args)
    _, system = load_system(args)
    modes = count("--modes", args.modes, 1, min(system.n_dof, MAX_BRANCHES))
    excitations = tuple((s, h) for h in harmonics for s in ("LP", "HP"))
    result = campbell(system, np.linspace(0.0, lp_max, n) * RAD_S_PER_RPM, ratio=ratio,
                      n_modes=modes, excitations=excitations)
    emit(args, result)
