"""``rig analyze BAG``: order analysis of a recorded run -> critical speeds, plots, JSON."""

from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "analyze", help="order-track a recorded bag: Bode/polar plots, critical speeds, JSON",
        description="Reads /rig/probes with /rig/shaft_block (or /rig/keyphasor) from a bag, "
                    "runs the offline zero-phase order tracker over the whole run, finds the "
                    "critical speeds on the 1x Bode data (API 684 amplification factor and "
                    "separation margin) and writes bode_<order>.png, polar_<order>.png, "
                    "order_map_<probe>.png, bode.csv and summary.json. Amplitudes are 0-pk and "
                    "pk-pk; phase is the Bently lag (deg, 0-360) and the math phase. A damaged "
                    "bag is analysed up to the damage, with a warning. Amplitude peaks that "
                    "are not swept resonances (noise, data or ramp edge, constant speed, "
                    "AF > 50, no phase turn) are listed with the reason, not reported.")
    p.add_argument("bag", help="bag directory (or .mcap file)")
    p.add_argument("-o", "--output", metavar="DIR",
                   help="report folder (default: reports/<bag name>/ in the repository)")
    p.add_argument("--json", action="store_true", help="print the JSON summary instead of a table")
    p.add_argument("--orders", nargs="+", metavar="ORDER",
                   help="orders to track (default 1xLP 1xHP 2xLP 2xHP): n xLP or n xHP with n "
                        "a positive rational (0.5xLP, 1/3xHP, 3xLP) or a combination of both "
                        "shafts with integers (1xHP-1xLP, 2xLP+1xHP); at most 16. Orders that "
                        "coincide under the run's speed law are tracked once and named")
    p.add_argument("--bandwidth", type=float, metavar="HZ",
                   help="tracking bandwidth (default: automatic, sqrt of the fastest sweep "
                        "rate, at least 0.5 Hz and 4 / record length)")
    p.add_argument("--operating-range", type=float, nargs=2, metavar=("MIN", "MCS"),
                   help="LP operating range, r/min (minimum operating speed, maximum "
                        "continuous speed) for the separation margins")
    p.add_argument("--hp-operating-range", type=float, nargs=2, metavar=("MIN", "MCS"),
                   help="HP operating range, r/min")
    p.add_argument("--schedule", metavar="NAME",
                   help="take the operating ranges from this schedule's dwell speeds (default: "
                        "the schedule recorded on /rig/schedule_state, if any)")
    p.add_argument("--spectrum", action="store_true",
                   help="also the full spectrum of each x/y probe pair (FFT of x + i y: "
                        "forward whirl at f > 0, backward at f < 0) as a waterfall against "
                        "speed: waterfall_<station>.png and 'spectrum' (main lines) in the JSON")
    p.add_argument("--spectrum-window", type=float, metavar="S",
                   help="segment length of the spectra, s (default 1: 1 Hz resolution; "
                        "0.01-60); implies --spectrum")
    p.add_argument("--no-plots", action="store_true", help="skip the PNGs (faster)")
    p.set_defaults(func=run)


def run(args) -> int:
    import json
    import sys
    import warnings
    from pathlib import Path

    from rig_nodes import validation as v
    from rig_nodes.analysis.bag_analysis import analyze_bag
    from rig_nodes.paths import REPORTS_DIR

    bandwidth = None if args.bandwidth is None else v.positive("--bandwidth", args.bandwidth,
                                                                "Hz")
    ranges = {}
    if args.operating_range:
        ranges["lp"] = tuple(args.operating_range)
    if args.hp_operating_range:
        ranges["hp"] = tuple(args.hp_operating_range)
    output = Path(args.output) if args.output else REPORTS_DIR / Path(args.bag).resolve().name
    with warnings.catch_warnings():
        # The analysis lists every warning in its result; print them once, below.
        warnings.simplefilter("ignore")
        analysis = analyze_bag(args.bag, output, orders=args.orders, bandwidth_hz=bandwidth,
                               operating_range_rpm=ranges or None, schedule=args.schedule,
                               plots=not args.no_plots, spectrum=args.spectrum,
                               spectrum_window_s=args.spectrum_window)
    if args.json:
        json.dump(analysis.to_dict(), sys.stdout, indent=1)
        sys.stdout.write("\n")
        for w in analysis.warnings:
            print(f"rig analyze: warning: {w}", file=sys.stderr)
    else:
        print(analysis.table())
        print(f"report: {output} ({', '.join(sorted(p.name for p in analysis.files.values()))})")
    return 0
