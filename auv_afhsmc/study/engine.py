"""Where a study's tasks run: in this process, on a Dask LocalCluster, or on a user's cluster.

``scheduler`` is ``none`` (in-process, no Dask), ``local`` (a ``distributed.LocalCluster`` of
``workers`` single-threaded worker processes on this machine) or a scheduler's address
(``tcp://HOST:8786``: a cluster whose workers have this package installed, see
docs/studies.md). Every engine runs the same task, :func:`runs.run_batch`, on the same runs, so
the table is the same on each. Finished tasks are handed to ``on_done`` in the order they
finish; the caller writes them (``table.write_part``), so a killed study keeps them.
"""
from __future__ import annotations

import contextlib
import os
import time
from typing import Any, Callable, Dict, Iterator, List, Sequence, Tuple

from .runs import run_batch

Task = Tuple[int, List[Dict[str, Any]]]      # (batch index, its runs)
Done = Callable[[int, List[Dict[str, Any]]], None]
SCHEDULERS = ('none', 'local')


def default_scheduler() -> str:
    """``local`` with more than one core, else ``none``."""
    return 'local' if (os.cpu_count() or 1) > 1 else 'none'


def check_scheduler(name: str) -> str:
    """``name`` if it is an engine of this module.

    :raises ValueError: naming the accepted forms.
    """
    if name in SCHEDULERS or name.startswith(('tcp://', 'tls://', 'inproc://', 'ucx://')):
        return name
    raise ValueError(f'scheduler {name!r}: expected none, local or an address such as '
                     'tcp://HOST:8786')


#: the local workers' Dask settings:
#: - the statistical profiler off, since its sampling (every 10 ms) makes a run 5-15 % slower
#:   (56-61 ms in a worker against 54 ms, docs/studies.md);
#: - no ``MALLOC_TRIM_THRESHOLD_`` in their environment (Dask's nanny sets 65536 by default,
#:   and any value turns glibc's dynamic mmap threshold off). A run's recording arrays, a few
#:   MB, were then mapped and unmapped, and their pages faulted in again, every run: 5.0-5.5 s
#:   of system time in a 1000-run sweep against 1.2-1.4 s without it (docs/studies.md,
#:   "Speed").
LOCAL_CONFIG = {'distributed.worker.profile.enabled': False,
                'distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_': None}


def local_cluster(workers: int) -> Any:
    """A LocalCluster of ``workers`` single-threaded processes (the Python between a run's
    compiled loops holds the GIL), no dashboard, the profiler off and glibc's own memory
    thresholds (:data:`LOCAL_CONFIG`)."""
    import dask
    from dask.distributed import LocalCluster
    with dask.config.set(LOCAL_CONFIG):
        return LocalCluster(n_workers=max(1, workers), threads_per_worker=1, processes=True,
                            dashboard_address=None, silence_logs=40)


def run_tasks(tasks: Sequence[Task], laws: Sequence[str], on_done: Done,
              scheduler: str = 'none', workers: int = 1) -> Dict[str, float]:
    """Run every task and hand each one's rows to ``on_done`` as it finishes.

    :returns: the engine's timings: ``start_s`` (cluster up and connected), ``wall_s``
        (tasks submitted to the last one done) and ``tasks``.
    """
    t0 = time.perf_counter()
    check_scheduler(scheduler)
    if scheduler == 'none' or not tasks:
        t1 = time.perf_counter()
        for batch, runs in tasks:
            on_done(batch, run_batch(runs, laws))
        return {'start_s': t1 - t0, 'wall_s': time.perf_counter() - t1, 'tasks': len(tasks)}
    from dask.distributed import as_completed
    with _client(scheduler, workers) as client:
        t1 = time.perf_counter()
        futures = {client.submit(run_batch, runs, list(laws), key=f'auv-afhsmc-batch-{b}',
                                 pure=False): b for b, runs in tasks}
        for fut in as_completed(futures):
            on_done(futures[fut], fut.result())
            fut.release()
        wall = time.perf_counter() - t1
    return {'start_s': t1 - t0, 'wall_s': wall, 'tasks': len(tasks)}


#: a Dask worker's periodic callbacks of its statistical profiler
PROFILER_CALLBACKS = ('profile', 'profile-cycle')


def worker_profiler(dask_worker: Any, on: bool) -> bool:
    """Start (``on``) or stop a Dask worker's statistical profiler; returns whether it was
    running. ``Client.run`` calls it on each worker (it passes ``dask_worker``)."""
    callbacks = [dask_worker.periodic_callbacks.get(k) for k in PROFILER_CALLBACKS]
    was = any(pc is not None and pc.is_running() for pc in callbacks)
    for pc in callbacks:
        if pc is not None:
            pc.start() if on else pc.stop()
    return was


@contextlib.contextmanager
def _client(scheduler: str, workers: int) -> Iterator[Any]:
    """A Dask client of ``scheduler`` (``local``: a :func:`local_cluster` of ``workers``, shut
    down with the client).

    A user's cluster keeps its workers' settings, so their profiler is stopped here for the
    study (:data:`LOCAL_CONFIG`) and started again afterwards on the workers where it ran.
    """
    from dask.distributed import Client
    cluster = local_cluster(workers) if scheduler == 'local' else None
    client = Client(cluster if cluster is not None else scheduler, timeout=30)
    profiled: List[str] = []
    try:
        if cluster is None:
            ran = client.run(worker_profiler, on=False)
            profiled = [addr for addr, was in ran.items() if was]
        yield client
    finally:
        if profiled:
            with contextlib.suppress(Exception):      # a worker may have left meanwhile
                client.run(worker_profiler, on=True, workers=profiled)
        client.close()
        if cluster is not None:
            cluster.close()


def task_overhead(scheduler: str = 'local', workers: int = 2, n: int = 200) -> float:
    """The engine's cost of one task [s]: the wall time of ``n`` empty tasks, per task, times
    the workers (the share of a worker's time a task costs beside its runs)."""
    if scheduler == 'none':
        return 0.0
    from dask.distributed import wait
    with _client(scheduler, workers) as client:
        wait(client.map(len, [[i] for i in range(20)], pure=False))     # workers warm
        t0 = time.perf_counter()
        wait(client.map(run_batch, [[] for _ in range(n)], [[]] * n, pure=False))
        return (time.perf_counter() - t0) / n * workers
