# Parameters of the simulation node (rig_nodes/nodes/simulator.py); schema and
# ranges: rig_nodes/sim/config.py (sampling, drive, sensors) and NODE_PARAMS in
# the node (pacing, model, schedule).
# Use: python -m rig_nodes.nodes.simulator --ros-args --params-file config/simulator.yaml
/**:
  ros__parameters:
    model: lumped                  # lumped (the paper's 16 DOF) | fe (beam finite elements)
    rotor_config: ""               # rotor YAML; "" = config/rotor.yaml
    sample_rate_hz: 20000.0        # probe / bearing-force sample rate, Hz
    block_size: 2000               # samples per published block (100 ms at 20 kHz)
    realtime: true                 # true: sim time follows the wall clock; false: batch, as fast as subscribers take
    realtime_rate: 1.0             # sim seconds per wall second when realtime
    duration_s: 0.0                # stop after this much sim time, s (0 = run until stopped)
    schedule: ""                   # follow this speed schedule (name or YAML path) instead of /rig/speed_setpoint
    max_speed_rpm: 20000.0         # setpoints above this are refused, r/min
    lp_initial_rpm: 0.0            # r/min at t = 0
    hp_initial_rpm: 0.0
    lp_time_constant_s: 0.2        # drive: first-order lag of each shaft to its setpoint, s
    hp_time_constant_s: 0.2
    lp_max_accel_rpm_per_s: 500.0  # drive acceleration limits, r/min/s
    hp_max_accel_rpm_per_s: 750.0
    probe_gain: 1.0                # probe sensitivity relative to nominal
    probe_noise_um_rms: 0.05       # white noise per probe, um RMS
    probe_runout_um_0pk: 0.0       # electrical runout, 1x and 2x of the probe's shaft, um 0-pk each
    seed: 0                        # noise / runout seed (same seed, same run)
    modal_cutoff_hz: 600.0         # modes above respond quasi-statically (0 = integrate all)
    faults: ""                     # KIND[:key=value,...][@START[-END]] separated by ; (docs/faults.md; rig faults)
    rebase_speed_step_rpm: 15.0    # re-diagonalise the gyroscopic system after this speed change, r/min
