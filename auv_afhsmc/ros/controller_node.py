"""``controller``: the AFHSMC (or a baseline) as a ROS node, a thin shell around core.control.

Subscribes the state, ``setpoint`` and ``setpoint_twist``; publishes ``cmd_wrench`` and
``controller/state`` (std_msgs/Float64MultiArray, layout ``core.control.STATE_FIELDS``, named in
the message's dimension label) and ``/diagnostics``. The state comes from one
``nav_msgs/Odometry`` topic (``state_topic``, by default the plant's ``odom``; pose in the
odometry frame, twist in the child frame, REP-105), so the controller runs behind
robot_localization or any estimator; with ``state_topic: ''`` from ``pose`` and ``twist``.

Service ``~/enable`` (std_srvs/SetBool): disabled, the controller commands a zero wrench with
status 4 (disabled) in its state and diagnostics; enabled again, the law starts afresh (its
integrators and adaptation reset) on the next state.

Timing: the law runs once per control period, stamped with the state's time: when the state
of a new period arrives (the lockstep plant publishes it and waits for this command), and on
a timer at ``rate`` on the node clock (sim time with ``use_sim_time``), which also notices a
stale state. This is the order of ``core.simulation``, so the headless run and the graph
compute the same commands. A period uses the set-point due at its state's time
(``core.trajectory.ReferenceBuffer``): the newest one stamped at or before it, carried to it by
its rate of the same stamp; the trajectory node sends each sample up to
``core.trajectory.PREVIEW`` (0.5 s) ahead, so the choice does not hang on which message DDS
delivers first.

A state whose time goes back by more than two periods (a plant restarted under the running
controller, a reset clock, a replay that loops) starts a new run: the law is reset, so nothing
winds up across the jump, and that state gets its command at once; one a little older than the
last is out of order and dropped, unless it is offered again (a lockstep plant waiting for its
command behind a stray state stamped ahead of it), which starts a new run too.

Bad input never reaches the law: a NaN/Inf state, one out of range (beyond 100 km or 100 m/s),
or a state older than ``state_timeout`` gives a zero wrench with the reason in ``status`` (and
the log, once per episode), and so does a command the law gives as NaN/Inf (the law then
starts afresh); a set-point with NaN/Inf, an absurd value or a frame other than ``odom`` is
rejected with a warning and the last good one is kept. Gains and the nominal model change at
run time (validated; the law is rebuilt and its integrators and adaptation reset); ``rate``
needs a restart.
"""
from __future__ import annotations

import sys
import time
from typing import Any, Dict, Optional, Tuple

from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool

from . import convert, diagnostics
from .graph import DEFAULT_NAMESPACE, TOPICS
from .node_util import declare_schema, run_node
from ..core import control
from ..core.laws import controller_schema, make_law
from ..core.trajectory import extrapolate, ReferenceBuffer

#: a set-point farther than this from the origin is refused as absurd [m]
SETPOINT_LIMIT = 1.0e4
#: a state beyond these is refused as absurd: position [m], velocities [m/s, rad/s]
STATE_LIMITS = (1.0e5, 1.0e2)
#: parameters that need a restart
RESTART = ('rate', 'min_subscribers', 'state_topic')
STATUS_TEXT = {control.STATUS_NO_SETPOINT: 'no set-point yet',
               control.STATUS_BAD_STATE: 'state has NaN/Inf or is out of range',
               control.STATUS_STALE: 'state is stale',
               control.STATUS_DISABLED: 'disabled (~/enable)'}
#: the diagnostics level of each status
STATUS_LEVEL = {control.STATUS_OK: diagnostics.OK,
                control.STATUS_NO_SETPOINT: diagnostics.WARN,
                control.STATUS_BAD_STATE: diagnostics.ERROR,
                control.STATUS_STALE: diagnostics.ERROR,
                control.STATUS_DISABLED: diagnostics.WARN}


#: a state older than the last by more than this many control periods is a clock that went
#: back (a new run), not a message out of order [-]
JUMP_BACK = 2.0
#: at the start, a set-point's rate (``setpoint_twist``, sent beside it) is waited for this
#: long after the first set-point, steady time [s]: a moving set-point's first command taken
#: without its rate differs from the headless run's (a lockstep graph of case 2 ended 4 mm
#: off, twice in some twenty runs); a source of set-points alone costs this at its start
RATE_GRACE = 0.5


def plausible(eta: np.ndarray, nu: np.ndarray) -> bool:
    """A state the law may take: finite, and inside :data:`STATE_LIMITS`."""
    return convert.finite(eta, nu) and bool(np.all(np.abs(eta[:3]) <= STATE_LIMITS[0])) and \
        bool(np.all(np.abs(nu) <= STATE_LIMITS[1]))


def check_setpoint(frame: str, values: np.ndarray) -> Optional[str]:
    """Why a set-point must be refused, or None."""
    if frame not in ('', convert.WORLD_FRAME):
        return f'frame {frame!r} is not {convert.WORLD_FRAME!r}'
    if not convert.finite(values):
        return 'NaN/Inf'
    if np.any(np.abs(values) > SETPOINT_LIMIT):
        return f'value beyond {SETPOINT_LIMIT:g}'
    return None


class ControllerNode(Node):
    """The controller node."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault('namespace', DEFAULT_NAMESPACE)
        super().__init__('controller', **kwargs)
        self.params_schema = controller_schema()
        self.values = declare_schema(self, self.params_schema, self._on_change)
        self.law = make_law(self.values)
        self.period = 1.0 / float(self.values['rate'])
        self.state: Optional[Tuple[float, np.ndarray, np.ndarray]] = None
        #: the std of the state's x, y, z, yaw, then u, v, w, r from its odometry's covariance,
        #: None without one
        self.sigma: Optional[np.ndarray] = None
        self.pose: Optional[Tuple[float, np.ndarray]] = None
        self.twist: Optional[Tuple[float, np.ndarray]] = None
        self.refs = ReferenceBuffer()             # set-points and rates received
        self.setpoint_heard: Optional[float] = None   # steady time of the first set-point [s]
        self.ref_t = 0.0                          # stamp of the set-point last used [s]
        self.last_stamp: Optional[float] = None   # stamp of the last command [s]
        self.restarts = 0                         # times the state went back in time
        self.dropped_t = float('nan')             # stamp of the last state dropped as old [s]
        self.status = control.STATUS_OK
        self.enabled = True
        self.sent = 0                             # commands sent
        # timer periods with a state and a set-point in which no command went out
        self.missed = 0
        self.sent_at_tick = 0
        self.last_diag = np.zeros(len(control.STATE_FIELDS))
        self.pub_cmd = self.create_publisher(*self._topic('cmd_wrench'))
        self.pub_state = self.create_publisher(*self._topic('controller/state'))
        self.msg_cmd: Optional[WrenchStamped] = None        # reused (convert.stamped)
        self.msg_state: Optional[Float64MultiArray] = None
        inputs = [('setpoint', self._on_setpoint), ('setpoint_twist', self._on_setpoint_twist)]
        if self.values['state_topic']:
            cls, qos = TOPICS['odom']
            self.create_subscription(cls, self.values['state_topic'], self._on_odom, qos)
        else:
            inputs += [('pose', self._on_pose), ('twist', self._on_twist)]
        for name, cb in inputs:
            cls, qos = TOPICS[name]
            self.create_subscription(cls, name, cb, qos)
        self.create_timer(self.period, self._tick)
        self.create_service(SetBool, '~/enable', self._on_enable)
        self.diagnostics = diagnostics.Diagnostics(self, 'control loop', self._check)
        source = self.values['state_topic'] or 'pose + twist'
        self.get_logger().info(f"controller: law {self.values['law']}, {self.values['rate']} Hz, "
                               f"state from {source}")

    @staticmethod
    def _topic(name: str) -> Tuple[type, str, Any]:
        cls, qos = TOPICS[name]
        return cls, name, qos

    def _on_change(self, new: Dict[str, Any]) -> Optional[str]:
        for k in RESTART:
            if new[k] != self.values[k]:
                return f'{k} cannot change while running (restart the controller)'
        try:
            law = make_law(new)
        except ValueError as exc:
            return str(exc)
        self.law = law
        self.get_logger().info(f"controller: gains changed, law {new['law']} rebuilt")
        return None

    # -- inputs ----------------------------------------------------------------------------
    def _on_odom(self, msg: Odometry) -> None:
        t = convert.from_time(msg.header.stamp)
        eta, nu = convert.odom_from_msg(msg)
        self.sigma = convert.state_std(msg)
        self._offer(t, eta, nu)

    def _on_pose(self, msg: PoseStamped) -> None:
        self.pose = (convert.from_time(msg.header.stamp), convert.pose_from_msg(msg))
        self._pair()

    def _on_twist(self, msg: TwistStamped) -> None:
        self.twist = (convert.from_time(msg.header.stamp), convert.twist_from_msg(msg))
        self._pair()

    def _pair(self) -> None:
        """A state is a pose and a twist of the same stamp."""
        if self.pose is None or self.twist is None:
            return
        if abs(self.pose[0] - self.twist[0]) > 1e-6:
            return
        self._offer(self.pose[0], self.pose[1], self.twist[1])

    def _offer(self, t: float, eta: np.ndarray, nu: np.ndarray) -> None:
        """A state of time t: control now if it is a new period's."""
        if self.state is not None and t < self.state[0] - 1e-9:
            if t > self.state[0] - JUMP_BACK * self.period and abs(t - self.dropped_t) > 1e-9:
                self.dropped_t = t
                return             # older than what we have: out of order, dropped
            # far older (the clock went back), or a state dropped as out of order offered
            # again: its source insists on its time, and the newer state was the stray one (a
            # message stamped ahead of the plant would otherwise stall a lockstep graph)
            self._restart(t)
        self.state = (t, eta, nu)
        # a new period's state (the lockstep plant waits for its command), or the same state
        # offered again while no command has been sent for it (no set-point yet)
        if self.last_stamp is None or t >= self.last_stamp + 0.5 * self.period:
            self._control()

    def _restart(self, t: float) -> None:
        """The state's time went back (a plant restarted, a reset clock, a replay looping):
        a new run. The law starts afresh, with no integral or adaptation of the old timeline,
        and this state gets its command at once."""
        self.get_logger().warning(f'controller: the state went back in time from '
                                  f'{self.state[0]:.3f} s to {t:.3f} s: the law starts afresh')
        self.law.reset()
        self.last_stamp = None
        self.restarts += 1
        self.refs.restart(t, self.state[0])   # the set-point in use: held as it is

    def _accept(self, what: str, frame: str, values: np.ndarray) -> Optional[np.ndarray]:
        """The set-point values, or None (with a warning) when they must be refused."""
        why = check_setpoint(frame, values)
        if why:
            self.get_logger().warning(f'{what} refused: {why}')
            return None
        return values

    def _on_setpoint(self, msg: PoseStamped) -> None:
        eta = self._accept('set-point', msg.header.frame_id, convert.pose_from_msg(msg))
        if eta is not None:
            self.refs.add_pose(convert.from_time(msg.header.stamp), eta)
            if self.setpoint_heard is None:
                self.setpoint_heard = time.monotonic()

    def _on_setpoint_twist(self, msg: TwistStamped) -> None:
        nu = self._accept('set-point twist', msg.header.frame_id, convert.twist_from_msg(msg))
        if nu is not None:
            self.refs.add_rate(convert.from_time(msg.header.stamp), nu)

    def _on_enable(self, req: SetBool.Request, res: SetBool.Response) -> SetBool.Response:
        if bool(req.data) != self.enabled:
            self.enabled = bool(req.data)
            if self.enabled:
                self.law.reset()   # a fresh start: no integral or adaptation from before
            self.get_logger().info(f"controller: {'enabled' if self.enabled else 'disabled'}")
        res.success, res.message = True, 'enabled' if self.enabled else 'disabled: zero wrench'
        if not self.enabled and self.state is not None:
            self._safe(control.STATUS_DISABLED, self.state[0])
        self.diagnostics.publish()
        return res

    def _check(self) -> diagnostics.Report:
        """The controller's diagnostics: status, rate, missed periods, input ages, saturation."""
        now = self.get_clock().now().nanoseconds * 1e-9
        values: Dict[str, Any] = {
            'law': self.values['law'], 'enabled': self.enabled,
            'state source': self.values['state_topic'] or 'pose + twist',
            'commands sent': self.sent, 'periods missed': self.missed,
            'restarts (time went back)': self.restarts,
            'rate target [Hz]': self.values['rate']}
        if self.state is None:
            return diagnostics.STALE, 'no state received yet', values
        values['state age [s]'] = now - self.state[0]
        values['set-point age [s]'] = now - self.ref_t if self.refs else 'none'
        d = self.last_diag
        for name in ('sat_X', 'sat_Z', 'sat_N', 'resting'):
            values[name] = bool(d[control.FIELD_INDEX[name]])
        status = self.status
        if status == control.STATUS_OK:
            return diagnostics.OK, 'controlling', values
        return STATUS_LEVEL[status], STATUS_TEXT[status], values

    # -- the loop --------------------------------------------------------------------------
    def _tick(self) -> None:
        now = self.get_clock().now().nanoseconds * 1e-9
        if self.state is None:
            return
        if self.sent == self.sent_at_tick and self.enabled and self.refs:
            self.missed += 1       # a whole period with a state and no command
        self.sent_at_tick = self.sent
        if not self.enabled:
            self._safe(control.STATUS_DISABLED, max(now, self.state[0]))
            return
        if now - self.state[0] > self.values['state_timeout']:
            self._safe(control.STATUS_STALE, now)
        else:
            self._control()        # no-op when this state has had its command

    def _control(self) -> None:
        t, eta, nu = self.state
        if self.last_stamp is not None and t <= self.last_stamp + 1e-9:
            return                 # this state has had its command
        if self.pub_cmd.get_subscription_count() < self.values['min_subscribers'] or \
                self.pub_state.get_subscription_count() < min(1, self.values['min_subscribers']):
            return                 # a recorder is still connecting: start when it listens
        if not self.enabled:
            self._safe(control.STATUS_DISABLED, t)
            return
        if not plausible(eta, nu):
            self._safe(control.STATUS_BAD_STATE, t)
            return
        if not self.refs:
            # no command at all: a lockstep plant keeps offering t, a realtime plant's watchdog
            # holds zero force, and the run starts exactly when the target is known
            self._report(control.STATUS_NO_SETPOINT)
            self.pub_state.publish(convert.state_msg(
                control.safe_output(control.STATUS_NO_SETPOINT).diagnostics))
            return
        if not self.refs.has_rate and self.setpoint_heard is not None and \
                time.monotonic() - self.setpoint_heard < RATE_GRACE:
            return                 # its rate may still be on its way (a lockstep plant re-offers)
        self.ref_t, eta_d, eta_d_dot = self.refs.due(t)
        out = self.law.step(t, eta, nu, extrapolate(eta_d, eta_d_dot, t - self.ref_t),
                            eta_d_dot, self.sigma)
        if not convert.finite(out.wrench):
            # never sent: the law is started afresh (its state may hold the NaN) and the
            # actuators get zero, as for a bad state
            self.get_logger().error('controller: the law gave a NaN/Inf command; it starts '
                                    'afresh')
            self.law.reset()
            self._safe(control.STATUS_BAD_STATE, t)
            return
        self._report(control.STATUS_OK)
        self._send(t, out)

    def _safe(self, status: int, t: float) -> None:
        self._report(status)
        if status in (control.STATUS_BAD_STATE, control.STATUS_DISABLED):
            self.last_stamp = t    # this state has had its (zero) command
        self._send(t, control.safe_output(status))

    def _report(self, status: int) -> None:
        if status != self.status:
            if status == control.STATUS_OK:
                self.get_logger().info('controller: good input again, controlling')
            else:
                self.get_logger().warning(f'controller: {STATUS_TEXT[status]}: zero wrench')
            self.status = status
            self.diagnostics.publish()     # a change of health is told at once

    def _send(self, t: float, out: control.ControlOutput) -> None:
        if self.status == control.STATUS_OK:
            self.last_stamp = t
        self.msg_cmd = convert.wrench_msg(t, out.wrench, out=self.msg_cmd)
        self.msg_state = convert.state_msg(out.diagnostics, out=self.msg_state)
        self.last_diag = out.diagnostics
        self.pub_cmd.publish(self.msg_cmd)
        self.pub_state.publish(self.msg_state)
        self.sent += 1


def main(args: Optional[list] = None) -> int:
    """Run the controller node (``ros2 run auv_afhsmc controller``)."""
    return run_node(ControllerNode, args)


if __name__ == '__main__':
    sys.exit(main())
