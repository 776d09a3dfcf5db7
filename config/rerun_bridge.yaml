# Parameters of the rerun bridge node (rig_nodes/nodes/rerun_bridge.py); schema and
# ranges: rig_nodes/viz/bridge_config.py (node) and rig_nodes/viz/options.py (what is
# logged and how densely -- shared with `rig view`).
# Use: python -m rig_nodes.nodes.rerun_bridge --ros-args --params-file config/rerun_bridge.yaml
/**:
  ros__parameters:
    mode: save                     # save (.rrd, no viewer; headless/CI) | spawn (local viewer) | serve (gRPC server)
    path: ""                       # save: .rrd path; "" = reports/rerun/rig_live_<date>-<time>.rrd
    grpc_port: 9876                # serve: gRPC port a viewer connects to (rerun+http://<host>:<port>/proxy)
    web_viewer: false              # serve: also serve the web viewer
    web_port: 9090                 # serve: web viewer port
    rotor_config: ""               # rotor YAML for the Campbell / mode panels; "" = config/rotor.yaml
    model: lumped                  # lumped | fe
    model_panels: true             # log the Campbell diagram and the first mode shapes at start-up
    reliable: false                # false: best-effort, never slows the simulator (drops counted on /diagnostics); true: reliable keep-all, lossless, paces a batch simulator
    queue_depth: 100               # messages kept per subscription while a flush runs
    flush_period_s: 0.2            # wall time between batched logging calls, s
    diagnostics_period_s: 1.0      # s
    # -- what is logged (rig_nodes/viz/options.py) --
    waveform_rate_hz: 1000.0       # probe / force samples kept per second (every n-th sample; 0 = all; >= 3 per period of 2xHP at 9000 r/min)
    shaft_rate_hz: 100.0           # shaft speed samples per second from shaft_block (0 = all)
    orbit_rate_hz: 20.0            # orbit strips per second
    orbit_window_s: 0.1            # each orbit strip shows the last this-many seconds
    orbit_max_points: 250          # points per orbit strip at most
    waveform_window_s: 1.0         # waveform panels show the last this-many seconds
    spectrum_window_s: 1.0         # full spectra of x + i y per probe station: window, s (resolution 1 / window)
    spectrum_step_s: 0.5           # one spectrum per station this often, s (0 = no spectra)
    spectrum_max_hz: 500.0         # frequencies kept in the spectra, |f| <= this, Hz
    orders: [1xLP, 1xHP, 2xLP, 2xHP]   # (rig view: orders tracked offline when the bag has no order_tracks)
    bode_orders: [1xLP, 1xHP]      # orders with Bode / polar panels
    campbell_lp_max_rpm: 8000.0    # Campbell diagram up to this LP speed, r/min
    campbell_speeds: 121           # speeds in the Campbell sweep
    campbell_modes: 8              # branches in the Campbell diagram
    mode_shapes: 3                 # first forward modes drawn in 3-D
    mode_shape_lp_rpm: 0.0         # LP speed the mode shapes are computed at, r/min
