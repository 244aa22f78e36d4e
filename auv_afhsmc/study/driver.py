"""A whole study: split into tasks, skip what an earlier attempt finished, run, write.

:func:`run_study` is what ``auv-afhsmc sweep`` does: the study's runs in batches (the engine's
tasks), the batches already in the output folder skipped (a resume), the rest run on the
chosen engine with a progress bar, each finished batch written as its part, then the table,
the summary and the plots.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import pyarrow as pa

from . import engine, table
from .spec import batches, Study

#: wall time of one run per simulated second and law on this machine [s/s], for sizing tasks
RUN_COST = 7e-4
#: the work a task is sized to [s]: the engine's ~2-5 ms per task stays under 1 % of it
TASK_WORK = 0.5


def batch_size(study: Study) -> int:
    """Runs per task: about :data:`TASK_WORK` of work, and at least 8 tasks per study (so two
    workers share it); it depends on the study alone, so a resume finds the same batches."""
    per_run = RUN_COST * study.duration * len(study.laws)
    return max(1, min(math.ceil(TASK_WORK / per_run), math.ceil(study.n_runs / 8)))


@dataclass
class StudyResult:
    """What :func:`run_study` did."""

    table: pa.Table
    out: str
    runs_done_before: int           # runs found finished in ``out`` (a resume)
    runs_run: int                   # runs run by this call
    tasks: int
    batch_size: int
    timings: Dict[str, float] = field(default_factory=dict)
    files: List[str] = field(default_factory=list)


def run_study(study: Study, out: str, scheduler: str = 'none', workers: int = 1,
              size: Optional[int] = None, progress: bool = True, csv: bool = False,
              fresh: bool = False, outputs: bool = True) -> StudyResult:
    """Run ``study`` into the folder ``out`` (``table``'s layout) on ``scheduler``.

    :param size: runs per task (default :func:`batch_size`).
    :param outputs: write ``results.parquet``, the plots (and ``results.csv`` with ``csv``).
    :raises StudyError: when ``out`` holds another study's parts.
    """
    t0 = time.perf_counter()
    size = size or batch_size(study)
    done = table.prepare(out, study, size, fresh)
    groups = batches(range(study.n_runs), size)
    todo = [(b, [study.run(i) for i in idx]) for b, idx in enumerate(groups) if b not in done]
    before = sum(len(groups[b]) for b in done if b < len(groups))
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=study.n_runs * len(study.laws), initial=before * len(study.laws),
                   unit='run', desc=study.name, file=sys.stderr, dynamic_ncols=True)

    preload: List[object] = []

    def finished(batch: int, rows: List[dict]) -> None:
        if outputs and not preload:       # the engine is up: matplotlib meanwhile
            preload.append(table.preload_plots())
        table.write_part(out, batch, rows)
        if bar is not None:
            bar.update(len(rows))
    try:
        timings = engine.run_tasks(todo, study.laws, finished, scheduler, workers)
    finally:
        if bar is not None:
            bar.close()
    result = table.collect(out, range(len(groups)))
    files: List[str] = []
    if outputs:
        files = table.write_results(out, result, csv) + table.plots(result, out)
    timings['total_s'] = time.perf_counter() - t0
    return StudyResult(table=result, out=out, runs_done_before=before,
                       runs_run=sum(len(r) for _, r in todo), tasks=len(todo),
                       batch_size=size, timings=timings, files=files)
