"""Shared fixtures: short headless runs recorded to MCAP, and a distinct ROS_DOMAIN_ID."""
import os

import pytest

# one DDS domain per test process so parallel runs do not cross-talk
os.environ.setdefault('ROS_DOMAIN_ID', str(10 + os.getpid() % 200))


@pytest.fixture(scope='session')
def short_run(tmp_path_factory):
    """A 6 s case 1 run of the default law, recorded."""
    from auv_afhsmc.cli import main
    path = tmp_path_factory.mktemp('runs') / 'short.mcap'
    args = ['sim', '--case', 'case1', '--duration', '6', '--law', 'pid', '--output', str(path)]
    assert main(args) == 0
    return path
