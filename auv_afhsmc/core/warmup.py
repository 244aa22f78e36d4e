"""Compile (or load from the cache) every kernel once: ``python -m auv_afhsmc.core.warmup``.

``make venv`` runs it, so no node pays the compile time at start-up. It runs a short closed
loop of each kind (a sliding law and the PID, with and without a per-step hook), which is why
it lies in the core's top layer, beside the simulation, and not in :mod:`.jit` at the bottom.
"""
from __future__ import annotations

import time

from .jit import cache_dir, ENABLED, prune_caches


def warm() -> float:
    """Compile (or load from the cache) every kernel by running a short closed loop of every
    law, compiled and stepped from Python, and measuring it [s] (the imports counted)."""
    t0 = time.perf_counter()
    from .config import run_config
    from .laws import LAWS
    from .metrics import run_metrics
    from .simulation import simulate
    for law in LAWS:
        r = simulate(run_config('case1', overrides={'controller': {'law': law}}), 0.05)
        simulate(run_config('case1', overrides={'controller': {'law': law}}), 0.05,
                 hook=lambda rec: None)
    run_metrics(r.t, r.eta, r.t, r.eta_d, r.t, r.wrench)
    return time.perf_counter() - t0


if __name__ == '__main__':
    where = f', cache {cache_dir()}' if ENABLED else ''
    print(f'kernels ready ({"numba" if ENABLED else "pure Python"}) in {warm():.1f} s{where}')
    if ENABLED:
        old = prune_caches()
        if old:
            print(f'removed {len(old)} cache(s) of earlier sources')
