"""``rig compare A B ...``: Bode/polar overlays and critical speeds of runs, bags, campaigns."""

from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "compare", help="overlay the Bode/polar plots and list the critical speeds of runs, "
                        "bags or campaign cases",
        description="Each input is a bag, a report folder of rig run / rig analyze, or a "
                    "campaign case DIR#N (DIR: the campaign's output folder, N: the case "
                    "index; a run case's kept bag, or a model case's steady-state response). "
                    "Writes bode_1xLP.png, bode_1xHP.png, polar_*.png and compare.json.")
    p.add_argument("inputs", nargs="+", help="2 to 12 bags, report folders or DIR#N")
    p.add_argument("--probe", help="probe channel, e.g. D2_x (default: the largest 1x "
                                   "response of the first input)")
    p.add_argument("-o", "--out", metavar="DIR",
                   help="output folder (default: reports/compare/)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def run(args) -> int:
    import json
    import sys
    from pathlib import Path

    from rig_nodes import validation as v
    from rig_nodes.campaign.compare import MAX_INPUTS, compare, table_text
    from rig_nodes.paths import REPORTS_DIR
    if not 2 <= len(args.inputs) <= MAX_INPUTS:
        raise v.fail("inputs", f"{len(args.inputs)} given", f"compare 2..{MAX_INPUTS} inputs")
    out = Path(args.out) if args.out else REPORTS_DIR / "compare"
    if out.exists() and not out.is_dir():
        raise v.fail("--out", str(out), "exists and is not a folder")
    data = compare(args.inputs, out, args.probe)
    if args.json:
        json.dump(data, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(table_text(data))
    return 0
