"""``auv-afhsmc``: sim, bringup, report, play and sweep (docs/interfaces.md, "Command line")."""
from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Any, Dict, List, Optional

from . import argtypes


def _progress(duration: float):
    start = time.monotonic()

    def show(t: float) -> None:
        if not sys.stderr.isatty() and t > 0 and int(t) % 20:
            return
        frac = min(1.0, t / duration) if duration > 0 else 1.0
        bar = '#' * int(30 * frac)
        sys.stderr.write(f'\r  [{bar:<30}] {t:7.1f}/{duration:.0f} s sim, '
                         f'{time.monotonic() - start:5.1f} s wall')
        sys.stderr.flush()
    return show


def _run_args(p: argparse.ArgumentParser) -> None:
    p.add_argument('--case', default='case1',
                   help='case1, case2 or a parameters file that sets the case (default case1)')
    p.add_argument('--vehicle', default=None,
                   help='a shipped vehicle (paper, remus100, bluerov2_heavy: config/vehicles) '
                   'or a vehicle file; the plant and the nominal model alike (default paper)')
    p.add_argument('--params-file', action='append', default=[],
                   help='ROS 2 parameters file overriding any node parameter (repeatable)')
    p.add_argument('--duration', type=argtypes.positive, default=None,
                   help='simulated seconds (default: 120 for case1, 700 for case2)')
    p.add_argument('--output', default=None, help='recording path (default runs/<case>.mcap)')
    p.add_argument('--law', default=None,
                   help='controller law, one of core.laws.LAWS (default afhsmc; '
                   'docs/parameters.md lists them)')
    p.add_argument('--seed', type=argtypes.count(0), default=None,
                   help='seed of every random process')
    p.add_argument('--estimate', action='store_true',
                   help='simulate the navigation sensors and run the controller on the '
                   "estimator's odometry (docs/estimation.md)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument('--lockstep', dest='mode', action='store_const', const='lockstep')
    mode.add_argument('--realtime', dest='mode', action='store_const', const='realtime')


def _defaults(a: argparse.Namespace) -> None:
    base = os.path.splitext(os.path.basename(a.case))[0]
    if a.duration is None:
        a.duration = 700.0 if base == 'case2' else 120.0
    if a.output is None:
        a.output = os.path.join('runs', f'{base}.mcap')


def overrides_of(a: argparse.Namespace) -> Dict[str, Dict[str, Any]]:
    """Command-line options as parameter overrides."""
    out: Dict[str, Dict[str, Any]] = {}
    if a.law:
        out['controller'] = {'law': a.law}
    if a.seed is not None:
        out['plant'] = {'seed': a.seed}
    if getattr(a, 'mode', None):
        out.setdefault('plant', {})['mode'] = a.mode
    if getattr(a, 'estimate', False):
        from .core.estimator import TOPIC
        out.setdefault('plant', {})['sensors.enabled'] = True
        out.setdefault('controller', {})['state_topic'] = TOPIC
    return out


def cmd_sim(a: argparse.Namespace) -> int:
    from .core.bag import BagWriter
    from .core.config import run_config
    from .core.simulation import simulate
    from .ros.recording import SimRecorder, store_config
    _defaults(a)
    config = run_config(a.case, a.params_file, overrides_of(a), a.vehicle)
    t0 = time.monotonic()
    with BagWriter(a.output) as writer:
        store_config(writer, config, {'command': 'sim', 'case': a.case,
                                      'duration': a.duration})
        simulate(config, a.duration, hook=SimRecorder(writer), progress=_progress(a.duration))
    sys.stderr.write('\n')
    wall = time.monotonic() - t0
    print(f'sim: {a.duration:.0f} s simulated in {wall:.1f} s '
          f'({a.duration / max(wall, 1e-9):.0f}x real time); recording: {a.output}')
    return 0


def cmd_report(a: argparse.Namespace) -> int:
    from .report import report
    report(a.recording, a.out, a.json, a.window, a.namespace)
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog='auv-afhsmc', description=__doc__)
    sub = ap.add_subparsers(dest='command', required=True)
    s = sub.add_parser('sim', help='headless closed loop in one process, recorded to MCAP')
    _run_args(s)
    s.set_defaults(func=cmd_sim)
    r = sub.add_parser('report', help='metrics and PNG plots of a recording')
    r.add_argument('recording')
    r.add_argument('--out', default=None, help='folder for the PNG plots')
    r.add_argument('--json', action='store_true', help='print the metrics as JSON')
    r.add_argument('--window', nargs=2, type=argtypes.finite, metavar=('T0', 'T1'),
                   help='RMS window [s from the start]')
    r.add_argument('--namespace', default='/auv')
    r.set_defaults(func=cmd_report)
    from . import sweep
    sweep.add_parser(sub)
    _extra_commands(sub)
    return ap


def _extra_commands(sub: Any) -> None:
    """bringup and play (they start ROS processes; imported lazily)."""
    try:
        from . import bringup
        bringup.add_parser(sub, _run_args, _defaults, overrides_of)
    except ImportError:
        pass
    try:
        from .ros import player_node
        player_node.add_cli(sub)
    except ImportError:
        pass


def main(argv: Optional[List[str]] = None) -> int:
    """Entry point; one clear line and a non-zero exit on bad input, never a traceback."""
    from .core.bag import BagError
    a = build_parser().parse_args(argv)
    try:
        return int(a.func(a) or 0)
    except (BagError, ValueError, FileNotFoundError, OSError) as exc:
        sys.stderr.write(f'auv-afhsmc {a.command}: error: {exc}\n')
        return 2
    except KeyboardInterrupt:
        sys.stderr.write(f'auv-afhsmc {a.command}: interrupted\n')
        return 130


if __name__ == '__main__':
    sys.exit(main())
