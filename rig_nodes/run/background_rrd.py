"""The .rrd of a finished `rig run`, written by a process of its own after the report.

`rig run` starts this module detached (its own session: a Ctrl-C in the terminal
after the run does not reach it) once the report is written, so converting the
bag to a Rerun recording is never on the run's critical path. It writes
``<name>.rrd.partial`` beside the target and renames it when complete: a
reader sees either no file or the whole recording. Its log (and any error) is
``rrd.log`` in the report folder.

    python -m rig_nodes.run.background_rrd BAG OUT.rrd MODEL [ROTOR_CONFIG]
"""

from __future__ import annotations

import os
import sys
from pathlib import Path


def partial_path(rrd: Path) -> Path:
    return rrd.with_name(rrd.name + ".partial")


def write_rrd(bag: Path, rrd: Path, model: str, rotor_config: str | None) -> Path:
    from rig_nodes.model.config import load_rotor_config
    from rig_nodes.model.registry import build_model
    from rig_nodes.viz.bag_export import export_bag
    system = build_model(model, load_rotor_config(rotor_config or None))
    tmp = partial_path(rrd)
    try:
        export_bag(bag, tmp, system=system)
        os.replace(tmp, rrd)
    finally:
        tmp.unlink(missing_ok=True)
    return rrd


def main(argv: list[str]) -> int:
    if len(argv) not in (3, 4):
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        return 2
    bag, rrd, model = Path(argv[0]), Path(argv[1]), argv[2]
    write_rrd(bag, rrd, model, argv[3] if len(argv) == 4 else None)
    print(f"wrote {rrd}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
