# Parameters of the speed-command node (rig_nodes/nodes/speed_command.py); each is
# checked against its bound at start (rig_nodes/nodes/speed_params.py): a bad value is
# one error line and exit 2.
# Use: python -m rig_nodes.nodes.speed_command --ros-args --params-file config/speed_node.yaml
/**:
  ros__parameters:
    publish_rate_hz: 100.0       # /rig/speed_setpoint rate, Hz of the node clock (sim time if
                                 # use_sim_time); 1..1000
    state_rate_hz: 2.0           # /rig/schedule_state heartbeat, Hz of wall time (also sent on
                                 # every change); 0.1..100
    feedback_rate_hz: 2.0        # RunSchedule feedback rate, Hz of wall time; 0.1..100
    default_rate_rpm_s: 100.0    # LP ramp rate of direct commands without a rate, and of the
                                 # approach to a schedule's start, r/min/s; between the LP
                                 # min_band_rate_rpm_s and max_acceleration_rpm_s of the limits
    hp_ratio: 1.5                # HP/LP ratio for a command that gives only LP (data: [lp]);
                                 # > 0 and <= 10
    max_command_rate_hz: 50.0    # direct commands evaluated per second of wall time; a newer
                                 # command replaces one still waiting (counted as dropped, on
                                 # /diagnostics); 1..1000
    diagnostics_period_s: 1.0    # /diagnostics report period, s of wall time; 0.1..60
    limits_file: ""              # speed limits YAML; "" = config/speed_limits.yaml
    schedules_dir: ""            # where named schedules live (an existing directory);
                                 # "" = config/schedules
