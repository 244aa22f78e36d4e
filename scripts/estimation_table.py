"""Write the estimation section of docs/results.md: case 1 on the estimate over 50 seeds.

Each seed is ``auv-afhsmc sim --estimate --seed N --duration 180``, recorded under
runs/estimation/ and measured from the recording alone (``report.load_run``: the truth on
``pose``, the estimate with its covariance on ``estimate/odom``). The table gives the RMS
estimation error per DOF, the NEES of x, y, z and psi (its seeds' average at each instant
against the two-sided 95 % chi-square bounds of 4 x seeds degrees of freedom), and the closed
loop's figures (settling, final true error, commands at rest).
Usage: ``python scripts/estimation_table.py [--seeds 50] [--jobs 2]``.
"""
from __future__ import annotations

import argparse
from multiprocessing import Pool
import os
import re
import sys
import time
from typing import Any, Dict

import numpy as np
from scipy.stats import chi2

from auv_afhsmc.cli import main as cli_main
from auv_afhsmc.core.config import plant_vehicle, run_config
from auv_afhsmc.core.estimator import TOPIC
from auv_afhsmc.core.metrics import criteria, DOFS, estimate_errors, hold, nees as nees_of
from auv_afhsmc.report import load_run, metrics_of

OUT = os.path.join('runs', 'estimation')
DOC = os.path.join('docs', 'results.md')
BEGIN, END = '<!-- estimation: begin -->', '<!-- estimation: end -->'
#: seconds after which the NEES is averaged (the prior's first fixes are done)
T0 = 5.0
#: the paper's settling times (docs/model.md) [s]
PAPER = (36.0, 46.0, 12.0, 39.0)


#: the shipped vehicles beside the paper's, each on so many seeds
OTHERS, OTHER_SEEDS = ('remus100', 'bluerov2_heavy'), 5


def one(seed: int, vehicle: str = 'paper') -> Dict[str, Any]:
    """Case 1 on the estimate for one seed, measured from its recording."""
    path = os.path.join(OUT, f'case1_estimate_{vehicle}_{seed}.mcap')
    code = cli_main(['sim', '--estimate', '--seed', str(seed), '--duration', '180',
                     '--vehicle', vehicle, '--output', path])
    if code != 0:
        raise SystemExit(f'sim seed {seed} failed ({code})')
    rec = load_run(path)
    t, eta = rec['pose']
    te, est = rec[TOPIC]
    i, j, e = estimate_errors(t, eta, te, est[:, :4])
    C = est[j, 4:].reshape(-1, 4, 4)
    nees = nees_of(e, C)
    tt = t[i] - t[0]
    keep = tt >= T0
    t_ref, eta_d = rec['setpoint']
    t_cmd, wrench = rec['cmd_wrench']
    config = run_config('case1', vehicle=vehicle)
    crit = criteria(t - t[0], eta, hold(t_ref, eta_d, t), hold(t_cmd, wrench, t),
                    plant_vehicle(config).limits, overshoot=True)
    m = metrics_of(rec)
    last = tt >= tt[-1] - 5.0
    sd = np.sqrt(np.einsum('nii->ni', C[last]))
    err = eta[i][last] - eta_d[-1]
    err[:, 3] = (err[:, 3] + np.pi) % (2 * np.pi) - np.pi
    return {'seed': seed, 'vehicle': vehicle, 'nees': nees[keep],
            'rms': np.sqrt(np.mean(e[keep] ** 2, axis=0)),
            'settling': [m[d]['settling_s'] for d in DOFS],
            'final_true': np.array([m[d]['final_abs_error_max'] for d in DOFS]),
            'within_3sigma': bool(np.all(np.abs(err) <= 3.0 * sd)),
            'rest_rms': np.array(crit['rest_rms'])}


def _one(job: tuple) -> Dict[str, Any]:
    return one(*job)


def _closed_loop(runs: list) -> Dict[str, Any]:
    """How many runs meet each of the issue's figures of the closed loop."""
    fin = np.array([r['final_true'] for r in runs])
    rest = np.array([r['rest_rms'] for r in runs])
    return {
        'n': len(runs),
        'settle': sum(all(s is not None and s <= p for s, p in zip(r['settling'], PAPER))
                      for r in runs),
        'settle_120': sum(all(s is not None and s <= 120.0 for s in r['settling'])
                          for r in runs),
        'final': int(np.sum((fin[:, :3].max(axis=1) <= 0.15) & (fin[:, 3] <= 0.03))),
        'final_median': np.median(fin, axis=0),
        'sigma3': sum(r['within_3sigma'] for r in runs),
        'rest': int(np.sum(rest.max(axis=1) <= 0.05)), 'rest_median': np.median(rest, axis=0)}


def render(runs: list, others: list, wall: float) -> str:
    n = len(runs)
    steps = min(len(r['nees']) for r in runs)
    avg = np.mean([r['nees'][:steps] for r in runs], axis=0)
    lo, hi = chi2.ppf(0.025, 4 * n) / n, chi2.ppf(0.975, 4 * n) / n
    inside = float(np.mean((avg >= lo) & (avg <= hi)))
    rms = np.sqrt(np.mean([r['rms'] ** 2 for r in runs], axis=0))
    worst = np.max([r['rms'] for r in runs], axis=0)
    lines = [BEGIN, '', '## Case 1 on the estimate (issue 17)', '',
             f'`python scripts/estimation_table.py`: seeds 0-{n - 1}, each `auv-afhsmc sim '
             '--estimate --seed N --duration 180` (the default sensors of `sensors.*`: IMU '
             'heading 0.5 deg with a drifting bias, DVL 1 cm/s at 5 Hz, depth 100 Pa at 10 Hz, '
             'GNSS at the surface, USBL 0.5 m at 1 Hz with 0.5 s latency), measured from the '
             f'recordings; {wall:.0f} s of wall time on this machine.', '',
             '| figure | x | y | z | psi |', '| --- | --- | --- | --- | --- |',
             '| RMS estimation error, all seeds, t >= 5 s [m, rad] | ' +
             ' | '.join(f'{v:.4f}' for v in rms) + ' |',
             '| worst seed\'s RMS error [m, rad] | ' + ' | '.join(f'{v:.4f}' for v in worst) +
             ' |', '']
    lines += [f'- NEES of x, y, z, psi, averaged over the {n} seeds at each instant from {T0:.0f} '
              f's on: its mean {avg.mean():.2f} (4 for a consistent filter); the 95 % bounds '
              f'of {4 * n} degrees of freedom are [{lo:.2f}, {hi:.2f}], and the average lies '
              f'inside them at {100 * inside:.0f} % of the instants.']
    lines += ['', f'| closed loop, runs meeting | paper, {n} seeds | ' +
              ' | '.join(f'{v}, {OTHER_SEEDS} seeds' for v in OTHERS) + ' |',
              '| --- | --- |' + ' --- |' * len(OTHERS)]
    cols = [_closed_loop(runs)] + [_closed_loop([r for r in others if r['vehicle'] == v])
                                   for v in OTHERS]
    for label, key in (("every DOF settled within the paper's 36 / 46 / 12 / 39 s", 'settle'),
                       ('every DOF settled by 120 s', 'settle_120'),
                       ('true final error (largest over the last 5 s) <= 0.15 m, 0.03 rad',
                        'final'),
                       ("... and inside the estimate's own 3 sigma", 'sigma3'),
                       ('commands over the last 30 s <= 5 % RMS of each limit', 'rest')):
        lines.append(f'| {label} | ' + ' | '.join(f"{c[key]} of {c['n']}" for c in cols) + ' |')
    lines.append('| median true final error x, y, z, psi [m, rad] | ' + ' | '.join(
        ', '.join(f'{v:.3f}' for v in c['final_median']) for c in cols) + ' |')
    lines.append('| median command RMS X, Z, N at rest [% of limit] | ' + ' | '.join(
        ', '.join(f'{100 * v:.1f}' for v in c['rest_median']) for c in cols) + ' |')
    lines += ['', 'Why the paper\'s vehicle misses the heading figures: docs/estimation.md.',
              '', END]
    return '\n'.join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seeds', type=int, default=50)
    ap.add_argument('--jobs', type=int, default=os.cpu_count() or 1)
    ap.add_argument('--out', default=DOC)
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    t0 = time.monotonic()
    jobs = [(s, 'paper') for s in range(a.seeds)] + \
        [(s, v) for v in OTHERS for s in range(OTHER_SEEDS)]
    done = []
    with Pool(a.jobs) as pool:
        for k, r in enumerate(pool.imap(_one, jobs), 1):
            done.append(r)
            sys.stderr.write(f'\r  {k}/{len(jobs)} runs, {time.monotonic() - t0:.0f} s')
    sys.stderr.write('\n')
    block = render([r for r in done if r['vehicle'] == 'paper'],
                   [r for r in done if r['vehicle'] != 'paper'], time.monotonic() - t0)
    text = open(a.out).read() if os.path.exists(a.out) else ''
    if BEGIN in text:
        text = re.sub(re.escape(BEGIN) + '.*?' + re.escape(END), lambda _: block, text,
                      flags=re.S)
    else:
        text = text.rstrip('\n') + '\n\n' + block + '\n'
    with open(a.out, 'w') as fh:
        fh.write(text)
    print(block)
    return 0


if __name__ == '__main__':
    sys.exit(main())
