# Monte Carlo of the run-up: how much the measured critical speeds, their
# amplification factors and the peak amplitudes scatter with the unbalance a
# balancing grade leaves (amount and heavy-spot angle of the LPT and HPT
# unbalances) and with the B3/B4 stiffness tolerance of a bearing batch.
# Each case is a run case: the default run-up (config/schedules/runup.yaml,
# LP 300 -> 6000 r/min at 100 r/min/s) through the ROS-free simulator and the
# offline analyzer; summary.md shows histograms and scatter plots.
#
#   ./rig campaign config/campaigns/unbalance_monte_carlo.yaml --workers 2
name: unbalance_monte_carlo
description: Run-up with random LP/HP unbalance and B3/B4 stiffness scatter
kind: run
seed: 2026
base:
  schedule: runup
  orders: [1xLP, 1xHP, 2xLP, 2xHP]
design:
  random:
    cases: 24
    parameters:
      - name: LPT unbalance
        path: unbalance[0].amount          # kg*m; the default is 1e-4 (10 g at 10 mm)
        lognormal: {median: 1.0e-4, sigma: 0.3}
      - name: LPT heavy spot
        path: unbalance[0].phase           # deg
        uniform: {low: -180, high: 180}
      - name: HPT unbalance
        path: unbalance[1].amount          # kg*m; default 5e-5
        lognormal: {median: 5.0e-5, sigma: 0.3}
      - name: HPT heavy spot
        path: unbalance[1].phase
        uniform: {low: -180, high: 180}
      - name: B4 stiffness
        paths: [inter_shaft_bearing.B4.ky, inter_shaft_bearing.B4.kz]
        normal: {mean: 2.98957e6, std: 1.5e5}   # N/m, 5 % batch scatter
      - name: B3 stiffness
        paths: [supports.B3.ky, supports.B3.kz]
        normal: {mean: 1.39208e6, std: 7.0e4}
