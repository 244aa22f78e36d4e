"""``plant``: the simulated vehicle as a ROS node (a thin shell around core.plant.Plant).

Subscribes ``cmd_wrench`` (and ``setpoint``, for the markers); publishes ``pose``, ``twist``,
``odom``, ``applied_wrench``, ``disturbance``, ``/clock``, ``/diagnostics`` and, at
``marker_rate`` on the steady clock, ``markers`` (visualization_msgs/MarkerArray: the vehicle,
its set-point and its path over the last ``trail_length`` positions) (docs/interfaces.md).

Services (std_srvs): ``~/reset`` (Trigger): back to the initial pose at rest, the disturbance
drawn again from its seed; sim time goes on. ``~/pause`` (SetBool): true stops sim time (no
integration, no /clock) in both modes, false resumes it.

With ``sensors.enabled`` it also publishes the navigation sensors (``core.sensors``: ``imu/data``,
``dvl/twist``, ``depth/pressure``, ``gnss/pose``, ``usbl/pose``) as each sample is delivered,
stamped with its measurement time; a re-offered state offers the samples delivered with it
again too (an estimator takes each sample once and answers the IMU's again).
``sensors.dvl.enabled`` switches the DVL's bottom lock at run time.

Timing modes:
- ``lockstep``: publishes the state at t_k and /clock = t_k, then waits for the command stamped
  t_k before integrating one control period. Deterministic and faster than real time; if no
  command comes within ``lockstep_timeout`` wall seconds the state is published again.
- ``realtime``: integrates on a wall timer (``rate_factor`` simulated seconds per wall second).
Watchdog: a command older than ``watchdog_timeout`` (sim time) is replaced by zero force.
"""
from __future__ import annotations

import dataclasses
import math
import sys
import time
from typing import Any, Dict, Optional

from geometry_msgs.msg import WrenchStamped
import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_srvs.srv import SetBool, Trigger

from visualization_msgs.msg import MarkerArray

from . import convert, diagnostics
from .markers import markers_msg
from .qos import TF_QOS
from .graph import DEFAULT_NAMESPACE, SENSOR_TOPICS, TOPICS
from .node_util import declare_schema, run_node
from ..core.plant import Plant, SCHEMA

#: parameters that can change while running (the rest need a restart)
RUNTIME = ('watchdog_timeout', 'lockstep_timeout', 'clock_rate', 'current.speed',
           'current.direction', 'trail_length', 'sensors.dvl.enabled')


class PlantNode(Node):
    """The plant simulator node."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault('namespace', DEFAULT_NAMESPACE)
        super().__init__('plant', **kwargs)
        self.values = declare_schema(self, SCHEMA, self._on_change)
        self.plant = Plant(self.values)
        self.period = float(self.values['control_period'])
        self.lockstep = self.values['mode'] == 'lockstep'
        self.pubs = {name: self.create_publisher(cls, name, qos)
                     for name, (cls, qos) in TOPICS.items() if name in (
                         'pose', 'twist', 'odom', 'applied_wrench', 'disturbance', '/clock')}
        cls, qos = TOPICS['cmd_wrench']
        self.create_subscription(cls, 'cmd_wrench', self._on_cmd, qos)
        self.sensor_pubs = {kind: self.create_publisher(cls, topic, qos)
                            for kind, (topic, cls, qos) in SENSOR_TOPICS.items()} \
            if self.values['sensors.enabled'] else {}
        self.last_sensors: list = []              # the sensor messages last published
        self.cmd_time: Optional[float] = None     # stamp of the last accepted command [s]
        self.cmd = np.zeros(4)
        self.warned = False
        self.last_pub_wall = 0.0
        self.periods = 0                          # periods integrated
        self.stale = 0                            # ... of them without this period's command
        self.started: Optional[float] = None      # wall time of the first period [s]
        self.last_clock_tick: Optional[float] = None
        self.msgs: Dict[str, Any] = {}            # the messages of _publish, reused
        self.last_out: Optional[Any] = None       # the plant output last published
        self.paused = False
        self.trips = 0                            # watchdog trips (actuators zeroed)
        self.resets = 0
        # the plant makes the simulated time, so its own timers run on the steady clock: on
        # the node clock a plant given use_sim_time would wait for a /clock only it publishes
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        if self.lockstep:
            self.create_timer(0.05, self._lockstep_tick, clock=steady)   # re-publish if none
        else:
            self.create_timer(self.period / self.values['rate_factor'], self._advance,
                              clock=steady)
        #: the body frame on /tf and in odom: base_link, prefixed in a fleet (auv1/base_link)
        self.body = self.values['frame_prefix'] + convert.BODY_FRAME
        self.pub_tf = None
        if self.values['publish_tf']:
            from tf2_msgs.msg import TFMessage
            self.pub_tf = self.create_publisher(TFMessage, '/tf', TF_QOS)
        self.setpoint: Optional[np.ndarray] = None
        self.trail: list = []
        if self.values['marker_rate'] > 0.0:
            cls, qos = TOPICS['setpoint']
            self.create_subscription(cls, 'setpoint', self._on_setpoint, qos)
            self.pub_markers = self.create_publisher(MarkerArray, 'markers', 10)
            self.create_timer(1.0 / self.values['marker_rate'], self._markers,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_service(Trigger, '~/reset', self._on_reset)
        self.create_service(SetBool, '~/pause', self._on_pause)
        self.diagnostics = diagnostics.Diagnostics(self, 'simulation', self._check)
        self.get_logger().info(
            f"plant: {self.values['mode']} mode, period {self.period} s, physics dt "
            f"{self.plant.dt} s")
        self._publish()

    # -- markers ---------------------------------------------------------------------------
    def _on_setpoint(self, msg: Any) -> None:
        eta_d = convert.pose_from_msg(msg)
        if convert.finite(eta_d):
            self.setpoint = eta_d

    def _markers(self) -> None:
        # the state last published: another plant.output() would draw the measurement noise
        # of a period that does not exist, and the run would no longer be the headless one
        out = self.last_out
        self.trail.append(out.eta[:3].copy())
        del self.trail[:-int(self.values['trail_length'])]
        ns = self.values['frame_prefix'].strip('/') or self.get_namespace().strip('/') or 'auv'
        self.pub_markers.publish(markers_msg(out.t, ns, out.eta, self.setpoint, self.trail))

    # -- services and diagnostics ----------------------------------------------------------
    def _on_reset(self, req: Trigger.Request, res: Trigger.Response) -> Trigger.Response:
        self.plant.reset()
        self.cmd, self.cmd_time = np.zeros(4), None
        self.resets += 1
        self.get_logger().info(f'plant: reset at t = {self.plant.t:.2f} s')
        self._publish()
        res.success, res.message = True, f'reset to the initial pose at t = {self.plant.t:.3f} s'
        return res

    def _on_pause(self, req: SetBool.Request, res: SetBool.Response) -> SetBool.Response:
        was, self.paused = self.paused, bool(req.data)
        if was != self.paused:
            self.get_logger().info(f"plant: {'paused' if self.paused else 'resumed'} at "
                                   f't = {self.plant.t:.2f} s')
            if not self.paused:
                if self.lockstep and self.cmd_time is not None and \
                        abs(self.cmd_time - self.plant.t) < 0.5 * self.period:
                    self._advance()         # this period's command came while paused
                else:
                    self._publish(again=True)   # a lockstep controller answers it
        res.success = True
        res.message = f"{'paused' if self.paused else 'running'} at t = {self.plant.t:.6f} s"
        return res

    def _check(self) -> diagnostics.Report:
        """The plant's diagnostics: time, periods, periods without their own command, watchdog
        trips, the achieved real-time factor."""
        values: Dict[str, Any] = {
            'mode': self.values['mode'], 'sim time [s]': self.plant.t, 'paused': self.paused,
            'periods': self.periods, 'periods without their command': self.stale,
            'watchdog trips': self.trips, 'resets': self.resets}
        if self.started is not None and self.periods:
            wall = max(time.monotonic() - self.started, 1e-9)
            values['real-time factor'] = self.periods * self.period / wall
        if self.cmd_time is None:
            return diagnostics.STALE, 'no command received yet', values
        values['command age [s]'] = self.plant.t - self.cmd_time
        if self.paused:
            return diagnostics.OK, 'paused', values
        if self.warned:
            return diagnostics.WARN, 'no command: actuators zeroed (watchdog)', values
        return diagnostics.OK, 'simulating', values

    def _on_change(self, new: Dict[str, Any]) -> Optional[str]:
        for k, v in new.items():
            if v != self.values.get(k) and k not in RUNTIME:
                return f'{k} cannot change while running (restart the plant)'
        self.plant.sensors.configure(new)
        env = self.plant.env
        env.params = dataclasses.replace(env.params, current_speed=new['current.speed'],
                                         current_direction=new['current.direction'])
        return None

    # -- state out -------------------------------------------------------------------------
    def _publish(self, again: bool = False) -> None:
        """Publish the state (and /clock); ``again``: the state last published, offered once
        more. It is not measured anew: each output draws the measurement noise of a period,
        and a re-offer drawing it would make the run differ from the headless one."""
        if not again or self.last_out is None:
            self.last_out = self.plant.output()
            self._publish_sensors()
        else:
            for kind, msg in self.last_sensors:
                self.sensor_pubs[kind].publish(msg)
        out = self.last_out
        t = out.t
        m = self.msgs                 # refilled every period (convert.stamped)
        m['pose'] = convert.pose_msg(t, out.eta, out=m.get('pose'))
        m['twist'] = convert.twist_msg(t, out.nu, out=m.get('twist'))
        m['odom'] = convert.odom_msg(t, out.eta, out.nu, out=m.get('odom'), child=self.body)
        m['applied_wrench'] = convert.wrench_msg(t, out.applied, out=m.get('applied_wrench'))
        m['disturbance'] = convert.wrench_msg(t, out.disturbance, out=m.get('disturbance'))
        for name in ('pose', 'twist', 'odom', 'applied_wrench', 'disturbance'):
            self.pubs[name].publish(m[name])
        if self.pub_tf is not None:
            m['tf'] = convert.transform_msg(t, out.eta, self.body, out=m.get('tf'))
            self.pub_tf.publish(m['tf'])
        # every subscriber of /clock wakes for each message: in real time it is thinned out to
        # clock_rate (the controller runs on the state messages, its timer only watches for
        # stale state); lockstep moves the clock every period
        tick = self._clock_tick(t)
        if tick != self.last_clock_tick:
            self.pubs['/clock'].publish(convert.clock_msg(t))
            self.last_clock_tick = tick
        self.last_pub_wall = time.monotonic()

    def _publish_sensors(self) -> None:
        """Publish the sensor samples delivered now (before the state, which a lockstep
        controller answers)."""
        # the IMU's last: it paces the estimator, which then has the others of its step
        self.last_sensors = [(m.kind, convert.measurement_msg(m, self.body))
                             for m in sorted(self.plant.measure(), key=lambda m: m.kind == 'imu')]
        for kind, msg in self.last_sensors:
            self.sensor_pubs[kind].publish(msg)

    def _clock_tick(self, t: float) -> float:
        """Which /clock slot sim time t falls in (a new slot: publish /clock)."""
        rate = self.values['clock_rate']
        if self.lockstep or rate <= 0.0:
            return t
        return math.floor(t * rate + 1e-6)

    # -- commands in -----------------------------------------------------------------------
    def _on_cmd(self, msg: WrenchStamped) -> None:
        w = convert.wrench_from_msg(msg)
        if not convert.finite(w):
            self.get_logger().warning('cmd_wrench with NaN/Inf ignored')
            return
        stamp = convert.from_time(msg.header.stamp)
        self.cmd, self.cmd_time = w, stamp
        if self.lockstep and not self.paused and abs(stamp - self.plant.t) < 0.5 * self.period:
            self._advance()

    def _watchdog(self) -> np.ndarray:
        """The command to hold, or zeros when it is older than the watchdog allows."""
        age = None if self.cmd_time is None else self.plant.t - self.cmd_time
        if age is None or age > self.values['watchdog_timeout']:
            if not self.warned and self.cmd_time is not None:
                self.get_logger().warning(
                    f'no command for {age:.2f} s (sim time): actuators zeroed')
                self.warned = True
                self.trips += 1
            return np.zeros(4)
        self.warned = False
        return self.cmd

    def _advance(self) -> None:
        if self.paused:
            return
        if self.cmd_time is None and self.values['wait_for_command']:
            if time.monotonic() - self.last_pub_wall > 0.2:
                self._publish(again=True)   # offer t = 0 until the controller is up
            return
        if self.started is None and self.cmd_time is not None:
            self.started = time.monotonic()
        if self.cmd_time is not None:          # counted from the first command on
            self.periods += 1
            if self.plant.t - self.cmd_time > 0.5 * self.period:
                self.stale += 1    # this period runs on an older command
        self.plant.set_command(self._watchdog())
        self.plant.advance(self.period)
        self._publish()

    def _lockstep_tick(self) -> None:
        # until the first command, offer the initial state often (a controller may start late)
        wait = 0.2 if self.cmd_time is None else self.values['lockstep_timeout']
        if not self.paused and time.monotonic() - self.last_pub_wall > wait:
            if self.cmd_time is not None:
                self.get_logger().warning(
                    f'lockstep: no command for t = {self.plant.t:.2f} s; state re-published')
            self._publish(again=True)

    def on_shutdown(self) -> None:
        """One line of timing statistics (the benchmark reads it)."""
        if self.started is None or self.periods == 0:
            return
        wall = max(time.monotonic() - self.started, 1e-9)
        sys.stderr.write(f'plant: {self.periods} periods in {wall:.2f} s wall '
                         f'({self.periods / wall:.1f} per s), {self.stale} without their own '
                         f'command ({100.0 * self.stale / self.periods:.2f} %)\n')


def main(args: Optional[list] = None) -> int:
    """Run the plant node (``ros2 run auv_afhsmc plant``)."""
    return run_node(PlantNode, args)


if __name__ == '__main__':
    sys.exit(main())
