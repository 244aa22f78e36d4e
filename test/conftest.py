"""Shared fixtures: short headless runs recorded to MCAP, and a distinct ROS_DOMAIN_ID."""
import os
from pathlib import Path

import pytest

# one DDS domain per test process so parallel runs do not cross-talk; tests keep to 0 .. 229
# (230-231 are make bench's, 232 make soak's, so they can run beside the suite)
os.environ.setdefault('ROS_DOMAIN_ID', str(10 + os.getpid() % 200))


@pytest.fixture(scope='session')
def short_run(tmp_path_factory):
    """A 6 s case 1 run of the default law, recorded."""
    from auv_afhsmc.cli import main
    path = tmp_path_factory.mktemp('runs') / 'short.mcap'
    args = ['sim', '--case', 'case1', '--duration', '6', '--law', 'pid', '--output', str(path)]
    assert main(args) == 0
    return path


@pytest.fixture
def peer_bags():
    """Bags written by rosbag2 itself: $AUV_AFHSMC_PEER_BAGS, or shared/ beside the checkout
    (where CI lays it)."""
    env = os.environ.get('AUV_AFHSMC_PEER_BAGS')
    d = Path(env) if env else Path(__file__).resolve().parents[2] / 'shared' / 'data' / 'rosbag2'
    if not (d / 'talker.mcap').is_file():
        pytest.skip(f'peer rosbag2 bags not found at {d} (set AUV_AFHSMC_PEER_BAGS)')
    return d


@pytest.fixture(scope='session')
def mcap_validate(tmp_path_factory):
    """The Go validator of scripts/mcap_validate (the official Go MCAP library), built once."""
    import shutil
    import subprocess
    go = shutil.which('go')
    if go is None:
        pytest.skip('Go is not installed: the official Go MCAP check is skipped')
    src = Path(__file__).resolve().parents[1] / 'scripts' / 'mcap_validate'
    exe = tmp_path_factory.mktemp('go') / 'mcap_validate'
    res = subprocess.run([go, 'build', '-o', str(exe), '.'], cwd=src, capture_output=True,
                         text=True, timeout=600)
    offline = ('dial tcp', 'proxy.golang.org', 'no such host', 'connection refused',
               'i/o timeout', '403 Forbidden')
    if res.returncode != 0 and any(s in res.stderr for s in offline):
        pytest.skip('the Go MCAP library could not be downloaded: ' + res.stderr.strip()[-200:])
    assert res.returncode == 0, res.stderr
    return exe


@pytest.fixture
def call_service():
    """Call a ROS service from a tester node and return its response (over real DDS), sent
    again when unanswered (:func:`procs.call`)."""
    import procs

    def call(node, srv, name, req):
        client = node.create_client(srv, name)
        assert client.wait_for_service(timeout_sec=20), name
        return procs.call(node, client, req)
    return call


def pytest_sessionstart(session):
    import time
    session.config._fuzz_started = time.monotonic()


def pytest_terminal_summary(terminalreporter, config):
    """`make fuzz` (and the fuzz slice of `make test`): inputs tried and failures per class;
    with $FUZZ_TALLY also as JSON there (scripts/reliability_doc.py reads it)."""
    import json
    import sys
    import time
    fuzz = sys.modules.get('test_fuzz')
    tally = getattr(fuzz, 'TALLY', None)
    if tally:
        terminalreporter.write_line('fuzz: inputs tried, failures per input class')
        for name, (tried, failed) in sorted(tally.items()):
            terminalreporter.write_line(f'  {name:16} {tried} inputs tried, {failed} failures')
        out = os.environ.get('FUZZ_TALLY')
        if out:
            Path(out).parent.mkdir(parents=True, exist_ok=True)
            Path(out).write_text(json.dumps({
                'profile': os.environ.get('HYPOTHESIS_PROFILE', 'ci'),
                'seconds': time.monotonic() - getattr(config, '_fuzz_started', time.monotonic()),
                'classes': tally}, indent=1))
