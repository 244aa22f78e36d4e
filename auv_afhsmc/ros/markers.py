"""``visualization_msgs`` markers of one vehicle for RViz and Foxglove's 3D panel: the vehicle,
its set-point and its recent path, in the world frame ``odom``."""
from __future__ import annotations

from typing import Optional, Sequence

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from . import convert

#: marker ids within the namespace (one vehicle's)
VEHICLE, SETPOINT, TRAIL = 0, 1, 2


def _marker(t: float, ns: str, mid: int, kind: int, rgba: Sequence[float]) -> Marker:
    m = convert.stamped(Marker, t, convert.WORLD_FRAME)
    m.ns, m.id, m.type, m.action = ns, mid, kind, Marker.ADD
    m.color = ColorRGBA(r=float(rgba[0]), g=float(rgba[1]), b=float(rgba[2]),
                        a=float(rgba[3]))
    m.pose.orientation.w = 1.0
    return m


def markers_msg(t: float, ns: str, eta: Sequence[float], setpoint: Optional[Sequence[float]],
                trail: Sequence[Sequence[float]], length: float = 1.0) -> MarkerArray:
    """The vehicle (an arrow of ``length`` [m] along its bow at eta), its set-point (a sphere,
    when known) and its recent path (a line through the ``trail`` positions [m])."""
    out = MarkerArray()
    body = _marker(t, ns, VEHICLE, Marker.ARROW, (1.0, 0.55, 0.0, 1.0))
    body.pose = convert.pose_msg(t, eta).pose
    body.scale.x, body.scale.y, body.scale.z = length, 0.15 * length, 0.15 * length
    out.markers.append(body)
    if setpoint is not None:
        goal = _marker(t, ns, SETPOINT, Marker.SPHERE, (0.1, 0.8, 0.2, 0.8))
        goal.pose = convert.pose_msg(t, setpoint).pose
        goal.scale.x = goal.scale.y = goal.scale.z = 0.3 * length
        out.markers.append(goal)
    path = _marker(t, ns, TRAIL, Marker.LINE_STRIP, (0.2, 0.5, 1.0, 0.9))
    path.scale.x = 0.03 * length
    path.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in trail]
    out.markers.append(path)
    return out
