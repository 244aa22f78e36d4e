#!/usr/bin/env python3
"""make bench: speed of the headless loop and of the ROS graph, measured in this one run.

Prints the real-time factor of headless case 1 and the per-step cost of the plant and the
controller. It also gives the speed-up over the naive reference model (core/reference.py) in
the same process. For the ROS graph it prints the control-loop latency (state published to
command received, as seen by the recorder) p50/p99 in lockstep and real time, the highest
control rate with under 1 % missed periods, and the recorder's own zero-loss capacity (a
publisher faster than the graph, every message counted in the file). Nothing
here gates CI; the numbers are ratios and percentiles of this machine, this run.
It times a study (1000 runs of case 1, 200 with --quick: runs per second per core and the
Dask engine's overhead per task) and compares eight
real-time vehicles in vehicle containers with one process per node.
Options: --quick (shorter graph runs, a smaller sweep), --no-graph.
"""
import argparse
import os
import sys
import tempfile
import time
from typing import Optional

import numpy as np

from auv_afhsmc.core import jit
from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.laws import make_law
from auv_afhsmc.core.dynamics import pack_vehicle, rk4_kernel
from auv_afhsmc.core.plant import Plant
from auv_afhsmc.core.reference import naive_rk4
from auv_afhsmc.core.simulation import simulate

#: the bench's DDS domains (230, 231) lie above the tests' (at most 229), so `make bench`
#: beside `make test` never shares one with a test graph (the soak has 232)
BENCH_DOMAIN = 230


def per_step(fn, n=2000):
    """Mean wall time of fn() [us]."""
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n * 1e6


def headless() -> None:
    cfg = run_config('case1')
    simulate(cfg, 1.0)                          # kernels loaded from the cache before timing
    t0 = time.perf_counter()
    simulate(cfg, 120.0)
    wall = time.perf_counter() - t0
    t0 = time.perf_counter()
    simulate(cfg, 120.0, hook=lambda rec: None)
    wall_py = time.perf_counter() - t0
    print(f'headless case 1 (afhsmc, 120 s): {wall:.2f} s wall in the compiled loop '
          f'({wall / 12001 * 1e6:.1f} us per control period, plant and law), {wall_py:.2f} s '
          f'stepped from Python (with the recording hook)')
    print(f'real-time factor: {120.0 / wall:.0f}')
    print(f'real-time factor stepped from Python: {120.0 / wall_py:.0f}')
    plant = Plant(cfg['plant'])
    plant.set_command(np.array([10.0, 0.0, -5.0, 1.0]))
    us_plant = per_step(lambda: plant.advance(0.01))
    law = make_law(cfg['controller'])
    eta, nu = np.zeros(4), np.array([0.3, 0.05, 0.0, 0.02])
    eta_d, zero = np.array([11.0, 8.0, -5.0, 0.6]), np.zeros(4)
    us_ctrl = per_step(lambda: law.step(0.0, eta, nu, eta_d, zero))
    print(f'plant step: {us_plant:.1f} us; controller step (afhsmc): {us_ctrl:.1f} us '
          f'(one call each from Python, as the nodes make them)')
    # the same model, the plain way, in this process
    p = plant.vehicle
    x = np.concatenate((np.zeros(4), [0.3, 0.05, 0.0, 0.02], np.zeros(3)))
    u = np.concatenate(([10.0, -5.0, 1.0], [0.1, 0.05, 0.0], np.zeros(4)))
    xl, ul = list(x), list(u)
    vp = pack_vehicle(p)
    us_naive = per_step(lambda: naive_rk4(xl, ul, p, 0.01), 500)
    us_core = per_step(lambda: rk4_kernel(x, u, 0.01, vp), 20000)
    print(f'RK4 step: core {us_core:.2f} us ({"numba" if jit.ENABLED else "plain Python"}), '
          f'naive reference {us_naive:.1f} us; speed-up {us_naive / us_core:.0f}x')


def estimation() -> None:
    """The estimator's cost per measurement and per step, and case 1 on the estimate."""
    from auv_afhsmc.core.estimator import Estimator, TOPIC
    cfg = run_config('case1', overrides={'plant': {'sensors.enabled': True},
                                         'controller': {'state_topic': TOPIC}})
    simulate(cfg, 1.0)
    t0 = time.perf_counter()
    simulate(cfg, 60.0)
    wall = time.perf_counter() - t0
    plain = run_config('case1')
    t0 = time.perf_counter()
    simulate(plain, 60.0, compiled=False)
    wall_py = time.perf_counter() - t0
    # the filter alone on one run's measurements, with and without the late USBL fixes
    plant = Plant(cfg['plant'])
    samples = []
    for k in range(3001):
        samples.append((k * 0.01, plant.measure()))
        plant.advance(0.01)
    n_meas = sum(len(m) for _, m in samples)
    est = Estimator(cfg['estimator'])
    t0 = time.perf_counter()
    for t, ms in samples:
        for m in ms:
            est.measure(m)
        est.advance(t)
        est.command(t, np.zeros(4))
    us = (time.perf_counter() - t0) * 1e6
    late = est.counts['usbl']['late']
    print(f'estimator: {us / len(samples):.0f} us per control period (predict and the '
          f'updates), {us / n_meas:.0f} us per measurement over {n_meas} of 30 s '
          f'({late} USBL fixes 0.5 s late, each re-running 50 steps)')
    print(f'real-time factor with estimation on (case 1 on the estimate, 60 s): '
          f'{60.0 / wall:.0f}; the same loop from Python without it {60.0 / wall_py:.0f} '
          f'(ratio {wall_py / wall:.2f})')


def _plant_stats(path: str) -> Optional[tuple]:
    """(periods, periods per wall second, periods without their own command) from the stats
    lines of a log (summed over the plants of a vehicle container), or None if it has none."""
    import re
    found = re.findall(r'plant: (\d+) periods in ([\d.]+) s wall \(([\d.]+) per s\), (\d+)',
                       open(path).read())
    if not found:
        return None
    return (sum(int(m[0]) for m in found), min(float(m[2]) for m in found),
            sum(int(m[3]) for m in found))


def _missed(log_dir: str) -> float:
    """Fraction of control periods without their own command, over every plant's log."""
    import glob
    periods = stale = 0
    for path in glob.glob(os.path.join(log_dir, '*.log')):      # plants and containers
        st = _plant_stats(path)
        if st:
            periods, stale = periods + st[0], stale + st[2]
    return stale / periods if periods else 1.0


def _fleet_run(vehicles: int, executor: str, duration: float, out: str,
               per_process: Optional[int] = None) -> float:
    """A real-time fleet at 100 Hz with the given node executor and vehicles per process
    (bringup.vehicles_per_process); its missed periods."""
    from auv_afhsmc import bringup
    cfg = run_config('case1', overrides={'plant': {'mode': 'realtime'}})
    env = dict(os.environ, ROS_DOMAIN_ID=str(BENCH_DOMAIN),
               AUV_AFHSMC_EXECUTOR=executor)
    bringup.run(cfg, duration, out, env=env, vehicles=vehicles, per_process=per_process)
    return _missed(os.path.dirname(out))


def _graph_run(mode: str, rate: float, duration: float, out: str) -> dict:
    """One bring-up; latency from the recorder's wall log times, timing from the plant's log."""
    from auv_afhsmc import bringup
    from auv_afhsmc.core.bag import read_bag
    from auv_afhsmc.report import load_run
    cfg = run_config('case1', overrides={
        'plant': {'mode': mode, 'control_period': 1.0 / rate},
        'controller': {'rate': rate}})
    env = dict(os.environ, ROS_DOMAIN_ID=str(BENCH_DOMAIN))
    t0 = time.monotonic()
    bringup.run(cfg, duration, out, env=env, wall_log_time=True)
    wall = time.monotonic() - t0
    bag = read_bag(out)
    run = load_run(out)
    first = {}
    if 'cmd_wrench' not in run:
        return {'latency_ms': np.array([np.nan]), 'missed': 1.0, 'rate': 0.0,
                'msgs': len(bag.messages), 'wall': wall}
    for rel in ('pose', 'cmd_wrench'):
        times = [m.log_time for m in bag.messages if m.topic == f'/auv/{rel}']
        first[rel] = {}
        for stamp, lt in zip(run[rel][0], times):
            first[rel].setdefault(round(stamp, 6), lt)
    lat = [first['cmd_wrench'][s] - lt for s, lt in first['pose'].items()
           if s in first['cmd_wrench']]
    periods, rate_got, stale = _plant_stats(os.path.join(os.path.dirname(out), 'plant.log')) \
        or (1, 0.0, 1)
    return {'latency_ms': np.array(lat) * 1e-6, 'missed': stale / max(periods, 1),
            'rate': rate_got, 'msgs': len(bag.messages), 'wall': wall}


def _record_at(rate: float, seconds: float, out: str, domain: int) -> tuple:
    """Publish PoseStamped at ``rate`` [msgs/s] for ``seconds`` into a recorder process (a
    publisher faster than any graph); (sent, in the file, achieved rate [msgs/s])."""
    import subprocess
    import rclpy
    from auv_afhsmc.core.bag import read_bag
    from auv_afhsmc.ros import convert
    from auv_afhsmc.ros.graph import TOPICS
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    rec = subprocess.Popen([sys.executable, '-m', 'auv_afhsmc.ros.recorder_node', '--ros-args',
                            '-p', f'output:={out}', '-p', "topics:=['/load']"], env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init(domain_id=domain)
    node = rclpy.create_node('load')
    cls, qos = TOPICS['pose']
    pub = node.create_publisher(cls, '/load', qos)
    sent = 0
    try:
        deadline = time.monotonic() + 30
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        msg = convert.pose_msg(0.0, [1.0, 2.0, 3.0, 0.4])
        t0 = time.monotonic()
        while True:
            now = time.monotonic() - t0
            if now >= seconds:
                break
            while sent < now * rate:
                msg.header.stamp = convert.to_time(sent / rate)
                pub.publish(msg)
                sent += 1
            time.sleep(0.0005)
        achieved = sent / (time.monotonic() - t0)
        pub.wait_for_all_acked()
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        rec.terminate()
        rec.wait(60)
    got = sum(1 for m in read_bag(out).messages if m.topic == '/load')
    return sent, got, achieved


def recorder_capacity(quick: bool) -> None:
    """The recorder's own zero-loss capacity: the highest publish rate of which every message
    is in the file (reliable QoS, as the graph's state topics)."""
    seconds = 2.0 if quick else 5.0
    best = None
    with tempfile.TemporaryDirectory() as tmp:
        for k, rate in enumerate((2000.0, 5000.0, 10000.0, 20000.0, 40000.0)):
            sent, got, achieved = _record_at(rate, seconds, os.path.join(tmp, f'{k}.mcap'),
                                             BENCH_DOMAIN + k % 2)
            lost = sent - got
            print(f'recorder at {achieved:.0f} msgs/s offered: {got} of {sent} in the file'
                  f'{"" if lost == 0 else f" ({lost} lost)"}')
            if lost or achieved < 0.95 * rate:
                break
            best = achieved
    print(f'recorder zero-loss capacity: '
          f'{"below the lowest rate tried" if best is None else f"at least {best:.0f} msgs/s"}'
          f' (the lockstep graph of one vehicle sends about 1000)')


def graph(quick: bool) -> None:
    dur = 8.0 if quick else 20.0
    with tempfile.TemporaryDirectory() as tmp:
        for mode in ('lockstep', 'realtime'):
            r = _graph_run(mode, 100.0, dur, os.path.join(tmp, f'{mode}.mcap'))
            p50, p99 = np.percentile(r['latency_ms'], [50, 99])
            extra = '' if mode == 'lockstep' else f'; missed periods {100 * r["missed"]:.2f} %'
            print(f'{mode} 100 Hz: state -> command latency p50 {p50:.2f} ms, '
                  f'p99 {p99:.2f} ms{extra}')
        best = None
        for rate in (100.0, 200.0, 400.0, 800.0):
            r = _graph_run('realtime', rate, dur, os.path.join(tmp, f'rt{rate:.0f}.mcap'))
            print(f'realtime {rate:.0f} Hz: missed periods {100 * r["missed"]:.2f} %, '
                  f'achieved {r["rate"]:.0f} periods per wall second')
            if r['missed'] < 0.01 and r['rate'] > 0.99 * rate:
                best = rate
            else:
                break
        print(f'highest control rate with < 1 % missed periods: '
              f'{"none tried" if best is None else f"{best:.0f} Hz"}')
        # the process layout of a fleet, measured in this run: eight real-time vehicles at
        # 100 Hz in vehicle containers (bringup's default) and with a process per node
        missed = {}
        for layout, per in (('containers', None), ('per node', 0)):
            d = os.path.join(tmp, f'fleet_{per}')
            os.makedirs(d)
            missed[layout] = _fleet_run(8, 'events', dur, os.path.join(d, 'fleet.mcap'), per)
        print(f'8 vehicles real time 100 Hz, missed periods: in vehicle containers (one per '
              f'core) {100 * missed["containers"]:.2f} %, one process per node '
              f'{100 * missed["per node"]:.1f} %')


def sweep(quick: bool) -> None:
    """``auv-afhsmc sweep --runs 1000 --laws afhsmc`` (200 with --quick) on the default engine
    (a Dask LocalCluster of one worker per core), the same runs in-process for the per-core
    rate, and the engine's cost per task."""
    from auv_afhsmc.study import driver, engine, spec
    runs = 200 if quick else 1000
    cores = os.cpu_count() or 1
    sched = engine.default_scheduler()
    with tempfile.TemporaryDirectory() as tmp:
        solo = driver.run_study(spec.shorthand(max(20, runs // 20), ['afhsmc']),
                                os.path.join(tmp, 'solo'), 'none', progress=False)
        study = spec.shorthand(runs, ['afhsmc'])
        t0 = time.perf_counter()
        res = driver.run_study(study, os.path.join(tmp, 'all'), sched, cores, progress=False)
        wall = time.perf_counter() - t0
    per_core = solo.runs_run / solo.timings['wall_s']
    print(f'sweep: {runs} runs of case 1 (120 s each, afhsmc) in {wall:.1f} s on {sched} '
          f'with {cores} workers (engine start {res.timings["start_s"]:.1f} s, tasks '
          f'{res.timings["wall_s"]:.1f} s, table and plots the rest): '
          f'{runs / wall:.1f} runs/s, {runs / wall / cores:.1f} runs/s per core; in-process '
          f'{per_core:.1f} runs/s on one core')
    over = engine.task_overhead(sched, cores)
    task = res.batch_size / per_core
    print(f'engine overhead per task: {over * 1e3:.1f} ms of a worker against {task:.2f} s of '
          f'runs per task ({res.batch_size} runs): {100 * over / task:.2f} % of the work')


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument('--quick', action='store_true')
    ap.add_argument('--no-graph', action='store_true')
    a = ap.parse_args()
    headless()
    estimation()
    sweep(a.quick)
    if not a.no_graph:
        graph(a.quick)
        recorder_capacity(a.quick)
    return 0


if __name__ == '__main__':
    sys.exit(main())
