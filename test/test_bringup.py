"""The real graph over DDS: the lockstep bring-up agrees with the headless sim and meets case 1."""
from collections import Counter
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from pathlib import Path

from auv_afhsmc import bringup
from auv_afhsmc.core.bag import read_bag
from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.metrics import run_metrics
from auv_afhsmc.core.simulation import simulate
from auv_afhsmc.report import load_run


def _lockstep_case1(tmp_path, name, duration, domain_offset, vehicles=1, per_process=None,
                    case='case1'):
    """Run the lockstep graph of a case (case 1 unless told) in its own DDS domain; (config,
    recording path)."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(150 + (os.getpid() + domain_offset) % 80))
    os.environ['ROS_DOMAIN_ID'] = env['ROS_DOMAIN_ID']
    config = run_config(case, overrides={'plant': {'mode': 'lockstep'}})
    out = str(tmp_path / f'{name}.mcap')
    codes = bringup.run(config, duration, out, env=env, vehicles=vehicles,
                        per_process=per_process)
    assert all(c in (0, -2) for c in codes.values()), codes
    return config, out


def test_lockstep_bringup_matches_the_headless_sim(tmp_path, mcap_validate):
    """The controller takes its state from odom alone (state_topic's default; pose and twist
    are recorded, not subscribed): case 1's IAE within 0.1 % of the headless run."""
    config, out = _lockstep_case1(tmp_path, 'case1', 8.0, 0)
    run = load_run(out)
    ref = simulate(config, 8.0)
    t_pose, eta = run['pose']
    t_end = min(t_pose[-1], ref.t[-1])
    m_graph = run_metrics(*_clip(t_pose, eta, t_end), *run['setpoint'])
    m_sim = run_metrics(*_clip(ref.t, ref.eta, t_end), ref.t, ref.eta_d)
    for dof in ('x', 'y', 'z', 'psi'):
        a, b = m_graph[dof]['iae'], m_sim[dof]['iae']
        assert abs(a - b) <= 1e-3 * abs(b) + 1e-9, (dof, a, b)
    # an independent reader decodes every message
    with AnyReader([Path(out)]) as reader:
        n = sum(1 for c, t, raw in reader.messages() if reader.deserialize(raw, c.msgtype))
    assert n > 5000
    # the official Go MCAP library accepts the file
    res = subprocess.run([str(mcap_validate), out], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and ': ok:' in res.stdout, res.stdout
    # no message lost while running (the stop cuts the last period or two): in 0..8 s a
    # command, pose, twist and applied wrench for every one of the 801 control periods
    for rel in ('cmd_wrench', 'pose', 'twist', 'applied_wrench'):
        assert len(_stamps(run[rel][0], 8.0)) == 801, rel
    bag = read_bag(out)
    counts = Counter(m.topic for m in bag.messages)
    assert counts['/auv/controller/state'] >= counts['/auv/cmd_wrench']
    # every node's health and the plant's markers are in the recording (and decoded above)
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped
    from rclpy.serialization import deserialize_message
    from visualization_msgs.msg import MarkerArray
    names = {st.name for m in bag.messages if m.topic == '/diagnostics'
             for st in deserialize_message(m.data, DiagnosticArray).status}
    assert {'auv/plant: simulation', 'auv/controller: control loop',
            'auv/trajectory: reference', 'recorder: recording'} <= names, names
    # /tf: odom -> base_link every period, equal to the pose (tf2_msgs, built in the venv)
    from tf2_msgs.msg import TFMessage
    poses = [m for m in bag.messages if m.topic == '/auv/pose']
    tfs = [deserialize_message(m.data, TFMessage).transforms[0] for m in bag.messages
           if m.topic == '/tf']
    frames = {(tr.header.frame_id, tr.child_frame_id) for tr in tfs}
    assert frames == {('odom', 'base_link')}, frames
    # one transform for every period's pose: by stamp, since the plant offers t = 0 again
    # until the first command, and a re-offer between the recorder's match of pose and of /tf
    # is on one topic only (a loaded machine: 822 poses and 821 transforms, both of 801 stamps)
    tf_stamps = {round(tr.header.stamp.sec + tr.header.stamp.nanosec * 1e-9, 6) for tr in tfs}
    assert tf_stamps == {round(p.publish_time * 1e-9, 6) for p in poses}
    assert abs(len(tfs) - len(poses)) <= 3, (len(tfs), len(poses))
    pose_of = {round(p.publish_time * 1e-9, 6): deserialize_message(p.data, PoseStamped).pose
               for p in poses}
    for tr in tfs[::50]:
        pose = pose_of[round(tr.header.stamp.sec + tr.header.stamp.nanosec * 1e-9, 6)]
        v, q = tr.transform.translation, tr.transform.rotation
        assert (v.x, v.y, v.z) == (pose.position.x, pose.position.y, pose.position.z)
        assert (q.z, q.w) == (pose.orientation.z, pose.orientation.w)
    marks = [deserialize_message(m.data, MarkerArray) for m in bag.messages
             if m.topic == '/auv/markers']
    assert marks and {mk.header.frame_id for mk in marks[-1].markers} == {'odom'}
    assert len(marks[-1].markers) == 3 and marks[-1].markers[2].points
    # publish time = the header stamp (read by the recorder from the serialized bytes)
    poses = [m for m in bag.messages if m.topic == '/auv/pose']
    assert [m.publish_time * 1e-9 for m in poses] == pytest.approx(list(t_pose), abs=1e-9)


def test_lockstep_bringup_of_case2_tracks_as_the_headless_sim(tmp_path):
    """The moving set-point over DDS (/auv/setpoint_twist) and the tracking guidance: the
    graph's path over 100 s is the headless run's to float round-off, waves and current
    included. The trajectory node sends each 20 Hz sample ahead of its time, so every period
    uses the sample the headless run uses, whatever the DDS timing (measured: 1e-14 m; with
    each sample sent at its time, 0.02-4 mm, as the state or the set-point came first)."""
    config, out = _lockstep_case1(tmp_path, 'case2', 100.0, 37, case='case2')
    t_pose, eta = _clip(*load_run(out)['pose'], 100.0)
    ref = simulate(config, 100.0)
    idx = np.searchsorted(np.round(ref.t, 6), np.round(t_pose, 6))
    assert np.all(np.abs(ref.t[idx] - t_pose) < 1e-6)
    assert len(t_pose) > 9000
    gap = np.abs(eta - ref.eta[idx])
    assert np.max(gap) < 1e-9, np.max(gap, axis=0)


def test_lockstep_bringup_of_case1_meets_the_controller_figures(tmp_path):
    """Issue 4's acceptance: the whole case 1 over DDS, measured from the recording."""
    config, out = _lockstep_case1(tmp_path, 'case1', 120.0, 29)
    run = load_run(out)
    t_pose, eta = _clip(*run['pose'], 120.0)
    assert t_pose[-1] >= 119.9
    m = run_metrics(t_pose, eta, *run['setpoint'])
    for dof, paper in (('x', 36.0), ('y', 46.0), ('z', 12.0), ('psi', 39.0)):
        assert m[dof]['settling_s'] is not None and m[dof]['settling_s'] <= paper, dof
    assert m['psi']['overshoot_pct'] <= 21.67 and m['y']['overshoot_pct'] <= 11.25
    assert m['x']['overshoot_pct'] <= 5.0 and m['z']['overshoot_pct'] <= 5.0
    for dof, tol in (('x', 0.05), ('y', 0.05), ('z', 0.02), ('psi', 0.01)):
        assert m[dof]['final_abs_error_max'] <= tol, dof
    ref = simulate(config, 120.0)
    m_sim = run_metrics(ref.t, ref.eta, ref.t, ref.eta_d)
    for dof in ('x', 'y', 'z', 'psi'):
        assert m[dof]['iae'] == pytest.approx(m_sim[dof]['iae'], rel=1e-3), dof


def _stamps(t, t_end):
    return np.unique(np.round(t[t <= t_end + 1e-9], 6))


def _clip(t, eta, t_end):
    keep = t <= t_end + 1e-9
    t, eta = t[keep], eta[keep]
    # the plant offers its t = 0 state until the controller is up: keep the first of each
    _, first = np.unique(np.round(t, 6), return_index=True)
    return t[first], eta[first]


def _kill_mid_run(tmp_path, domain_offset, extra, process):
    """Start a 300 s bringup (``extra`` arguments), SIGKILL the process whose command line
    matches ``process`` (a pgrep pattern, ``{tmp}`` for tmp_path) once the recording is on
    disk; the bringup must exit 1 with a finalized recording. Returns its stderr."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(150 + (os.getpid() + domain_offset) % 80))
    out = tmp_path / 'killed.mcap'
    cmd = [sys.executable, '-m', 'auv_afhsmc.cli', 'bringup', '--case', 'case1', '--duration',
           '300', *extra, '--output', str(out)]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    deadline = time.monotonic() + 90
    # running: at least one compressed chunk of the recording is on disk
    while time.monotonic() < deadline and not (out.exists() and out.stat().st_size > 50000):
        time.sleep(0.1)
    pattern = process.format(tmp=tmp_path)
    pids = subprocess.run(['pgrep', '-f', pattern], capture_output=True,
                          text=True).stdout.split()
    assert pids, f'no process matches {pattern}'
    os.kill(int(pids[0]), signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1
    got = read_bag(str(out))
    assert got.truncated is None and len(got.messages) > 100   # finalized and readable
    return err


def test_a_node_killed_mid_run_stops_the_graph_and_is_named(tmp_path):
    err = _kill_mid_run(tmp_path, 7, [], 'controller_node.*{tmp}/killed.params.yaml')
    assert 'node controller exited' in err


def test_a_vehicle_container_killed_mid_run_is_named_with_its_vehicles(tmp_path):
    err = _kill_mid_run(tmp_path, 9, ['--vehicles', '2', '--per-process', '1'],
                        'ros.container {tmp}/container2.json')
    assert 'node container2 (plant, trajectory, controller of /auv2) exited' in err, err


@pytest.mark.parametrize('per_process', [None, 0, 2])
def test_a_fleet_of_two_runs_each_vehicle_to_its_own_set_point_in_one_file(
        tmp_path, per_process):
    """In vehicle containers (by default one per core; 2: both vehicles in one process) or
    with every node in its own process (0)."""
    _, out = _lockstep_case1(tmp_path, 'fleet', 6.0, 13 + (per_process or 0), vehicles=2,
                             per_process=per_process)
    logs = {os.path.basename(f) for f in os.listdir(tmp_path) if f.endswith('.log')}
    expected = {None: {'container1.log', 'container2.log'}, 2: {'container1.log'}}
    assert ({f for f in logs if f.startswith('container')} == expected.get(per_process, set()))
    targets = []
    for k, ns in enumerate(('/auv1', '/auv2')):
        run = load_run(out, ns)
        t, eta = run['pose']
        sp = run['setpoint'][1][-1]
        targets.append(sp)
        assert abs(eta[0, 1] - bringup.FLEET_SPACING * k) < 1e-9     # its own start
        assert t[-1] >= 6.0 - 1e-9 and eta[-1, 2] < -1.0               # ran 6 s and dived
    assert abs(targets[1][1] - targets[0][1] - bringup.FLEET_SPACING) < 1e-9
    bag = read_bag(out)
    topics = {m.topic for m in bag.messages}
    assert {'/auv1/clock', '/auv2/clock', '/auv1/cmd_wrench', '/auv2/cmd_wrench'} <= topics
    # each vehicle's frames are its own on the shared /tf
    from rclpy.serialization import deserialize_message
    from tf2_msgs.msg import TFMessage
    children = {tr.child_frame_id for m in bag.messages if m.topic == '/tf'
                for tr in deserialize_message(m.data, TFMessage).transforms}
    assert children == {'auv1/base_link', 'auv2/base_link'}, children


def test_vehicles_share_processes_one_per_core_unless_told():
    cores = os.cpu_count() or 1
    assert bringup.vehicles_per_process(1) == 0 and bringup.vehicles_per_process(1, 4) == 0
    assert bringup.vehicles_per_process(8) == -(-8 // cores)
    assert bringup.vehicles_per_process(8, 0) == 0 and bringup.vehicles_per_process(8, 3) == 3
    with pytest.raises(ValueError, match='per_process'):
        bringup.vehicles_per_process(8, -1)


@pytest.mark.parametrize('spec,why', [
    (None, 'No such file'), ('{"nodes": []}', 'non-empty'),
    ('{"nodes": [{"node": "robot"}]}', 'bad entry'), ('[1, 2', 'container spec')])
def test_a_bad_container_spec_is_one_line_and_status_2(tmp_path, spec, why):
    path = tmp_path / 'spec.json'
    if spec is not None:
        path.write_text(spec)
    res = subprocess.run([sys.executable, '-m', 'auv_afhsmc.ros.container', str(path)],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2
    assert res.stderr.count('\n') == 1 and why in res.stderr, res.stderr


def test_a_route_published_at_run_time_is_followed_replaced_and_a_bad_one_refused(tmp_path):
    """A mission planner's nav_msgs/Path over DDS into the running lockstep graph: a NaN path
    is refused and the route goes on; a second path of 3 waypoints replaces the first mid-run;
    the vehicle passes within 0.3 m of each waypoint it was sent to and ends inside the
    tolerance at the last; route_progress tells the index steered to. The run ends once B's
    last waypoint has been held for 5 s (320 s at most)."""
    import threading
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path as PathMsg
    from auv_afhsmc.ros import convert
    from rclpy.serialization import deserialize_message
    from auv_afhsmc.ros.graph import ROUTE_TOPICS, TOPICS
    env = dict(os.environ, ROS_DOMAIN_ID=str(150 + (os.getpid() + 61) % 80))
    old = os.environ.get('ROS_DOMAIN_ID')
    os.environ['ROS_DOMAIN_ID'] = env['ROS_DOMAIN_ID']
    config = run_config('case1', overrides={'plant': {'mode': 'lockstep'}, 'trajectory': {
        'case': 'setpoint', 'setpoint': [0.0, 0.0, -1.0, 0.0]}})
    out = str(tmp_path / 'route.mcap')
    route_a = [[1.5, 0.0, -1.0, 0.0], [1.5, 1.5, -1.25, 1.57], [0.0, 1.5, -1.0, 3.14]]
    route_b = [[0.5, 2.5, -1.5, 2.0], [-0.5, 2.5, -1.5, 3.0], [-0.5, 3.5, -1.25, 1.5]]
    progress, sent, stop = [], {'nan': False, 'b': False}, threading.Event()
    held = {'since': None, 'done': threading.Event()}     # B's last waypoint, in sim time

    def on_pose(msg):
        t, eta = convert.from_time(msg.header.stamp), convert.pose_from_msg(msg)
        at = bool(progress) and progress[-1] == 2 and sent['b'] and \
            np.linalg.norm(eta[:3] - np.array(route_b[-1][:3])) <= 0.05
        held['since'] = (held['since'] if held['since'] is not None else t) if at else None
        if at and t - held['since'] >= 5.5:
            held['done'].set()

    def path(points):
        msg = PathMsg()
        msg.header.frame_id = 'odom'
        msg.poses = [PoseStamped(header=msg.header, pose=convert.pose_msg(0.0, p).pose)
                     for p in points]
        return msg

    def planner():
        """The mission planner, beside the graph (the bring-up needs the main thread)."""
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        ctx = Context()                  # its own: the bring-up has the default one
        rclpy.init(context=ctx)
        node = rclpy.create_node('planner', context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        node.create_subscription(ROUTE_TOPICS['route_progress'][0], '/auv/route_progress',
                                 lambda m: progress.append(m.data),
                                 ROUTE_TOPICS['route_progress'][1])
        node.create_subscription(TOPICS['pose'][0], '/auv/pose', on_pose, TOPICS['pose'][1])
        pub = node.create_publisher(PathMsg, '/auv/path', ROUTE_TOPICS['path'][1])
        try:
            # the trajectory node's subscription (the recorder subscribes too, on discovery)
            while not stop.is_set() and not any(
                    i.node_name == 'trajectory'
                    for i in node.get_subscriptions_info_by_topic('/auv/path')):
                ex.spin_once(timeout_sec=0.1)
            end = time.monotonic() + 1.0
            while time.monotonic() < end:
                ex.spin_once(timeout_sec=0.1)     # matched, not only discovered
            pub.publish(path(route_a))
            while not stop.is_set():
                ex.spin_once(timeout_sec=0.05)
                if progress and progress[-1] == 1 and not sent['nan']:
                    pub.publish(path([[np.nan, 0.0, 0.0, 0.0]]))          # refused
                    sent['nan'] = True
                if progress and progress[-1] == 2 and not sent['b']:
                    pub.publish(path(route_b))                            # replaces A
                    sent['b'] = True
        finally:
            ex.shutdown()
            node.destroy_node()
            rclpy.try_shutdown(context=ctx)
    thread = threading.Thread(target=planner)
    thread.start()
    try:
        codes = bringup.run(config, 320.0, out, env=env, stop_when=held['done'].is_set)
    finally:
        stop.set()
        thread.join(30)
        if old is not None:
            os.environ['ROS_DOMAIN_ID'] = old
    assert all(c in (0, -2) for c in codes.values()), codes
    assert sent['nan'] and sent['b'], progress[-10:]
    poses = [m for m in read_bag(out).messages if m.topic == '/auv/pose']    # poses alone
    msgs = [deserialize_message(m.data, PoseStamped) for m in poses]
    t = np.array([convert.from_time(m.header.stamp) for m in msgs])
    eta = np.array([convert.pose_from_msg(m) for m in msgs])
    for wp in route_a[:2] + route_b:
        d = np.linalg.norm(eta[:, :3] - np.array(wp[:3]), axis=1)
        assert d.min() <= 0.3, (wp, d.min())
    # A's last waypoint was replaced before it was reached; B's last is where it ends
    assert np.linalg.norm(eta[:, :3] - np.array(route_a[2][:3]), axis=1).min() > 0.3
    last = t >= t[-1] - 5.0
    assert np.all(np.linalg.norm(eta[last, :3] - np.array(route_b[-1][:3]), axis=1) <= 0.05)
    assert progress[-1] == 2                                          # B's last, held


def test_with_measurement_noise_the_lockstep_graph_is_still_the_headless_run(tmp_path):
    """Each published state draws the noise of its period. The plant offers its state again
    while it waits (for the controller at start, after a pause, a late command) and the
    markers read it; none of these may draw noise of their own, or the graph's noise sequence,
    and so its run, is no longer the headless one."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(150 + (os.getpid() + 67) % 80))
    os.environ['ROS_DOMAIN_ID'] = env['ROS_DOMAIN_ID']
    config = run_config('case1', overrides={'plant': {
        'mode': 'lockstep', 'noise.position_std': 0.01, 'noise.yaw_std': 0.002, 'seed': 3}})
    out = str(tmp_path / 'noisy.mcap')
    codes = bringup.run(config, 4.0, out, env=env)
    assert all(c in (0, -2) for c in codes.values()), codes
    t_graph, eta_graph = load_run(out)['pose']
    # the headless run's published (measured) poses, as `auv-afhsmc sim` records them
    from auv_afhsmc.cli import main
    from auv_afhsmc.core.config import to_params_yaml
    params = tmp_path / 'noisy.yaml'
    params.write_text(to_params_yaml(config))
    sim_out = str(tmp_path / 'noisy_sim.mcap')
    assert main(['sim', '--case', str(params), '--duration', '4', '--output', sim_out]) == 0
    t_sim, eta_sim = load_run(sim_out)['pose']
    first = {}
    for t, eta in zip(t_graph, eta_graph):
        first.setdefault(round(float(t), 6), eta)
    for t, eta in zip(t_sim, eta_sim):
        got = first.get(round(float(t), 6))
        if got is not None and t <= 3.9:
            assert np.allclose(got, eta, atol=1e-9), t
    assert len(first) >= 390


def test_a_container_adds_its_controllers_only_once_the_go_file_exists(tmp_path):
    """A plant can see the recorder's subscription before the recorder has matched the plant;
    the bring-up's go file says the recorder has, and the controllers wait for it."""
    from auv_afhsmc.ros import container
    go = tmp_path / 'containers.go'
    assert not container.plants_matched([], str(go))
    go.write_text('go\n')
    assert container.plants_matched([], str(go)) and container.plants_matched([])
    spec = tmp_path / 'spec.json'
    spec.write_text('{"nodes": [{"node": "plant"}], "go_file": 3}')
    with pytest.raises(ValueError, match='go_file'):
        container.load_spec(str(spec))
