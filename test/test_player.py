"""Player and recorder over real DDS: rosbag2's own bag and our recordings survive a replay."""
import os
import signal
import subprocess
import sys
import time
from collections import Counter

import pytest

from auv_afhsmc.core.bag import read_bag
from procs import ros_tester, start_recorder, stop


def _play(path, env, *extra):
    cmd = [sys.executable, '-m', 'auv_afhsmc.cli', 'play', str(path), '--wait', '5', *extra]
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)


def _env(offset):
    return dict(os.environ, ROS_DOMAIN_ID=str(20 + (os.getpid() + offset) % 80))


def _replay_and_record(src, out, offset, *extra, rec_params=()):
    env = _env(offset)
    rec = start_recorder(out, env, *rec_params)
    try:
        res = _play(src, env, *extra)
        assert res.returncode == 0, res.stderr
        # the player exits once every message is acknowledged, and the recorder takes what
        # its subscriptions still hold before it finalizes: no wait is needed in between
    finally:
        rec.send_signal(signal.SIGTERM)       # SIGTERM must finalize the file too
        rec.wait(20)
    return _without_own_diagnostics(read_bag(str(out)))


def _without_own_diagnostics(bag):
    """The recording less the player's and the recorder's own /diagnostics (their health, not
    part of the replay; a /diagnostics of the recording played back is kept)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message

    def players(m):
        if m.topic != '/diagnostics':
            return False
        return all(st.name.startswith(('player', 'recorder')) for st in
                   deserialize_message(m.data, DiagnosticArray).status)
    return bag._replace(messages=[m for m in bag.messages if not players(m)])


def test_rosbag2_talker_replayed_and_recorded_gives_the_same_messages(tmp_path, peer_bags):
    src = peer_bags / 'talker.mcap'
    got = _replay_and_record(src, tmp_path / 'again.mcap', 1, '--rate', '10')
    want = [m.data for m in read_bag(str(src)).messages if m.topic == '/topic']
    assert [m.data for m in got.messages if m.topic == '/topic'] == want
    assert got.truncated is None        # finalized on SIGTERM: summary written


def test_our_recording_replayed_and_recorded_keeps_the_counts(short_run, tmp_path):
    got = _replay_and_record(short_run, tmp_path / 'again.mcap', 2, '--rate', '20')
    want = Counter(m.topic for m in read_bag(str(short_run)).messages)
    assert Counter(m.topic for m in got.messages) == want


def test_the_batch_recorder_keeps_every_message_in_order_of_receipt(short_run, tmp_path):
    """batch_period (a fleet's recorder): the same messages as one callback each, and log
    times that never go back and are the transport's receive times, not the batch's."""
    got = _replay_and_record(short_run, tmp_path / 'batch.mcap', 5, '--rate', '20',
                             rec_params=('-p', 'batch_period:=0.05'))
    src = read_bag(str(short_run))
    for topic in {m.topic for m in src.messages}:
        assert [m.data for m in got.messages if m.topic == topic] == \
            [m.data for m in src.messages if m.topic == topic], topic
    logs = [m.log_time for m in got.messages]
    assert logs == sorted(logs)
    # receive times, not the time of the take: a batch of 50 ms would share one log time, so
    # a take's time gives about span / 50 ms distinct ones; receive times give one per message
    # but for those the transport hands over together (measured: 94 % distinct alone, 86-88 %
    # beside a test run: 5651 messages in 0.3 s)
    span = (logs[-1] - logs[0]) / 1e9
    assert len(set(logs)) > max(0.25 * len(logs), 20 * span / 0.05), (len(set(logs)), span)


@pytest.mark.parametrize('content', (None, b'not an mcap file at all'))
def test_player_refuses_missing_or_foreign_files_in_one_line(tmp_path, content):
    path = tmp_path / 'bad.mcap'
    if content is not None:
        path.write_bytes(content)
    res = _play(path, _env(3))
    assert res.returncode == 2
    assert 'Traceback' not in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_recorder_killed_mid_run_leaves_a_readable_prefix(short_run, tmp_path):
    env = _env(4)
    out = tmp_path / 'killed.mcap'
    rec = start_recorder(out, env, '-p', 'chunk_size:=4096')
    try:
        player = subprocess.Popen([sys.executable, '-m', 'auv_afhsmc.cli', 'play',
                                   str(short_run), '--wait', '5', '--rate', '2'], env=env,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 30
        while out.stat().st_size < 20000 and time.monotonic() < deadline:
            time.sleep(0.1)
        rec.kill()                       # SIGKILL: no chance to finalize
        rec.wait(10)
        player.wait(60)
    finally:
        if rec.poll() is None:
            rec.kill()
    got = read_bag(str(out))
    assert got.truncated                 # no summary
    assert len(got.messages) > 100       # but every complete chunk is there


def test_player_topics_offset_and_clock(short_run, tmp_path):
    got = _replay_and_record(short_run, tmp_path / 'part.mcap', 5, '--rate', '20', '--topics',
                             '/auv/pose', '--start-offset', '3', '--clock')
    src = [m for m in read_bag(str(short_run)).messages if m.topic == '/auv/pose']
    t0 = src[0].log_time + 3_000_000_000
    want = [m.data for m in src if m.log_time >= t0]
    assert {m.topic for m in got.messages} == {'/auv/pose', '/clock'}
    assert [m.data for m in got.messages if m.topic == '/auv/pose'] == want
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    clocks = [deserialize_message(m.data, Clock) for m in got.messages if m.topic == '/clock']
    first = clocks[0].clock.sec + clocks[0].clock.nanosec * 1e-9
    assert abs(first - t0 * 1e-9) < 1e-6          # /clock follows the recording's log time


def test_pause_holds_the_replay_and_its_clock(short_run, call_service):
    """~/pause (SetBool) over DDS: /clock stands still while paused and goes on from there."""
    import rclpy
    from rosgraph_msgs.msg import Clock
    from std_srvs.srv import SetBool
    env = _env(7)
    proc = subprocess.Popen([sys.executable, '-m', 'auv_afhsmc.cli', 'play', str(short_run),
                             '--clock', '--wait', '5'], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    with ros_tester(int(env['ROS_DOMAIN_ID']), 'pause_tester') as node:
        clocks = []
        node.create_subscription(Clock, '/clock', lambda m: clocks.append(
            m.clock.sec + m.clock.nanosec * 1e-9), 10)

        def spin(seconds):
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                rclpy.spin_once(node, timeout_sec=0.02)

        def pause(on):
            assert call_service(node, SetBool, '/player/pause',
                                SetBool.Request(data=on)).success
        try:
            deadline = time.monotonic() + 20
            while not clocks and time.monotonic() < deadline:
                spin(0.1)
            assert clocks, proc.stdout.read() if proc.poll() is not None else 'no /clock'
            pause(True)
            spin(0.3)
            held = clocks[-1]
            spin(1.0)
            assert clocks[-1] == held
            pause(False)
            deadline = time.monotonic() + 20
            while clocks[-1] <= held + 0.5 and time.monotonic() < deadline:
                spin(0.1)
            assert clocks[-1] > held + 0.5          # it goes on
            assert proc.wait(30) == 0
        finally:
            stop(proc)


def test_a_volatile_replay_publisher_keeps_a_deep_history_and_a_latched_one_its_own():
    """A replay at --rate 4 outruns a subscriber that lags for a moment: with the recorded
    depth of 10 a recorder under load lost 63 /clock messages. The writer's history is not
    matched against the reader's, so deepening it changes no connection; a transient-local
    topic keeps its recorded depth, which is what a late subscriber gets."""
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    from auv_afhsmc.ros.player_node import PLAY_DEPTH, qos_of, replay_qos
    clock = replay_qos(qos_of('- {history: keep_last, depth: 10, reliability: reliable, '
                              'durability: volatile}'))
    assert clock.depth == PLAY_DEPTH >= 400
    assert clock.reliability == ReliabilityPolicy.RELIABLE
    assert clock.durability == DurabilityPolicy.VOLATILE
    latched = replay_qos(qos_of('- {history: keep_last, depth: 64, reliability: reliable, '
                                'durability: transient_local}'))
    assert latched.depth == 64 and latched.durability == DurabilityPolicy.TRANSIENT_LOCAL
