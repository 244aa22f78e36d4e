"""numpy <-> geometry_msgs conversions shared by the nodes and the headless simulator."""
from __future__ import annotations

import math
from typing import Any, Optional, Sequence, Tuple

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


def stamped(cls: type, t: float, frame: str, out: Any = None):
    """A message of a stamped type with its header filled in: a new one, or ``out`` refilled.

    A node that publishes every period passes its previous message as ``out``: rclpy
    serializes a message when it is published, so it can be reused, and building the nested
    message objects anew was a tenth of a vehicle's CPU time.
    """
    m = cls() if out is None else out
    ns = int(round(t * 1e9))
    m.header.stamp.sec, m.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
    m.header.frame_id = frame
    return m


def _xyz(vec, values: Sequence[float]) -> None:
    vec.x, vec.y, vec.z = float(values[0]), float(values[1]), float(values[2])


def _pose(pose, eta: Sequence[float]) -> None:
    _xyz(pose.position, eta)
    q = pose.orientation
    q.x, q.y, q.z, q.w = yaw_to_quaternion(float(eta[3]))


def _twist(twist, nu: Sequence[float]) -> None:
    _xyz(twist.linear, nu)
    twist.angular.z = float(nu[3])


def pose_msg(t: float, eta: Sequence[float], frame: str = WORLD_FRAME,
             out: Optional[PoseStamped] = None) -> PoseStamped:
    """eta = [x, y, z, psi] -> PoseStamped (into ``out`` if given, see :func:`stamped`)."""
    m = stamped(PoseStamped, t, frame, out)
    _pose(m.pose, eta)
    return m


def pose_from_msg(m: PoseStamped) -> np.ndarray:
    """PoseStamped -> eta."""
    p, q = m.pose.position, m.pose.orientation
    return np.array([p.x, p.y, p.z, quaternion_to_yaw(q.x, q.y, q.z, q.w)])


def twist_msg(t: float, nu: Sequence[float], frame: str = BODY_FRAME,
              out: Optional[TwistStamped] = None) -> TwistStamped:
    """[u, v, w, r] (or eta_dot for the set-point twist) -> TwistStamped."""
    m = stamped(TwistStamped, t, frame, out)
    _twist(m.twist, nu)
    return m


def twist_from_msg(m: TwistStamped) -> np.ndarray:
    """TwistStamped -> [u, v, w, r]."""
    tw = m.twist
    return np.array([tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.z])


def wrench_msg(t: float, w: Sequence[float], frame: str = BODY_FRAME,
               out: Optional[WrenchStamped] = None) -> WrenchStamped:
    """[X, Y, Z, N] -> WrenchStamped (force.x, force.y, force.z, torque.z)."""
    m = stamped(WrenchStamped, t, frame, out)
    _xyz(m.wrench.force, w)
    m.wrench.torque.z = float(w[3])
    return m


def wrench_from_msg(m: WrenchStamped) -> np.ndarray:
    """WrenchStamped -> [X, Y, Z, N]."""
    f = m.wrench.force
    return np.array([f.x, f.y, f.z, m.wrench.torque.z])


def odom_msg(t: float, eta: Sequence[float], nu: Sequence[float],
             out: Optional[Odometry] = None, child: str = BODY_FRAME) -> Odometry:
    """The state in one nav_msgs/Odometry (frame odom, child ``child`` (base_link), twist in
    the body)."""
    m = stamped(Odometry, t, WORLD_FRAME, out)
    m.child_frame_id = child
    _pose(m.pose.pose, eta)
    _twist(m.twist.twist, nu)
    return m


def odom_from_msg(m: Odometry) -> Tuple[np.ndarray, np.ndarray]:
    """nav_msgs/Odometry -> (eta, nu): the pose in the message's frame, the twist in its child
    frame (REP-105), as :func:`odom_msg` writes them."""
    p, q = m.pose.pose.position, m.pose.pose.orientation
    tw = m.twist.twist
    return (np.array([p.x, p.y, p.z, quaternion_to_yaw(q.x, q.y, q.z, q.w)]),
            np.array([tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.z]))


def transform_msg(t: float, eta: Sequence[float], child: str = BODY_FRAME,
                  out: Any = None) -> Any:
    """eta as the odom -> ``child`` transform of a tf2_msgs/TFMessage (into ``out``, a
    TFMessage with one transform, if given). tf2_msgs is imported here: the PyPI wheels lack
    it, and the venv builds it (scripts/build_interfaces.sh)."""
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
    if out is None:
        out = TFMessage(transforms=[TransformStamped()])
    tr = out.transforms[0]
    stamped(TransformStamped, t, WORLD_FRAME, tr)
    tr.child_frame_id = child
    _xyz(tr.transform.translation, eta)
    q = tr.transform.rotation
    q.x, q.y, q.z, q.w = yaw_to_quaternion(float(eta[3]))
    return out


def clock_msg(t: float) -> Clock:
    """rosgraph_msgs/Clock."""
    return Clock(clock=to_time(t))


def state_msg(values: Sequence[float], out: Optional[Float64MultiArray] = None
              ) -> Float64MultiArray:
    """Controller diagnostics -> Float64MultiArray labelled with STATE_FIELDS."""
    if out is None:
        out = Float64MultiArray()
        out.layout.dim = [MultiArrayDimension(label=','.join(STATE_FIELDS),
                                              size=len(STATE_FIELDS), stride=len(STATE_FIELDS))]
    out.data = [float(v) for v in values]
    return out


def finite(*arrays: np.ndarray) -> bool:
    """True when every value is finite."""
    return all(math.isfinite(v) for a in arrays for v in np.ravel(a))
