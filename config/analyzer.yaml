# Parameters of the order-tracking analyzer node (rig_nodes/nodes/analyzer.py); ranges
# and meaning: PARAMS in the node.  Inputs /rig/probes + /rig/shaft_block (SampleBlock),
# output /rig/order_tracks (OrderTrackArray: per channel and order the speed, amplitude
# 0-pk and pk-pk, Bently phase lag and math phase, quality flags), health on /diagnostics.
# Use: python -m rig_nodes.nodes.analyzer --ros-args --params-file config/analyzer.yaml
/**:
  ros__parameters:
    use_sim_time: true             # node clock on /clock; estimate stamps are the data's own anyway
    orders: ["1xLP", "1xHP", "2xLP", "2xHP"]   # at most 16: n xLP / n xHP (n rational: 0.5xLP, 1/3xHP) or a xLP +/- b xHP (1xHP-1xLP); docs/orders_and_spectra.md
    bandwidth_hz: 0.0              # tracking bandwidth, Hz (0 = automatic: sqrt of the top order's sweep rate)
    sweep_rate_rpm_per_s: 150.0    # fastest shaft ramp expected, r/min/s (the default run-up: HP at 150)
    lag_s: -1.0                    # look-ahead of the estimates, s (-1 = one settling time 1/B; 0 = causal filter)
    output_rate_hz: 10.0           # estimates (OrderTrackArray messages) per second of data time
    max_shaft_rpm: 12000.0         # highest shaft speed tracked, r/min (anti-alias passband)
    low_snr_phase_deg: 5.0         # LOW_SNR flag when the phase 1-sigma exceeds this, deg
    idle_flush_s: 2.0              # wall s without data -> publish the estimates the lag holds back
    diagnostics_period_s: 1.0      # /diagnostics period (wall clock), s
    queue_depth: 1000              # subscription depth, blocks
