"""``make soak``: a fleet in real time for a long run, with the recorder; prints the figures.

A fleet of ``--vehicles`` (4) runs case 1 in real time for ``--minutes`` (30) under
``auv-afhsmc bringup``. Every ``--sample`` seconds the resident set size (RSS) of each of
the graph's processes is read from /proc. After the run the recording is read back:

- memory: after ``--warmup`` minutes, each process's RSS stays within 5 % of its value at
  the end of the warm-up;
- timing: the controllers' missed periods (from their /diagnostics in the recording) per
  third of the run after the warm-up do not grow: the last third's at most
  max(1.5 x the first third's, the first third's + 0.1 % of its periods);
- the recording: finalized, every vehicle's pose at the plant's rate for the whole run with no
  gap over 5 periods.

The figures go to stdout, to ``runs/soak/soak.json`` and into docs/reliability.md
(scripts/reliability_doc.py). Exit status 0 when every check holds, 1 otherwise. Not in CI:
it takes the run's length in wall time.
"""
from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import time
from typing import Dict, List

ROOT = Path(__file__).resolve().parents[1]


def rss_kib(pid: int) -> int:
    """Resident set size of a process [KiB] (0 once it is gone)."""
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def graph_pids(marker: str) -> Dict[int, str]:
    """The processes whose command line names ``marker`` (the run's folder): pid -> name."""
    out = subprocess.run(['pgrep', '-af', marker], capture_output=True, text=True).stdout
    pids = {}
    for line in out.splitlines():
        pid, _, cmd = line.partition(' ')
        if 'soak.py' in cmd or 'pgrep' in cmd:
            continue
        words = cmd.split()
        name = next((w.rsplit('.', 1)[-1] for w in words if w.startswith('auv_afhsmc.')),
                    words[0])
        if name == 'container':
            name = 'container ' + Path(words[-1]).stem
        elif name == 'cli':
            name = 'bringup'
        pids[int(pid)] = name
    return pids


def missed_by_controller(path: str) -> Dict[str, List[tuple]]:
    """Per controller: (log time [s], periods missed, commands sent) from its /diagnostics."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message
    from auv_afhsmc.core.bag import read_bag
    out: Dict[str, List[tuple]] = {}
    for m in read_bag(path, ['/diagnostics']).messages:
        for st in deserialize_message(m.data, DiagnosticArray).status:
            if 'controller' not in st.name:
                continue
            kv = {k.key: k.value for k in st.values}
            if 'periods missed' in kv:
                out.setdefault(st.name, []).append(
                    (m.log_time * 1e-9, int(kv['periods missed']), int(kv['commands sent'])))
    return out


def main(argv: List[str] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--minutes', type=float, default=30.0, help='length of the run [min]')
    ap.add_argument('--warmup', type=float, default=5.0, help='warm-up not judged [min]')
    ap.add_argument('--vehicles', type=int, default=4)
    ap.add_argument('--sample', type=float, default=10.0, help='RSS sampling period [s]')
    ap.add_argument('--out', default=str(ROOT / 'runs' / 'soak'))
    a = ap.parse_args(argv)
    out_dir = Path(a.out).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    rec = out_dir / 'soak.mcap'
    duration = a.minutes * 60.0
    env = dict(os.environ, ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', '232'))
    cmd = [sys.executable, '-m', 'auv_afhsmc.cli', 'bringup', '--case', 'case1', '--realtime',
           '--vehicles', str(a.vehicles), '--duration', str(duration), '--output', str(rec)]
    print(f'soak: {a.vehicles} vehicles in real time for {a.minutes:g} min '
          f'(warm-up {a.warmup:g} min), recording {rec}', flush=True)
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    samples: Dict[str, List[tuple]] = {}
    while proc.poll() is None:
        time.sleep(a.sample)
        t = time.monotonic() - t0
        for pid, name in graph_pids(str(out_dir)).items():
            kib = rss_kib(pid)
            if kib:
                samples.setdefault(name, []).append((t, kib))
        done = min(1.0, t / (duration + 30.0))
        bar = '#' * int(30 * done)
        print(f'\r  [{bar:30}] {t / 60:5.1f} min wall', end='', file=sys.stderr, flush=True)
    print(file=sys.stderr)
    stdout, stderr = proc.communicate()
    figures = {'vehicles': a.vehicles, 'minutes': a.minutes, 'warmup_minutes': a.warmup,
               'exit_status': proc.returncode, 'checks': {}}
    checks = figures['checks']
    checks['bringup exited 0'] = proc.returncode == 0
    if proc.returncode != 0:
        print(stderr[-2000:], file=sys.stderr)
    # memory
    warm = a.warmup * 60.0
    memory = {}
    for name, series in sorted(samples.items()):
        after = [kib for t, kib in series if t >= warm]
        if len(after) < 2:
            continue
        base = after[0]
        drift = max(abs(k - base) for k in after) / base
        memory[name] = {'rss_after_warmup_MiB': round(base / 1024, 1),
                        'rss_end_MiB': round(after[-1] / 1024, 1),
                        'max_drift_percent': round(100 * drift, 2)}
    figures['memory'] = memory
    checks['RSS flat within 5 %'] = bool(memory) and all(
        m['max_drift_percent'] <= 5.0 for m in memory.values())
    # timing and the recording
    from auv_afhsmc.core.bag import read_bag
    bag = read_bag(str(rec))
    checks['recording finalized'] = bag.truncated is None
    timing = {}
    for name, series in sorted(missed_by_controller(str(rec)).items()):
        t_start = series[0][0]
        judged = [s for s in series if s[0] - t_start >= warm]
        if len(judged) < 3:
            continue
        n = len(judged)
        thirds = [judged[0], judged[n // 3], judged[2 * n // 3], judged[-1]]
        missed = [thirds[i + 1][1] - thirds[i][1] for i in range(3)]
        sent = [thirds[i + 1][2] - thirds[i][2] for i in range(3)]
        timing[name] = {'missed_per_third': missed, 'commands_per_third': sent,
                        'missed_percent': round(100 * sum(missed) / max(1, sum(sent)), 3)}
    figures['timing'] = timing
    checks['missed periods not growing'] = bool(timing) and all(
        t['missed_per_third'][2] <= max(1.5 * t['missed_per_third'][0],
                                        t['missed_per_third'][0] +
                                        0.001 * t['commands_per_third'][0])
        for t in timing.values())
    poses = {}
    for k in range(1, a.vehicles + 1):
        topic = f'/auv{k}/pose' if a.vehicles > 1 else '/auv/pose'
        # the header stamps (the recording's publish times): the plant's own sim time
        stamps = sorted(m.publish_time * 1e-9 for m in bag.messages if m.topic == topic)
        gaps = max((b - a_ for a_, b in zip(stamps, stamps[1:])), default=float('inf'))
        span = stamps[-1] - stamps[0] if stamps else 0.0
        poses[topic] = {'messages': len(stamps), 'span_s': round(span, 2),
                        'largest_gap_s': round(gaps, 3)}
    figures['recording'] = {'messages': len(bag.messages), 'poses': poses,
                            'file_MiB': round(rec.stat().st_size / 2**20, 1)}
    checks['every pose stream whole'] = all(
        p['span_s'] >= duration - 5.0 and p['largest_gap_s'] <= 0.05 for p in poses.values())
    figures['passed'] = all(checks.values())
    (out_dir / 'soak.json').write_text(json.dumps(figures, indent=1))
    print(json.dumps(figures, indent=1))
    subprocess.run([sys.executable, str(ROOT / 'scripts' / 'reliability_doc.py'),
                    '--soak', str(out_dir / 'soak.json')], check=False)
    return 0 if figures['passed'] else 1


if __name__ == '__main__':
    sys.exit(main())
