"""``auv-afhsmc bringup``: the ROS graph as separate processes with one parameters file.

Starts the recorder, waits until it is ready, then the plant, controller and trajectory
(``python -m auv_afhsmc.ros.<node>_node --ros-args --params-file run.params.yaml``; the
controller, trajectory and recorder run on the plant's /clock). It follows the simulated time
on /clock with a node of its own, and stops the nodes when ``--duration`` is reached (the
recorder last, with SIGINT, so the file is finalized). If a node dies first, the others are
stopped, the recording is finalized and the exit status is 1, naming the node. Ctrl-C stops
everything cleanly.

A fleet (``--vehicles N``) runs its vehicles' nodes in vehicle containers
(``python -m auv_afhsmc.ros.container``), as many as there are cores, each holding the plant,
trajectory and controller of its share of the vehicles on one executor; ``--per-process 0``
gives every node its own process instead (the one-vehicle graph always does).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import time
from typing import Any, Callable, Dict, List, Optional

from . import argtypes

DEFAULT_NAMESPACE = '/auv'      # ros.graph.DEFAULT_NAMESPACE, without importing rclpy here
#: what the plant and the trajectory publish (the recorder must hear them before t = 0 moves)
PLANT_TOPICS = ('pose', 'twist', 'odom', 'applied_wrench', 'disturbance', 'setpoint',
                'setpoint_twist')


class NodeFailed(RuntimeError):
    """A node of the graph exited before the run was over."""


def fleet_namespaces(n: int) -> List[str]:
    """The vehicles' namespaces: /auv for one vehicle, /auv1 .. /auvN for a fleet."""
    return [DEFAULT_NAMESPACE] if n <= 1 else [f'{DEFAULT_NAMESPACE}{k}' for k in range(1, n + 1)]


def clock_topic(ns: str, fleet: bool) -> str:
    """/clock for one vehicle; each vehicle of a fleet has its own lockstep clock."""
    return f'{ns}/clock' if fleet else '/clock'


#: north spacing of a fleet's vehicles [m]
FLEET_SPACING = 4.0


def fleet_args(config: Dict[str, Dict[str, Any]], vehicles: int
               ) -> Dict[str, Dict[str, List[str]]]:
    """Per-vehicle initial pose and set-point of a fleet, shifted north by FLEET_SPACING."""
    if vehicles <= 1:
        return {}
    from .core.trajectory import CASE1
    plant, traj = config.get('plant', {}), config.get('trajectory', {})
    pose0 = list(plant.get('initial_pose', [0.0, 0.0, 0.0, 0.0]))
    case = traj.get('case', 'case1')
    target = list(CASE1) if case == 'case1' else list(traj.get('setpoint', [0.0] * 4))
    out = {}
    for k, ns in enumerate(fleet_namespaces(vehicles)):
        dy = FLEET_SPACING * k
        args = {'plant': ['-p', 'initial_pose:=' + _num_list(
            [pose0[0], pose0[1] + dy, pose0[2], pose0[3]]),
            '-p', f"frame_prefix:={ns.strip('/')}/"]}
        if case in ('case1', 'setpoint'):
            args['trajectory'] = ['-p', 'case:=setpoint', '-p', 'setpoint:=' + _num_list(
                [target[0], target[1] + dy, target[2], target[3]])]
        out[ns] = args
    return out


def _num_list(values: List[float]) -> str:
    return '[' + ', '.join(f'{float(v)!r}' for v in values) + ']'


#: the vehicle nodes in start order, with their own ROS arguments (the controller starts once
#: the recorder hears the plant, and sends only when the plant and the recorder listen)
NODE_ARGS = (('plant', []), ('trajectory', ['-p', 'use_sim_time:=true']),
             ('controller', ['-p', 'use_sim_time:=true', '-p', 'min_subscribers:=2']))


def vehicles_per_process(vehicles: int, per_process: Optional[int] = None) -> int:
    """How many vehicles share a container process (0: every node its own process).

    One vehicle: always 0 (the graph of docs/interfaces.md). A fleet: ``per_process`` if given,
    else the vehicles spread evenly over the cores, one container per core.
    """
    if vehicles <= 1:
        return 0
    if per_process is not None:
        if per_process < 0:
            raise ValueError(f'per_process must be >= 0, got {per_process}')
        return per_process
    return math.ceil(vehicles / max(1, os.cpu_count() or 1))


class Graph:
    """The processes of one run: a recorder and, per vehicle, plant, trajectory, controller.

    :param vehicle_args: extra ``-p`` arguments per vehicle and node, e.g. a fleet's own
        initial poses and set-points: ``{ns: {'plant': [...], 'trajectory': [...]}}``.
    """

    def __init__(self, params_file: str, output: str, env: Optional[Dict[str, str]] = None,
                 log_dir: Optional[str] = None, vehicles: int = 1,
                 vehicle_args: Optional[Dict[str, Dict[str, List[str]]]] = None,
                 per_process: Optional[int] = None, estimator: bool = False) -> None:
        self.params_file = params_file
        self.output = output
        self.env = dict(os.environ if env is None else env)
        self.log_dir = log_dir or os.path.dirname(os.path.abspath(output))
        self.procs: Dict[str, subprocess.Popen] = {}
        self.namespaces = fleet_namespaces(vehicles)
        self.fleet = vehicles > 1
        self.vehicle_args = vehicle_args or {}
        #: vehicles per container process (0: every node its own process)
        self.per_process = vehicles_per_process(vehicles, per_process)
        self.about: Dict[str, str] = {}     # what a container process holds
        #: log times on sim time (the default) or on the wall clock (latency measurements);
        #: a fleet records on the wall clock (each vehicle has its own sim clock)
        self.recorder_sim_time = not self.fleet
        self.logs: Dict[str, str] = {}
        #: the plant simulates its sensors: each vehicle gets an estimator node too
        self.estimator = estimator
        if estimator and self.per_process:
            raise ValueError('the estimator runs in the one-process-per-node graph '
                             '(--per-process 0, or one vehicle)')

    def _name(self, node: str, ns: str) -> str:
        return node if not self.fleet else f'{node}@{ns}'

    def _start(self, name: str, extra: List[str], module: Optional[str] = None
               ) -> subprocess.Popen:
        log = os.path.join(self.log_dir, name.replace('@/', '_') + '.log')
        self.logs[name] = log
        cmd = [sys.executable, '-m', f'auv_afhsmc.ros.{module or name}_node', '--ros-args',
               '--params-file', self.params_file, *extra]
        fh = open(log, 'w')
        proc = subprocess.Popen(cmd, env=self.env, stdout=fh, stderr=subprocess.STDOUT)
        self.procs[name] = proc
        return proc

    def _node_args(self, node: str, ns: str, extra: List[str]) -> List[str]:
        args = ['-r', f'__ns:={ns}', *extra]
        if self.fleet:
            args += ['-r', f'/clock:={clock_topic(ns, True)}']
        return args + self.vehicle_args.get(ns, {}).get(node, [])

    def _vehicle(self, node: str, ns: str, extra: List[str]) -> None:
        self._start(self._name(node, ns), self._node_args(node, ns, extra), module=node)

    def _containers(self) -> None:
        """The vehicles in groups of ``per_process``, each group's nodes in one process."""
        k = self.per_process
        if os.path.exists(self._go_file()):
            os.remove(self._go_file())          # a former run's
        for i in range(0, len(self.namespaces), k):
            group = self.namespaces[i:i + k]
            nodes = []
            for ns in group:
                for node, extra in NODE_ARGS:
                    args = ['--params-file', self.params_file, *self._node_args(node, ns, extra)]
                    nodes.append({'node': node, 'args': args})
            name = f'container{i // k + 1}'
            spec = os.path.join(self.log_dir, f'{name}.json')
            with open(spec, 'w') as fh:
                json.dump({'nodes': nodes, 'go_file': self._go_file()}, fh, indent=1)
            log = os.path.join(self.log_dir, f'{name}.log')
            self.logs[name] = log
            self.about[name] = f'plant, trajectory, controller of {", ".join(group)}'
            self.procs[name] = subprocess.Popen(
                [sys.executable, '-m', 'auv_afhsmc.ros.container', spec], env=self.env,
                stdout=open(log, 'w'), stderr=subprocess.STDOUT)

    def start(self, ready_timeout: float = 30.0) -> None:
        """Start the recorder, wait for it, then the other nodes."""
        clock = 'true' if self.recorder_sim_time else 'false'
        # a fleet's recorder takes its messages in batches: a callback per message cost a
        # third of a core at eight vehicles' 7000 messages a second, a batch a tenth
        batch = ['-p', 'batch_period:=0.05'] if self.fleet else []
        self._start('recorder', ['-p', f'use_sim_time:={clock}', '-p', f'output:={self.output}',
                                 '-p', f'config_file:={self.params_file}',
                                 '-p', f'graph_namespace:={",".join(self.namespaces)}', *batch])
        deadline = time.monotonic() + ready_timeout
        while 'ready' not in self.tail('recorder'):
            self.check()
            if time.monotonic() > deadline:
                raise NodeFailed('recorder did not get ready in time')
            time.sleep(0.05)
        if self.per_process:
            self._containers()          # they add their controllers once the recorder listens
        else:
            for ns in self.namespaces:
                if self.estimator:      # before the plant: it hears the first samples
                    self._vehicle('estimator', ns, ['-p', 'use_sim_time:=true'])
                for node, extra in NODE_ARGS[:2]:
                    self._vehicle(node, ns, extra)
        # the lockstep plant holds t = 0 until the first command: the controller starts once
        # the recorder has matched every publisher so far, and it sends its first command only
        # when the plant and the recorder both listen to it
        needles = []
        # with the sensors on, what they and the estimator publish too
        sensed: tuple = ()
        if self.estimator:
            from .core.estimator import TOPIC
            from .core.sensors import TOPICS
            sensed = (*TOPICS.values(), TOPIC)
        for ns in self.namespaces:
            needles += [f'matched {ns}/{t}' for t in PLANT_TOPICS + sensed]
            needles.append(f'matched {clock_topic(ns, self.fleet)}')
        if self._publishes_tf():
            needles.append('matched /tf')
        self._wait_log('recorder', needles, ready_timeout * max(1, len(self.namespaces)))
        if self.per_process:
            with open(self._go_file(), 'w') as fh:
                fh.write('the recorder has matched every plant topic\n')
        else:
            # the controller's first command waits for every subscriber of cmd_wrench: the
            # plant, the recorder and, with the sensors, the estimator (else it may count the
            # estimator and the recorder while the plant is not matched yet, and the plant,
            # waiting for a command already sent, would hold t = 0 for ever)
            extra = list(NODE_ARGS[2][1])
            if self.estimator:
                extra[extra.index('min_subscribers:=2')] = 'min_subscribers:=3'
            for ns in self.namespaces:
                self._vehicle('controller', ns, extra)

    def _go_file(self) -> str:
        """The file whose existence lets the containers add their controllers."""
        return os.path.join(self.log_dir, 'containers.go')

    def _publishes_tf(self) -> bool:
        """Whether the plants broadcast /tf (their ``publish_tf``, true unless the parameters
        file says otherwise)."""
        from .core.config import load_params_file
        try:
            plant = load_params_file(self.params_file).get('plant', {})
        except (OSError, ValueError):
            return True
        return bool(plant.get('publish_tf', True))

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
                what = f' ({self.about[name]})' if name in self.about else ''
                raise NodeFailed(f'node {name}{what} exited with status {code}: '
                                 + ' | '.join(last))

    def stop(self, timeout: float = 15.0) -> Dict[str, Optional[int]]:
        """SIGINT to the plants and trajectories, then the controllers, then the recorder; wait
        for each group before the next. The simulated world stops first, so a real-time plant
        runs no period without its controller, and no node is torn down while a peer it talks
        to is half gone."""
        codes: Dict[str, Optional[int]] = {}
        # (a container holds plants: it stops with them)
        controllers = [n for n in self.procs if n.startswith('controller')]
        others = [n for n in self.procs if n != 'recorder' and n not in controllers]
        for group in (others, controllers, ['recorder'] if 'recorder' in self.procs else []):
            for name in group:
                if self.procs[name].poll() is None:
                    self.procs[name].send_signal(signal.SIGINT)
            for name in group:
                try:
                    codes[name] = self.procs[name].wait(timeout)
                except subprocess.TimeoutExpired:
                    # stuck: its Python stacks go to its log (faulthandler), then it is killed
                    self.procs[name].send_signal(signal.SIGUSR1)
                    time.sleep(1.0)
                    self.procs[name].kill()
                    codes[name] = self.procs[name].wait()
        return codes


def follow_clock(graph: Graph, duration: float, progress: Optional[Callable[[float], None]]
                 = None, stall_timeout: float = 30.0,
                 stop_when: Optional[Callable[[], bool]] = None,
                 start_timeout: float = 180.0) -> float:
    """Spin a small node on the clock(s) until every vehicle's sim time reaches ``duration``,
    or until ``stop_when()`` is true (a mission's own end, checked every 0.1 s at most);
    returns the slowest vehicle's time.

    A fleet's clocks are followed one at a time, each until it reaches ``duration``: every
    /clock message wakes this process, and following all of them at once cost a fifth of a
    core with eight vehicles in real time.

    :raises NodeFailed: when a node dies or a clock stops for ``stall_timeout`` wall seconds
        (``start_timeout`` before its first step: a kernel cache that the sources no longer
        match, after an edit of the core, compiles in the nodes as they start, which took
        the demo's first step past 30 s).
    """
    import rclpy
    from rosgraph_msgs.msg import Clock
    from .ros.qos import CLOCK_QOS
    from .ros.convert import from_time
    domain = graph.env.get('ROS_DOMAIN_ID')
    rclpy.init(domain_id=int(domain) if domain else None)
    node = rclpy.create_node('bringup')
    clocks = {clock_topic(ns, graph.fleet): [0.0, time.monotonic()] for ns in graph.namespaces}

    def on_clock(msg: Any, topic: str) -> None:
        t = from_time(msg.clock)
        if t > clocks[topic][0]:
            clocks[topic][:] = [t, time.monotonic()]

    shown = -1.0
    try:
        for topic in clocks:
            clocks[topic][1] = time.monotonic()
            sub = node.create_subscription(Clock, topic, lambda m, c=topic: on_clock(m, c),
                                           CLOCK_QOS)
            while clocks[topic][0] < duration - 1e-9:
                if stop_when is not None and stop_when():
                    break
                rclpy.spin_once(node, timeout_sec=0.1)
                graph.check()
                t, wall = clocks[topic]
                if progress is not None and t >= shown + 1.0:
                    shown = t
                    progress(shown)
                if time.monotonic() - wall > (stall_timeout if t > 0.0 else start_timeout):
                    raise NodeFailed(f'the simulated clock {topic} stopped at {t:.2f} s')
            node.destroy_subscription(sub)
        _pause_and_drain(node, graph)
        return min(c[0] for c in clocks.values())
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


#: how long the recorder gets to take what the paused plants published last [wall s]
DRAIN_S = 0.5
#: a plant's pause unanswered this long is sent again [wall s]
PAUSE_RESEND_S = 0.5


def _pause_and_drain(node: Any, graph: Graph, timeout: float = 2.0) -> None:
    """Pause every plant (``plant/pause``), then give the recorder :data:`DRAIN_S` to take what
    they published last, before the stop.

    Why: a lockstep graph can run ahead of the recorder, and the samples a plant has published
    but not yet delivered die with its process; a fleet's recording once ended at 5.11 s of a
    6 s run on one vehicle. A pause unanswered after :data:`PAUSE_RESEND_S` is sent again (a
    service just found may not be matched both ways yet, and DDS then drops the request or
    the answer; a second pause does nothing more). A plant that does not answer in
    ``timeout`` is stopped anyway.
    """
    import rclpy
    from std_srvs.srv import SetBool
    calls = {}
    for ns in graph.namespaces:
        client = node.create_client(SetBool, f'{ns}/plant/pause')
        if client.wait_for_service(timeout_sec=timeout):
            calls[client] = (client.call_async(SetBool.Request(data=True)), time.monotonic())
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        waiting = {c: (f, t) for c, (f, t) in calls.items() if not f.done()}
        if not waiting:
            break
        for client, (fut, sent) in waiting.items():
            if time.monotonic() - sent > PAUSE_RESEND_S:
                client.remove_pending_request(fut)
                calls[client] = (client.call_async(SetBool.Request(data=True)),
                                 time.monotonic())
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(DRAIN_S)


def run(config: Dict[str, Dict[str, Any]], duration: float, output: str,
        progress: Optional[Callable[[float], None]] = None,
        env: Optional[Dict[str, str]] = None,
        wall_log_time: bool = False, vehicles: int = 1,
        per_process: Optional[int] = None,
        stop_when: Optional[Callable[[], bool]] = None) -> Dict[str, Optional[int]]:
    """Run the graph for ``duration`` simulated seconds, or until ``stop_when()`` is true;
    returns each node's exit status.

    With ``vehicles`` > 1 the vehicles run in /auv1 .. /auvN, each on its own lockstep clock
    (/auvK/clock), vehicle K started FLEET_SPACING * (K - 1) metres north of the first with its
    set-point moved as much (case1 and setpoint references), all in one recording;
    ``per_process`` vehicles share a container process (:func:`vehicles_per_process`).

    :raises NodeFailed: when a node died (the others are stopped and the file finalized).
    """
    from .core.config import to_params_yaml
    os.makedirs(os.path.dirname(os.path.abspath(output)), exist_ok=True)
    params = os.path.splitext(os.path.abspath(output))[0] + '.params.yaml'
    with open(params, 'w') as fh:
        fh.write(to_params_yaml(config))
    sensing = bool(config.get('plant', {}).get('sensors.enabled', False))
    graph = Graph(params, os.path.abspath(output), env, vehicles=vehicles,
                  vehicle_args=fleet_args(config, vehicles),
                  per_process=0 if sensing else per_process, estimator=sensing)
    if wall_log_time:
        graph.recorder_sim_time = False
    failure: Optional[NodeFailed] = None
    try:
        graph.start()
        follow_clock(graph, duration, progress, stop_when=stop_when)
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
    config = run_config(a.case, a.params_file, over, a.vehicle)
    t0 = time.monotonic()
    try:
        codes = run(config, a.duration, a.output, _progress(a.duration),
                    vehicles=a.vehicles, per_process=a.per_process)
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
    p.add_argument('--vehicles', type=argtypes.count(1), default=1,
                   help='vehicles in /auv1 .. /auvN, each with its own set-point (default 1, '
                   'in /auv)')
    p.add_argument('--per-process', type=argtypes.count(0), default=None, metavar='K',
                   help='a fleet: K vehicles share one process (their plant, trajectory and '
                   'controller on one executor); 0: every node its own process (default: the '
                   'vehicles spread over one process per core)')
    p.set_defaults(func=lambda a: cmd_bringup(a, defaults, overrides_of))
