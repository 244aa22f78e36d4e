"""``trajectory``: publishes the reference (core.trajectory) as ``setpoint`` and
``setpoint_twist`` (the feed-forward rate, world frame) at ``rate`` on the node clock.

A reference of time alone (the cases, a set-point) is sent ahead: at each tick, the samples
up to ``core.trajectory.PREVIEW`` (0.5 s) ahead not sent yet, each stamped with its time, so
that a lockstep graph's controller has it before the state of its time even when this node
lags behind the clock (``core.trajectory.ReferenceBuffer`` takes it when due), and the headless
run and the graph use the same samples. Samples lie on the grid k / rate of the node clock.
Waypoints and routes follow the pose, so each of their samples is sent at its time.

The paper's cases, a fixed set-point, or waypoints (advanced when ``pose`` comes within
``waypoint_radius``). Parameters change at run time (validated; the generator is rebuilt).

Routes: a ``nav_msgs/Path`` on ``path`` (a mission planner's route, frame ``odom``: each pose a
waypoint with its depth and heading) replaces whatever is followed; its waypoints are handed
to the controller one after another, each taken once ``pose`` is within ``route_radius`` of
it, and ``route_progress`` (std_msgs/Int32, latched) tells the index of the waypoint steered
to (len - 1: the last, held). An empty path holds the current position. A malformed path
(NaN/Inf, a frame other than ``odom``, a waypoint or leg beyond 10 km) is refused with a
warning, and the route followed goes on. ``/diagnostics`` reports the reference and the route.
"""
from __future__ import annotations

import math
import sys
from typing import Any, Dict, Optional

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
import numpy as np
from rclpy.node import Node
from std_msgs.msg import Int32

from . import convert, diagnostics
from .graph import DEFAULT_NAMESPACE, ROUTE_TOPICS, TOPICS
from .node_util import declare_schema, run_node
from ..core.trajectory import check_route, PREVIEW, ReferenceBuffer, SAME_STAMP, Trajectory, \
    TRAJECTORY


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
        self.route: Optional[np.ndarray] = None   # the route followed (n x 4), or None
        self.progress = -1                        # the route waypoint steered to
        self.last_ref = np.zeros(4)
        self.ahead: Optional[int] = None          # the last tick (k of k / rate) sent
        self.pub_progress = self.create_publisher(Int32, 'route_progress',
                                                  ROUTE_TOPICS['route_progress'][1])
        self.create_subscription(Path, 'path', self._on_path, ROUTE_TOPICS['path'][1])
        self._follow_pose(self.values['case'])
        self.timer = self.create_timer(1.0 / self.values['rate'], self._publish)
        self.diagnostics = diagnostics.Diagnostics(self, 'reference', self._check)
        self.get_logger().info(f"trajectory: {self.values['case']} at {self.values['rate']} Hz")
        self._publish()

    def _on_change(self, new: Dict[str, Any]) -> Optional[str]:
        try:
            traj = Trajectory(new)
        except ValueError as exc:
            return str(exc)
        self.traj = traj
        self.ahead = None                         # the next tick sends its own sample too
        if self.route is not None:
            self.get_logger().info('trajectory: parameters changed: the route is dropped')
            self.route = None
        self._follow_pose(new['case'])
        if new['rate'] != self.values['rate']:
            self.timer.cancel()
            self.timer = self.create_timer(1.0 / new['rate'], self._publish)
        return None

    def _on_path(self, msg: Path) -> None:
        frames = {msg.header.frame_id} | {p.header.frame_id for p in msg.poses}
        bad = sorted(f for f in frames if f not in ('', convert.WORLD_FRAME))
        wp = np.array([convert.pose_from_msg(p) for p in msg.poses]).reshape(-1, 4)
        why = f'frame {bad[0]!r} is not {convert.WORLD_FRAME!r}' if bad else check_route(wp)
        if why:
            self.get_logger().warning(f'path refused ({why}); the route followed goes on')
            return
        if not len(wp):
            # an empty path: hold where the vehicle is (or the reference of now, if unknown)
            hold = self.eta if self.eta is not None else self.last_ref
            wp = np.asarray(hold, dtype=float).reshape(1, 4)
        values = dict(self.values, case='waypoints', waypoints=wp.ravel().tolist(),
                      waypoint_radius=self.values['route_radius'])
        self.traj = Trajectory(values)
        self.route = wp
        self._follow_pose('waypoints')
        self.get_logger().info(f'trajectory: a route of {len(msg.poses)} waypoints '
                               f'({"holding" if not msg.poses else "following"})')
        self._set_progress(0)
        self._publish()

    def _set_progress(self, index: int) -> None:
        if index != self.progress:
            self.progress = index
            self.pub_progress.publish(Int32(data=int(index)))

    def _check(self) -> diagnostics.Report:
        values: Dict[str, Any] = {'case': 'route' if self.route is not None else
                                  self.values['case'],
                                  'set-point': ' '.join(f'{v:.3f}' for v in self.last_ref)}
        if self.route is not None:
            values.update({'route waypoints': len(self.route), 'route index': self.progress})
        return diagnostics.OK, 'publishing', values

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
        if self.traj.case == 'waypoints':
            self._send(t)                         # follows the pose: the sample of now
            return
        period = 1.0 / self.values['rate']
        tick = math.floor((t + SAME_STAMP) / period)   # the last tick at or before now
        ahead = min(max(1, math.ceil(PREVIEW / period - 1e-9)), ReferenceBuffer.SIZE // 2)
        first = tick
        if self.ahead is not None and tick - 1 <= self.ahead <= tick + ahead:
            first = self.ahead + 1                # what is not sent yet (all of it, if late)
        # else nothing was sent for this tick yet: the start, a change, the clock went back
        for k in range(first, tick + ahead + 1):
            self._send(k * period)
        self.ahead = tick + ahead
        self.last_ref = self.traj.reference(t)[0]   # the diagnostics tell the one of now

    def _send(self, t: float) -> None:
        """Publish the reference's sample of time ``t`` [s], stamped ``t``."""
        eta_d, eta_d_dot = self.traj.reference(t, self.eta)
        self.last_ref = eta_d
        if self.route is not None:
            self._set_progress(self.traj.index)
        self.pubs['setpoint'].publish(convert.pose_msg(t, eta_d))
        self.pubs['setpoint_twist'].publish(
            convert.twist_msg(t, eta_d_dot, convert.WORLD_FRAME))


def main(args: Optional[list] = None) -> int:
    """Run the trajectory node (``ros2 run auv_afhsmc trajectory``)."""
    return run_node(TrajectoryNode, args)


if __name__ == '__main__':
    sys.exit(main())
