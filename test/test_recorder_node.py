"""The recorder node's services over real DDS: ~/split gives complete files that together hold
every message once, ~/pause skips what comes meanwhile; /diagnostics counts it all. The files
are checked by an independent reader (rosbags)."""
import os
import signal
import subprocess
import sys
import time

import pytest
import rclpy
from rosbags.highlevel import AnyReader
from std_srvs.srv import SetBool, Trigger

from auv_afhsmc.ros import convert
from auv_afhsmc.ros.graph import TOPICS
from procs import ros_tester, stop

TOPIC = '/rtest/pose'


@pytest.fixture
def recorder(tmp_path):
    domain = 150 + os.getpid() % 50
    out = tmp_path / 'rec.mcap'
    proc = subprocess.Popen(
        [sys.executable, '-m', 'auv_afhsmc.ros.recorder_node', '--ros-args', '-p',
         f'output:={out}', '-p', f'topics:=["{TOPIC}"]'],
        env=dict(os.environ, ROS_DOMAIN_ID=str(domain)), stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True)
    with ros_tester(domain, 'recorder_tester') as node:
        try:
            yield node, proc, out
        finally:
            stop(proc)


def _stamps(path):
    with AnyReader([path]) as reader:
        return [round(reader.deserialize(raw, conn.msgtype).header.stamp.sec
                      + reader.deserialize(raw, conn.msgtype).header.stamp.nanosec * 1e-9, 3)
                for conn, _, raw in reader.messages()]


def test_split_and_pause_lose_and_double_nothing(recorder, call_service):
    node, proc, out = recorder
    from diagnostic_msgs.msg import DiagnosticArray
    diag = []
    node.create_subscription(DiagnosticArray, '/diagnostics', diag.append, 10)
    cls, qos = TOPICS['pose']
    pub = node.create_publisher(cls, TOPIC, qos)
    deadline = time.monotonic() + 30
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    assert pub.get_subscription_count() > 0, 'the recorder did not subscribe'
    k = 0

    def publish(n):
        nonlocal k
        for _ in range(n):
            pub.publish(convert.pose_msg(0.01 * k, [k, 0.0, 0.0, 0.0]))
            k += 1
            rclpy.spin_once(node, timeout_sec=0.002)
    publish(100)
    res = call_service(node, Trigger, '/recorder/split', Trigger.Request())
    assert res.success and res.message.endswith('rec_1.mcap'), res.message
    publish(100)
    assert call_service(node, SetBool, '/recorder/pause', SetBool.Request(data=True)).success
    publish(50)
    assert call_service(node, SetBool, '/recorder/pause', SetBool.Request(data=False)).success
    publish(50)
    end = time.monotonic() + 1.5
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    status = [st for a in diag for st in a.status if st.name.startswith('recorder')][-1]
    values = {kv.key: kv.value for kv in status.values}
    assert values['files'] == '2' and int(values['file size [bytes]']) > 0, values
    proc.send_signal(signal.SIGINT)
    assert proc.wait(20) == 0, proc.stdout.read()
    first, second = _stamps(out), _stamps(out.parent / 'rec_1.mcap')
    both = first + second
    assert len(both) == len(set(both)), 'a message was written twice'
    # every message before the pause and after it is there; only some of the 50 published
    # while paused (those still queued when the pause came are written) are missing
    published = [round(0.01 * i, 3) for i in range(300)]
    missing = sorted(set(published) - set(both))
    assert set(both) <= set(published)
    assert all(200 * 0.01 - 1e-6 <= m <= 250 * 0.01 for m in missing), missing[:5]
    assert 0 < len(missing) <= 50
    assert max(first) < min(second)            # the split is one instant
    assert len(first) >= 90                    # the first 100, less what was queued
    assert int(values['messages written']) == len(both)
    assert int(values['messages skipped (paused)']) == len(missing)
