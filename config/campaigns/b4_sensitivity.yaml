# How the critical speeds move with the inter-shaft bearing's stiffness.
#
# The paper gives no parameter table; the default B4 (2.99e6 N/m, calibrated to
# Table 1's 3528 and 4524 r/min) is one to two orders below a real roller
# bearing's. This sweep runs the frequency-domain model (Campbell diagram,
# standstill modes, unbalance response) over B4 = 1e6 .. 1e8 N/m on a log grid,
# ky and kz together (an isotropic bearing). summary.md plots the forward 1xLP
# critical speeds against B4 with Table 1's two values at the default B4.
#
#   ./rig campaign config/campaigns/b4_sensitivity.yaml --workers 2
#
# Schema: rig_nodes/campaign/spec.py (docs/campaigns.md).
name: b4_sensitivity
description: Forward 1xLP and 1xHP critical speeds vs the B4 radial stiffness (1e6..1e8 N/m)
kind: model
seed: 2026
base:
  rotor: default            # config/rotor.yaml
  model: lumped             # or fe
  sweep:
    lp_max_rpm: 8000        # Campbell and unbalance sweep up to this LP speed, r/min
    speeds: 200             # grid of the sweep (crossings are refined by root finding)
design:
  grid:
    - name: B4 stiffness
      paths: [inter_shaft_bearing.B4.ky, inter_shaft_bearing.B4.kz]
      log: {from: 1.0e6, to: 1.0e8, points: 21}    # N/m
