"""A study's results on disk: Parquet parts per finished task, resumable, then one table.

Layout of an output folder::

    OUT/study.json          the study's settings and fingerprint (a resume must match it)
    OUT/parts/batch-NNNNNN.parquet   the rows of one finished task, written atomically
    OUT/results.parquet     every row, sorted by (run, law); ``results.csv`` on request
    OUT/*.png               histograms and per-law / per-vehicle summaries

A task's part is written whole to a temporary name and renamed, so a study killed at any
instant leaves only complete parts; a restart with the same output reads them and runs only
the batches that have none.
"""
from __future__ import annotations

import json
import os
import threading
from typing import Any, Dict, Iterable, List, Sequence, Set

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from ..core.metrics import DOFS
from .runs import AXES, COLUMNS
from .spec import Study, StudyError

_TYPES = {'int64': pa.int64(), 'float64': pa.float64(), 'string': pa.string(),
          'bool': pa.bool_()}
#: the Parquet schema of a study's rows, with each column's meaning as its metadata
SCHEMA = pa.schema([pa.field(n, _TYPES[t], nullable=True, metadata={'doc': d})
                    for n, t, d in COLUMNS])
PARTS = 'parts'


def part_path(out: str, batch: int) -> str:
    """Where task ``batch``'s rows go."""
    return os.path.join(out, PARTS, f'batch-{batch:06d}.parquet')


def prepare(out: str, study: Study, batch_size: int, fresh: bool = False) -> Set[int]:
    """Make ``out`` ready for ``study``; the batches already done there (a resume).

    :raises StudyError: when ``out`` holds another study's parts (unless ``fresh``, which
        removes them).
    """
    os.makedirs(os.path.join(out, PARTS), exist_ok=True)
    meta_path = os.path.join(out, 'study.json')
    meta = {'fingerprint': study.fingerprint(), 'batch_size': batch_size,
            'runs': study.n_runs, 'laws': study.laws, 'study': study.spec}
    if os.path.exists(meta_path) and not fresh:
        try:
            with open(meta_path) as fh:
                old = json.load(fh)
        except (OSError, ValueError):
            old = {}
        mine = (meta['fingerprint'], batch_size)
        if (old.get('fingerprint'), old.get('batch_size')) != mine:
            raise StudyError(f'{out} holds the parts of another study or batch size '
                             f'(fingerprint {old.get("fingerprint")}, batch '
                             f'{old.get("batch_size")}); use another --out or --fresh')
    elif fresh:
        for name in os.listdir(os.path.join(out, PARTS)):
            os.remove(os.path.join(out, PARTS, name))
    tmp = meta_path + '.tmp'
    with open(tmp, 'w') as fh:
        json.dump(meta, fh, indent=1, sort_keys=True, default=str)
    os.replace(tmp, meta_path)
    return done_batches(out)


def done_batches(out: str) -> Set[int]:
    """The batches whose part is on disk and readable (a torn one is removed, run again)."""
    done: Set[int] = set()
    folder = os.path.join(out, PARTS)
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name)
        if name.endswith('.tmp'):
            os.remove(path)
            continue
        if not (name.startswith('batch-') and name.endswith('.parquet')):
            continue
        try:
            pq.read_metadata(path)
        except (OSError, pa.ArrowInvalid):
            os.remove(path)
            continue
        done.add(int(name[len('batch-'):-len('.parquet')]))
    return done


def as_table(rows: Sequence[Dict[str, Any]]) -> pa.Table:
    """Rows as a table of :data:`SCHEMA`, sorted by (run, law)."""
    rows = sorted(rows, key=lambda r: (r['run'], r['law']))
    return pa.Table.from_pylist(list(rows), schema=SCHEMA)


def write_part(out: str, batch: int, rows: Sequence[Dict[str, Any]]) -> None:
    """Task ``batch``'s rows, atomically (temporary file, then rename)."""
    path = part_path(out, batch)
    tmp = path + '.tmp'
    pq.write_table(as_table(rows), tmp)
    os.replace(tmp, path)


def collect(out: str, batches: Iterable[int]) -> pa.Table:
    """The rows of ``batches``' parts as one table sorted by (run, law)."""
    tables = [pq.read_table(part_path(out, b), schema=SCHEMA) for b in sorted(batches)]
    t = pa.concat_tables(tables) if tables else SCHEMA.empty_table()
    return t.sort_by([('run', 'ascending'), ('law', 'ascending')])


def write_results(out: str, table: pa.Table, csv: bool = False) -> List[str]:
    """``results.parquet`` (and ``results.csv``) in ``out``; the paths written."""
    paths = [os.path.join(out, 'results.parquet')]
    pq.write_table(table, paths[0] + '.tmp')
    os.replace(paths[0] + '.tmp', paths[0])
    if csv:
        paths.append(os.path.join(out, 'results.csv'))
        pacsv.write_csv(table, paths[1])
    return paths


def summary(table: pa.Table) -> str:
    """Per law: runs within the final tolerance, meeting every criterion, median settling."""
    rows = table.to_pylist()
    lines = []
    for law in sorted({r['law'] for r in rows}):
        mine = [r for r in rows if r['law'] == law]
        at = [r for r in mine if r['final_max_x'] is not None and r['final_max_x'] <= 0.05
              and r['final_max_y'] <= 0.05 and r['final_max_z'] <= 0.02]
        ok = sum(1 for r in at if r['final_max_psi'] <= 0.02)
        med = {d: np.median([r[f'settle_{d}'] for r in mine if r[f'settle_{d}'] is not None]
                            or [np.nan]) for d in DOFS}
        crit = sum(bool(r['criteria_ok']) for r in mine)
        lines.append(f'{law}: {ok}/{len(mine)} runs within the final tolerance, {len(at)} in '
                     f'position, {crit} meet every criterion of vehicles.md; median settling '
                     + ', '.join(f'{d} {v:.1f} s' for d, v in med.items()))
    return '\n'.join(lines)


def _pyplot() -> Any:
    """matplotlib's pyplot on the Agg backend (no display)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def preload_plots() -> threading.Thread:
    """Import matplotlib in a thread while the study's tasks run: the import is about 1 s of
    the end of a study (docs/studies.md, "Speed"), and the process only waits on its workers
    meanwhile. :func:`plots` then finds it imported (or waits for the import to finish)."""
    thread = threading.Thread(target=_pyplot, name='preload-matplotlib', daemon=True)
    thread.start()
    return thread


def plots(table: pa.Table, out: str) -> List[str]:
    """Histograms per law (settling, overshoot, final error, commands at rest) and the share
    meeting vehicles.md's criteria per law and vehicle (PNG); the paths written."""
    plt = _pyplot()
    rows = table.to_pylist()
    laws = sorted({r['law'] for r in rows})
    files = []
    panels = {'settle': [(f'settle_{d}', f'settle {d} [s]') for d in DOFS],
              'overshoot': [(f'overshoot_{d}', f'overshoot {d} [%]') for d in DOFS],
              'final': [(f'final_{d}', f'|final| {d} [m or rad]') for d in DOFS],
              'rest': [(f'rest_rms_{a}', f'rest RMS {a} [share]') for a in AXES]
              + [('chattering', 'chattering [N/s]')]}
    for what, cols in panels.items():
        fig, axes = plt.subplots(1, len(cols), figsize=(3.5 * len(cols), 3.4))
        for ax, (col, title) in zip(axes, cols):
            for law in laws:
                vals = [abs(r[col]) for r in rows if r['law'] == law and r[col] is not None]
                if vals:
                    ax.hist(vals, bins=20, alpha=0.5, label=law, histtype='stepfilled')
            ax.set_title(title)
            ax.grid(True, alpha=0.3)
        labelled = [ax for ax in axes if ax.get_legend_handles_labels()[0]]
        if labelled:                       # a DOF that never settled has no bars
            labelled[0].legend()
        fig.tight_layout()
        f = os.path.join(out, f'sweep_{what}.png')
        fig.savefig(f, dpi=90)
        plt.close(fig)
        files.append(f)
    vehicles = sorted({r['vehicle'] for r in rows})
    groups = vehicles if len(vehicles) <= 12 else ['all']
    fig, ax = plt.subplots(figsize=(max(5.0, 1.0 + 0.8 * len(groups) * len(laws)), 3.6))
    width = 0.8 / max(1, len(laws))
    for k, law in enumerate(laws):
        share = []
        for g in groups:
            mine = [r for r in rows if r['law'] == law and (g == 'all' or r['vehicle'] == g)]
            share.append(100.0 * sum(bool(r['criteria_ok']) for r in mine) / max(1, len(mine)))
        ax.bar(np.arange(len(groups)) + k * width, share, width, label=law)
    ax.set_xticks(np.arange(len(groups)) + 0.4 - width / 2)
    ax.set_xticklabels(groups, rotation=30, ha='right')
    ax.set_ylabel('runs meeting vehicles.md [%]')
    ax.set_ylim(0, 100)
    ax.legend()
    ax.grid(True, axis='y', alpha=0.3)
    fig.tight_layout()
    f = os.path.join(out, 'sweep_criteria.png')
    fig.savefig(f, dpi=90)
    plt.close(fig)
    files.append(f)
    return files
