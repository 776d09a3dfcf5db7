"""`rig run`: the main job — a run-up on the virtual rig, recorded, analysed, reported."""


def register(sub):
    p = sub.add_parser(
        "run", help="run a test on the virtual rig: run-up -> bag -> analysis -> report",
        description="Launches the rig on sim time (simulator, speed node, analyzer, "
                    "recorder), runs the schedule through the critical speeds with the "
                    "config's unbalance, records a bag under bags/, analyses it and writes a "
                    "report folder under reports/ (critical speeds measured vs the model "
                    "and the paper's Table 1, Campbell/Bode/polar PNGs, summary.md, .rrd).")
    p.add_argument("--schedule", default="runup",
                   help="schedule name in config/schedules or a YAML path (default runup)")
    p.add_argument("--config", help="rotor config YAML (default config/rotor.yaml)")
    p.add_argument("--model", default="lumped", help="lumped (default) or fe")
    p.add_argument("--duration", type=float, default=0.0,
                   help="sim time to run, s (default: the schedule's length)")
    p.add_argument("--realtime", action="store_true",
                   help="pace sim time with the wall clock (default: batch, as fast as it goes)")
    p.add_argument("--viewer", action="store_true", help="open the Rerun viewer at the end")
    p.add_argument("--seed", type=int, default=0, help="probe noise / runout seed (default 0)")
    p.add_argument("--output", help="report folder (default reports/run_<date>-<time>)")
    p.add_argument("--bag", help="bag folder to create (default bags/run_<date>-<time>)")
    p.add_argument("--domain-id", type=int, help="ROS_DOMAIN_ID (default: the environment's, "
                                                 "else one derived from the pid)")
    p.add_argument("--fault", action="append", default=[], metavar="SPEC",
                   help="a fault, KIND[:key=value,...][@START[-END]] (repeatable; `rig faults` "
                        "lists kinds and parameters, docs/faults.md)")
    p.add_argument("--json", action="store_true",
                   help="end with a JSON object (report_dir, bag, rrd, critical_speeds)")
    p.set_defaults(func=run)


def run(args):
    import json
    import sys

    from rig_nodes import validation as v
    from rig_nodes.cli.view import require_display
    from rig_nodes.run.orchestrate import RunInterrupted, RunOptions, run_rig
    if args.viewer:
        require_display("--viewer")
    from rig_nodes.faults import parse_fault
    faults = [parse_fault(text, f"--fault[{i}]") for i, text in enumerate(args.fault)]
    opts = RunOptions(faults=faults,
        schedule=args.schedule, rotor_config=args.config, model=args.model,
        # At most a day of sim time, as a schedule (rig_nodes/schedule/bounds.py).
        duration_s=v.number("--duration", args.duration, low=0.0, high=86400.0, unit="s"),
        realtime=args.realtime,
        viewer=args.viewer, seed=v.number("--seed", args.seed, low=0, high=2**31 - 1,
                                          integer=True),
        report_dir=args.output, bag=args.bag,
        domain_id=None if args.domain_id is None else v.number(
            "--domain-id", args.domain_id, low=0, high=232, integer=True))
    stream = sys.stderr if args.json else sys.stdout
    try:
        result = run_rig(opts, stream=stream)
    except RunInterrupted as exc:
        print(f"rig run: interrupted: {exc}", file=sys.stderr)
        return 130
    # A run stopped by Ctrl-C still reports what was recorded, and says so by its status.
    status = 130 if result.partial else 0
    if args.json:
        print(json.dumps(result.to_dict(), indent=1, default=float))
        return status
    print("\ncritical speeds, r/min of the order's shaft: measured (analyzer, Bode peak), "
          "model critical (Campbell crossing), model steady-state peak at the probe")
    print(f"{'order':>6} {'probe':>6} {'measured':>10} {'critical':>10} {'error':>8} "
          f"{'peak':>10} {'error':>8}  mode")
    for c in sorted(result.comparisons, key=lambda c: (c.order, c.measured_rpm, c.probe)):
        d = c.to_dict()
        pred = "-" if c.predicted_rpm is None else f"{c.predicted_rpm:.1f}"
        err = "-" if c.error_pct is None else f"{c.error_pct:+.2f}%"
        peak = "-" if c.model_peak_rpm is None else f"{c.model_peak_rpm:.1f}"
        perr = "-" if d["error_vs_model_peak_pct"] is None else \
            f"{d['error_vs_model_peak_pct']:+.2f}%"
        print(f"{c.order:>6} {c.probe:>6} {c.measured_rpm:>10.1f} {pred:>10} {err:>8} "
              f"{peak:>10} {perr:>8}  {c.mode}")
    print(f"\nreport: {result.report_dir / 'summary.md'}\nbag:    {result.bag}\n"
          f"rerun:  {result.rrd}\n({result.sim_time_s:.1f} s of sim time in "
          f"{result.wall_time_s:.1f} s)")
    if result.partial:
        print(f"partial run: {result.partial}")
    return status
