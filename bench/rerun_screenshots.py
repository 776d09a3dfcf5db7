"""Screenshots of every tab of the rig's Rerun blueprint at the critical speeds.

`rerun --screenshot-to` shows the newest time of a recording and the blueprint's
active tab, and cannot move the time cursor or switch tabs.  So this script
simulates a run-up (HP = 1.5 x LP, 100 r/min/s) that *ends* at each critical
speed of the default rotor (Table 1: 3528 and 4524 r/min LP), converts it to an
.rrd as `rig view` does, saves one blueprint per tab (the same blueprint with
another `active_tab`), and takes one screenshot per tab:

    Xvfb :77 &        # apt-get install -y xvfb mesa-vulkan-drivers
    DISPLAY=:77 .venv/bin/python bench/rerun_screenshots.py OUT_DIR

Needs a display (Xvfb) and mesa's software Vulkan: not run by the test suite.
Prints one `name: value` line per screenshot (the PNG path), last.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

CRITICAL_LP_RPM = (3528.0, 4524.0)
RAMP_RPM_S = 100.0
RUN_S = 3.0                     # the run-up before each critical speed
RATIO = 1.5


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--rerun", default=str(Path(sys.executable).with_name("rerun")))
    ap.add_argument("--window-size", default="1600x1000")
    args = ap.parse_args(argv)
    from rig_nodes.model.config import load_rotor_config
    from rig_nodes.model.modal import RAD_S_PER_RPM
    from rig_nodes.model.registry import build_model
    from rig_nodes.model.unbalance import default_unbalances
    from rig_nodes.viz import ViewOptions, export_bag
    from rig_nodes.viz.blueprint import RigLayout, default_blueprint
    from rig_nodes.viz.model_scene import build_model_scene
    from rig_nodes.viz.sim_bag import write_simulated_bag
    from rig_nodes.viz.sink import APPLICATION_ID

    cfg = load_rotor_config(None)
    system = build_model("lumped", cfg)
    options = ViewOptions()
    scene = build_model_scene(system, options)
    layout = RigLayout(tuple(c.name for c in system.probe_channels),
                       tuple(c.name for c in system.bearing_channels), options.bode_orders)
    args.out.mkdir(parents=True, exist_ok=True)
    figures = {}
    for crit in CRITICAL_LP_RPM:
        start_rpm = crit - RAMP_RPM_S * RUN_S
        def setpoint(t, start_rpm=start_rpm):
            lp = (start_rpm + RAMP_RPM_S * t) * RAD_S_PER_RPM
            return lp, RATIO * lp
        bag = args.out / f"runup_to_{crit:.0f}"
        # a small file: the viewer takes its screenshot after a few frames, and the
        # cursor (following the data) must have reached the end by then
        params = {"lp_initial_rpm": start_rpm, "hp_initial_rpm": RATIO * start_rpm, "seed": 3,
                  "sample_rate_hz": 5000.0, "block_size": 500}
        write_simulated_bag(bag, system, default_unbalances(cfg), RUN_S, sim_params=params,
                            setpoint=setpoint)
        rrd = args.out / f"runup_to_{crit:.0f}.rrd"
        export_bag(bag, rrd, system=system, options=options)
        n_tabs = len(default_blueprint(layout, scene, options).root_container.contents)
        for i in range(n_tabs):
            bp = default_blueprint(layout, scene, options, active_tab=i, follow=True)
            rbl = args.out / f"tab{i}.rbl"
            bp.save(APPLICATION_ID, rbl)
            png = args.out / f"lp{crit:.0f}_tab{i}.png"
            t0 = time.perf_counter()
            subprocess.run([args.rerun, "--screenshot-to", str(png), "--window-size",
                            args.window_size, str(rrd), str(rbl)], check=True, timeout=300)
            figures[f"lp{crit:.0f}_tab{i} ({time.perf_counter() - t0:.0f} s)"] = str(png)
    for name, value in figures.items():
        print(f"{name}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
