"""``/diagnostics`` of every node, in diagnostic_updater's conventions.

Each node publishes one ``diagnostic_msgs/DiagnosticArray`` a second on the absolute topic
``/diagnostics`` (the aggregator's input), with one ``DiagnosticStatus``:

- ``name``: ``<node's fully qualified name>: <task>`` (diagnostic_updater's "node: task");
- ``hardware_id``: the vehicle's namespace without the slash (``auv``, ``auv2``), so a fleet's
  statuses are told apart;
- ``level``: OK, WARN, ERROR, or STALE (no input has come yet);
- ``message``: one line that says why when not OK;
- ``values``: key-value pairs (rates, counts, ages, flags) as text.

The timer runs on the steady clock, not the node clock: a paused or stopped simulation (sim
time standing still) is exactly when a node's health must still be reported.
"""
from __future__ import annotations

from typing import Any, Callable, Dict, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import QoSProfile

from . import convert

#: levels (diagnostic_msgs/DiagnosticStatus)
OK, WARN, ERROR, STALE = (DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR,
                          DiagnosticStatus.STALE)
#: the topic, absolute as diagnostic_aggregator reads it, and its QoS (diagnostic_updater's)
TOPIC = '/diagnostics'
QOS = QoSProfile(depth=10)
#: what a node's check returns: level, message, key-values
Report = Tuple[bytes, str, Dict[str, Any]]


def _text(v: Any) -> str:
    if isinstance(v, float):
        return f'{v:.6g}'
    return str(v)


def status_msg(name: str, hardware_id: str, report: Report) -> DiagnosticStatus:
    """One DiagnosticStatus from a node's report."""
    level, message, values = report
    return DiagnosticStatus(level=level, name=name, message=message, hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=_text(v)) for k, v in values.items()])


class Diagnostics:
    """Publishes ``check()`` (a :data:`Report`) as ``/diagnostics`` once per ``period`` [s] of
    steady time. ``task`` names what is checked (``control loop``, ``simulation``, ...)."""

    def __init__(self, node: Node, task: str, check: Callable[[], Report],
                 period: float = 1.0) -> None:
        self.node = node
        self.check = check
        self.name = f'{node.get_fully_qualified_name().lstrip("/")}: {task}'
        self.hardware_id = node.get_namespace().strip('/') or node.get_name()
        self.pub = node.create_publisher(DiagnosticArray, TOPIC, QOS)
        self.timer = node.create_timer(period, self.publish,
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))

    def publish(self) -> None:
        """Publish the node's status now (also on demand: a state change worth telling)."""
        msg = DiagnosticArray()
        t = self.node.get_clock().now().nanoseconds * 1e-9
        msg.header = convert.stamped(DiagnosticArray, t, '').header
        msg.status = [status_msg(self.name, self.hardware_id, self.check())]
        self.pub.publish(msg)

    def publish_final(self, timeout: float = 1.0) -> None:
        """Publish the status now and wait (up to ``timeout`` [s]) until every subscriber has
        it: a node about to exit on a fault tells it before its publisher is gone."""
        self.publish()
        self.pub.wait_for_all_acked(Duration(nanoseconds=int(timeout * 1e9)))
