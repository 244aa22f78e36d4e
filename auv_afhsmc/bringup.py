"""``auv-afhsmc bringup``: the ROS graph as separate processes with one parameters file.

Starts the recorder, waits until it is ready, then the plant, controller and trajectory
(``python -m auv_afhsmc.ros.<node>_node --ros-args --params-file run.params.yaml``; the
controller, trajectory and recorder run on the plant's /clock). It follows the simulated time
on /clock with a node of its own, and stops the nodes when ``--duration`` is reached (the
recorder last, with SIGINT, so the file is finalized). If a node dies first, the others are
stopped, the recording is finalized and the exit status is 1, naming the node. Ctrl-C stops
everything cleanly.
"""
from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from typing import Any, Callable, Dict, List, Optional

NODES = ('plant', 'controller', 'trajectory')
DEFAULT_NAMESPACE = '/auv'      # ros.graph.DEFAULT_NAMESPACE, without importing rclpy here
#: what the plant and the trajectory publish (the recorder must hear them before t = 0 moves)
PLANT_TOPICS = ('pose', 'twist', 'odom', 'applied_wrench', 'disturbance', 'setpoint',
                'setpoint_twist')


class NodeFailed(RuntimeError):
    """A node of the graph exited before the run was over."""


class Graph:
    """The processes of one run."""

    def __init__(self, params_file: str, output: str, env: Optional[Dict[str, str]] = None,
                 log_dir: Optional[str] = None) -> None:
        self.params_file = params_file
        self.output = output
        self.env = dict(os.environ if env is None else env)
        self.log_dir = log_dir or os.path.dirname(os.path.abspath(output))
        self.procs: Dict[str, subprocess.Popen] = {}
        #: log times on sim time (the default) or on the wall clock (latency measurements)
        self.recorder_sim_time = True
        self.logs: Dict[str, str] = {}

    def _start(self, name: str, extra: List[str]) -> subprocess.Popen:
        log = os.path.join(self.log_dir, f'{name}.log')
        self.logs[name] = log
        cmd = [sys.executable, '-m', f'auv_afhsmc.ros.{name}_node', '--ros-args',
               '--params-file', self.params_file, *extra]
        fh = open(log, 'w')
        proc = subprocess.Popen(cmd, env=self.env, stdout=fh, stderr=subprocess.STDOUT)
        self.procs[name] = proc
        return proc

    def start(self, ready_timeout: float = 30.0) -> None:
        """Start the recorder, wait for it, then the other nodes."""
        clock = 'true' if self.recorder_sim_time else 'false'
        self._start('recorder', ['-p', f'use_sim_time:={clock}', '-p', f'output:={self.output}',
                                 '-p', f'config_file:={self.params_file}',
                                 '-p', f'graph_namespace:={DEFAULT_NAMESPACE}'])
        deadline = time.monotonic() + ready_timeout
        while 'ready' not in self.tail('recorder'):
            self.check()
            if time.monotonic() > deadline:
                raise NodeFailed('recorder did not get ready in time')
            time.sleep(0.05)
        self._start('plant', [])
        self._start('trajectory', ['-p', 'use_sim_time:=true'])
        # the lockstep plant holds t = 0 until the first command: the controller starts once
        # the recorder has matched every publisher so far, and it sends its first command only
        # when the plant and the recorder both listen to it
        self._wait_log('recorder', [f'matched {DEFAULT_NAMESPACE}/{t}' for t in PLANT_TOPICS] +
                       ['matched /clock'], ready_timeout)
        self._start('controller', ['-p', 'use_sim_time:=true', '-p', 'min_subscribers:=2'])

    def _wait_log(self, name: str, needles: List[str], timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while True:
            log = self.tail(name, 1_000_000)
            missing = [n for n in needles if n not in log]
            if not missing:
                return
            self.check()
            if time.monotonic() > deadline:
                raise NodeFailed(f'{name}: not connected in time ({", ".join(missing)})')
            time.sleep(0.05)

    def tail(self, name: str, n: int = 2000) -> str:
        """The end of a node's log."""
        try:
            with open(self.logs[name]) as fh:
                return fh.read()[-n:]
        except OSError:
            return ''

    def check(self) -> None:
        """:raises NodeFailed: naming the first node that has exited."""
        for name, proc in self.procs.items():
            code = proc.poll()
            if code is not None:
                last = self.tail(name, 600).strip().splitlines()[-3:]
                raise NodeFailed(f'node {name} exited with status {code}: ' + ' | '.join(last))

    def stop(self, timeout: float = 15.0) -> Dict[str, Optional[int]]:
        """SIGINT to the plant, controller and trajectory, then the recorder; wait for all."""
        codes: Dict[str, Optional[int]] = {}
        order = [n for n in NODES if n in self.procs] + \
            (['recorder'] if 'recorder' in self.procs else [])
        for group in ([n for n in order if n != 'recorder'], ['recorder']):
            for name in group:
                if self.procs[name].poll() is None:
                    self.procs[name].send_signal(signal.SIGINT)
            for name in group:
                try:
                    codes[name] = self.procs[name].wait(timeout)
                except subprocess.TimeoutExpired:
                    self.procs[name].kill()
                    codes[name] = self.procs[name].wait()
        return codes


def follow_clock(graph: Graph, duration: float, progress: Optional[Callable[[float], None]]
                 = None, stall_timeout: float = 30.0) -> float:
    """Spin a small node on /clock until sim time reaches ``duration``; returns the time.

    :raises NodeFailed: when a node dies or the clock stops for ``stall_timeout`` wall seconds.
    """
    import rclpy
    from rosgraph_msgs.msg import Clock
    from .ros.qos import CLOCK_QOS
    from .ros.convert import from_time
    domain = graph.env.get('ROS_DOMAIN_ID')
    rclpy.init(domain_id=int(domain) if domain else None)
    node = rclpy.create_node('bringup')
    now = {'t': 0.0, 'wall': time.monotonic()}

    def on_clock(msg: Any) -> None:
        t = from_time(msg.clock)
        if t > now['t']:
            now['t'], now['wall'] = t, time.monotonic()

    node.create_subscription(Clock, '/clock', on_clock, CLOCK_QOS)
    shown = -1.0
    try:
        while now['t'] < duration - 1e-9:
            rclpy.spin_once(node, timeout_sec=0.1)
            graph.check()
            if progress is not None and now['t'] >= shown + 1.0:
                shown = now['t']
                progress(shown)
            if time.monotonic() - now['wall'] > stall_timeout:
                raise NodeFailed(f'the simulated clock stopped at {now["t"]:.2f} s')
        return now['t']
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def run(config: Dict[str, Dict[str, Any]], duration: float, output: str,
        progress: Optional[Callable[[float], None]] = None,
        env: Optional[Dict[str, str]] = None,
        wall_log_time: bool = False) -> Dict[str, Optional[int]]:
    """Run the graph for ``duration`` simulated seconds; returns each node's exit status.

    :raises NodeFailed: when a node died (the others are stopped and the file finalized).
    """
    from .core.config import to_params_yaml
    os.makedirs(os.path.dirname(os.path.abspath(output)), exist_ok=True)
    params = os.path.splitext(os.path.abspath(output))[0] + '.params.yaml'
    with open(params, 'w') as fh:
        fh.write(to_params_yaml(config))
    graph = Graph(params, os.path.abspath(output), env)
    graph.recorder_sim_time = not wall_log_time
    failure: Optional[NodeFailed] = None
    try:
        graph.start()
        follow_clock(graph, duration, progress)
    except NodeFailed as exc:
        failure = exc
    finally:
        codes = graph.stop()
    if failure is not None:
        raise failure
    return codes


def cmd_bringup(a: argparse.Namespace, defaults: Callable, overrides_of: Callable) -> int:
    from .cli import _progress
    from .core.config import run_config
    defaults(a)
    over = overrides_of(a)
    over.setdefault('plant', {}).setdefault('mode', 'lockstep')
    config = run_config(a.case, a.params_file, over)
    t0 = time.monotonic()
    try:
        codes = run(config, a.duration, a.output, _progress(a.duration))
    except NodeFailed as exc:
        sys.stderr.write(f'\nbringup: {exc}; the others were stopped, recording: {a.output}\n')
        return 1
    sys.stderr.write('\n')
    bad = {n: c for n, c in codes.items() if c not in (0, -signal.SIGINT)}
    wall = time.monotonic() - t0
    print(f"bringup: {a.duration:.0f} s simulated ({config['plant']['mode']}) in {wall:.1f} s; "
          f'recording: {a.output}')
    if bad:
        sys.stderr.write('bringup: nodes ended badly: ' +
                         ', '.join(f'{n} ({c})' for n, c in bad.items()) + '\n')
        return 1
    return 0


def add_parser(sub: Any, run_args: Callable, defaults: Callable, overrides_of: Callable) -> None:
    """The ``bringup`` sub-command of ``auv-afhsmc``."""
    p = sub.add_parser('bringup', help='plant, controller, trajectory and recorder as separate '
                       'ROS 2 processes (default --lockstep)')
    run_args(p)
    p.set_defaults(func=lambda a: cmd_bringup(a, defaults, overrides_of))
