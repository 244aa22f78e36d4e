"""``recorder``: a rosbag2-compatible MCAP recorder (core.bag.BagWriter) as a ROS node.

Records with raw subscriptions (the serialized CDR bytes are written, never deserialized).
``topics`` empty records every topic it discovers, including topics that appear later (the
graph is polled every ``discovery_period`` s). The QoS of each subscription is made compatible
with the topic's publishers (reliable only when all of them are; transient-local only when all
of them are, so latched set-points are caught), and the publishers' profiles are stored as
``offered_qos_profiles``. Log times are the node clock's receive time (sim time with
``use_sim_time``); publish times are the header stamp, read from the serialized bytes of
types that start with a Header (or a Time), else the receive time. ``config_file``, when
given, is stored in the file (metadata ``auv_afhsmc`` and a ``params.yaml`` attachment). The
file is finalized on SIGINT/SIGTERM; chunks are flushed as they complete, so a crash loses at
most the last chunk.

Services (std_srvs): ``~/pause`` (SetBool): true stops writing (what arrives meanwhile is
counted as skipped, not written), false resumes. ``~/split`` (Trigger): finalize this file and
go on in the next, as rosbag2's split does: ``run.mcap``, then ``run_1.mcap``, ``run_2.mcap``
..., each a complete recording with every channel and the run's configuration; no message is
lost or written twice (the split happens between two messages). ``/diagnostics`` reports the
messages written, skipped and dropped (a failed write), the file and its size.
"""
from __future__ import annotations

import os
import sys
import time
from typing import Any, Dict, List, Optional, Tuple

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_srvs.srv import SetBool, Trigger

from . import diagnostics
from .graph import full_name, TOPICS, type_name
from .messages import message_class
from .qos import offered, TF_QOS
from .node_util import declare_schema, NodeFatal, run_node
from ..core import schema
from ..core.bag import BagWriter, cdr_stamp, qos_dict, stamp_offset
from ..core.config import load_params_file
from .recording import store_config

RECORDER: Dict[str, schema.Param] = {
    'output': schema.Param('run.mcap', 'path of the MCAP file to write', schema.text),
    'topics': schema.Param([], 'topics to record (empty: every topic discovered)',
                           schema.strings),
    'discovery_period': schema.Param(0.2, 'how often the graph is polled for new topics [s]',
                                     schema.positive),
    'config_file': schema.Param('', 'parameters file of the run to store in the recording '
                                '(empty: none)', schema.text),
    'graph_namespace': schema.Param('', 'subscribe at once to the topics of the vehicle graph '
                                    'under this namespace (comma-separated for a fleet, whose '
                                    'vehicles each have <ns>/clock), with their known types '
                                    'and QoS (empty: discovery only)', schema.text),
    'chunk_size': schema.Param(262144, 'size of an MCAP chunk before compression [B]',
                               schema.integer),
    'batch_period': schema.Param(0.0, 'take the messages every this many seconds of steady '
                                 'time instead of one callback each (0: a callback each); a '
                                 'fleet\'s rate costs a third of the CPU, and the log times '
                                 'are the transport\'s receive times [s]',
                                 schema.non_negative),
}


def _policy_name(value: Any) -> str:
    return getattr(value, 'name', str(value)).lower()


#: messages a recorder subscription queues while the recorder lags behind it [-]
RECORDER_DEPTH = 10000


def recording_qos(reliability: ReliabilityPolicy, durability: DurabilityPolicy) -> QoSProfile:
    """The recorder's subscription profile: the publishers' reliability and durability, and a
    deep queue. With the compiled core a lockstep vehicle runs 700 periods a second, about
    6000 messages; with the publishers' depth of 100 a recorder that fell 0.2 s behind (a busy
    moment on this 2-core machine) lost the oldest, 216 poses of one 120 s run."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=RECORDER_DEPTH,
                      reliability=reliability, durability=durability)


class RecorderNode(Node):
    """The MCAP recorder node."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('recorder', **kwargs)
        self.values = declare_schema(self, RECORDER, self._on_change)
        self.paused = False
        self.split_index = 0                  # files finished by ~/split
        self.written_before = 0               # messages in the files finished
        self.skipped_paused = 0
        self.dropped = 0
        self.failed = ''                      # why the storage failed (then nothing is written)
        self.channels: Dict[str, Tuple[str, List[Any]]] = {}   # topic -> type, offered QoS
        self.writer = self._open(self.values['output'])
        self.subs: Dict[str, Any] = {}
        self.stamped: Dict[str, bool] = {}   # topic -> its messages start with a stamp
        self.skipped: set = set()
        self.matched: set = set()         # topics whose publishers this recorder has matched
        self.wanted: List[str] = list(self.values['topics'])
        # batch mode: the subscriptions live on a node no executor waits on, and a steady
        # timer takes what they hold (one wake-up a period instead of one a message)
        self.side: Optional[Node] = \
            Node('recorder_batch', **kwargs) if self.values['batch_period'] > 0.0 else None
        self.last_log = 0
        spaces = [n for n in self.values['graph_namespace'].split(',') if n]
        for ns in spaces:
            for rel, (cls, qos) in TOPICS.items():
                if rel == '/clock' and len(spaces) > 1:
                    rel = 'clock'                  # a fleet: each vehicle's own clock
                topic = full_name(ns, rel)
                if topic not in self.subs and (not self.wanted or topic in self.wanted):
                    self._subscribe(topic, type_name(cls), cls, [offered(qos)],
                                    recording_qos(qos.reliability, qos.durability))
        tf = message_class('tf2_msgs/msg/TFMessage')
        if spaces and tf is not None and '/tf' not in self.subs and \
                (not self.wanted or '/tf' in self.wanted):
            # the plants' /tf, shared by a fleet's vehicles, from their first state on
            self._subscribe('/tf', 'tf2_msgs/msg/TFMessage', tf, [offered(TF_QOS)],
                            recording_qos(TF_QOS.reliability, TF_QOS.durability))
        self._discover()
        # discovery runs on the steady clock: sim time may not move before the graph is up
        self.create_timer(self.values['discovery_period'], self._discover,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        if self.side is not None:
            self.create_timer(self.values['batch_period'], self._drain,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_service(SetBool, '~/pause', self._on_pause)
        self.create_service(Trigger, '~/split', self._on_split)
        self.diagnostics = diagnostics.Diagnostics(self, 'recording', self._check)
        self.get_logger().info(f"recorder: ready, writing {self.values['output']}")

    def _open(self, path: str) -> BagWriter:
        """A new file with every channel known so far and the run's configuration."""
        writer = BagWriter(path, chunk_size=self.values['chunk_size'])
        if self.values['config_file']:
            store_config(writer, load_params_file(self.values['config_file']),
                         {'command': 'recorder', 'config_file': self.values['config_file']})
        for topic, (name, offered_qos) in self.channels.items():
            writer.add_topic(topic, name, offered_qos)
        return writer

    def split_path(self, index: int) -> str:
        """The file of split ``index`` (0: ``output`` itself, then ``<stem>_<index>.mcap``)."""
        if index == 0:
            return self.values['output']
        stem, ext = os.path.splitext(self.values['output'])
        return f'{stem}_{index}{ext or ".mcap"}'

    # -- services and diagnostics ----------------------------------------------------------
    def _on_pause(self, req: SetBool.Request, res: SetBool.Response) -> SetBool.Response:
        if bool(req.data) != self.paused:
            self.paused = bool(req.data)
            self.get_logger().info(f"recorder: {'paused' if self.paused else 'recording'}")
        res.success, res.message = True, 'paused' if self.paused else 'recording'
        return res

    def _on_split(self, req: Trigger.Request, res: Trigger.Response) -> Trigger.Response:
        if self.side is not None:
            self._drain()          # what the batch subscriptions hold belongs to this file
        done = self.writer.path
        self.written_before += sum(self.writer.counts.values())
        self.writer.close()
        self.split_index += 1
        self.writer = self._open(self.split_path(self.split_index))
        self.get_logger().info(f'recorder: {done} closed, writing {self.writer.path}')
        res.success, res.message = True, self.writer.path
        return res

    def _check(self) -> diagnostics.Report:
        """The recorder's diagnostics: messages written, skipped while paused, dropped; the
        file and its size."""
        written = self.written_before + sum(self.writer.counts.values())
        try:
            size = self.writer.size
        except (OSError, ValueError):
            size = -1
        values: Dict[str, Any] = {
            'file': self.writer.path, 'file size [bytes]': size, 'files': self.split_index + 1,
            'topics': len(self.subs), 'messages written': written,
            'messages skipped (paused)': self.skipped_paused, 'messages dropped': self.dropped,
            'paused': self.paused,
            # what a crash would lose now: the open chunk, still in memory
            'messages in the open chunk': self.writer.in_open_chunk,
            'open chunk span [s]': self.writer.open_span}
        if self.failed:
            return diagnostics.ERROR, self.failed, values
        if self.dropped:
            return diagnostics.ERROR, f'{self.dropped} messages could not be written', values
        if self.paused:
            return diagnostics.OK, 'paused', values
        if not self.subs:
            return diagnostics.STALE, 'no topic to record yet', values
        return diagnostics.OK, 'recording', values

    def _on_change(self, new: Dict[str, Any]) -> Optional[str]:
        for k, v in new.items():
            if v != self.values[k]:
                return f'{k} cannot change while recording (restart the recorder)'
        return None

    def _qos(self, topic: str) -> QoSProfile:
        infos = self.get_publishers_info_by_topic(topic)
        reliable = bool(infos) and all(
            i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
        latched = bool(infos) and all(
            i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
        return recording_qos(
            ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)

    def _offered(self, topic: str) -> List[Dict[str, Any]]:
        out = []
        for i in self.get_publishers_info_by_topic(topic):
            q = i.qos_profile
            out.append(qos_dict(history=_policy_name(q.history), depth=q.depth,
                                reliability=_policy_name(q.reliability),
                                durability=_policy_name(q.durability),
                                liveliness='automatic'))
        return out

    def _discover(self) -> None:
        for topic, sub in self.subs.items():
            if topic not in self.matched and sub.get_publisher_count() > 0:
                self.matched.add(topic)
                self.get_logger().info(f'matched {topic}')
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subs or topic in self.skipped:
                continue
            if self.wanted and topic not in self.wanted:
                continue
            if topic.endswith('/_action/status') or topic.startswith('/rosout') or \
                    topic == '/parameter_events':
                continue
            if not self.get_publishers_info_by_topic(topic):
                continue           # only subscribers so far: wait for a publisher
            name = types[0]
            cls = message_class(name)
            if cls is None:
                self.get_logger().warning(f'{topic}: type {name} not installed, skipped')
                self.skipped.add(topic)
                continue
            self._subscribe(topic, name, cls, self._offered(topic), self._qos(topic))

    def _subscribe(self, topic: str, type_name: str, cls: type, offered_qos: List[Any],
                   qos: QoSProfile) -> None:
        self.channels[topic] = (type_name, offered_qos)
        self.writer.add_topic(topic, type_name, offered_qos)
        self.stamped[topic] = stamp_offset(type_name)
        owner = self.side if self.side is not None else self
        self.subs[topic] = owner.create_subscription(
            cls, topic, lambda data, t=topic: self._on_message(t, data), qos, raw=True)
        self.get_logger().info(f'recording {topic} ({type_name})')

    def _write(self, topic: str, data: bytes, log_time: int) -> None:
        if self.paused:
            self.skipped_paused += 1
            return
        if self.failed:
            self.dropped += 1
            return
        # publish time = the header stamp (read from the bytes), else the log time
        stamp = cdr_stamp(data) if self.stamped[topic] else None
        try:
            self.writer.write(topic, data, log_time, log_time if stamp is None else stamp)
        except OSError as exc:
            self.dropped += 1
            self._storage_failed(exc)

    def _storage_failed(self, exc: OSError) -> None:
        """A write failed (a full disk, a file-size limit): one error on the log and on
        /diagnostics, the file left with every chunk completed before, and the node stops
        (status 1), so its supervisor (the bring-up) stops the vehicles rather than run them
        unrecorded."""
        # (a chunk may be whole on disk although the index after it failed: at least these)
        self.failed = (f'cannot write {self.writer.path}: {exc.strerror or exc}; the file keeps '
                       f'at least the {self.writer.on_disk} messages of its complete chunks')
        self.writer.abandon()
        self.get_logger().error(f'recorder: {self.failed}')
        self.diagnostics.publish_final()
        raise NodeFatal(f'recorder: {self.failed}')

    def _on_message(self, topic: str, data: bytes) -> None:
        self._write(topic, data, self.get_clock().now().nanoseconds)   # log time: receipt

    def _drain(self) -> None:
        """Batch mode: write what every subscription holds, in order of receive time.

        The receive time is the transport's (system clock), moved onto the node clock by the
        message's age when that is sim time; log times never go back.
        """
        wall = time.time_ns()
        offset = self.get_clock().now().nanoseconds - wall
        got = []
        for topic, sub in self.subs.items():
            with sub.handle:
                while True:
                    taken = sub.handle.take_message(sub.msg_type, True)
                    if taken is None:
                        break
                    data, info = taken
                    received = info.get('received_timestamp') or wall
                    got.append((received + offset, topic, data))
        got.sort(key=lambda m: m[0])
        for log, topic, data in got:
            self.last_log = max(log, self.last_log)
            self._write(topic, data, self.last_log)

    def on_shutdown(self) -> None:
        """Take what the subscriptions still hold (delivered, not yet called back: a player
        that exits once every message is acknowledged), then finalize the file (summary and
        rosbag2 metadata)."""
        if not self.failed:
            self._drain()
        if self.side is not None:
            self.side.destroy_node()
        if self.failed:
            return                 # told on the log and in the exit line; nothing to finalize
        self.writer.close()
        total = self.written_before + sum(self.writer.counts.values())
        where = self.values['output'] if not self.split_index else \
            f"{self.split_index + 1} files from {self.values['output']}"
        sys.stderr.write(f'recorder: {total} messages on {len(self.writer.counts)} topics '
                         f'written to {where}\n')


def main(args: Optional[list] = None) -> int:
    """Run the recorder node (``ros2 run auv_afhsmc recorder``)."""
    return run_node(RecorderNode, args)


if __name__ == '__main__':
    sys.exit(main())
