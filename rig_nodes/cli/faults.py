"""`rig faults`: the fault kinds, their parameters (unit, default, range, meaning)."""


def register(sub):
    p = sub.add_parser(
        "faults", help="list the fault kinds and their parameters",
        description="Every fault kind the simulator knows (rig simulate/run --fault, the "
                    "faults: list of a schedule, the simulator's set_faults service), with "
                    "its parameters: name, unit, default, range (or choices) and meaning, "
                    "its source and the signature to expect; and the point names of the "
                    "model a fault can act on. docs/faults.md has the equations.")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--model", default="lumped", help="model whose point names to list")
    p.set_defaults(func=run)


def run(args):
    import json

    from rig_nodes import validation as v
    from rig_nodes.faults import kinds_table
    from rig_nodes.faults.points import point_names
    from rig_nodes.model.config import load_rotor_config
    from rig_nodes.model.registry import build_model, model_names

    model = v.choice("--model", args.model, model_names())
    points = point_names(build_model(model, load_rotor_config()))
    kinds = kinds_table()
    if args.json:
        print(json.dumps({"kinds": kinds, "points": {model: points}}, indent=1))
        return 0
    for kind in kinds:
        print(f"{kind['kind']}: {kind['summary']}")
        for p in kind["params"]:
            allowed = (", ".join(p["choices"]) if isinstance(p.get("choices"), list) else
                       "a point name" if "choices" in p else
                       f"{p['range'][0]:g}..{p['range'][1]:g}")
            print(f"  {p['name']:<20} {p['unit'] or '-':<6} default {p['default']!s:<8} "
                  f"{allowed:<16} {p['meaning']}")
        print(f"  signature: {kind['signature']}")
        print(f"  source: {kind['source']}")
    print(f"points ({model} model): {', '.join(points)}")
    print("syntax: --fault KIND[:key=value,...][@START[-END]] (s of sim time); docs/faults.md")
    return 0
