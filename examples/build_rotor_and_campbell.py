"""Build the default rotor, list its modes, draw the Campbell diagram, print Table 1.

    python examples/build_rotor_and_campbell.py [OUTPUT_DIR]
"""

import sys
from pathlib import Path

import numpy as np

from rig_nodes.model import RAD_S_PER_RPM, build_lumped, campbell, load_rotor_config, modal_analysis

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
cfg = load_rotor_config()                       # config/rotor.yaml, SI inside
system = build_lumped(cfg)                      # the paper's 16 DOF (FE: registry.build_model)
print(modal_analysis(system, 3000 * RAD_S_PER_RPM, 4500 * RAD_S_PER_RPM, n_modes=4).table())
lp = np.linspace(0.0, 6600.0, 200) * RAD_S_PER_RPM          # LP speeds, rad/s
diagram = campbell(system, lp, ratio=1.5)                    # HP = 1.5 x LP
for c in diagram.critical("LP", "forward")[:2]:              # the paper's Table 1: 3528, 4524
    print(f"1xLP forward critical: {c.lp_rpm:.1f} r/min LP ({c.mode})")
print("wrote", diagram.plot(out / "campbell.png"))
