"""Fuzzing (hypothesis, seeded) with one oracle per input class: the input is taken and the run
goes on correctly, or it is refused with one clear error; never a traceback, never a message
lost from what was already written.

`make test` runs a bounded slice (the ``ci`` profile, derandomized); `make fuzz` runs the
``fuzz`` profile (HYPOTHESIS_PROFILE=fuzz, many more inputs) and prints, per class, how many
inputs were tried and how many failed (conftest's terminal summary).
"""
import math
import os
from pathlib import Path
import time

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from auv_afhsmc.core.bag import BagError, read_bag
from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.laws import make_law
from auv_afhsmc.core.plant import Plant

settings.register_profile('ci', max_examples=40, derandomize=True, deadline=None,
                          suppress_health_check=[HealthCheck.function_scoped_fixture])
settings.register_profile('fuzz', max_examples=10000, derandomize=False, deadline=None,
                          suppress_health_check=[HealthCheck.function_scoped_fixture])
settings.load_profile(os.environ.get('HYPOTHESIS_PROFILE', 'ci'))

#: per input class: [inputs tried, failures] (printed by conftest at the end of the session)
TALLY = {}


def _tally(name, ok):
    t = TALLY.setdefault(name, [0, 0])
    t[0] += 1
    t[1] += 0 if ok else 1


def _oracle(name, fn):
    """Run ``fn``: a ValueError or BagError with a message is a clear refusal; anything else
    raised is a failure of the class (counted, then raised for hypothesis to shrink)."""
    try:
        fn()
    except (ValueError, BagError) as exc:
        ok = bool(str(exc).strip())
        _tally(name, ok)
        assert ok, f'{type(exc).__name__} without a message'
        return
    except Exception:
        _tally(name, False)
        raise
    _tally(name, True)


# -- parameters files: wrong types, out-of-range and odd values, unknown keys, nesting --------
NODES = ('plant', 'controller', 'trajectory')
KEYS = {'plant': ['vehicle.m', 'vehicle.X_u', 'vehicle.Y_vv', 'initial_pose', 'seed',
                  'current.speed', 'physics_dt', 'control_period', 'actuator_limits',
                  'trail_length', 'frame_prefix', 'publish_tf', 'vehicle.actuator_lag'],
        'controller': ['law', 'rate', 'sliding.rate', 'sliding.phi', 'sliding.lag_ratio',
                       'guidance.line_look', 'rest.position', 'model.m', 'state_topic',
                       'pid.i_u', 'model.N_rr'],
        'trajectory': ['case', 'setpoint', 'waypoints', 'route_radius', 'rate']}
VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-10**12, 10**12),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=6),
    st.lists(st.text(max_size=4), max_size=3), st.dictionaries(st.text(max_size=4),
                                                               st.integers(), max_size=2))


@st.composite
def _overrides(draw):
    node = draw(st.sampled_from(NODES))
    key = draw(st.one_of(st.sampled_from(KEYS[node]), st.text(min_size=1, max_size=10)))
    return {node: {key: draw(VALUES)}}


@given(_overrides())
def test_fuzz_parameters_are_taken_or_refused_with_a_reason(over):
    def run():
        cfg = run_config('case1', overrides=over)
        # what passed validation must build: the law and the plant, and one step of each
        law = make_law(cfg['controller'])
        plant = Plant(cfg['plant'])
        out = law.step(0.0, plant.output().eta, plant.output().nu, [11.0, 8.0, -5.0, 0.6],
                       [0.0] * 4)
        assert all(math.isfinite(v) for v in out.wrench)
        plant.set_command(out.wrench)
        plant.advance(0.01)
    _oracle('parameters', run)


@given(text=st.text(max_size=200))
def test_fuzz_parameters_file_text_is_read_or_refused(tmp_path_factory, text):
    path = tmp_path_factory.mktemp('params') / 'p.yaml'
    path.write_text(text)
    _oracle('parameters file', lambda: run_config('case1', params_files=[str(path)]))


# -- recordings: byte flips, truncation, zero length, not MCAP ---------------------------------
@pytest.fixture(scope='module')
def recording(tmp_path_factory):
    from auv_afhsmc.cli import main
    path = tmp_path_factory.mktemp('fuzzrec') / 'r.mcap'
    assert main(['sim', '--duration', '3', '--law', 'pid', '--output', str(path)]) == 0
    data = path.read_bytes()
    return data, read_bag(str(path)).messages


def _check_prefix(got, want):
    """What is read of a damaged file is what was written, in order: a prefix of every topic's
    messages (nothing invented, nothing out of order, nothing of the good part lost past the
    first damage)."""
    by_topic = {}
    for m in want:
        by_topic.setdefault(m.topic, []).append(m.data)
    seen = {}
    for m in got:
        seen.setdefault(m.topic, []).append(m.data)
    for topic, datas in seen.items():
        assert datas == by_topic.get(topic, [])[:len(datas)], topic


@given(data=st.data())
def test_fuzz_damaged_recordings_read_a_prefix_or_fail_clearly(
        recording, tmp_path_factory, data):
    raw, want = recording
    kind = data.draw(st.sampled_from(['truncate', 'flip', 'flips', 'empty', 'junk']))
    b = bytearray(raw)
    if kind == 'truncate':
        b = b[:data.draw(st.integers(0, len(raw) - 1))]
    elif kind in ('flip', 'flips'):
        for _ in range(1 if kind == 'flip' else data.draw(st.integers(2, 20))):
            i = data.draw(st.integers(0, len(raw) - 1))
            b[i] ^= data.draw(st.integers(1, 255))
    elif kind == 'empty':
        b = bytearray()
    else:
        b = bytearray(data.draw(st.binary(max_size=64)))
    path = Path(tmp_path_factory.mktemp('dmg')) / 'd.mcap'
    path.write_bytes(bytes(b))

    def run():
        got = read_bag(str(path))
        if kind == 'truncate':
            _check_prefix(got.messages, want)
        elif kind in ('flip', 'flips'):
            # a flip the CRCs catch ends the reading there; one in a part no check reads
            # (an index, padding) may pass: what is read is still what was written
            _check_prefix(got.messages, want)
    _oracle('recording', run)


# -- rosbag2 folders: a broken metadata.yaml ---------------------------------------------------
FILE_LISTS = st.one_of(st.none(), st.integers(), st.text(max_size=8),
                       st.lists(st.one_of(st.sampled_from(['r_0.mcap', '../r_0.mcap',
                                                           '/etc/passwd', 'missing.mcap', '',
                                                           'metadata.yaml']),
                                          st.integers(), st.text(max_size=6)), max_size=4))


@given(data=st.data())
def test_fuzz_rosbag2_folders_read_their_files_or_fail_clearly(recording, tmp_path_factory,
                                                               data):
    import yaml
    raw, want = recording
    folder = Path(tmp_path_factory.mktemp('bag'))
    (folder / 'r_0.mcap').write_bytes(raw)
    good = {'rosbag2_bagfile_information': {'version': 9, 'storage_identifier': 'mcap',
                                            'relative_file_paths': ['r_0.mcap']}}
    text = yaml.safe_dump(good)
    kind = data.draw(st.sampled_from(['flip', 'truncate', 'junk', 'files', 'missing']))
    if kind == 'flip':
        b = bytearray(text.encode())
        for _ in range(data.draw(st.integers(1, 5))):
            b[data.draw(st.integers(0, len(b) - 1))] ^= data.draw(st.integers(1, 255))
        (folder / 'metadata.yaml').write_bytes(bytes(b))
    elif kind == 'truncate':
        (folder / 'metadata.yaml').write_text(text[:data.draw(st.integers(0, len(text)))])
    elif kind == 'junk':
        (folder / 'metadata.yaml').write_bytes(data.draw(st.binary(max_size=80)))
    elif kind == 'files':
        good['rosbag2_bagfile_information']['relative_file_paths'] = data.draw(FILE_LISTS)
        (folder / 'metadata.yaml').write_text(yaml.safe_dump(good))

    def run():
        got = read_bag(str(folder))
        # what is read is the folder's one file, whole: never another file, nothing twice
        assert [m.data for m in got.messages] == [m.data for m in want]
    _oracle('rosbag2 folder', run)


# -- command-line numbers ---------------------------------------------------------------------
NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                    st.integers(-10**6, 10**6).map(str), st.text(max_size=6))


def _cli_options():
    """Every sub-command's options that take a value, from the parser itself:
    (sub-command, flag, nargs, the check its type names)."""
    import argparse
    from auv_afhsmc.cli import build_parser
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return [(name, a.option_strings[-1], a.nargs, getattr(a.type, '__name__', str(a.type)))
            for name, sp in sorted(sub.choices.items()) for a in sp._actions
            if a.option_strings and a.type is not None]


CLI_OPTIONS = _cli_options()


def _taken_as_checked(kind, v):
    """A value the parser took satisfies what its type's name says."""
    if kind.startswith('integer >='):
        return isinstance(v, int) and v >= int(kind.split('>=')[1])
    assert isinstance(v, float) and math.isfinite(v), v
    return {'positive': v > 0, 'non_negative': v >= 0}.get(kind, True)


@given(st.sampled_from(CLI_OPTIONS), st.lists(NUMBERS, min_size=1, max_size=2))
def test_fuzz_command_line_numbers_parse_or_are_refused(option, values):
    from auv_afhsmc.cli import build_parser
    command, flag, nargs, kind = option
    values = values * (nargs or 1)
    argv = [command] + (['x.mcap'] if command in ('play', 'report') else []) + \
        [flag, *values[:nargs or 1]]

    def run():
        try:
            a = build_parser().parse_args(argv)
        except SystemExit as exc:
            assert exc.code == 2
            return
        v = getattr(a, flag.lstrip('-').replace('-', '_'))
        for x in (v if nargs else [v]):         # what is taken is in range for the option
            assert _taken_as_checked(kind, x), (flag, x)
    _oracle('command line', run)


# -- subscribed topics: NaN/Inf, huge values, wrong frames, odd stamps, bursts ------------------
@pytest.fixture(scope='module')
def live_graph():
    """The lockstep plant, trajectory and controller nodes, in this process on one executor
    with a tester node, in a DDS domain of their own (real rclpy nodes over real DDS)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from auv_afhsmc.ros import container, convert
    from auv_afhsmc.ros.graph import TOPICS
    domain = 180 + os.getpid() % 40
    rclpy.init(domain_id=domain)
    sim = ['-p', 'use_sim_time:=true']
    nodes = [container._factory({'node': n, 'args': sim + extra})() for n, extra in (
        ('plant', ['-p', 'mode:=lockstep', '-p', 'lockstep_timeout:=0.05']),
        ('trajectory', []), ('controller', []))]
    tester = rclpy.create_node('fuzz_tester')
    executor = SingleThreadedExecutor()
    for n in nodes + [tester]:
        executor.add_node(n)
    seen = {'t': 0.0, 'cmds': [], 'poses': []}

    def on_pose(msg):
        seen['t'] = max(seen['t'], convert.from_time(msg.header.stamp))
        seen['poses'].append(convert.pose_from_msg(msg))
    tester.create_subscription(TOPICS['pose'][0], '/auv/pose', on_pose, TOPICS['pose'][1])
    # the controller's own commands (the tester publishes on cmd_wrench too): each message its
    # publisher sends, seen on its way out
    controller = nodes[2]
    send = controller.pub_cmd.publish

    def sent(msg):
        seen['cmds'].append(convert.wrench_from_msg(msg))
        send(msg)
    controller.pub_cmd.publish = sent
    from auv_afhsmc.ros.trajectory_node import ROUTE_TOPICS
    known = dict(TOPICS, **ROUTE_TOPICS)
    pubs = {rel: tester.create_publisher(known[rel][0], f'/auv/{rel}', known[rel][1])
            for rel in ('setpoint', 'setpoint_twist', 'odom', 'cmd_wrench', 'path')}
    from auv_afhsmc.core.schema import PLANT
    limits = np.array(PLANT['vehicle.actuator_limits'].default)
    graph = {'executor': executor, 'pubs': pubs, 'seen': seen, 'limits': limits}
    assert _advance(graph, 0.5, 60.0), 'the graph did not start'   # half a second simulated
    yield graph
    for n in nodes + [tester]:
        executor.remove_node(n)
        n.destroy_node()
    executor.shutdown()
    rclpy.try_shutdown()


def _advance(graph, seconds, timeout):
    """Spin until the lockstep plant has simulated ``seconds`` more; False on the deadline."""
    seen = graph['seen']
    goal = seen['t'] + seconds - 1e-9
    end = time.monotonic() + timeout
    while seen['t'] < goal:
        if time.monotonic() > end:
            return False
        graph['executor'].spin_once(timeout_sec=0.01)
    return True


FIELD = st.one_of(st.floats(-20.0, 20.0), st.floats(allow_nan=True, allow_infinity=True),
                  st.sampled_from([0.0, 1e300, -1e300, 1e-300, float('nan'), float('inf')]))
STAMP = st.one_of(st.sampled_from([0.0, -0.001, 0.001, -0.015, 0.015, -1.0, 1.0, -1e6, 1e6]),
                  st.floats(-1e3, 1e3))
FRAME = st.one_of(st.sampled_from(['odom', '', 'map', 'base_link']), st.text(max_size=8))


def _header(msg, t, frame):
    from auv_afhsmc.ros import convert
    msg.header.stamp = convert.to_time(min(max(t, 0.0), 2.0e9))
    msg.header.frame_id = frame
    return msg


@st.composite
def _topic_input(draw):
    """(topic, [messages]): one message, or a burst of copies."""
    from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
    from nav_msgs.msg import Odometry, Path as PathMsg
    topic = draw(st.sampled_from(['setpoint', 'setpoint_twist', 'odom', 'cmd_wrench', 'path']))
    dt, frame, child = draw(STAMP), draw(FRAME), draw(FRAME)
    v = [draw(FIELD) for _ in range(11)]
    points = draw(st.lists(st.tuples(FIELD, FIELD, FIELD), max_size=4))

    def build(t):
        if topic in ('setpoint', 'odom'):
            msg = Odometry() if topic == 'odom' else PoseStamped()
            pose = msg.pose.pose if topic == 'odom' else msg.pose
            pose.position.x, pose.position.y, pose.position.z = v[0], v[1], v[2]
            (pose.orientation.x, pose.orientation.y, pose.orientation.z,
             pose.orientation.w) = v[3], v[4], v[5], v[6]
            if topic == 'odom':
                msg.child_frame_id = child
                tw = msg.twist.twist
                tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.z = v[7:11]
            return _header(msg, t, frame)
        if topic == 'setpoint_twist':
            msg = TwistStamped()
            msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = v[0], v[1], v[2]
            msg.twist.angular.z = v[3]
            return _header(msg, t, frame)
        if topic == 'cmd_wrench':
            msg = WrenchStamped()
            msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = v[0], v[1], v[2]
            msg.wrench.torque.z = v[3]
            return _header(msg, t, frame)
        msg = PathMsg()
        for x, y, z in points:
            p = PoseStamped()
            p.pose.position.x, p.pose.position.y, p.pose.position.z = x, y, z
            p.pose.orientation.w = 1.0
            msg.poses.append(_header(p, t, frame))
        return _header(msg, t, frame)
    burst = draw(st.sampled_from([1, 1, 1, 5, 50]))
    return topic, dt, build, burst


@given(_topic_input())
def test_fuzz_topics_never_stop_the_graph_or_give_a_bad_command(live_graph, case):
    topic, dt, build, burst = case
    seen = live_graph['seen']

    def run():
        t = seen['t'] + dt
        for _ in range(burst):
            live_graph['pubs'][topic].publish(build(t))
        seen['cmds'].clear()
        # the graph goes on: the lockstep plant advances, which needs a command each period
        assert _advance(live_graph, 0.03, 10.0), \
            f'the graph stopped at t = {seen["t"]:.2f} s after {seen.get("last")}'
        seen['last'] = (topic, dt, burst, build(t))
        cmds = np.array(seen['cmds'])
        assert len(cmds) and np.isfinite(cmds).all(), 'a NaN/Inf command'
        assert (np.abs(cmds[:, [0, 2, 3]]) <= live_graph['limits'] + 1e-9).all(), \
            f'a command past the actuator limits: {np.abs(cmds).max(axis=0)}'
        assert np.isfinite(seen['poses'][-1]).all(), 'a NaN/Inf state'
    _oracle('topics', run)
