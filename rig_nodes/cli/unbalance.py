"""`rig unbalance`: steady-state unbalance response (Bode data) over a speed sweep."""

from rig_nodes.cli._common import (
    MAX_UNBALANCE_SPEEDS,
    MAX_UNBALANCES,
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
    p = sub.add_parser("unbalance", help="steady-state unbalance response over LP speed")
    add_model_options(p)
    add_speed_law_options(p)
    p.add_argument("--lp-min", type=number_arg, default=100.0, help="lowest LP speed, r/min")
    p.add_argument("--lp-max", type=number_arg, default=8000.0, help="highest LP speed, r/min")
    p.add_argument("--speeds", type=number_arg, default=500,
                   help=f"number of speeds (default 500, at most {MAX_UNBALANCE_SPEEDS})")
    p.add_argument("--unbalance", action="append", metavar="DISC:KG_M:DEG",
                   help="an unbalance, e.g. D2:1e-4:0 (repeatable; default: from the config)")
    p.set_defaults(func=run)


def parse_unbalance(text: str, discs=None):
    """DISC:AMOUNT[:PHASE] with the config's ranges for amount (kg*m) and phase (deg);
    DISC one of `discs` (the description's disc names)."""
    from rig_nodes import validation as v
    from rig_nodes.model.config import PHASE, UNBALANCE
    from rig_nodes.model.unbalance import Unbalance
    parts = text.split(":")
    if len(parts) not in (2, 3):
        raise v.fail("--unbalance", text, "must be DISC:AMOUNT_KG_M[:PHASE_DEG], e.g. D2:1e-4:0")
    disc = parts[0] if discs is None else v.choice("--unbalance disc", parts[0], discs)
    try:
        amount = float(parts[1])
        phase = float(parts[2]) if len(parts) == 3 else 0.0
    except ValueError:
        raise v.fail("--unbalance", text, "amount and phase must be numbers") from None
    return Unbalance(disc, v.number("--unbalance amount", amount, low=UNBALANCE[0],
                                    high=UNBALANCE[1], unit="kg*m"),
                     v.number("--unbalance phase", phase, low=PHASE[0], high=PHASE[1],
                              unit="deg"))


def run(args):
    import numpy as np

    from rig_nodes import validation as v
    from rig_nodes.model.config import check_eccentricity
    from rig_nodes.model.unbalance import default_unbalances, unbalance_response
    from rig_nodes.units import RAD_S_PER_RPM
    lo, hi = rpm("--lp-min", args.lp_min), rpm("--lp-max", args.lp_max, low=1.0)
    if hi <= lo:
        raise v.fail("--lp-max", hi, f"must be greater than --lp-min ({lo:g} r/min)")
    n = count("--speeds", args.speeds, 1, MAX_UNBALANCE_SPEEDS)
    if args.unbalance and len(args.unbalance) > MAX_UNBALANCES:
        raise v.fail("--unbalance", f"{len(args.unbalance)} times",
                     f"at most {MAX_UNBALANCES} unbalances")
    for t in args.unbalance or ():
        parse_unbalance(t)                  # the form first, before the model is built
    ratio = ratio_of(args)
    cfg, system = load_system(args)
    unb = [parse_unbalance(t, list(cfg.discs)) for t in args.unbalance or ()]
    for u in unb:          # the config's rule: an eccentricity U/m a real disc can have
        check_eccentricity("--unbalance amount", u.amount, u.disc, cfg.discs[u.disc].mass)
    result = unbalance_response(system, unb or default_unbalances(cfg),
                                np.linspace(lo, hi, n) * RAD_S_PER_RPM, ratio=ratio)
    emit(args, result)
