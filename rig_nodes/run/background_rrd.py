"""The .rrd of a finished `rig run`, written by a process of its own after the report.

`rig run` starts this module detached (its own session: a Ctrl-C in the terminal
after the run does not reach it) once the report is written, so converting the
bag to a Rerun recording is never on the run's critical path. It writes
``<name>.rrd.partial`` beside the target and renames it when complete: a
reader sees either no file or the whole recording. Its log (and any error) is
``rrd.log`` in the report folder.

    python -m rig_nodes.run.background_rrd BAG OUT.rrd MODEL WAVEFORM_RATE_HZ [ROTOR_CONFIG]
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

# Probe and force samples kept per second in the run's recording (rig view's default is
# 5000): at least 3 per period of the highest order shown, 2x the top shaft speed
# (waveform_rate_hz), and at least this: 2xHP at the default run-up's 9000 r/min is
# 300 Hz. Above the kept rate's Nyquist there is only the probe noise and the
# quasi-static high modes. ~0.9 MB per sim second instead of ~2.5; the full rate stays
# in the bag (`rig view BAG --waveform-rate 0`).
MIN_WAVEFORM_RATE_HZ = 1000.0
SAMPLES_PER_PERIOD = 3.0


def waveform_rate_hz(top_speed_rpm: float) -> float:
    """Samples per second that keep SAMPLES_PER_PERIOD of 2x `top_speed_rpm`, in
    steps of 500 Hz, at least MIN_WAVEFORM_RATE_HZ."""
    need = SAMPLES_PER_PERIOD * 2.0 * top_speed_rpm / 60.0
    return max(MIN_WAVEFORM_RATE_HZ, 500.0 * math.ceil(need / 500.0))


def partial_path(rrd: Path) -> Path:
    return rrd.with_name(rrd.name + ".partial")


def write_rrd(bag: Path, rrd: Path, model: str, rate_hz: float,
              rotor_config: str | None) -> Path:
    from rig_nodes.model.config import load_rotor_config
    from rig_nodes.model.registry import build_model
    from rig_nodes.viz.bag_export import export_bag
    from rig_nodes.viz.options import ViewOptions
    system = build_model(model, load_rotor_config(rotor_config or None))
    tmp = partial_path(rrd)
    try:
        export_bag(bag, tmp, system=system,
                   options=ViewOptions(waveform_rate_hz=rate_hz))
        os.replace(tmp, rrd)
    finally:
        tmp.unlink(missing_ok=True)
    return rrd


def main(argv: list[str]) -> int:
    if len(argv) not in (4, 5):
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        return 2
    bag, rrd, model, rate = Path(argv[0]), Path(argv[1]), argv[2], float(argv[3])
    write_rrd(bag, rrd, model, rate, argv[4] if len(argv) == 5 else None)
    print(f"wrote {rrd}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
