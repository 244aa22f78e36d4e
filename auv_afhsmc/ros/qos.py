"""Named QoS profiles of the graph, and their rosbag2 (offered_qos_profiles) form."""
from __future__ import annotations

from typing import Any, Dict

from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)

from ..core.bag import qos_dict
from ..core.trajectory import ReferenceBuffer

#: state, commands and diagnostics: every sample matters to the recorder and the lockstep
STATE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
#: set-points: latched, so a controller started late still gets the current target; as deep
#: as the controller's buffer, so that the samples the trajectory node sends ahead in one go
#: are all delivered (a shallower history lets a new one overwrite one not yet delivered)
SETPOINT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=ReferenceBuffer.SIZE,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: routes in: reliable and volatile, so a planner's publisher of either durability matches
ROUTE_QOS = STATE_QOS
#: /tf, as tf2_ros's TransformBroadcaster offers it (depth 100, reliable, volatile)
TF_QOS = STATE_QOS
#: /clock, as rclpy's time source subscribes to it
CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)


def offered(profile: QoSProfile) -> Dict[str, Any]:
    """A QoSProfile in rosbag2's offered_qos_profiles form."""
    return qos_dict(history=profile.history.name.lower(), depth=profile.depth,
                    reliability=profile.reliability.name.lower(),
                    durability=profile.durability.name.lower(),
                    liveliness='automatic')
