"""The topics of one vehicle's graph: relative names, types and QoS (docs/interfaces.md)."""
from __future__ import annotations

from typing import Dict, Tuple

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, TwistStamped, \
    TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu
from std_msgs.msg import Float64MultiArray, Int32

from ..core.estimator import TOPIC as ESTIMATE_TOPIC
from ..core.sensors import TOPICS as SENSOR_NAMES
from .qos import CLOCK_QOS, ROUTE_QOS, SETPOINT_QOS, STATE_QOS

#: the namespace of one vehicle when none is given (`-r __ns:=/auv2` overrides it)
DEFAULT_NAMESPACE = '/auv'

#: relative topic -> (message class, QoS); '/clock' is absolute
TOPICS: Dict[str, Tuple[type, QoSProfile]] = {
    'pose': (PoseStamped, STATE_QOS),
    'twist': (TwistStamped, STATE_QOS),
    'odom': (Odometry, STATE_QOS),
    'applied_wrench': (WrenchStamped, STATE_QOS),
    'disturbance': (WrenchStamped, STATE_QOS),
    'setpoint': (PoseStamped, SETPOINT_QOS),
    'setpoint_twist': (TwistStamped, SETPOINT_QOS),
    'cmd_wrench': (WrenchStamped, STATE_QOS),
    'controller/state': (Float64MultiArray, STATE_QOS),
    '/clock': (Clock, CLOCK_QOS),
}
#: the navigation sensors' topics (plant -> estimator), by sensor (core.sensors.KINDS), and
#: the estimator's odometry; reliable like the state, so a lockstep run loses none
SENSOR_TOPICS: Dict[str, Tuple[str, type, QoSProfile]] = {
    kind: (SENSOR_NAMES[kind], cls, STATE_QOS) for kind, cls in (
        ('imu', Imu), ('dvl', TwistWithCovarianceStamped), ('depth', FluidPressure),
        ('gnss', PoseWithCovarianceStamped), ('usbl', PoseWithCovarianceStamped))}
ESTIMATE_TOPICS: Dict[str, Tuple[type, QoSProfile]] = {
    ESTIMATE_TOPIC: (Odometry, STATE_QOS),
}
#: a route's topics (trajectory node), outside the closed loop the headless run records
ROUTE_TOPICS: Dict[str, Tuple[type, QoSProfile]] = {
    'path': (Path, ROUTE_QOS),
    'route_progress': (Int32, SETPOINT_QOS),
}


def type_name(cls: type) -> str:
    """The ROS type name of a message class, e.g. geometry_msgs/msg/PoseStamped."""
    mod = cls.__module__.split('.')
    return f'{mod[0]}/msg/{cls.__name__}'


def full_name(namespace: str, relative: str) -> str:
    """Resolve a topic against a namespace ('/auv' + 'pose' -> '/auv/pose')."""
    if relative.startswith('/'):
        return relative
    ns = '/' + namespace.strip('/') if namespace.strip('/') else ''
    return f'{ns}/{relative}'
