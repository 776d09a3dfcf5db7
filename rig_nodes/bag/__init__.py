"""rosbag2-compatible MCAP bags: bytes in, bytes out (no ROS import).

* `BagWriter` writes ``<bag>/<bag>_0.mcap`` + ``metadata.yaml`` the way
  ``ros2 bag record -s mcap`` (Jazzy) does, crash-safe to about half a second.
* `BagReader` reads them back in log-time order -- also when the recorder was
  killed or the file is cut or corrupt, reporting what was lost as `BagDamage`.
* `load_definition` builds the schema text and RIHS01 hash of a message type
  from the ament share directories on AMENT_PREFIX_PATH.

Serialization (CDR <-> Python objects) is left to the callers (rclpy in the
nodes, rosbags or rclpy in tests and tools).
"""

from rig_nodes.bag.metadata import BagMetadata, TopicRecord, read_metadata_file
from rig_nodes.bag.msgdefs import MessageDefinition, load_definition
from rig_nodes.bag.qos import (
                               INFINITE_NS,
                               QosProfile,
                               adapt_offer_to_recorded,
                               adapt_request_to_offers,
)
from rig_nodes.bag.reader import BagDamage, BagDamageWarning, BagMessage, BagReader, TopicInfo
from rig_nodes.bag.writer import BagWriter, WriterOptions, timestamped_bag_path

__all__ = [
    "BagDamage", "BagDamageWarning", "BagMessage", "BagMetadata", "BagReader", "BagWriter",
    "INFINITE_NS", "MessageDefinition", "QosProfile", "TopicInfo", "TopicRecord",
    "WriterOptions", "adapt_offer_to_recorded", "adapt_request_to_offers", "load_definition",
    "read_metadata_file", "timestamped_bag_path",
]
