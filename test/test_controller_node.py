"""The controller node over real DDS: bad or stale state gives a safe wrench with the reason,
bad set-points and parameters are refused, and good data brings control back."""
import os
import subprocess
import sys
import time

import numpy as np
import pytest
import rclpy
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter

from auv_afhsmc.core.control import FIELD_INDEX, STATUS_BAD_STATE, STATUS_OK, STATUS_STALE
from auv_afhsmc.ros import convert
from auv_afhsmc.ros.graph import TOPICS


@pytest.fixture
def graph():
    domain = 40 + os.getpid() % 50
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    old = os.environ.get('ROS_DOMAIN_ID')
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    proc = subprocess.Popen([sys.executable, '-m', 'auv_afhsmc.ros.controller_node'],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rclpy.init()
    node = rclpy.create_node('controller_tester')
    got = {'cmd': [], 'state': []}
    for rel, key in (('cmd_wrench', 'cmd'), ('controller/state', 'state')):
        cls, qos = TOPICS[rel]
        node.create_subscription(cls, f'/auv/{rel}', lambda m, k=key: got[k].append(m), qos)
    pubs = {rel: node.create_publisher(TOPICS[rel][0], f'/auv/{rel}', TOPICS[rel][1])
            for rel in ('pose', 'twist', 'setpoint')}
    yield node, pubs, got, proc
    proc.terminate()
    proc.wait(10)
    node.destroy_node()
    rclpy.try_shutdown()
    if old is not None:
        os.environ['ROS_DOMAIN_ID'] = old


def _feed(node, pubs, seconds, eta=(0.0, 0.0, 0.0, 0.0), state=True):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if state:
            t = node.get_clock().now().nanoseconds * 1e-9
            pubs['pose'].publish(convert.pose_msg(t, eta))
            pubs['twist'].publish(convert.twist_msg(t, np.zeros(4)))
        rclpy.spin_once(node, timeout_sec=0.02)


def _last(got):
    w = convert.wrench_from_msg(got['cmd'][-1])
    status = int(got['state'][-1].data[FIELD_INDEX['status']])
    return w, status


def test_nan_and_stale_state_give_a_zero_wrench_and_control_comes_back(graph):
    node, pubs, got, proc = graph
    pubs['setpoint'].publish(convert.pose_msg(0.0, [11.0, 8.0, -5.0, 0.6]))
    _feed(node, pubs, 3.0)
    assert got['cmd'], 'no command from the controller: ' + (
        proc.stdout.read() if proc.poll() is not None else '')
    w, status = _last(got)
    assert status == STATUS_OK and abs(w[2]) > 1.0        # diving towards z = -5
    _feed(node, pubs, 1.0, eta=(np.nan, 0.0, 0.0, 0.0))
    w, status = _last(got)
    assert status == STATUS_BAD_STATE and np.allclose(w, 0.0)
    _feed(node, pubs, 1.0)
    w, status = _last(got)
    assert status == STATUS_OK and abs(w[2]) > 1.0
    got['cmd'].clear()
    _feed(node, pubs, 1.5, state=False)                    # state stops: stale after 0.5 s
    w, status = _last(got)
    assert status == STATUS_STALE and np.allclose(w, 0.0)
    # a NaN set-point is refused and the last good one is kept
    bad = convert.pose_msg(0.0, [np.nan, 0.0, 0.0, 0.0])
    pubs['setpoint'].publish(bad)
    _feed(node, pubs, 1.0)
    w, status = _last(got)
    assert status == STATUS_OK and w[2] < -1.0


def test_bad_parameters_are_refused_at_run_time_with_a_reason(graph):
    node, pubs, got, proc = graph
    client = node.create_client(SetParameters, '/auv/controller/set_parameters')
    assert client.wait_for_service(timeout_sec=20)
    for name, value, why in (('sliding.lag_ratio', -1.0, 'sliding.lag_ratio'),
                             ('law', 'magic', 'law'),
                             ('rate', 50.0, 'restart')):
        req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
        fut = client.call_async(req)
        rclpy.spin_until_future_complete(node, fut, timeout_sec=20)
        res = fut.result().results[0]
        assert not res.successful and why in res.reason, (name, res.reason)


def test_unknown_law_at_start_exits_with_one_line():
    env = dict(os.environ, ROS_DOMAIN_ID=str(91 + os.getpid() % 8))
    res = subprocess.run([sys.executable, '-m', 'auv_afhsmc.ros.controller_node', '--ros-args',
                          '-p', 'law:=magic'], env=env, capture_output=True, text=True,
                         timeout=30)
    assert res.returncode == 2
    assert 'law' in res.stderr and 'Traceback' not in res.stderr + res.stdout
