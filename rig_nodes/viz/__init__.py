"""Rerun visualisation of the rig (no ROS import): bag -> .rrd, and the bridge's core.

Entry points::

    export_bag(bag, output=None, system=None, options=None) -> ExportSummary   # rig view
    RigLogger(options, channel_order).probes(run) / .forces / .shaft_run /
        .joint_states / .order_series  -> batches                            # both paths
    RerunSink(open_recording(RecordingTarget(...), blueprint)).send(batches)
    default_blueprint(RigLayout(...), build_model_scene(system)) -> rrb.Blueprint
    decode_sample_block(raw) and friends (rig_nodes.msgs): CDR bytes -> numpy, no rclpy

Entity paths and units: entities.py.  Decimation and orbit geometry: options.py.
"""

from rig_nodes.msgs import (
                            SampleBlockData,
                            decode_joint_state,
                            decode_keyphasor_events,
                            decode_order_track_array,
                            decode_sample_block,
)
from rig_nodes.viz.bag_export import ExportSummary, default_output, export_bag
from rig_nodes.viz.blueprint import RigLayout, default_blueprint
from rig_nodes.viz.model_scene import ModelScene, build_model_scene
from rig_nodes.viz.options import ViewOptions, parse_view_options
from rig_nodes.viz.rig_logger import RigLogger
from rig_nodes.viz.sink import RecordingTarget, RerunSink, open_recording
from rig_nodes.viz.streams import OrbitBuilder, SampleRun, contiguous_runs

__all__ = [
    "ExportSummary", "ModelScene", "OrbitBuilder", "RecordingTarget", "RerunSink", "RigLayout",
    "RigLogger", "SampleBlockData", "SampleRun", "ViewOptions", "build_model_scene",
    "contiguous_runs", "decode_joint_state", "decode_keyphasor_events", "decode_order_track_array",
    "decode_sample_block", "default_blueprint", "default_output", "export_bag",
    "open_recording", "parse_view_options",
]
