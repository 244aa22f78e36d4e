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
from auv_afhsmc.core.metrics import criteria, DOFS, hold
from auv_afhsmc.report import load_run, metrics_of

OUT = os.path.join('runs', 'estimation')
DOC = os.path.join('docs', 'results.md')
BEGIN, END = '<!-- estimation: begin -->', '<!-- estimation: end -->'
#: seconds after which the NEES is averaged (the prior's first fixes are done)
T0 = 5.0
#: the paper's settling times (docs/model.md) [s]
PAPER = (36.0, 46.0, 12.0, 39.0)


def one(seed: int) -> Dict[str, Any]:
    """Case 1 on the estimate for one seed, measured from its recording."""
    path = os.path.join(OUT, f'case1_estimate_{seed}.mcap')
    code = cli_main(['sim', '--estimate', '--seed', str(seed), '--duration', '180',
                     '--output', path])
    if code != 0:
        raise SystemExit(f'sim seed {seed} failed ({code})')
    rec = load_run(path)
    t, eta = rec['pose']
    te, est = rec[TOPIC]
    common, i, j = np.intersect1d(np.round(t * 1e6), np.round(te * 1e6), return_indices=True)
    e = est[j, :4] - eta[i]
    e[:, 3] = (e[:, 3] + np.pi) % (2 * np.pi) - np.pi
    C = est[j, 4:].reshape(-1, 4, 4)
    nees = np.einsum('ni,ni->n', e, np.linalg.solve(C, e[:, :, None])[:, :, 0])
    tt = t[i] - t[0]
    keep = tt >= T0
    t_ref, eta_d = rec['setpoint']
    t_cmd, wrench = rec['cmd_wrench']
    config = run_config('case1')
    crit = criteria(t - t[0], eta, hold(t_ref, eta_d, t), hold(t_cmd, wrench, t),
                    plant_vehicle(config).limits, overshoot=True)
    m = metrics_of(rec)
    last = tt >= tt[-1] - 5.0
    sd = np.sqrt(np.einsum('nii->ni', C[last]))
    err = eta[i][last] - eta_d[-1]
    err[:, 3] = (err[:, 3] + np.pi) % (2 * np.pi) - np.pi
    return {'seed': seed, 'nees': nees[keep], 'rms': np.sqrt(np.mean(e[keep] ** 2, axis=0)),
            'settling': [m[d]['settling_s'] for d in DOFS],
            'final_true': np.array([m[d]['final_abs_error_max'] for d in DOFS]),
            'within_3sigma': bool(np.all(np.abs(err) <= 3.0 * sd)),
            'rest_rms': np.array(crit['rest_rms'])}


def render(runs: list, wall: float) -> str:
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
    settled = [r['settling'] for r in runs]
    ok_settle = sum(all(s is not None and s <= p for s, p in zip(st, PAPER)) for st in settled)
    fin = np.array([r['final_true'] for r in runs])
    ok_final = int(np.sum((fin[:, :3].max(axis=1) <= 0.15) & (fin[:, 3] <= 0.03)))
    ok_3s = sum(r['within_3sigma'] for r in runs)
    rest = np.array([r['rest_rms'] for r in runs])
    ok_rest = int(np.sum(rest.max(axis=1) <= 0.05))
    lines += [f'- The closed loop (the controller on the estimate), per seed: every DOF settled '
              f'within the paper\'s 36 / 46 / 12 / 39 s in {ok_settle} of {n}; the true final '
              f'error (its largest over the last 5 s) within 0.15 m and 0.03 rad in {ok_final} '
              f'of {n} (median x, y, z, psi: ' +
              ', '.join(f'{v:.3f}' for v in np.median(fin, axis=0)) +
              f'), and inside the estimate\'s own 3 sigma throughout those 5 s in {ok_3s}; '
              f'the commands over the last 30 s within 5 % RMS of each actuator\'s limit in '
              f'{ok_rest} of {n} (median RMS X, Z, N: ' +
              ', '.join(f'{100 * v:.1f} %' for v in np.median(rest, axis=0)) + ').',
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
    runs = []
    with Pool(a.jobs) as pool:
        for k, r in enumerate(pool.imap(one, range(a.seeds)), 1):
            runs.append(r)
            sys.stderr.write(f'\r  {k}/{a.seeds} seeds, {time.monotonic() - t0:.0f} s')
    sys.stderr.write('\n')
    block = render(runs, time.monotonic() - t0)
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
