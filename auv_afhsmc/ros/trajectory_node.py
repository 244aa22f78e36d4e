"""``trajectory``: publishes the reference (core.trajectory) as ``setpoint`` and
``setpoint_twist`` (the feed-forward rate, world frame) at ``rate`` on the node clock.

The paper's cases, a fixed set-point, or waypoints (advanced when ``pose`` comes within
``waypoint_radius``). Parameters change at run time (validated; the generator is rebuilt).
"""
from __future__ import annotations

import sys
from typing import Any, Dict, Optional

from geometry_msgs.msg import PoseStamped
import numpy as np
from rclpy.node import Node

from . import convert
from .graph import DEFAULT_NAMESPACE, TOPICS
from .node_util import declare_schema, run_node
from ..core.trajectory import Trajectory, TRAJECTORY


class TrajectoryNode(Node):
    """The set-point / trajectory generator node."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault('namespace', DEFAULT_NAMESPACE)
        super().__init__('trajectory', **kwargs)
        self.values = declare_schema(self, TRAJECTORY, self._on_change)
        self.traj = Trajectory(self.values)
        self.eta: Optional[np.ndarray] = None
        self.pubs = {name: self.create_publisher(TOPICS[name][0], name, TOPICS[name][1])
                     for name in ('setpoint', 'setpoint_twist')}
        self.pose_sub = None
        self._follow_pose(self.values['case'])
        self.timer = self.create_timer(1.0 / self.values['rate'], self._publish)
        self.get_logger().info(f"trajectory: {self.values['case']} at {self.values['rate']} Hz")
        self._publish()

    def _on_change(self, new: Dict[str, Any]) -> Optional[str]:
        try:
            traj = Trajectory(new)
        except ValueError as exc:
            return str(exc)
        self.traj = traj
        self._follow_pose(new['case'])
        if new['rate'] != self.values['rate']:
            self.timer.cancel()
            self.timer = self.create_timer(1.0 / new['rate'], self._publish)
        return None

    def _follow_pose(self, case: str) -> None:
        """Subscribe ``pose`` only for a waypoint list (it advances on the vehicle's position):
        a subscription wakes the node for every state, 100 times a second."""
        if case == 'waypoints' and self.pose_sub is None:
            cls, qos = TOPICS['pose']
            self.pose_sub = self.create_subscription(cls, 'pose', self._on_pose, qos)
        elif case != 'waypoints' and self.pose_sub is not None:
            self.destroy_subscription(self.pose_sub)
            self.pose_sub = None
            self.eta = None

    def _on_pose(self, msg: PoseStamped) -> None:
        eta = convert.pose_from_msg(msg)
        if convert.finite(eta):
            self.eta = eta

    def _publish(self) -> None:
        t = self.get_clock().now().nanoseconds * 1e-9
        eta_d, eta_d_dot = self.traj.reference(t, self.eta)
        self.pubs['setpoint'].publish(convert.pose_msg(t, eta_d))
        self.pubs['setpoint_twist'].publish(
            convert.twist_msg(t, eta_d_dot, convert.WORLD_FRAME))


def main(args: Optional[list] = None) -> int:
    """Run the trajectory node (``ros2 run auv_afhsmc trajectory``)."""
    return run_node(TrajectoryNode, args)


if __name__ == '__main__':
    sys.exit(main())
