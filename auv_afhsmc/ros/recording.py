"""Writes a headless run to MCAP with exactly the topics, types and QoS of the ROS graph."""
from __future__ import annotations

import json
from typing import Any, Dict, Mapping

from rclpy.serialization import serialize_message

from . import convert
from .graph import ESTIMATE_TOPIC, ESTIMATE_TOPICS, full_name, SENSOR_TOPICS, TOPICS, \
    type_name
from .qos import offered, TF_QOS
from .. import __version__
from ..core.bag import BagWriter
from ..core.config import to_params_yaml
from ..core.simulation import StepRecord


def store_config(writer: BagWriter, config: Mapping[str, Mapping[str, Any]],
                 extra: Mapping[str, Any]) -> None:
    """Put a run's configuration in the file: metadata ``auv_afhsmc`` and a params attachment."""
    params = to_params_yaml(config)
    writer.add_metadata('auv_afhsmc', {'version': __version__, 'params_yaml': params,
                                       'run': json.dumps(dict(extra), sort_keys=True)})
    writer.add_attachment('params.yaml', params.encode(), 'application/yaml')


class SimRecorder:
    """A :class:`~auv_afhsmc.core.simulation.StepRecord` hook that records each period."""

    def __init__(self, writer: BagWriter, namespace: str = '/auv') -> None:
        self.writer = writer
        self.names: Dict[str, str] = {}
        for rel, (cls, qos) in TOPICS.items():
            name = full_name(namespace, rel)
            self.names[rel] = name
            writer.add_topic(name, type_name(cls), [offered(qos)])
        # the plant node's /tf broadcast (odom -> base_link), as the graph records it
        self.names['/tf'] = '/tf'
        writer.add_topic('/tf', 'tf2_msgs/msg/TFMessage', [offered(TF_QOS)])

        self.msgs: Dict[str, Any] = {}     # one message per topic, refilled (convert.stamped)
        self.namespace = namespace
        self.sensing = False

    def _sensor_topics(self) -> None:
        """The sensors' and the estimator's topics, added with the first estimate."""
        topics = {topic: (cls, qos) for topic, cls, qos in SENSOR_TOPICS.values()}
        topics.update(ESTIMATE_TOPICS)
        for rel, (cls, qos) in topics.items():
            self.names[rel] = full_name(self.namespace, rel)
            self.writer.add_topic(self.names[rel], type_name(cls), [offered(qos)])
        self.sensing = True

    def _put(self, rel: str, msg: Any, t_ns: int) -> None:
        self.msgs[rel] = msg
        self.writer.write(self.names[rel], serialize_message(msg), t_ns, t_ns)

    def __call__(self, rec: StepRecord) -> None:
        t, out, ns, m = rec.t, rec.plant, convert.to_ns(rec.t), self.msgs
        self._put('/clock', convert.clock_msg(t), ns)
        if rec.estimate is not None:          # the estimator node's in- and output
            if not self.sensing:
                self._sensor_topics()
            for meas in rec.measurements:     # logged when delivered, stamped when measured
                topic = self.names[SENSOR_TOPICS[meas.kind][0]]
                self.writer.write(topic, serialize_message(convert.measurement_msg(meas)), ns,
                                  convert.to_ns(meas.stamp))
            eta, nu, P = rec.estimate
            odom = convert.odom_covariance(convert.odom_msg(t, eta, nu,
                                                            out=m.get(ESTIMATE_TOPIC)), P)
            self._put(ESTIMATE_TOPIC, odom, ns)
        self._put('pose', convert.pose_msg(t, out.eta, out=m.get('pose')), ns)
        self._put('twist', convert.twist_msg(t, out.nu, out=m.get('twist')), ns)
        self._put('odom', convert.odom_msg(t, out.eta, out.nu, out=m.get('odom')), ns)
        self._put('/tf', convert.transform_msg(t, out.eta, out=m.get('/tf')), ns)
        self._put('applied_wrench', convert.wrench_msg(t, out.applied,
                                                       out=m.get('applied_wrench')), ns)
        self._put('disturbance', convert.wrench_msg(t, out.disturbance,
                                                    out=m.get('disturbance')), ns)
        if rec.reference is not None:
            eta_d, eta_d_dot = rec.reference
            self._put('setpoint', convert.pose_msg(t, eta_d, out=m.get('setpoint')), ns)
            self._put('setpoint_twist', convert.twist_msg(t, eta_d_dot, convert.WORLD_FRAME,
                                                          out=m.get('setpoint_twist')), ns)
        self._put('cmd_wrench', convert.wrench_msg(t, rec.control.wrench,
                                                   out=m.get('cmd_wrench')), ns)
        self._put('controller/state', convert.state_msg(rec.control.diagnostics,
                                                        out=m.get('controller/state')), ns)
