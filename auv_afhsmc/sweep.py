"""``auv-afhsmc sweep``: a study of many closed-loop runs, on Dask or in-process, into Parquet.

``sweep STUDY.yaml`` runs a study file (``auv_afhsmc/study/spec.py``, docs/studies.md):
vehicles, set-points, currents, waves and laws as factors, a factorial or random design, a
seed. Without a file the flags are the shorthand of earlier versions: ``--runs`` random
draws of the Table 3 vehicle perturbed by ``--spread`` (mass, yaw inertia, added mass and
damping each scaled by U(1 - p, 1 + p)) with a current up to ``--current-max`` and a
set-point around case 1, or with ``--family`` an envelope vehicle of vehicles.md and a
set-point within 30 m. Every law runs the same draws. The result is a Parquet table, one row
per (run, law), with every metric and whether vehicles.md's criteria hold, plus histograms
and a per-law, per-vehicle summary (PNG). A study killed and restarted with the same ``--out``
resumes. The core only, no ROS.
"""
from __future__ import annotations

import argparse
import os
from typing import Any, Dict, List, Sequence

from . import argtypes
from .study import driver, engine, spec, table


def run_sweep(runs: int, laws: Sequence[str], seed: int = 0, duration: float = 120.0,
              workers: int = 2, spread: float = 0.2, current_max: float = 0.2,
              progress: bool = True, family: bool = False, out: str = '',
              scheduler: str = '') -> List[Dict[str, Any]]:
    """The rows of the shorthand study (module docstring), sorted by (run, law); into a
    temporary folder unless ``out`` is given."""
    import tempfile
    study = spec.shorthand(runs, laws, seed, duration, spread, current_max, family)
    scheduler = scheduler or ('local' if workers > 1 else 'none')
    with tempfile.TemporaryDirectory() as tmp:
        res = driver.run_study(study, out or tmp, scheduler, workers, progress=progress,
                               fresh=not out, outputs=False)
        return res.table.to_pylist()


def _study(a: argparse.Namespace) -> spec.Study:
    given = {k: getattr(a, k) for k in ('runs', 'seed', 'duration') if getattr(a, k) is not None}
    if a.laws is not None:
        given['laws'] = [x for x in a.laws.split(',') if x]
    if a.study:
        if a.family or a.spread is not None or a.current_max is not None:
            raise spec.StudyError('--family, --spread and --current-max are the shorthand '
                                  'without a study file; set them in the file')
        return spec.load(a.study, given)
    return spec.shorthand(given.get('runs', 20), given.get('laws', ['afhsmc', 'hsmc']),
                          given.get('seed', 0), given.get('duration', 120.0),
                          0.2 if a.spread is None else a.spread,
                          0.2 if a.current_max is None else a.current_max, a.family)


def cmd_sweep(a: argparse.Namespace) -> int:
    try:
        study = _study(a)
        res = driver.run_study(study, a.out, a.scheduler, a.workers, a.batch,
                               progress=not a.no_progress, csv=a.csv, fresh=a.fresh)
    except (spec.StudyError, ValueError) as exc:
        print(f'sweep: {exc}')
        return 2
    print(table.summary(res.table))
    t = res.timings
    resumed = (f'; {res.runs_done_before} runs were done already (resumed)'
               if res.runs_done_before else '')
    print(f'sweep: {res.table.num_rows} rows ({study.n_runs} runs x {len(study.laws)} laws) in '
          f'{t["total_s"]:.1f} s on {a.scheduler} ({res.tasks} tasks of {res.batch_size} runs, '
          f'engine start {t["start_s"]:.1f} s){resumed}; table '
          f'{os.path.join(a.out, "results.parquet")}; plots '
          f'{", ".join(os.path.basename(p) for p in res.files if p.endswith(".png"))}')
    return 0


def _scheduler(text: str) -> str:
    try:
        return engine.check_scheduler(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_parser(sub: Any) -> None:
    """The ``sweep`` sub-command of ``auv-afhsmc``."""
    p = sub.add_parser('sweep', help='a study of many runs (a study file, or the shorthand '
                       'flags) on Dask or in-process, into a Parquet table and plots')
    p.add_argument('study', nargs='?', default=None,
                   help='a study file (docs/studies.md); without it the flags below say it')
    p.add_argument('--runs', type=argtypes.count(1), default=None,
                   help='random draws (default 20; each run by every law)')
    p.add_argument('--laws', default=None,
                   help='comma-separated laws (default afhsmc,hsmc)')
    p.add_argument('--seed', type=argtypes.count(0), default=None)
    p.add_argument('--duration', type=argtypes.positive, default=None,
                   help='simulated seconds per run (default 120)')
    p.add_argument('--spread', type=argtypes.non_negative, default=None,
                   help='relative spread of the vehicle parameters (default 0.2)')
    p.add_argument('--current-max', type=argtypes.non_negative, default=None,
                   help='largest current [m/s] (default 0.2)')
    p.add_argument('--family', action='store_true',
                   help='each run a vehicle of the envelope (core/family.py) and a set-point '
                   'within 30 m, instead of the Table 3 vehicle perturbed around case 1 (use '
                   '--current-max 0 and --duration 180 for vehicles.md\'s calm-water criteria)')
    p.add_argument('--scheduler', type=_scheduler, default=engine.default_scheduler(),
                   help='none (in-process), local (a Dask LocalCluster of --workers '
                   'processes; the default with more than one core) or a Dask scheduler '
                   'address tcp://HOST:8786')
    p.add_argument('--workers', type=argtypes.count(1), default=os.cpu_count() or 1,
                   help='worker processes of the local cluster')
    p.add_argument('--batch', type=argtypes.count(1), default=None,
                   help='runs per task (default: about 0.5 s of work, at least 8 tasks)')
    p.add_argument('--out', default=os.path.join('runs', 'sweep'),
                   help='output folder; a restart with the same one resumes')
    p.add_argument('--csv', action='store_true', help='also write results.csv')
    p.add_argument('--fresh', action='store_true',
                   help='discard the parts of an earlier study in --out')
    p.add_argument('--no-progress', action='store_true', help='no progress bar')
    p.set_defaults(func=cmd_sweep)
