"""colcon build of the package, and a node started from the install the way ros2 run does."""
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys

import pytest

from procs import wait_output

ROOT = Path(__file__).resolve().parents[1]
NODES = ('plant', 'controller', 'trajectory', 'recorder', 'player', 'container')
SKIP = shutil.ignore_patterns('.venv', '.git', 'build', 'install', 'log', 'runs', '*.egg-info',
                              '__pycache__', '.pytest_cache')


@pytest.fixture(scope='module')
def install(tmp_path_factory):
    colcon = Path(sys.executable).with_name('colcon')
    if not colcon.exists():
        pytest.skip('colcon is not installed in this environment')
    ws = tmp_path_factory.mktemp('ws')
    shutil.copytree(ROOT, ws / 'src' / 'auv_afhsmc', ignore=SKIP)
    res = subprocess.run([str(colcon), 'build', '--packages-select', 'auv_afhsmc'], cwd=ws,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    return ws / 'install'


def test_colcon_installs_every_node_and_the_share_files(install):
    lib = install / 'auv_afhsmc' / 'lib' / 'auv_afhsmc'
    for node in NODES:
        assert os.access(lib / node, os.X_OK), node
    share = install / 'auv_afhsmc' / 'share' / 'auv_afhsmc'
    for f in ('package.xml', 'launch/afhsmc.launch.py', 'launch/plant.launch.py',
              'config/vehicles/paper.yaml', 'config/case1.yaml'):
        assert (share / f).is_file(), f
    assert (install.parent / 'install' / 'setup.bash').is_file()


def test_a_node_starts_from_the_install_like_ros2_run(install):
    exe = install / 'auv_afhsmc' / 'lib' / 'auv_afhsmc' / 'plant'
    env = dict(os.environ, ROS_DOMAIN_ID=str(30 + os.getpid() % 60))
    script = (f'source {install}/setup.bash && python -c "import auv_afhsmc; '
              f'print(auv_afhsmc.__file__)" && exec {exe} --ros-args -p mode:=realtime')
    proc = subprocess.Popen(['bash', '-c', script], env=env, cwd=install.parent,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        lines = wait_output(proc, 'realtime mode', 30).splitlines()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(15)
    assert str(install) in lines[0], lines[0]       # the package came from the install
    assert proc.returncode == 0
