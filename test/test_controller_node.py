"""The controller node over real DDS: bad or stale state gives a safe wrench with the reason,
bad set-points and parameters are refused, and good data brings control back; the state from
nav_msgs/Odometry or from pose and twist; /diagnostics; the ~/enable service."""
import os
import subprocess
import sys
import time

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from std_srvs.srv import SetBool

from auv_afhsmc.core.control import FIELD_INDEX, STATUS_BAD_STATE, STATUS_DISABLED, \
    STATUS_OK, STATUS_STALE
from auv_afhsmc.ros import convert
from procs import call, stop
from auv_afhsmc.ros.graph import TOPICS


@pytest.fixture(params=['odom'])
def graph(request):
    """The controller node in a process, and a tester node that feeds it: the state on
    ``odom`` (the default), or with ``pose_twist`` on pose and twist (state_topic '')."""
    domain = 40 + os.getpid() % 50
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    old = os.environ.get('ROS_DOMAIN_ID')
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    args = [] if request.param == 'odom' else ['--ros-args', '-p', "state_topic:=''"]
    proc = subprocess.Popen([sys.executable, '-m', 'auv_afhsmc.ros.controller_node'] + args,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rclpy.init()
    node = rclpy.create_node('controller_tester')
    got = {'cmd': [], 'state': [], 'diag': []}
    for rel, key in (('cmd_wrench', 'cmd'), ('controller/state', 'state')):
        cls, qos = TOPICS[rel]
        node.create_subscription(cls, f'/auv/{rel}', lambda m, k=key: got[k].append(m), qos)
    node.create_subscription(DiagnosticArray, '/diagnostics', got['diag'].append, 10)
    names = ('odom', 'setpoint') if request.param == 'odom' else ('pose', 'twist', 'setpoint')
    pubs = {rel: node.create_publisher(TOPICS[rel][0], f'/auv/{rel}', TOPICS[rel][1])
            for rel in names}
    yield node, pubs, got, proc
    stop(proc)
    node.destroy_node()
    rclpy.try_shutdown()
    if old is not None:
        os.environ['ROS_DOMAIN_ID'] = old


def _feed(node, pubs, got, until, timeout=20.0, eta=(0.0, 0.0, 0.0, 0.0), state=True):
    """Publish the state (when ``state``) and spin until ``until()`` holds: the event a phase
    waits for, not a fixed time, so a loaded machine cannot flake it; fails after ``timeout``
    wall seconds with the last command and status."""
    end = time.monotonic() + timeout
    while not (got['cmd'] and got['state'] and until()):
        assert time.monotonic() < end, f'not within {timeout} s; last: ' + (
            str(_last(got)) if got['cmd'] and got['state'] else 'no command')
        if state:
            t = node.get_clock().now().nanoseconds * 1e-9
            if 'odom' in pubs:
                pubs['odom'].publish(convert.odom_msg(t, eta, np.zeros(4)))
            else:
                pubs['pose'].publish(convert.pose_msg(t, eta))
                pubs['twist'].publish(convert.twist_msg(t, np.zeros(4)))
        rclpy.spin_once(node, timeout_sec=0.02)


def _last(got):
    w = convert.wrench_from_msg(got['cmd'][-1])
    status = int(got['state'][-1].data[FIELD_INDEX['status']])
    return w, status


def _is(got, status, diving=None):
    """A predicate: the last status is ``status`` and the heave command dives (True), climbs
    (False), is zero (None)."""
    def check():
        w, st = _last(got)
        if diving is None:
            return st == status and np.allclose(w, 0.0)
        return st == status and (w[2] > 1.0 if diving else w[2] < -1.0)
    return check


def _commands(got, n):
    """A predicate: ``n`` more commands have come since it was made."""
    start = len(got['cmd'])
    return lambda: len(got['cmd']) >= start + n


@pytest.mark.parametrize('graph', ['odom', 'pose_twist'], indirect=True)
def test_nan_and_stale_state_give_a_zero_wrench_and_control_comes_back(graph):
    node, pubs, got, proc = graph
    pubs['setpoint'].publish(convert.pose_msg(0.0, [11.0, 8.0, -5.0, 0.6]))
    _feed(node, pubs, got, lambda: abs(_last(got)[0][2]) > 1.0 and
          _last(got)[1] == STATUS_OK)                     # diving towards z = -5
    w, _ = _last(got)
    diving = w[2] > 0.0
    _feed(node, pubs, got, _is(got, STATUS_BAD_STATE), eta=(np.nan, 0.0, 0.0, 0.0))
    _feed(node, pubs, got, _is(got, STATUS_OK, diving))
    # finite but absurd (the fuzzer's 1e300 m gave a NaN command): refused the same
    _feed(node, pubs, got, _is(got, STATUS_BAD_STATE), eta=(1e300, 0.0, 0.0, 0.0))
    _feed(node, pubs, got, _is(got, STATUS_OK, diving))
    # the state stops: stale after 0.5 s, and zero until then or since
    _feed(node, pubs, got, _is(got, STATUS_STALE), state=False)
    # a NaN set-point is refused and the last good one is kept: fifty commands later still
    # the same heave
    pubs['setpoint'].publish(convert.pose_msg(0.0, [np.nan, 0.0, 0.0, 0.0]))
    _feed(node, pubs, got, _is(got, STATUS_OK, diving))
    _feed(node, pubs, got, _commands(got, 50))
    assert _is(got, STATUS_OK, diving)()


def test_bad_parameters_are_refused_at_run_time_with_a_reason(graph):
    node, pubs, got, proc = graph
    client = node.create_client(SetParameters, '/auv/controller/set_parameters')
    assert client.wait_for_service(timeout_sec=20)
    for name, value, why in (('sliding.lag_ratio', -1.0, 'sliding.lag_ratio'),
                             ('law', 'magic', 'law'),
                             ('rate', 50.0, 'restart')):
        req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
        res = call(node, client, req).results[0]
        assert not res.successful and why in res.reason, (name, res.reason)


def test_unknown_law_at_start_exits_with_one_line():
    env = dict(os.environ, ROS_DOMAIN_ID=str(91 + os.getpid() % 8))
    res = subprocess.run([sys.executable, '-m', 'auv_afhsmc.ros.controller_node', '--ros-args',
                          '-p', 'law:=magic'], env=env, capture_output=True, text=True,
                         timeout=30)
    assert res.returncode == 2
    assert 'law' in res.stderr and 'Traceback' not in res.stderr + res.stdout


def _controller_status(got):
    for arr in reversed(got['diag']):
        for st in arr.status:
            if st.name.startswith('auv/controller'):
                return st
    return None


def test_diagnostics_say_error_within_1_5_s_of_a_lost_state_and_ok_once_it_is_back(graph):
    """diagnostic_updater's conventions: name "node: task", hardware_id the vehicle, a level,
    the reason, key-values (rate, missed periods, input ages, saturation)."""
    node, pubs, got, proc = graph
    pubs['setpoint'].publish(convert.pose_msg(0.0, [11.0, 8.0, -5.0, 0.6]))
    got['diag'].clear()
    _feed(node, pubs, got, lambda: _controller_status(got) is not None and
          _controller_status(got).level == DiagnosticStatus.OK)
    st = _controller_status(got)
    assert st.hardware_id == 'auv', st
    keys = {kv.key for kv in st.values}
    assert {'commands sent', 'periods missed', 'state age [s]', 'sat_X'} <= keys, keys
    got['diag'].clear()
    t0 = time.monotonic()
    while time.monotonic() - t0 < 3.0:
        rclpy.spin_once(node, timeout_sec=0.02)
        st = _controller_status(got)
        if st is not None and st.level == DiagnosticStatus.ERROR:
            break
    assert st.level == DiagnosticStatus.ERROR and 'stale' in st.message, st
    assert time.monotonic() - t0 <= 1.5
    got['diag'].clear()
    _feed(node, pubs, got, lambda: _controller_status(got) is not None and
          _controller_status(got).level == DiagnosticStatus.OK)


def test_disabled_by_the_enable_service_it_commands_zero_and_says_so(graph, call_service):
    node, pubs, got, proc = graph
    pubs['setpoint'].publish(convert.pose_msg(0.0, [11.0, 8.0, -5.0, 0.6]))
    _feed(node, pubs, got, lambda: abs(_last(got)[0][2]) > 1.0)
    diving = _last(got)[0][2] > 0.0
    for on in (False, True):
        assert call_service(node, SetBool, '/auv/controller/enable', SetBool.Request(data=on)
                            ).success
        if on:
            _feed(node, pubs, got, _is(got, STATUS_OK, diving))
        else:
            got['diag'].clear()
            _feed(node, pubs, got, lambda: _is(got, STATUS_DISABLED)() and
                  _controller_status(got) is not None and
                  _controller_status(got).level == DiagnosticStatus.WARN)
