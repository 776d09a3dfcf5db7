"""`rig modal`: natural frequencies, whirl, damping and mode characters."""

from rig_nodes.cli._common import (
    add_model_options,
    add_speed_law_options,
    count,
    emit,
    load_system,
    number_arg,
    ratio_of,
    rpm,
)


def register(sub):
    p = sub.add_parser("modal", help="modal analysis at one operating point")
    add_model_options(p)
    add_speed_law_options(p)
    p.add_argument("--lp-rpm", type=number_arg, default=0.0, help="LP speed, r/min (default 0)")
    p.add_argument("--hp-rpm", type=number_arg,
                   help="HP speed, r/min, negative for a counter-rotating HP spool "
                        "(default: the config's HP law at --lp-rpm)")
    p.add_argument("--modes", type=number_arg, default=8,
                   help="number of modes to list (default 8)")
    p.set_defaults(func=run)


def run(args):
    from rig_nodes.model.modal import RAD_S_PER_RPM, modal_analysis
    lp = rpm("--lp-rpm", args.lp_rpm)
    ratio = ratio_of(args)
    from rig_nodes.model.plausibility import MAX_RPM
    hp_rpm = None if args.hp_rpm is None else rpm("--hp-rpm", args.hp_rpm, low=-MAX_RPM)
    _, system = load_system(args)
    if hp_rpm is None:
        hp_rpm = float(system.hp_speed(lp * RAD_S_PER_RPM, ratio)) / RAD_S_PER_RPM
        rpm("--lp-rpm x ratio (the HP speed)", hp_rpm, low=-MAX_RPM)
    n = count("--modes", args.modes, 1, system.n_dof)
    emit(args, modal_analysis(system, lp * RAD_S_PER_RPM, hp_rpm * RAD_S_PER_RPM, n_modes=n))
