"""Compilation of the numeric kernels with numba, when it is there.

The kernels (``*_kernel`` functions of the core modules) are plain Python on numpy arrays and
floats, written in the subset numba compiles. :func:`njit` compiles them (cached on disk next
to the sources, so a process after the first loads them in milliseconds); without numba, or
with ``AUV_AFHSMC_JIT=0`` in the environment, the same functions run as ordinary Python, only
slower. The classes of the core (``Plant``, the control laws, the guidance) are thin wrappers
around these kernels, so the headless simulator, its compiled loop and the ROS nodes all run
the same code.

``python -m auv_afhsmc.core.jit`` compiles every kernel once (``make venv`` does it), so no
node pays the compile time at start-up.
"""
from __future__ import annotations

import os
from typing import Any, Callable

ENABLED = os.environ.get('AUV_AFHSMC_JIT', '1') != '0'
try:
    if not ENABLED:
        raise ImportError('disabled by AUV_AFHSMC_JIT=0')
    import numba
except ImportError:                         # pragma: no cover - depends on the install
    numba = None
    ENABLED = False


def njit(func: Callable[..., Any]) -> Callable[..., Any]:
    """Compile ``func`` in nopython mode (cached), or return it unchanged without numba."""
    if numba is None:
        return func
    return numba.njit(cache=True, nogil=True)(func)


def warm() -> float:
    """Compile (or load from the cache) every kernel by running a short closed loop [s]."""
    import time

    from .config import run_config
    from .simulation import simulate
    t0 = time.perf_counter()
    for law in ('afhsmc', 'pid'):
        simulate(run_config('case1', overrides={'controller': {'law': law}}), 0.05)
        simulate(run_config('case1', overrides={'controller': {'law': law}}), 0.05,
                 hook=lambda rec: None)
    return time.perf_counter() - t0


if __name__ == '__main__':
    print(f'kernels ready ({"numba" if ENABLED else "pure Python"}) in {warm():.1f} s')
