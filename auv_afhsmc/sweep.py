"""``auv-afhsmc sweep``: a Monte-Carlo study of case 1 with perturbed vehicle, current and target.

Each run draws, from one seed, a plant vehicle off the controller's nominal model (mass, yaw
inertia, added mass and damping each scaled by U(1 - p, 1 + p)), a steady current (speed
U(0, c_max) towards a uniform direction), and a set-point around case 1 (x, y +- 2 m,
z +- 1 m, psi +- 0.2 rad). With ``--family`` each run draws instead a vehicle of the envelope of
``shared/design/vehicles.md`` (``core/family.py``: plant and nominal model alike) and a
set-point within 30 m with any heading and a depth of 1-10 m. Every law runs the same draws.
The runs go to worker processes, with a progress bar. The result is a CSV table, one row per
(run, law), with settling time, overshoot and final error per DOF and whether vehicles.md's
criteria hold (``metrics.criteria``), and histogram PNGs per law. The core only, no ROS.
"""
from __future__ import annotations

import argparse
import csv
import math
import multiprocessing
import os
import sys
import time
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np

from . import argtypes

from .core.config import plant_vehicle, run_config
from .core.family import as_overrides, random_setpoint, random_vehicle
from .core.metrics import criteria, DOFS, run_metrics
from .core.simulation import simulate
from .core.trajectory import CASE1

#: vehicle parameters scaled by the draw (name, nominal value)
PERTURBED = (('m', 18.5), ('I_z', 1.57), ('Y_v_dot', -0.85), ('N_r_dot', -2.15),
             ('X_u', 6.53), ('Y_v', 0.08), ('N_r', -12.32))


def draw(seed: int, index: int, spread: float, current_max: float,
         family: bool = False) -> Dict[str, Any]:
    """The perturbations of run ``index`` (the same for every law); with ``family``, a vehicle
    of the envelope and a set-point within 30 m."""
    rng = np.random.default_rng([seed, index])
    if family:
        over = as_overrides(random_vehicle(rng))
        target = random_setpoint(rng)
        over['plant'].update({'current.speed': float(rng.uniform(0, current_max)),
                              'current.direction': float(rng.uniform(-math.pi, math.pi))})
        over['trajectory'] = {'case': 'setpoint', 'setpoint': target}
        return over
    vehicle = {f'vehicle.{k}': v * float(rng.uniform(1 - spread, 1 + spread))
               for k, v in PERTURBED}
    target = [CASE1[0] + rng.uniform(-2, 2), CASE1[1] + rng.uniform(-2, 2),
              CASE1[2] + rng.uniform(-1, 1), CASE1[3] + rng.uniform(-0.2, 0.2)]
    return {'plant': dict(vehicle, **{'current.speed': float(rng.uniform(0, current_max)),
                                      'current.direction': float(rng.uniform(-math.pi,
                                                                             math.pi))}),
            'trajectory': {'case': 'setpoint', 'setpoint': [float(v) for v in target]}}


def one(job: Tuple[int, str, Dict[str, Any], float]) -> Dict[str, Any]:
    """Run one (index, law, draw, duration) and measure it."""
    index, law, d, duration = job
    over = {'plant': d['plant'], 'trajectory': d['trajectory'],
            'controller': dict(d.get('controller', {}), law=law)}
    cfg = run_config('case1', overrides=over)
    r = simulate(cfg, duration)
    m = run_metrics(r.t, r.eta, r.t, r.eta_d, r.t, r.wrench)
    c = criteria(r.t, r.eta, r.eta_d, r.wrench, plant_vehicle(cfg).limits)
    row: Dict[str, Any] = {'run': index, 'law': law,
                           'current_speed': d['plant']['current.speed'],
                           'mass': d['plant']['vehicle.m'], 'criteria_ok': int(c['ok']),
                           'rest_rms_max': max(c['rest_rms'])}
    for dof in DOFS:
        row[f'settle_{dof}'] = m[dof]['settling_s']
        row[f'overshoot_{dof}'] = m[dof]['overshoot_pct']
        row[f'final_{dof}'] = m[dof]['final_error']
        row[f'final_max_{dof}'] = m[dof]['final_abs_error_max']
    row['chattering'] = m.get('chattering_total_per_s')
    return row


def run_sweep(runs: int, laws: Sequence[str], seed: int = 0, duration: float = 120.0,
              workers: int = 2, spread: float = 0.2, current_max: float = 0.2,
              progress: bool = True, family: bool = False) -> List[Dict[str, Any]]:
    """All rows of the study (see the module docstring)."""
    jobs = [(i, law, draw(seed, i, spread, current_max, family), duration)
            for i in range(runs) for law in laws]
    rows: List[Dict[str, Any]] = []
    start = time.monotonic()
    ctx = multiprocessing.get_context('spawn')
    shown = 0.0
    with ctx.Pool(max(1, workers)) as pool:
        for k, row in enumerate(pool.imap_unordered(one, jobs, chunksize=4), 1):
            rows.append(row)
            if progress and (k == len(jobs) or time.monotonic() - shown > 0.1):
                shown = time.monotonic()
                frac = k / len(jobs)
                sys.stderr.write(f'\r  [{"#" * int(30 * frac):<30}] {k}/{len(jobs)} runs, '
                                 f'{time.monotonic() - start:5.1f} s')
                sys.stderr.flush()
    if progress:
        sys.stderr.write('\n')
    rows.sort(key=lambda r: (r['run'], r['law']))
    return rows


def write_csv(rows: List[Dict[str, Any]], path: str) -> None:
    """The table, one row per (run, law); a run that never settled has an empty cell."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, 'w', newline='') as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: ('' if v is None else v) for k, v in r.items()})


def histograms(rows: List[Dict[str, Any]], out_dir: str) -> List[str]:
    """Settling time, overshoot and final-error histograms per law (PNG)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    laws = sorted({r['law'] for r in rows})
    files = []
    for what, unit in (('settle', 's'), ('overshoot', '%'), ('final', 'm or rad')):
        fig, axes = plt.subplots(1, 4, figsize=(14, 3.4))
        for ax, dof in zip(axes, DOFS):
            for law in laws:
                vals = [r[f'{what}_{dof}'] for r in rows if r['law'] == law]
                vals = [abs(v) if what == 'final' else v for v in vals if v is not None]
                if vals:
                    ax.hist(vals, bins=20, alpha=0.5, label=law)
            ax.set_title(f'{what} {dof} [{unit}]')
            ax.grid(True, alpha=0.3)
        labelled = [ax for ax in axes if ax.get_legend_handles_labels()[0]]
        if labelled:                       # a DOF that never settled has no bars
            labelled[0].legend()
        fig.tight_layout()
        f = os.path.join(out_dir, f'sweep_{what}.png')
        fig.savefig(f, dpi=90)
        plt.close(fig)
        files.append(f)
    return files


def summary(rows: List[Dict[str, Any]]) -> str:
    """Per law: share of runs that reached the target, median settling times."""
    lines = []
    for law in sorted({r['law'] for r in rows}):
        mine = [r for r in rows if r['law'] == law]
        # within the tolerance over the whole of the run's last seconds, not on average
        at = [r for r in mine if r['final_max_x'] <= 0.05 and r['final_max_y'] <= 0.05
              and r['final_max_z'] <= 0.02]
        ok = sum(1 for r in at if r['final_max_psi'] <= 0.02)
        med = {d: np.median([r[f'settle_{d}'] for r in mine if r[f'settle_{d}'] is not None]
                            or [np.nan]) for d in DOFS}
        # in a current the heading turns with the flow (docs/model.md item 4): the position
        # alone is the share that held
        crit = sum(r['criteria_ok'] for r in mine)
        lines.append(f'{law}: {ok}/{len(mine)} runs within the final tolerance, {len(at)} in '
                     f'position, {crit} meet every criterion of vehicles.md; median settling '
                     + ', '.join(f'{d} {v:.1f} s' for d, v in med.items()))
    return '\n'.join(lines)


def cmd_sweep(a: argparse.Namespace) -> int:
    t0 = time.monotonic()
    laws = [x for x in a.laws.split(',') if x]
    rows = run_sweep(a.runs, laws, a.seed, a.duration, a.workers, a.spread, a.current_max,
                     family=a.family)
    os.makedirs(a.out, exist_ok=True)
    table = os.path.join(a.out, 'sweep.csv')
    write_csv(rows, table)
    pngs = histograms(rows, a.out)
    print(summary(rows))
    print(f'sweep: {len(rows)} runs in {time.monotonic() - t0:.1f} s; table {table}; '
          f'plots {", ".join(os.path.basename(p) for p in pngs)}')
    return 0


def add_parser(sub: Any) -> None:
    """The ``sweep`` sub-command of ``auv-afhsmc``."""
    p = sub.add_parser('sweep', help='Monte-Carlo study of case 1 (perturbed vehicle, current, '
                       'set-point) with a CSV table and histograms')
    p.add_argument('--runs', type=argtypes.count(1), default=20,
                   help='draws (each run by every law)')
    p.add_argument('--laws', default='afhsmc,hsmc', help='comma-separated laws')
    p.add_argument('--seed', type=argtypes.count(0), default=0)
    p.add_argument('--duration', type=argtypes.positive, default=120.0,
                   help='simulated seconds per run')
    p.add_argument('--workers', type=argtypes.count(1), default=os.cpu_count() or 1)
    p.add_argument('--spread', type=argtypes.non_negative, default=0.2,
                   help='relative spread of the vehicle parameters')
    p.add_argument('--current-max', type=argtypes.non_negative, default=0.2,
                   help='largest current [m/s]')
    p.add_argument('--family', action='store_true',
                   help='each run a vehicle of the envelope (core/family.py) and a set-point '
                   'within 30 m, instead of the Table 3 vehicle perturbed around case 1 (use '
                   '--current-max 0 and --duration 180 for vehicles.md\'s calm-water criteria)')
    p.add_argument('--out', default=os.path.join('runs', 'sweep'))
    p.set_defaults(func=cmd_sweep)
