"""Storage faults over real processes: the recorder against a file-size limit (RLIMIT_FSIZE) and
a full file system (a small tmpfs), alone and under the bring-up; and what a SIGKILL of the
recorder loses, bounded by its open chunk."""
import contextlib
import os
import re
import resource
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from auv_afhsmc.core.bag import read_bag
from procs import ros_tester, spin_until, start_recorder, stop

LIMIT = 96 * 1024        # bytes a process may write to any one file [bytes]


def _limited():
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT, LIMIT))


def _env(offset, tmp_path):
    return dict(os.environ, ROS_DOMAIN_ID=str(100 + (os.getpid() + offset) % 40),
                ROS_LOG_DIR=str(tmp_path / 'roslog'))


def _prefix_of(got, want):
    """Every topic's messages read are the first ones written, in order."""
    for topic in {m.topic for m in got}:
        mine = [m.data for m in got if m.topic == topic]
        assert mine == [m.data for m in want if m.topic == topic][:len(mine)], topic


def _recorder_status(arrays):
    for arr in reversed(arrays):
        for st in arr.status:
            if st.name.startswith('recorder'):
                return st
    return None


@contextlib.contextmanager
def _recording(short_run, env, out, chunk_size, rate, limited=False):
    """A recorder process (under the file-size limit when ``limited``) taking ``short_run``
    played at ``rate``, and a tester node gathering /diagnostics: (recorder, node, arrays)."""
    from diagnostic_msgs.msg import DiagnosticArray
    player = None
    with ros_tester(int(env['ROS_DOMAIN_ID']), 'fault_tester') as node:
        diags = []
        node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 50)
        rec = start_recorder(out, env, '-p', f'chunk_size:={chunk_size}',
                             preexec_fn=_limited if limited else None)
        try:
            # the recorder's health is heard before anything is played: a fault before the
            # tester has matched its /diagnostics would go unseen
            spin_until(node, lambda: _recorder_status(diags) is not None or
                       rec.poll() is not None, 60, "the recorder's diagnostics")
            player = subprocess.Popen([sys.executable, '-m', 'auv_afhsmc.cli', 'play',
                                       str(short_run), '--wait', '5', '--rate', str(rate)],
                                      env=env, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL)
            yield rec, node, diags
        finally:
            stop(rec)
            if player is not None:
                stop(player)


@contextlib.contextmanager
def _small_disk(path):
    """A tmpfs of LIMIT bytes mounted at ``path``: a real full disk (ENOSPC); the test is
    skipped where mounting is not allowed (no CAP_SYS_ADMIN)."""
    path.mkdir()
    res = subprocess.run(['mount', '-t', 'tmpfs', '-o', f'size={LIMIT}', 'tmpfs', str(path)],
                         capture_output=True, text=True)
    if res.returncode != 0:
        pytest.skip(f'cannot mount a tmpfs here: {res.stderr.strip()}')
    try:
        yield path
    finally:
        subprocess.run(['umount', '-l', str(path)], capture_output=True)


@pytest.mark.parametrize('fault', ['file size limit', 'full disk'])
def test_a_recorder_that_cannot_write_says_so_once_keeps_its_chunks_and_exits_1(
        short_run, tmp_path, fault):
    """A write fails past RLIMIT_FSIZE (EFBIG, as a quota does) or on a full file system
    (ENOSPC, a tmpfs of the same size)."""
    env = _env(1, tmp_path)
    limited = fault == 'file size limit'
    why = 'File too large' if limited else 'No space left on device'
    with contextlib.ExitStack() as stack:
        folder = tmp_path if limited else stack.enter_context(_small_disk(tmp_path / 'disk'))
        out = folder / 'full.mcap'
        _record_until_it_fails(short_run, env, out, limited, why)


def _record_until_it_fails(short_run, env, out, limited, why):
    from diagnostic_msgs.msg import DiagnosticStatus
    import rclpy
    with _recording(short_run, env, out, 8192, 4, limited=limited) as (rec, node, diags):
        deadline = time.monotonic() + 60
        while rec.poll() is None and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        for _ in range(20):                 # the last diagnostics still on their way
            rclpy.spin_once(node, timeout_sec=0.05)
        log = rec.stdout.read().decode(errors='replace')
    assert rec.returncode == 1, log
    assert 'Traceback' not in log, log
    errors = [ln for ln in log.splitlines() if 'cannot write' in ln]
    # one error on the log (and the same as the exit line), the reason and what was kept
    assert len({e.split('recorder: ', 1)[1] for e in errors}) == 1, errors
    assert why in errors[0], errors
    kept = int(re.search(r'keeps at least the (\d+) messages', errors[0]).group(1))
    st = _recorder_status(diags)
    assert st is not None and st.level == DiagnosticStatus.ERROR, st
    assert 'cannot write' in st.message and why in st.message, st.message
    # the file keeps every chunk completed before the fault (and the one whose index the
    # fault cut, if it is whole), all of it what was written
    assert out.stat().st_size <= LIMIT
    got = read_bag(str(out))
    assert got.truncated and kept > 100, (got.truncated, kept)
    assert kept <= len(got.messages) <= kept + 8192 // 100, (len(got.messages), kept)
    want = read_bag(str(short_run)).messages
    _prefix_of([m for m in got.messages if m.topic != '/diagnostics'], want)


@pytest.mark.parametrize('fault', ['file size limit', 'full disk'])
def test_the_bringup_stops_the_vehicles_when_its_recorder_cannot_write(tmp_path, fault):
    env = _env(2, tmp_path)
    limited = fault == 'file size limit'
    with contextlib.ExitStack() as stack:
        folder = tmp_path if limited else stack.enter_context(_small_disk(tmp_path / 'disk'))
        _bringup_until_it_fails(env, tmp_path, folder / 'fleet.mcap', limited,
                                'File too large' if limited else 'No space left on device')


def _bringup_until_it_fails(env, tmp_path, out, limited, why):
    if limited:
        # the limit holds for every process of the graph: the kernels' cache must be written
        # before (an edited core compiles them anew, and numba's cache write would hit it)
        subprocess.run([sys.executable, '-m', 'auv_afhsmc.core.warmup'], check=True,
                       timeout=600, capture_output=True)
    res = subprocess.run([sys.executable, '-m', 'auv_afhsmc.cli', 'bringup', '--case', 'case1',
                          '--duration', '300', '--lockstep', '--output', str(out)], env=env,
                         capture_output=True, text=True, timeout=240,
                         preexec_fn=_limited if limited else None)
    assert res.returncode == 1, res.stderr
    assert 'Traceback' not in res.stderr, res.stderr
    assert 'node recorder exited with status 1' in res.stderr, res.stderr
    assert why in res.stderr, res.stderr
    # every node of the graph is gone: nothing runs on unrecorded
    left = subprocess.run(['pgrep', '-f', str(tmp_path)], capture_output=True, text=True)
    assert not left.stdout.strip(), left.stdout
    got = read_bag(str(out))
    assert got.truncated and len(got.messages) > 100
    t = [m.log_time for m in got.messages if m.topic == '/auv/pose']
    assert t == sorted(t) and len(t) > 10


def test_a_recorder_killed_loses_at_most_its_open_chunk(short_run, tmp_path):
    """SIGKILL: no chance to finalize. The file keeps every message its last /diagnostics
    counted as written less those it counted in the open chunk (the bound, with its span)."""
    import rclpy
    env = _env(3, tmp_path)
    out = tmp_path / 'killed.mcap'
    with _recording(short_run, env, out, 16384, 1) as (rec, node, diags):
        deadline = time.monotonic() + 30
        values = {}
        while time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
            st = _recorder_status(diags)
            if st is not None:
                values = {kv.key: kv.value for kv in st.values}
                if int(values['messages written']) > 300 and \
                        int(values['messages in the open chunk']) > 0:
                    break
        rec.send_signal(signal.SIGKILL)
        rec.wait(10)
    written = int(values['messages written'])
    open_chunk = int(values['messages in the open chunk'])
    span = float(values['open chunk span [s]'])
    got = read_bag(str(out))
    assert got.truncated
    assert len(got.messages) >= written - open_chunk, (len(got.messages), written, open_chunk)
    # at 16 KiB a chunk holds well under a second of the graph's messages at its own pace
    assert 0 < open_chunk < 400 and 0.0 <= span < 2.0, (open_chunk, span)
    _prefix_of([m for m in got.messages if m.topic != '/diagnostics'],
               read_bag(str(short_run)).messages)


# -- time faults -------------------------------------------------------------------------------
def _node(module, env, *params):
    return subprocess.Popen([sys.executable, '-m', f'auv_afhsmc.ros.{module}', '--ros-args',
                             '-p', 'use_sim_time:=true', *params], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)


def test_time_faults_a_late_plant_a_stalled_clock_and_a_restart_under_the_controller(
        tmp_path, call_service):
    """The controller starts 5 s before any plant; the lockstep plant is paused once it is past
    t = 1 s, for 2 s (its clock stalls), resumed and run for 1 s more; then it is killed and a new
    plant starts at t = 0 under the running controller (the time goes back). Each run's
    commands are those of a fresh controller, bit for bit: nothing winds up across a stall or
    a jump, nothing is NaN or past the limits, and every state has its command within the
    period (the lockstep plant waits for it, and it never re-offers for want of one)."""
    import rclpy
    from std_srvs.srv import SetBool
    from auv_afhsmc.core.schema import PLANT
    from auv_afhsmc.ros import convert
    from auv_afhsmc.ros.graph import TOPICS
    env = _env(4, tmp_path)
    limits = np.array(PLANT['vehicle.actuator_limits'].default)
    ctl = _node('controller_node', env)
    plants = []
    runs = []                # per plant: {stamp: wrench}
    with ros_tester(int(env['ROS_DOMAIN_ID']), 'time_tester') as node:
        cls, qos = TOPICS['setpoint']
        sp = node.create_publisher(cls, '/auv/setpoint', qos)
        sp.publish(convert.pose_msg(0.0, [5.0, 2.0, -2.0, 0.5]))

        def on_cmd(msg):
            if runs:
                runs[-1].setdefault(round(convert.from_time(msg.header.stamp), 6),
                                    convert.wrench_from_msg(msg))
        node.create_subscription(TOPICS['cmd_wrench'][0], '/auv/cmd_wrench', on_cmd,
                                 TOPICS['cmd_wrench'][1])

        def done(t_end):
            # a run's progress is told by its commands: one stamped in the 0.1 s from t_end
            # (a pose subscription could miss a new plant's first states while it is being
            # discovered; a lost command or two must not hang the test)
            return any(t_end - 1e-9 <= t < t_end + 0.1 for t in runs[-1])

        def until(cond, timeout, what):
            spin_until(node, lambda: cond() or ctl.poll() is not None, timeout, what)
            assert ctl.poll() is None, 'the controller exited'

        def spin_for(seconds):
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                rclpy.spin_once(node, timeout_sec=0.02)
        try:
            spin_for(5.0)                              # the controller waits, with no state
            for k in range(2):
                runs.append({})
                plants.append(_node('plant_node', env, '-p', 'mode:=lockstep'))
                if k == 0:
                    until(lambda: done(1.0), 90, 'the first second')
                    # a lockstep plant runs as fast as its loop, so where the pause lands is
                    # told by the plant's reply, not by when it was asked
                    res = call_service(node, SetBool, '/auv/plant/pause',
                                       SetBool.Request(data=True))
                    assert res.success, res.message
                    paused_at = float(res.message.split('t = ')[1].split()[0])
                    spin_for(0.3)                      # what was on its way
                    stalled = max(runs[0])
                    spin_for(2.0)                      # the clock stands still
                    assert max(runs[0]) == stalled, (max(runs[0]), stalled)
                    assert call_service(node, SetBool, '/auv/plant/pause',
                                        SetBool.Request(data=False)).success
                    t_end = round(paused_at, 2) + 1.0
                until(lambda: done(t_end), 90, f'run {k + 1} to t = {t_end:.2f} s')
                if k == 0:
                    stop(plants[0])
                    plants[0].send_signal(signal.SIGKILL)
                    spin_for(1.0)          # its last commands, still on their way, are run 1's
        except AssertionError:
            for p in [*plants, ctl]:       # what the nodes said, shown with the failure
                stop(p)
                print(p.args[2], p.stdout.read().decode(errors='replace'))
            print('commands received per run:', [len(r) for r in runs])
            raise
        finally:
            for p in plants:
                stop(p)
            stop(ctl)
    log = ctl.stdout.read().decode(errors='replace')
    assert 'went back in time' in log, log
    assert 'Traceback' not in log, log
    for k, run in enumerate(runs):
        assert run.get(0.0) is not None, f'run {k + 1}: no command for t = 0'
        w = np.array([run[t] for t in sorted(run)])
        assert np.isfinite(w).all() and (np.abs(w[:, [0, 2, 3]]) <= limits + 1e-9).all()
    # the last command before the stall answers the state the plant paused at: nothing was
    # integrated past the pause, and the stall came after the first second
    assert 1.0 - 1e-9 <= stalled and abs(stalled - paused_at) < 1e-6, (stalled, paused_at)
    common = [t for t in sorted(runs[0]) if t <= t_end and t in runs[1]]
    assert len(common) >= 200, len(common)
    for t in common:            # the restarted run is a fresh run; the stall changed nothing
        assert np.array_equal(runs[0][t], runs[1][t]), t
    for p in plants:
        out = p.stdout.read().decode(errors='replace')
        assert 'no command for t' not in out, out
