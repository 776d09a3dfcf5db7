# A labelled fault dataset: every fault kind of the rig (rig_nodes/faults, `rig faults`)
# at three severities and three steady speeds, and the healthy rotor at the same speeds.
# Each case is a run case: the ROS-free simulator (rig simulate) writes a bag of an 8 s
# dwell (config/campaigns/schedules/dwell_*.yaml), the offline analyzer reads it. The
# dataset's rows carry the labels (fault_kind, fault.<kind>.<parameter>, label.severity,
# label.speed_rpm) next to the features (peaks of 1x, 2x of each shaft at every probe),
# summary.md the table of both, ready for a confusion matrix.
#
# Severities (the parameter that sets how bad the fault is; the others are the kind's
# defaults, docs/faults.md):
#   unbalance_change       amount_g_mm 50 / 200 / 500 on the fan disc D1, from t = 2 s (blade loss)
#   coupling_misalignment  parallel_um 100 / 300 / 600
#   rub                    D2 against a casing of 100 um clearance offset by 90 / 97 / 99.5 um
#                          (gap 10 / 3 / 0.5 um on one side: a partial rub)
#   support_looseness      B1 with a gap of 20 / 50 / 150 um
#   intershaft_bearing     B4 as a ball bearing with a radial clearance of 5 / 20 / 50 um
#   crack                  a breathing crack in the coupling, depth a/D 0.1 / 0.25 / 0.4
#
#   ./rig campaign config/campaigns/fault_dataset.yaml --workers 2
name: fault_dataset
description: Every fault kind at three severities and three dwell speeds, and the healthy rotor
kind: run
seed: 14
base:
  schedule: schedules/dwell_3500.yaml   # each case names its own dwell
  orders: [0.5xLP, 1xLP, 1xHP, 2xLP, 2xHP, 3xLP]   # 0.5xLP: rub and looseness sub-harmonics
  keep_bags: false
design:
  cases:
    - {name: healthy at 2500, schedule: schedules/dwell_2500.yaml, labels: {severity: none, speed_rpm: 2500}}
    - {name: healthy at 3500, schedule: schedules/dwell_3500.yaml, labels: {severity: none, speed_rpm: 3500}}
    - {name: healthy at 5000, schedule: schedules/dwell_5000.yaml, labels: {severity: none, speed_rpm: 5000}}
    - {name: unbalance_change low at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: unbalance_change, disc: D1, start_s: 2.0, amount_g_mm: 50.0}], labels: {severity: low, speed_rpm: 2500}}
    - {name: unbalance_change low at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: unbalance_change, disc: D1, start_s: 2.0, amount_g_mm: 50.0}], labels: {severity: low, speed_rpm: 3500}}
    - {name: unbalance_change low at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: unbalance_change, disc: D1, start_s: 2.0, amount_g_mm: 50.0}], labels: {severity: low, speed_rpm: 5000}}
    - {name: unbalance_change medium at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: unbalance_change, disc: D1, start_s: 2.0, amount_g_mm: 200.0}], labels: {severity: medium, speed_rpm: 2500}}
    - {name: unbalance_change medium at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: unbalance_change, disc: D1, start_s: 2.0, amount_g_mm: 200.0}], labels: {severity: medium, speed_rpm: 3500}}
    - {name: unbalance_change medium at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: unbalance_change, disc: D1, start_s: 2.0, amount_g_mm: 200.0}], labels: {severity: medium, speed_rpm: 5000}}
    - {name: unbalance_change high at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: unbalance_change, disc: D1, start_s: 2.0, amount_g_mm: 500.0}], labels: {severity: high, speed_rpm: 2500}}
    - {name: unbalance_change high at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: unbalance_change, disc: D1, start_s: 2.0, amount_g_mm: 500.0}], labels: {severity: high, speed_rpm: 3500}}
    - {name: unbalance_change high at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: unbalance_change, disc: D1, start_s: 2.0, amount_g_mm: 500.0}], labels: {severity: high, speed_rpm: 5000}}
    - {name: coupling_misalignment low at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: coupling_misalignment, parallel_um: 100.0}], labels: {severity: low, speed_rpm: 2500}}
    - {name: coupling_misalignment low at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: coupling_misalignment, parallel_um: 100.0}], labels: {severity: low, speed_rpm: 3500}}
    - {name: coupling_misalignment low at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: coupling_misalignment, parallel_um: 100.0}], labels: {severity: low, speed_rpm: 5000}}
    - {name: coupling_misalignment medium at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: coupling_misalignment, parallel_um: 300.0}], labels: {severity: medium, speed_rpm: 2500}}
    - {name: coupling_misalignment medium at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: coupling_misalignment, parallel_um: 300.0}], labels: {severity: medium, speed_rpm: 3500}}
    - {name: coupling_misalignment medium at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: coupling_misalignment, parallel_um: 300.0}], labels: {severity: medium, speed_rpm: 5000}}
    - {name: coupling_misalignment high at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: coupling_misalignment, parallel_um: 600.0}], labels: {severity: high, speed_rpm: 2500}}
    - {name: coupling_misalignment high at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: coupling_misalignment, parallel_um: 600.0}], labels: {severity: high, speed_rpm: 3500}}
    - {name: coupling_misalignment high at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: coupling_misalignment, parallel_um: 600.0}], labels: {severity: high, speed_rpm: 5000}}
    - {name: rub low at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: rub, at: D2, clearance_um: 100.0, offset_um: 90.0}], labels: {severity: low, speed_rpm: 2500}}
    - {name: rub low at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: rub, at: D2, clearance_um: 100.0, offset_um: 90.0}], labels: {severity: low, speed_rpm: 3500}}
    - {name: rub low at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: rub, at: D2, clearance_um: 100.0, offset_um: 90.0}], labels: {severity: low, speed_rpm: 5000}}
    - {name: rub medium at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: rub, at: D2, clearance_um: 100.0, offset_um: 97.0}], labels: {severity: medium, speed_rpm: 2500}}
    - {name: rub medium at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: rub, at: D2, clearance_um: 100.0, offset_um: 97.0}], labels: {severity: medium, speed_rpm: 3500}}
    - {name: rub medium at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: rub, at: D2, clearance_um: 100.0, offset_um: 97.0}], labels: {severity: medium, speed_rpm: 5000}}
    - {name: rub high at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: rub, at: D2, clearance_um: 100.0, offset_um: 99.5}], labels: {severity: high, speed_rpm: 2500}}
    - {name: rub high at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: rub, at: D2, clearance_um: 100.0, offset_um: 99.5}], labels: {severity: high, speed_rpm: 3500}}
    - {name: rub high at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: rub, at: D2, clearance_um: 100.0, offset_um: 99.5}], labels: {severity: high, speed_rpm: 5000}}
    - {name: support_looseness low at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: support_looseness, support: B1, gap_um: 20.0}], labels: {severity: low, speed_rpm: 2500}}
    - {name: support_looseness low at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: support_looseness, support: B1, gap_um: 20.0}], labels: {severity: low, speed_rpm: 3500}}
    - {name: support_looseness low at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: support_looseness, support: B1, gap_um: 20.0}], labels: {severity: low, speed_rpm: 5000}}
    - {name: support_looseness medium at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: support_looseness, support: B1, gap_um: 50.0}], labels: {severity: medium, speed_rpm: 2500}}
    - {name: support_looseness medium at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: support_looseness, support: B1, gap_um: 50.0}], labels: {severity: medium, speed_rpm: 3500}}
    - {name: support_looseness medium at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: support_looseness, support: B1, gap_um: 50.0}], labels: {severity: medium, speed_rpm: 5000}}
    - {name: support_looseness high at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: support_looseness, support: B1, gap_um: 150.0}], labels: {severity: high, speed_rpm: 2500}}
    - {name: support_looseness high at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: support_looseness, support: B1, gap_um: 150.0}], labels: {severity: high, speed_rpm: 3500}}
    - {name: support_looseness high at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: support_looseness, support: B1, gap_um: 150.0}], labels: {severity: high, speed_rpm: 5000}}
    - {name: intershaft_bearing low at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: intershaft_bearing, clearance_um: 5.0}], labels: {severity: low, speed_rpm: 2500}}
    - {name: intershaft_bearing low at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: intershaft_bearing, clearance_um: 5.0}], labels: {severity: low, speed_rpm: 3500}}
    - {name: intershaft_bearing low at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: intershaft_bearing, clearance_um: 5.0}], labels: {severity: low, speed_rpm: 5000}}
    - {name: intershaft_bearing medium at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: intershaft_bearing, clearance_um: 20.0}], labels: {severity: medium, speed_rpm: 2500}}
    - {name: intershaft_bearing medium at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: intershaft_bearing, clearance_um: 20.0}], labels: {severity: medium, speed_rpm: 3500}}
    - {name: intershaft_bearing medium at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: intershaft_bearing, clearance_um: 20.0}], labels: {severity: medium, speed_rpm: 5000}}
    - {name: intershaft_bearing high at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: intershaft_bearing, clearance_um: 50.0}], labels: {severity: high, speed_rpm: 2500}}
    - {name: intershaft_bearing high at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: intershaft_bearing, clearance_um: 50.0}], labels: {severity: high, speed_rpm: 3500}}
    - {name: intershaft_bearing high at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: intershaft_bearing, clearance_um: 50.0}], labels: {severity: high, speed_rpm: 5000}}
    - {name: crack low at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: crack, depth_ratio: 0.1}], labels: {severity: low, speed_rpm: 2500}}
    - {name: crack low at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: crack, depth_ratio: 0.1}], labels: {severity: low, speed_rpm: 3500}}
    - {name: crack low at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: crack, depth_ratio: 0.1}], labels: {severity: low, speed_rpm: 5000}}
    - {name: crack medium at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: crack, depth_ratio: 0.25}], labels: {severity: medium, speed_rpm: 2500}}
    - {name: crack medium at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: crack, depth_ratio: 0.25}], labels: {severity: medium, speed_rpm: 3500}}
    - {name: crack medium at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: crack, depth_ratio: 0.25}], labels: {severity: medium, speed_rpm: 5000}}
    - {name: crack high at 2500, schedule: schedules/dwell_2500.yaml, faults: [{kind: crack, depth_ratio: 0.4}], labels: {severity: high, speed_rpm: 2500}}
    - {name: crack high at 3500, schedule: schedules/dwell_3500.yaml, faults: [{kind: crack, depth_ratio: 0.4}], labels: {severity: high, speed_rpm: 3500}}
    - {name: crack high at 5000, schedule: schedules/dwell_5000.yaml, faults: [{kind: crack, depth_ratio: 0.4}], labels: {severity: high, speed_rpm: 5000}}
