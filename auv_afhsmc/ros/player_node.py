"""``player``: replays a rosbag2-format MCAP file (ours or one written by rosbag2 itself).

Messages are published still serialized, in log-time order with the original spacing divided
by ``rate``. Options: ``loop``, ``topics`` (empty: all), ``start_offset`` (seconds from the
start of the recording to skip), ``clock`` (publish /clock from the log time, so nodes with
``use_sim_time`` follow the recording). Each topic's publisher uses the recorded
``offered_qos_profiles`` (reliability, durability, depth), so a latched topic stays latched. A
topic whose type is not installed is skipped with a warning; a missing, non-MCAP or corrupt
file is one clear line and exit status 2; a truncated file plays its valid prefix, and a
damaged one (a record outside the chunks fails the data section's CRC) what could be read,
with a warning.

``ros2 run auv_afhsmc player --ros-args -p bag:=run.mcap -p rate:=2.0`` or
``auv-afhsmc play run.mcap --rate 2``.

Service ``~/pause`` (std_srvs/SetBool): true holds the replay (and its /clock) where it is,
false goes on from there with the original spacing. ``/diagnostics`` reports the messages
played, the position in the recording and whether it is paused.
"""
from __future__ import annotations

import argparse
import sys
import time
from typing import Any, Dict, List, Optional, Sequence

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_srvs.srv import SetBool
import yaml

from . import convert, diagnostics
from .. import argtypes
from .graph import TOPICS
from .messages import message_class
from .node_util import declare_schema
from ..core import schema
from ..core.bag import BagError, read_bag, RawMessage

PLAYER: Dict[str, schema.Param] = {
    'bag': schema.Param('', 'MCAP file (or rosbag2 folder) to play', schema.text),
    'rate': schema.Param(1.0, 'playback speed factor [-]', schema.positive),
    'loop': schema.Param(False, 'start again at the end', schema.boolean),
    'topics': schema.Param([], 'topics to play (empty: all)', schema.strings),
    'start_offset': schema.Param(0.0, 'seconds of the recording to skip [s]',
                                 schema.non_negative),
    'clock': schema.Param(False, 'publish /clock from the log time', schema.boolean),
}


#: messages a volatile replay publisher keeps for a subscriber that lags [-]. At ``--rate 4`` a
#: 100 Hz topic sends 400 a second, and the recorded depth of 10 lasted 25 ms of a recorder's
#: lag: under a loaded test run one recording lost 63 /clock messages so. The history is the
#: writer's own (QoS matching ignores it); a transient-local topic keeps its recorded depth,
#: which is what a late subscriber is sent
PLAY_DEPTH = 1000


def replay_qos(profile: QoSProfile) -> QoSProfile:
    """``profile`` for a replay publisher: a volatile one keeps at least :data:`PLAY_DEPTH`."""
    if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL:
        return profile
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=max(profile.depth, PLAY_DEPTH),
                      reliability=profile.reliability, durability=profile.durability)


def qos_of(offered: str) -> QoSProfile:
    """The first recorded offered_qos_profile as a QoSProfile (reliable, volatile, 10 if none)."""
    try:
        profiles = yaml.safe_load(offered) or []
    except yaml.YAMLError:
        profiles = []
    p = profiles[0] if isinstance(profiles, list) and profiles and \
        isinstance(profiles[0], dict) else {}

    def pick(key: str, default: str) -> str:
        v = p.get(key, default)
        return str(v).lower() if not isinstance(v, int) else {
            'reliability': {1: 'reliable', 2: 'best_effort'},
            'durability': {1: 'transient_local', 2: 'volatile'}}.get(key, {}).get(v, default)
    reliable = pick('reliability', 'reliable') != 'best_effort'
    latched = pick('durability', 'volatile') == 'transient_local'
    depth = p.get('depth', 10)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST,
                      depth=int(depth) if isinstance(depth, int) and depth > 0 else 10,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else
                      ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else
                      DurabilityPolicy.VOLATILE)


class PlayerNode(Node):
    """The MCAP player node; :meth:`play` runs the replay."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('player', **kwargs)
        self.values = declare_schema(self, PLAYER)
        if not self.values['bag']:
            raise ValueError('parameter bag: the file to play is required')
        try:
            contents = read_bag(self.values['bag'], self.values['topics'] or None)
        except BagError as exc:
            raise ValueError(str(exc)) from None
        if contents.truncated:
            self.get_logger().warning(f'{self.values["bag"]} is cut short '
                                      f'({contents.truncated}): playing its valid prefix')
        if contents.damaged:
            self.get_logger().warning(f'{self.values["bag"]} is damaged ({contents.damaged}): '
                                      'playing what could be read')
        self.pubs: Dict[str, Any] = {}
        qos: Dict[str, str] = {}
        for m in contents.messages:
            qos.setdefault(m.topic, m.qos)
        for topic, type_name in sorted(contents.topics.items()):
            if topic not in qos:
                continue
            cls = message_class(type_name)
            if cls is None:
                self.get_logger().warning(f'{topic}: type {type_name!r} is not installed; '
                                          'skipped')
                continue
            self.pubs[topic] = self.create_publisher(cls, topic,
                                                     replay_qos(qos_of(qos[topic])))
        self.messages: List[RawMessage] = sorted(
            (m for m in contents.messages if m.topic in self.pubs), key=lambda m: m.log_time)
        self.clock_pub = None
        if self.values['clock'] and '/clock' not in self.pubs:
            cls, profile = TOPICS['/clock']
            self.clock_pub = self.create_publisher(cls, '/clock', replay_qos(profile))
        self.sent: Dict[str, int] = {t: 0 for t in self.pubs}
        self.paused = False
        self.position = 0.0                   # seconds into the recording played [s]
        self.replay_executor = SingleThreadedExecutor()
        self.replay_executor.add_node(self)
        self.create_service(SetBool, '~/pause', self._on_pause)
        self.diagnostics = diagnostics.Diagnostics(self, 'replay', self._check)

    def _on_pause(self, req: SetBool.Request, res: SetBool.Response) -> SetBool.Response:
        if bool(req.data) != self.paused:
            self.paused = bool(req.data)
            self.get_logger().info(f"player: {'paused' if self.paused else 'playing'} at "
                                   f'{self.position:.2f} s')
        res.success, res.message = True, 'paused' if self.paused else 'playing'
        return res

    def _check(self) -> diagnostics.Report:
        values: Dict[str, Any] = {'bag': self.values['bag'], 'paused': self.paused,
                                  'position [s]': self.position,
                                  'messages played': sum(self.sent.values()),
                                  'messages in the recording': len(self.messages)}
        return diagnostics.OK, 'paused' if self.paused else 'playing', values

    def _wait(self, until: float) -> float:
        """Serve services and timers until monotonic time ``until``; returns how long the
        replay was paused meanwhile [s], by which its schedule moves on."""
        held = 0.0
        while True:
            now = time.monotonic()
            if self.paused:
                self.replay_executor.spin_once(timeout_sec=0.05)
                held += time.monotonic() - now
                continue
            if now + held >= until:
                return held
            self.replay_executor.spin_once(timeout_sec=min(0.05, until + held - now))

    def play(self, wait_for_subscribers: float = 0.0) -> int:
        """Replay (once, or forever with ``loop``); returns the number of messages sent.

        :param wait_for_subscribers: wait up to this long [s] until every topic has a
            subscriber (a recorder discovering the topics), so nothing is played into the void.
        """
        if not self.messages:
            self.get_logger().warning('nothing to play')
            return 0
        deadline = time.monotonic() + wait_for_subscribers
        outputs = list(self.pubs.values()) + ([self.clock_pub] if self.clock_pub else [])
        while time.monotonic() < deadline and not all(
                p.get_subscription_count() for p in outputs):
            self.replay_executor.spin_once(timeout_sec=0.05)
        t0 = self.messages[0].log_time + int(self.values['start_offset'] * 1e9)
        todo = [m for m in self.messages if m.log_time >= t0]
        rate = self.values['rate']
        total = 0
        while True:
            start = time.monotonic()
            for m in todo:
                start += self._wait(start + (m.log_time - t0) * 1e-9 / rate)
                self.position = (m.log_time - self.messages[0].log_time) * 1e-9
                if self.clock_pub is not None:
                    self.clock_pub.publish(convert.clock_msg(m.log_time * 1e-9))
                self.pubs[m.topic].publish(m.data)
                self.sent[m.topic] += 1
                total += 1
            if not self.values['loop']:
                return total

    def wait_acked(self, timeout: float = 5.0) -> bool:
        """Wait until every reliable subscriber has acknowledged every message played (at most
        ``timeout`` [s] in all), so none is lost when the player exits; services are served
        meanwhile. Returns whether all were acknowledged."""
        deadline = time.monotonic() + timeout
        pending = list(self.pubs.values()) + ([self.clock_pub] if self.clock_pub else [])
        while pending and time.monotonic() < deadline:
            pending = [p for p in pending
                       if not p.wait_for_all_acked(Duration(nanoseconds=10_000_000))]
            self.replay_executor.spin_once(timeout_sec=0.0)
        if pending:
            self.get_logger().warning(
                f'player: {len(pending)} topics not acknowledged by every subscriber within '
                f'{timeout:.0f} s; their last messages may be lost to them')
        return not pending


def _run(ros_args: Optional[Sequence[str]], wait: float) -> int:
    rclpy.init(args=list(ros_args) if ros_args is not None else None)
    node = None
    code = 0
    try:
        node = PlayerNode()
        n = node.play(wait)
        node.wait_acked()
        sys.stderr.write(f'player: {n} messages on {len(node.pubs)} topics played\n')
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:
        sys.stderr.write(f'player: error: {exc}\n')
        code = 2
    finally:
        if node is not None:
            node.replay_executor.shutdown()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def main(args: Optional[list] = None) -> int:
    """Run the player node (``ros2 run auv_afhsmc player --ros-args -p bag:=FILE``)."""
    return _run(args if args is not None else sys.argv, 0.0)


def cmd_play(a: argparse.Namespace) -> int:
    """``auv-afhsmc play``: the player with command-line options."""
    ros = ['auv-afhsmc-play', '--ros-args', '-p', f'bag:={a.recording}',
           '-p', f'rate:={a.rate}', '-p', f'loop:={str(a.loop).lower()}',
           '-p', f'start_offset:={a.start_offset}', '-p', f'clock:={str(a.clock).lower()}']
    if a.topics:
        ros += ['-p', 'topics:=[' + ','.join(f"'{t}'" for t in a.topics) + ']']
    return _run(ros, a.wait)


def add_cli(sub: Any) -> None:
    """The ``play`` sub-command of ``auv-afhsmc``."""
    p = sub.add_parser('play', help='replay an MCAP recording onto the ROS graph')
    p.add_argument('recording')
    p.add_argument('--rate', type=argtypes.positive, default=1.0, help='playback speed factor')
    p.add_argument('--loop', action='store_true', help='start again at the end')
    p.add_argument('--topics', nargs='+', default=[], help='only these topics')
    p.add_argument('--start-offset', type=argtypes.non_negative, default=0.0,
                   help='seconds of the recording to skip')
    p.add_argument('--clock', action='store_true', help='publish /clock from the log time')
    p.add_argument('--wait', type=argtypes.non_negative, default=2.0,
                   help='wait up to this long for a subscriber before playing [s]')
    p.set_defaults(func=cmd_play)


if __name__ == '__main__':
    sys.exit(main())
