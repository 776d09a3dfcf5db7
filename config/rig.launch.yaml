# The whole virtual rig in namespace /rig: simulator, speed command, order-tracking
# analyzer, recorder and Rerun bridge, each a process with its parameter file.
#
#   rig launch                                     # from a clone (this file is the default)
#   rig launch schedule:=runup realtime:=false     # a deterministic batch run-up
#   rig launch record:=false viz:=false --print    # dry run: the resolved command lines
#   ros2 launch rig_bringup rig.launch.yaml        # in a ROS 2 install (colcon build)
#
# $(find-pkg-share rig_bringup)/config/X is this folder's X in both cases: colcon
# installs config/ as share/rig_bringup/config/ (ros_ws/src/rig_bringup/setup.py) and
# rig launch resolves find-pkg-share rig_bringup to the repository.
#
# Parameters come from each node's file (the recorder has none yet: its defaults); the few launch arguments below override
# their parameter (a later -p wins over the file), and their defaults are the
# files' values (tests/unit/test_launch_rig_file.py keeps them equal).
launch:
- arg:
    name: schedule
    default: ""
    description: speed schedule the simulator follows by itself (a name in config/schedules or a YAML path); "" = setpoints from the speed_command node
- arg:
    name: realtime
    default: "true"
    description: "true: sim time follows the wall clock; false: batch, as fast as the subscribers take"
    choice: [{value: "true"}, {value: "false"}]
- arg:
    name: model
    default: lumped
    description: rotor model of the simulator
    choice: [{value: lumped}, {value: fe}]
- arg:
    name: record
    default: "true"
    description: record every topic into a bag
    choice: [{value: "true"}, {value: "false"}]
- arg:
    name: bag
    default: ""
    description: bag directory of the recorder; "" = bags/rig_<date>-<time> in the repository
- arg:
    name: viz
    default: "true"
    description: stream probes, orbits and order tracks to Rerun
    choice: [{value: "true"}, {value: "false"}]
- arg:
    name: speed_command
    default: "true"
    description: run the speed-command node (not needed when the simulator follows a schedule itself)
    choice: [{value: "true"}, {value: "false"}]
- arg:
    name: rotor_config
    default: ""
    description: rotor model YAML of the simulator; "" = config/rotor.yaml
- arg:
    name: duration
    default: "0.0"
    description: the simulator stops after this much sim time, s (0 = until stopped, or the schedule's end)
- arg:
    name: seed
    default: "0"
    description: seed of the probe noise and runout (same seed, same run)
- arg:
    name: faults
    default: ""
    description: faults of the simulator, KIND[:key=value,...][@START[-END]] separated by ; (docs/faults.md)
- let:
    name: config
    value: $(find-pkg-share rig_bringup)/config

# The rig nodes of this launch, given to each node as `peers`: a node is ready when
# its endpoints are matched with every peer that takes or gives the same topic
# (rig_nodes/contract.py), and the simulator starts sim time only when every peer
# has said so (reliable volatile topics give late joiners nothing).
- let: {name: peer_speed_command, value: ""}
- group:
    if: $(var speed_command)
    scoped: false
    children:
    - let: {name: peer_speed_command, value: speed_command}
- let: {name: peer_recorder, value: ""}
- group:
    if: $(var record)
    scoped: false
    children:
    - let: {name: peer_recorder, value: recorder}
- let: {name: peer_rerun_bridge, value: ""}
- group:
    if: $(var viz)
    scoped: false
    children:
    - let: {name: peer_rerun_bridge, value: rerun_bridge}
- let:
    name: peers
    value: simulator $(var peer_speed_command) analyzer $(var peer_recorder) $(var peer_rerun_bridge)

- push-ros-namespace:
    namespace: rig

- node:
    pkg: rig_bringup
    exec: simulator
    name: simulator
    output: screen
    param:
    - from: $(var config)/simulator.yaml
    - {name: schedule, value: $(var schedule)}
    - {name: realtime, value: $(var realtime)}
    - {name: model, value: $(var model)}
    - {name: rotor_config, value: $(var rotor_config)}
    - {name: duration_s, value: $(var duration)}
    - {name: seed, value: $(var seed)}
    - {name: faults, value: $(var faults)}
    - {name: peers, value: $(var peers)}
    # A run with an end (schedule or duration) ends the launch when the simulator is done.
    on_exit: shutdown

- node:
    if: $(var speed_command)
    pkg: rig_bringup
    exec: speed_command
    name: speed_command
    output: screen
    param:
    - from: $(var config)/speed_node.yaml
    - {name: peers, value: $(var peers)}

- node:
    pkg: rig_bringup
    exec: analyzer
    name: analyzer
    output: screen
    param:
    - from: $(var config)/analyzer.yaml
    - {name: peers, value: $(var peers)}

- node:
    if: $(var record)
    pkg: rig_bringup
    exec: recorder
    name: recorder
    output: screen
    # The recorder closes the bag (summary, metadata.yaml) on SIGINT: give it time.
    sigterm_timeout: 10.0
    # No parameter file yet: the recorder's defaults (all topics, no compression).
    param:
    - {name: output, value: $(var bag)}
    # The rig's time is the simulator's: the bag is stamped and sized in sim time.
    - {name: use_sim_time, value: true}
    - {name: peers, value: $(var peers)}

- node:
    if: $(var viz)
    pkg: rig_bringup
    exec: rerun_bridge
    name: rerun_bridge
    output: screen
    param:
    - from: $(var config)/rerun_bridge.yaml
    - {name: peers, value: $(var peers)}
