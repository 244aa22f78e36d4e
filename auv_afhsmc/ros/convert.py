"""numpy <-> geometry_msgs conversions shared by the nodes and the headless simulator."""
from __future__ import annotations

import math
from typing import Any, Optional, Sequence, Tuple

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, TwistStamped, \
    TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from ..core.control import STATE_FIELDS
from ..core.sensors import Measurement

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


# -- the navigation sensors and the estimate (core.sensors, core.estimator) -----------------
#: the variance written for what a message leaves unmeasured (roll, pitch, a DVL's rates)
UNKNOWN_VARIANCE = 1.0e6


def _diag(cov: Any, values: Sequence[float], n: int) -> None:
    """Write an n x n row-major covariance with ``values`` on its diagonal."""
    c = [0.0] * (n * n)
    for i, v in enumerate(values):
        c[i * (n + 1)] = float(v)
    cov[:] = c


def measurement_msg(m: Measurement, body: str = BODY_FRAME) -> Any:
    """A sensor sample as its standard message, stamped with its measurement time: Imu,
    TwistWithCovarianceStamped (DVL), FluidPressure (depth), PoseWithCovarianceStamped
    (GNSS, USBL; frame odom). Each carries the sensor's variances."""
    z, var = m.z, m.var
    if m.kind == 'imu':
        msg = stamped(Imu, m.stamp, body)
        q = msg.orientation
        q.x, q.y, q.z, q.w = yaw_to_quaternion(float(z[0]))
        _diag(msg.orientation_covariance, (var[0], var[0], var[0]), 3)
        msg.angular_velocity.z = float(z[1])
        _diag(msg.angular_velocity_covariance, (var[1],) * 3, 3)
        _xyz(msg.linear_acceleration, z[2:5])
        _diag(msg.linear_acceleration_covariance, var[2:5], 3)
        return msg
    if m.kind == 'dvl':
        msg = stamped(TwistWithCovarianceStamped, m.stamp, body)
        _xyz(msg.twist.twist.linear, z)
        _diag(msg.twist.covariance, (*var[:3], *(UNKNOWN_VARIANCE,) * 3), 6)
        return msg
    if m.kind == 'depth':
        msg = stamped(FluidPressure, m.stamp, body)
        msg.fluid_pressure, msg.variance = float(z[0]), float(var[0])
        return msg
    msg = stamped(PoseWithCovarianceStamped, m.stamp, WORLD_FRAME)
    _xyz(msg.pose.pose.position, z)
    msg.pose.pose.orientation.w = 1.0
    _diag(msg.pose.covariance, (*var[:3], *(UNKNOWN_VARIANCE,) * 3), 6)
    return msg


def measurement_from_msg(kind: str, msg: Any) -> Measurement:
    """A sensor message back to a :class:`Measurement` of ``kind`` (delivered now: its
    ``deliver`` is its stamp, which the estimator does not use)."""
    t = from_time(msg.header.stamp)
    if kind == 'imu':
        o, w, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
        z = [quaternion_to_yaw(o.x, o.y, o.z, o.w), w.z, a.x, a.y, a.z]
        c = msg.linear_acceleration_covariance
        var = [msg.orientation_covariance[8], msg.angular_velocity_covariance[8],
               c[0], c[4], c[8]]
    elif kind == 'dvl':
        v, c = msg.twist.twist.linear, msg.twist.covariance
        z, var = [v.x, v.y, v.z], [c[0], c[7], c[14]]
    elif kind == 'depth':
        z, var = [msg.fluid_pressure], [msg.variance]
    else:
        p, c = msg.pose.pose.position, msg.pose.covariance
        z, var = [p.x, p.y, p.z], [c[0], c[7], c[14]]
    return Measurement(kind, t, t, np.array(z, dtype=float), np.array(var, dtype=float))


def state_std(m: Odometry) -> Optional[np.ndarray]:
    """The std of x, y, z and yaw of an Odometry's pose covariance, then of u, v, w and r of
    its twist's (0 where it gives none), or None when the pose gives none (all zero, as a
    simulator's truth; or not finite, or negative)."""
    c = m.pose.covariance
    var = np.array([c[0], c[7], c[14], c[35]], dtype=float)
    if not np.all(np.isfinite(var)) or np.any(var < 0.0) or not np.any(var > 0.0):
        return None
    ct = m.twist.covariance
    tw = np.array([ct[0], ct[7], ct[14], ct[35]], dtype=float)
    tw = np.where(np.isfinite(tw) & (tw > 0.0), tw, 0.0)
    return np.sqrt(np.concatenate((var, tw)))


def odom_covariance(m: Odometry, P: np.ndarray) -> Odometry:
    """Fill an Odometry's covariances from the estimator's (x y z psi u v w r b) one: the
    pose's x, y, z, yaw and the twist's linear x, y, z and angular z; roll and pitch and
    their rates are not estimated (:data:`UNKNOWN_VARIANCE`)."""
    for cov, rows, rot in ((m.pose.covariance, (0, 1, 2, 3), 5),
                           (m.twist.covariance, (4, 5, 6, 7), 5)):
        c = [0.0] * 36
        idx = (0, 1, 2, rot)
        for i, a in enumerate(rows):
            for j, b in enumerate(rows):
                c[idx[i] * 6 + idx[j]] = float(P[a, b])
        c[3 * 6 + 3] = c[4 * 6 + 4] = UNKNOWN_VARIANCE
        cov[:] = c
    return m
