"""The plant node over real DDS: lockstep determinism against the core, watchdog, parameters."""
import os
import subprocess
import sys
import time

import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from rcl_interfaces.srv import SetParameters

from auv_afhsmc.core.plant import Plant
from auv_afhsmc.ros import convert
from procs import call, spin_until, stop
from auv_afhsmc.ros.graph import TOPICS


def _start(*ros_args, domain):
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    cmd = [sys.executable, '-m', 'auv_afhsmc.ros.plant_node', '--ros-args', *ros_args]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


@pytest.fixture
def domain():
    d = 100 + os.getpid() % 100
    old = os.environ.get('ROS_DOMAIN_ID')
    os.environ['ROS_DOMAIN_ID'] = str(d)
    rclpy.init()
    yield d
    rclpy.try_shutdown()
    if old is not None:
        os.environ['ROS_DOMAIN_ID'] = old


def _cmd(t):
    return np.array([20.0 * np.sin(0.5 * t), 0.0, -15.0, 3.0 * np.cos(0.3 * t)])


def test_lockstep_plant_matches_the_core_exactly(domain):
    proc = _start('-p', 'mode:=lockstep', '-p', 'initial_pose:=[0.0, 0.0, 0.0, 0.2]',
                  domain=domain)
    node = rclpy.create_node('tester')
    poses = {}
    cls, qos = TOPICS['cmd_wrench']
    pub = node.create_publisher(cls, '/auv/cmd_wrench', qos)

    def on_pose(msg):
        t = round(convert.from_time(msg.header.stamp), 6)
        if t not in poses:
            poses[t] = convert.pose_from_msg(msg)
            if t < 2.0 - 1e-9:
                pub.publish(convert.wrench_msg(t, _cmd(t)))
    pcls, pqos = TOPICS['pose']
    node.create_subscription(pcls, '/auv/pose', on_pose, pqos)
    try:
        deadline = time.monotonic() + 60
        while len(poses) < 201 and time.monotonic() < deadline and proc.poll() is None:
            rclpy.spin_once(node, timeout_sec=0.1)
        assert len(poses) == 201, f'only {len(poses)} lockstep periods; plant said: ' + \
            (proc.stdout.read() if proc.poll() is not None else '')
    finally:
        stop(proc)
        node.destroy_node()
    ref = Plant({'initial_pose': [0.0, 0.0, 0.0, 0.2]})
    for k in range(200):
        t = round(k * 0.01, 6)
        assert np.allclose(poses[t], ref.output().eta, atol=1e-9), t
        ref.set_command(_cmd(t))
        ref.advance(0.01)
    assert np.allclose(poses[2.0], ref.output().eta, atol=1e-9)
    assert abs(poses[2.0][2]) > 0.1     # it really dived


def test_realtime_watchdog_zeroes_and_parameters_are_validated(domain):
    proc = _start('-p', 'mode:=realtime', '-p', 'vehicle.actuator_lag:=[0.0, 0.0, 0.0]',
                  domain=domain)
    node = rclpy.create_node('tester2')
    applied = []
    cls, qos = TOPICS['applied_wrench']
    node.create_subscription(cls, '/auv/applied_wrench',
                             lambda m: applied.append((convert.from_time(m.header.stamp),
                                                       convert.wrench_from_msg(m))), qos)
    ccls, cqos = TOPICS['cmd_wrench']
    pub = node.create_publisher(ccls, '/auv/cmd_wrench', cqos)
    clock = []
    kcls, kqos = TOPICS['/clock']
    node.create_subscription(kcls, '/clock', lambda m: clock.append(convert.from_time(m.clock)),
                             kqos)
    try:
        deadline = time.monotonic() + 30
        while not applied and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
        assert applied, 'no state from the plant'
        # one command, then silence: applied force must be zero within 0.5 s (sim time)
        t_cmd = applied[-1][0]
        pub.publish(convert.wrench_msg(t_cmd, [10.0, 0.0, 5.0, 1.0]))
        end = time.monotonic() + 3.0
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        got = [(t, w) for t, w in applied if t > t_cmd]
        assert any(np.allclose(w, [10, 0, 5, 1]) for _t, w in got), 'command never applied'
        late = [w for t, w in got if t > t_cmd + 0.5 + 0.02]
        assert late and all(np.allclose(w, 0) for w in late)
        # in real time /clock is thinned to clock_rate (50 Hz) of sim time; the state is not
        steps = np.diff([t for t in clock if t > t_cmd])
        assert len(steps) > 50 and np.allclose(np.median(steps), 0.02, atol=1e-6), steps[:10]
        assert np.allclose(np.median(np.diff([t for t, _w in got])), 0.01, atol=1e-6)
        # run-time parameter validation: refused with a reason, accepted when valid
        cli = node.create_client(SetParameters, '/auv/plant/set_parameters')
        assert cli.wait_for_service(timeout_sec=10)

        def set_param(p):
            return call(node, cli, SetParameters.Request(parameters=[p.to_parameter_msg()])
                        ).results[0]
        bad = set_param(Parameter('watchdog_timeout', Parameter.Type.DOUBLE, -1.0))
        assert not bad.successful and 'watchdog_timeout' in bad.reason
        wrong_type = set_param(Parameter('watchdog_timeout', Parameter.Type.STRING, 'x'))
        assert not wrong_type.successful
        fixed = set_param(Parameter('vehicle.m', Parameter.Type.DOUBLE, 20.0))
        assert not fixed.successful and 'restart' in fixed.reason
        rate = set_param(Parameter('rate_factor', Parameter.Type.DOUBLE, 2.0))
        assert not rate.successful and 'restart' in rate.reason   # the timer is fixed at start
        assert not set_param(Parameter('clock_rate', Parameter.Type.DOUBLE, -5.0)).successful
        good = set_param(Parameter('watchdog_timeout', Parameter.Type.DOUBLE, 0.3))
        assert good.successful
    finally:
        stop(proc)
        node.destroy_node()


def test_bad_start_parameter_exits_with_one_line(domain):
    proc = _start('-p', 'vehicle.m:=-3.0', domain=domain)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 2
    assert 'parameter vehicle.m' in out and 'Traceback' not in out


def _first_pose(*ros_args, domain):
    """Start a plant with these ROS arguments and return its first pose (or None)."""
    proc = _start(*ros_args, domain=domain)
    node = rclpy.create_node('first_pose')
    got = []
    cls, qos = TOPICS['pose']
    node.create_subscription(cls, '/auv/pose', lambda m: got.append(m), qos)
    try:
        deadline = time.monotonic() + 30
        while not got and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        stop(proc)
        node.destroy_node()
    return convert.pose_from_msg(got[0]) if got else None


def test_a_params_file_of_run_config_reaches_the_node_in_its_namespace(domain, tmp_path):
    from auv_afhsmc.core.config import run_config, to_params_yaml
    cfg = run_config('case1', overrides={'plant': {'initial_pose': [1.0, 2.0, -3.0, 0.5],
                                                   'mode': 'lockstep'}})
    f = tmp_path / 'run.params.yaml'
    f.write_text(to_params_yaml(cfg))
    pose = _first_pose('--params-file', str(f), domain=domain)
    assert pose is not None, 'no pose'
    assert np.allclose(pose, [1.0, 2.0, -3.0, 0.5])


def test_a_bare_node_name_section_applies_in_the_namespace_and_p_still_wins(domain, tmp_path):
    """docs/interfaces.md writes ``plant: ros__parameters:``; the node runs as /auv/plant."""
    f = tmp_path / 'bare.yaml'
    f.write_text('plant:\n  ros__parameters:\n    initial_pose: [4.0, 5.0, -1.0, 0.25]\n'
                 '    seed: 3\n')
    for extra, want in (((), [4.0, 5.0, -1.0, 0.25]),
                        (('-p', 'initial_pose:=[1.0, 1.0, 0.0, 0.0]'), [1.0, 1.0, 0.0, 0.0])):
        pose = _first_pose('--params-file', str(f), *extra, domain=domain)
        assert pose is not None and np.allclose(pose, want), extra


def test_reset_and_pause_services_and_the_plant_diagnostics(domain, call_service):
    """~/pause stops sim time (/clock and the state's stamps stand still although commands
    come), ~/reset puts the vehicle back on its initial pose at rest with time going on, and
    /diagnostics reports the simulation with the vehicle as hardware_id."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rosgraph_msgs.msg import Clock
    from std_srvs.srv import SetBool, Trigger
    start = [1.0, 2.0, -0.5, 0.3]
    proc = _start('-p', 'mode:=lockstep', '-p', f'initial_pose:={start}', domain=domain)
    node = rclpy.create_node('tester')
    got = {'pose': [], 'clock': [], 'diag': []}
    cls, qos = TOPICS['cmd_wrench']
    pub = node.create_publisher(cls, '/auv/cmd_wrench', qos)

    def on_pose(msg):
        t = convert.from_time(msg.header.stamp)
        got['pose'].append((t, convert.pose_from_msg(msg)))
        pub.publish(convert.wrench_msg(t, [20.0, 0.0, -10.0, 2.0]))
    node.create_subscription(TOPICS['pose'][0], '/auv/pose', on_pose, TOPICS['pose'][1])
    node.create_subscription(Clock, '/clock', lambda m: got['clock'].append(
        convert.from_time(m.clock)), TOPICS['/clock'][1])
    node.create_subscription(DiagnosticArray, '/diagnostics', got['diag'].append, 10)

    def spin(seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.02)

    def plant_status():
        status = [s for a in got['diag'] for s in a.status if s.name.startswith('auv/plant')]
        return status[-1] if status else None
    try:
        spin_until(node, lambda: got['pose'] and got['pose'][-1][0] > 0.5 or
                   proc.poll() is not None, 60, 'half a second simulated')
        assert proc.poll() is None, proc.stdout.read()
        assert call_service(node, SetBool, '/auv/plant/pause', SetBool.Request(data=True)).success
        spin(0.5)
        t_paused = got['clock'][-1]
        spin(1.5)                     # commands still come; time must stand still meanwhile
        assert got['clock'][-1] == t_paused and got['pose'][-1][0] <= t_paused + 1e-9
        assert call_service(node, SetBool, '/auv/plant/pause', SetBool.Request(data=False)).success
        spin_until(node, lambda: got['clock'][-1] > t_paused + 0.1, 30, 'time going on')
        spin_until(node, lambda: np.linalg.norm(got['pose'][-1][1][:3] - start[:3]) > 0.1, 30,
                   'the vehicle moving')
        n = len(got['pose'])
        res = call_service(node, Trigger, '/auv/plant/reset', Trigger.Request())
        assert res.success, res.message
        # the reset publishes the initial pose at once, and time has gone on
        spin_until(node, lambda: any(np.allclose(p[1], start, atol=1e-9)
                                     for p in got['pose'][n:]), 30, 'the initial pose again')
        reset = [p for p in got['pose'][n:] if np.allclose(p[1], start, atol=1e-9)]
        assert reset[0][0] >= got['pose'][n - 1][0]
        got['diag'].clear()
        spin_until(node, lambda: plant_status() is not None, 30, 'the plant diagnostics')
        last = plant_status()
        keys = {kv.key: kv.value for kv in last.values}
        assert last.hardware_id == 'auv' and last.level == DiagnosticStatus.OK, last
        assert keys['resets'] == '1' and 'watchdog trips' in keys, keys
    finally:
        stop(proc)
        node.destroy_node()
