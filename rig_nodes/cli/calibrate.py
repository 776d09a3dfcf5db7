"""`rig calibrate`: tune stiffnesses so the model hits target critical speeds."""

from rig_nodes.cli._common import add_speed_law_options, number_arg, ratio_of


def register(sub):
    p = sub.add_parser("calibrate", help="fit stiffnesses to target forward 1xLP critical speeds")
    p.add_argument("--config", help="rotor config YAML (default: config/rotor.yaml)")
    p.add_argument("--targets", type=number_arg, nargs="+", default=[3528.0, 4524.0],
                   help="target critical speeds, r/min (default: Table 1, 3528 4524)")
    p.add_argument("--params", nargs="+", default=["B3", "B4"],
                   help="stiffness groups to scale: a support or inter-shaft bearing name "
                        "(ky, kz), <bearing>_theta, a connector or flexible shaft name (EI) "
                        "(default: B3 B4)")
    p.add_argument("--output", help="write the calibrated config here (comments kept)")
    p.add_argument("--json", action="store_true")
    add_speed_law_options(p)
    p.set_defaults(func=run)


def run(args):
    import json

    from rig_nodes.cli._common import output_file, rpm
    from rig_nodes.errors import StorageError
    from rig_nodes.model.calibrate import calibrate
    from rig_nodes.model.config import load_rotor_config
    from rig_nodes.paths import DEFAULT_ROTOR_CONFIG
    targets = [rpm("--targets", t, low=1.0) for t in args.targets]
    if args.output:
        output_file("--output", args.output)
    ratio = ratio_of(args)
    src = args.config or DEFAULT_ROTOR_CONFIG
    result = calibrate(load_rotor_config(src), targets, args.params, ratio=ratio)
    if args.output:
        try:
            result.write(src, args.output)
        except OSError as exc:
            raise StorageError(f"--output = {args.output!r}: cannot be written "
                           f"({exc.strerror})") from None
    if args.json:
        print(json.dumps({**result.to_dict(), "output": args.output}, indent=1))
    else:
        print(result.table())
        if args.output:
            print(f"written: {args.output}")
