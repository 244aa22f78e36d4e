"""``estimator``: the EKF of ``core.estimator`` as a ROS node (docs/estimation.md).

Subscribes the navigation sensors (``imu/data`` sensor_msgs/Imu, ``dvl/twist``
geometry_msgs/TwistWithCovarianceStamped, ``depth/pressure`` sensor_msgs/FluidPressure,
``gnss/pose`` and ``usbl/pose`` geometry_msgs/PoseWithCovarianceStamped) and the commanded
wrench ``cmd_wrench`` (the process input); publishes ``estimate/odom`` (nav_msgs/Odometry, frame
``odom``, child ``base_link``, with covariance) and ``/diagnostics``. Each measurement is
taken at its header stamp with the covariance of its message, so one that comes late is fused
at its stamp; one with NaN/Inf, a negative variance or a frame other than its sensor's is
refused (counted, a WARN in the diagnostics) and never reaches the filter.

The IMU paces the output, as an INS does: each new IMU sample moves the estimate to its stamp
and publishes it; a sample offered again (a lockstep plant waiting for its command) is
answered with the estimate at its stamp again, with whatever came late meanwhile. A
controller runs on it with ``state_topic: estimate/odom``.
"""
from __future__ import annotations

import sys
import time
from typing import Any, Dict, Optional

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node

from . import convert, diagnostics
from .graph import DEFAULT_NAMESPACE, ESTIMATE_TOPIC, ESTIMATE_TOPICS, SENSOR_TOPICS, TOPICS
from .node_util import declare_schema, run_node
from ..core.estimator import Estimator, FUSED, LATE, REFUSED, REJECTED, SCHEMA, TOO_LATE
from ..core.sensors import FIXES, KINDS

#: a sensor silent this long (steady time) is named in the diagnostics [s]
SILENT = {'imu': 1.0, 'dvl': 5.0, 'depth': 5.0, 'usbl': 10.0}
#: a refused sample keeps the diagnostics at WARN this long (steady time) [s]
REFUSED_HOLD = 10.0


class EstimatorNode(Node):
    """The state estimator node."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault('namespace', DEFAULT_NAMESPACE)
        super().__init__('estimator', **kwargs)
        self.values = declare_schema(self, SCHEMA, self._on_change)
        self.filter = Estimator(self.values)
        cls, qos = ESTIMATE_TOPICS[ESTIMATE_TOPIC]
        self.pub = self.create_publisher(cls, ESTIMATE_TOPIC, qos)
        for kind, (topic, mcls, mqos) in SENSOR_TOPICS.items():
            self.create_subscription(mcls, topic, self._callback(kind), mqos)
        cls, qos = TOPICS['cmd_wrench']
        self.create_subscription(cls, 'cmd_wrench', self._on_cmd, qos)
        self.last: Dict[str, float] = {}          # stamp of each sensor's last sample [s]
        self.odom: Optional[Odometry] = None
        self.published = 0
        self.heard: Dict[str, float] = {}         # steady time each sensor was last heard
        self.refused_last: Optional[str] = None   # why the last refused sample was refused
        self.refused_at = -REFUSED_HOLD           # ... and when (steady time) [s]
        self.child = ''
        self.diagnostics = diagnostics.Diagnostics(self, 'state estimation', self._check)
        self.get_logger().info(f"estimator: {self.values['process']} process, step "
                               f"{self.filter.dt} s, on {', '.join(KINDS)}")

    def _on_change(self, new: Dict[str, Any]) -> Optional[str]:
        for k, v in new.items():
            if v != self.values.get(k):
                return f'{k} cannot change while running (restart the estimator)'
        return None

    def _callback(self, kind: str):
        frame = convert.WORLD_FRAME if kind in FIXES else None

        def on_msg(msg: Any) -> None:
            self.heard[kind] = time.monotonic()
            f = msg.header.frame_id
            if frame is not None and f not in ('', frame):
                self._refuse(kind, f'frame {f!r} is not {frame!r}')
                return
            if frame is None and f and not self.child:
                self.child = f
            m = convert.measurement_from_msg(kind, msg)
            last = self.last.get(kind)
            if last is not None and m.stamp <= last + 1e-9:
                # a sample offered again (each is taken once); the IMU's is answered again,
                # with what came late meanwhile (a fix of this step behind its IMU sample)
                if kind == 'imu' and m.stamp >= last - 1e-9 and self.odom is not None:
                    self._publish(m.stamp)
                return
            if self.filter.measure(m) == REFUSED:
                self._refuse(kind, 'NaN/Inf or a negative variance')
                return
            self.last[kind] = m.stamp
            if kind == 'imu':
                self._publish(m.stamp)
        return on_msg

    def _refuse(self, kind: str, why: str) -> None:
        now = time.monotonic()
        if now - self.refused_at > REFUSED_HOLD:
            self.get_logger().warning(f'{kind}: sample refused ({why})')
        self.refused_last, self.refused_at = f'{kind}: {why}', now
        if why.startswith('frame'):
            self.filter.counts[kind][REFUSED] += 1
        self.diagnostics.publish()

    def _on_cmd(self, msg: WrenchStamped) -> None:
        self.filter.command(convert.from_time(msg.header.stamp), convert.wrench_from_msg(msg))

    def _publish(self, t: float) -> None:
        self.filter.advance(t)
        eta, nu, P = self.filter.estimate()
        t = float(self.filter.t)
        self.odom = convert.odom_msg(t, eta, nu, out=self.odom,
                                     child=self.child or convert.BODY_FRAME)
        convert.odom_covariance(self.odom, P)
        self.pub.publish(self.odom)
        self.published += 1

    def _check(self) -> diagnostics.Report:
        """Per sensor: fused, late, rejected (gate), refused; the filter's time; silent
        sensors."""
        values: Dict[str, Any] = {'process': self.values['process'],
                                  'estimates published': self.published}
        if self.filter.t is not None:
            values['estimate time [s]'] = self.filter.t
            P = self.filter.P
            values['position std [m]'] = float(max(P[0, 0], P[1, 1]) ** 0.5)
            values['heading std [rad]'] = float(P[3, 3] ** 0.5)
            c, c_sd = self.filter.current
            values['current x, y [m/s]'] = f'{c[0]:.3f}, {c[1]:.3f}'
            values['current std [m/s]'] = float(max(c_sd))
        for kind in KINDS:
            c = self.filter.counts[kind]
            values[f'{kind} fused/late/rejected/refused'] = \
                f'{c[FUSED]}/{c[LATE]}/{c[REJECTED]}/{c[REFUSED] + c[TOO_LATE]}'
            if kind in self.filter.nis:
                values[f'{kind} last NIS'] = self.filter.nis[kind]
        if self.filter.t is None:
            return diagnostics.STALE, 'no IMU sample yet', values
        now = time.monotonic()
        if now - self.refused_at <= REFUSED_HOLD:
            return diagnostics.WARN, f'refused a sample ({self.refused_last})', values
        silent = [k for k, dt in SILENT.items() if now - self.heard.get(k, 0.0) > dt]
        if silent:
            return diagnostics.WARN, f"no {', '.join(silent)} samples", values
        return diagnostics.OK, 'estimating', values


def main(args: Optional[list] = None) -> int:
    """Run the estimator node (``ros2 run auv_afhsmc estimator``)."""
    return run_node(EstimatorNode, args)


if __name__ == '__main__':
    sys.exit(main())
