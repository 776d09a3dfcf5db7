"""`rig simulate`: the rig's simulator and bag writer without ROS."""

from rig_nodes.cli._common import number_arg


def register(sub):
    p = sub.add_parser(
        "simulate", help="simulate a schedule (with faults) into a bag, without ROS",
        description="Runs the rig's simulator (same parameters, rotor config, block cut and "
                    "seed as `rig run`, so the same samples) over a schedule and writes the "
                    "topics the simulator publishes (probes, bearing forces, shafts, "
                    "keyphasor, /clock, the fault labels /rig/faults) into a bag. Faults: "
                    "--fault KIND[:key=value,...][@START[-END]] (repeatable; `rig faults` "
                    "lists kinds and parameters) and the schedule's faults: list.")
    p.add_argument("--schedule", default="runup",
                   help="schedule name in config/schedules or a YAML path (default runup)")
    p.add_argument("--fault", action="append", default=[], metavar="SPEC",
                   help="a fault, e.g. coupling_misalignment:parallel_um=300@2 (repeatable)")
    p.add_argument("--duration", type=number_arg, metavar="S",
                   help="sim time to run, s (default: the schedule's length + 1 s)")
    p.add_argument("--seed", type=number_arg, default=0, help="probe noise / runout seed")
    p.add_argument("--model", default="lumped", help="lumped (default) or fe")
    p.add_argument("--config", help="rotor config YAML (default config/rotor.yaml)")
    p.add_argument("--bag", required=True, metavar="DIR", help="bag folder to create")
    p.add_argument("--json", action="store_true",
                   help="print {bag, sim_time_s, wall_time_s, faults} as JSON")
    p.set_defaults(func=run)


def run(args):
    import json
    from pathlib import Path

    from rig_nodes import validation as v
    from rig_nodes.faults import parse_fault
    from rig_nodes.model.registry import model_names
    from rig_nodes.run.offline import SimulateRequest, simulate

    faults = [parse_fault(text, f"--fault[{i}]") for i, text in enumerate(args.fault)]
    request = SimulateRequest(
        rotor_config=args.config, model=v.choice("--model", args.model, model_names()),
        schedule=args.schedule, duration_s=args.duration,
        seed=v.number("--seed", args.seed, low=0, high=2**31 - 1, integer=True),
        faults=faults, bag_dir=Path(args.bag))
    result = simulate(request)
    if args.json:
        print(json.dumps(result.to_dict(), indent=1))
    else:
        print(f"simulated {result.sim_time_s:.1f} s in {result.wall_time_s:.1f} s "
              f"({result.sim_time_s / max(result.wall_time_s, 1e-9):.1f}x real time); "
              f"bag: {result.bag}" + (f"; faults: {', '.join(f['kind'] for f in result.faults)}"
                                     if result.faults else ""))
    return 0
