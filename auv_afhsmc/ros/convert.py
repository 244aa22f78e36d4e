"""numpy <-> geometry_msgs conversions shared by the nodes and the headless simulator."""
from __future__ import annotations

import math
from typing import Sequence, Tuple

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from ..core.control import STATE_FIELDS

WORLD_FRAME = 'odom'
BODY_FRAME = 'base_link'


def to_time(t: float) -> Time:
    """Seconds -> builtin_interfaces/Time."""
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def from_time(stamp: Time) -> float:
    """builtin_interfaces/Time -> seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def to_ns(t: float) -> int:
    """Seconds -> integer nanoseconds."""
    return int(round(t * 1e9))


def yaw_to_quaternion(psi: float) -> Tuple[float, float, float, float]:
    """Rotation about +z by psi as (x, y, z, w)."""
    return 0.0, 0.0, math.sin(0.5 * psi), math.cos(0.5 * psi)


def quaternion_to_yaw(x: float, y: float, z: float, w: float) -> float:
    """Yaw of a quaternion (ZYX convention) in (-pi, pi]."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def stamped(cls: type, t: float, frame: str):
    """A new message of a stamped type with its header filled in."""
    m = cls()
    m.header.stamp = to_time(t)
    m.header.frame_id = frame
    return m


def _xyz(vec, values: Sequence[float]) -> None:
    vec.x, vec.y, vec.z = (float(v) for v in values[:3])


def pose_msg(t: float, eta: Sequence[float], frame: str = WORLD_FRAME) -> PoseStamped:
    """eta = [x, y, z, psi] -> PoseStamped."""
    m = stamped(PoseStamped, t, frame)
    _xyz(m.pose.position, eta)
    q = m.pose.orientation
    q.x, q.y, q.z, q.w = yaw_to_quaternion(float(eta[3]))
    return m


def pose_from_msg(m: PoseStamped) -> np.ndarray:
    """PoseStamped -> eta."""
    p, q = m.pose.position, m.pose.orientation
    return np.array([p.x, p.y, p.z, quaternion_to_yaw(q.x, q.y, q.z, q.w)])


def twist_msg(t: float, nu: Sequence[float], frame: str = BODY_FRAME) -> TwistStamped:
    """[u, v, w, r] (or eta_dot for the set-point twist) -> TwistStamped."""
    m = stamped(TwistStamped, t, frame)
    _xyz(m.twist.linear, nu)
    m.twist.angular.z = float(nu[3])
    return m


def twist_from_msg(m: TwistStamped) -> np.ndarray:
    """TwistStamped -> [u, v, w, r]."""
    tw = m.twist
    return np.array([tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.z])


def wrench_msg(t: float, w: Sequence[float], frame: str = BODY_FRAME) -> WrenchStamped:
    """[X, Y, Z, N] -> WrenchStamped (force.x, force.y, force.z, torque.z)."""
    m = stamped(WrenchStamped, t, frame)
    _xyz(m.wrench.force, w)
    m.wrench.torque.z = float(w[3])
    return m


def wrench_from_msg(m: WrenchStamped) -> np.ndarray:
    """WrenchStamped -> [X, Y, Z, N]."""
    f = m.wrench.force
    return np.array([f.x, f.y, f.z, m.wrench.torque.z])


def odom_msg(t: float, eta: Sequence[float], nu: Sequence[float]) -> Odometry:
    """The state in one nav_msgs/Odometry (frame odom, child base_link, twist in the body)."""
    m = stamped(Odometry, t, WORLD_FRAME)
    m.child_frame_id = BODY_FRAME
    ps = pose_msg(t, eta)
    m.pose.pose = ps.pose
    m.twist.twist = twist_msg(t, nu).twist
    return m


def clock_msg(t: float) -> Clock:
    """rosgraph_msgs/Clock."""
    return Clock(clock=to_time(t))


def state_msg(values: Sequence[float]) -> Float64MultiArray:
    """Controller diagnostics -> Float64MultiArray labelled with STATE_FIELDS."""
    m = Float64MultiArray()
    m.layout.dim = [MultiArrayDimension(label=','.join(STATE_FIELDS), size=len(STATE_FIELDS),
                                        stride=len(STATE_FIELDS))]
    m.data = [float(v) for v in values]
    return m


def finite(*arrays: np.ndarray) -> bool:
    """True when every value is finite."""
    return all(bool(np.all(np.isfinite(a))) for a in arrays)
