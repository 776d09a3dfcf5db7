"""`rig validate`: analytical (lumped) vs FE natural frequencies and modes (paper Figs. 7-9).

Writes validation.md, validation.json and mode-shape PNGs to the output folder
and prints the coupled-system table (or, with --json, the report's numbers).
Exit status 0 when the coupled system meets the acceptance, 1 when not.
"""


def register(sub):
    p = sub.add_parser("validate", help="compare the lumped and the FE model (frequencies, MAC)")
    p.add_argument("--config", help="rotor config YAML (default: config/rotor.yaml)")
    p.add_argument("--output", help="report folder (default: reports/validation)")
    p.add_argument("--json", action="store_true", help="print the numbers as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    import json
    import sys

    from rig_nodes.cli._common import _finite, output_dir
    from rig_nodes.errors import StorageError
    from rig_nodes.model.config import load_rotor_config
    from rig_nodes.model.lumped_vs_fe import validate
    from rig_nodes.model.registry import build_model
    from rig_nodes.paths import REPORTS_DIR

    out = args.output or REPORTS_DIR / "validation"
    output_dir("--output", out)
    cfg = load_rotor_config(args.config)
    build_model("lumped", cfg)         # refuses a rotor whose modes are absurd
    if "fe" in cfg.extra:
        build_model("fe", cfg)
    report = validate(cfg)
    try:
        paths = report.write(out)
    except OSError as exc:
        raise StorageError(f"--output = {str(out)!r}: cannot be written "
                           f"({exc.strerror})") from None
    if args.json:
        json.dump(_finite(report.to_dict()), sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        case = report.cases["coupled"]
        print(f"{case.title}: analytical (lumped) vs FE, first {len(case.pairs)} modes")
        print(f"{'mode':>4} {'analytical Hz':>14} {'FE Hz':>9} {'error':>8} {'MAC':>6}  character")
        for p in case.pairs:
            print(f"{p.mode:>4} {p.analytical_hz:>14.2f} {p.fe_hz:>9.2f} "
                  f"{p.relative_error * 100:>+7.2f}% {p.mac:>6.3f}  {p.fe_character}"
                  + ("" if p.meets else "  (misses acceptance)"))
        print(f"acceptance {'met' if report.accepted else 'NOT met'}; report: {paths['report']}")
    return 0 if report.accepted else 1
