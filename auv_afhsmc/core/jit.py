"""Compilation of the numeric kernels with numba, when it is there.

The kernels (``*_kernel`` functions of the core modules) are plain Python on numpy arrays and
floats, written in the subset numba compiles. :func:`njit` compiles them (cached on disk next
to the sources, so a process after the first loads them in milliseconds); without numba, or
with ``AUV_AFHSMC_JIT=0`` in the environment, the same functions run as ordinary Python, only
slower. The classes of the core (``Plant``, the control laws, the guidance) are thin wrappers
around these kernels, so the headless simulator, its compiled loop and the ROS nodes all run
the same code.

``python -m auv_afhsmc.core.warmup`` compiles every kernel once (``make venv`` does it), so no
node pays the compile time at start-up; it lies in the top layer of the core, since it runs
a closed loop, and this module stays at the bottom.

The cache. numba keys a cached function on its own source file only, so a kernel that calls a
kernel of another module (the loop calls the law, the law the guidance) would keep the old
callee after an edit of that module. Our kernels are therefore cached in a directory named by
a digest of every source file of the core (:func:`cache_dir`): any edit starts a fresh cache.

Reference counts. numba counts the references to every array a compiled function holds, its
arguments and the views it takes, with an atomic increment and decrement, about 7 ns each
here. A period of the compiled loop made about 280 of them, some 45 % of its time (measured
2026-12-25, ``docs/studies.md``). A kernel that allocates nothing and returns no new array
needs no counts: :func:`njit` compiles it without numba's runtime (its ``_nrt`` option,
:func:`_runtime`), and its callers keep their arrays alive across the call as before. A
kernel that does allocate says so (``@njit(allocates=True)``); one that does but does not
say so fails to compile with numba's "NRT required but not enabled", which the warm-up of
``make venv`` and the tests would show.
"""
from __future__ import annotations

import functools
import hashlib
import os
import shutil
from typing import Any, Callable, List, Optional

ENABLED = os.environ.get('AUV_AFHSMC_JIT', '1') != '0'
try:
    if not ENABLED:
        raise ImportError('disabled by AUV_AFHSMC_JIT=0')
    import numba
except ImportError:                         # pragma: no cover - depends on the install
    numba = None
    ENABLED = False


_CACHE_DIR: Optional[str] = None


def cache_dir() -> str:
    """Where the kernels are cached: ``core/__pycache__/numba-<digest of the core's sources>``,
    or the same name under ``~/.cache/auv_afhsmc`` when the package's directory is read-only."""
    global _CACHE_DIR
    if _CACHE_DIR is None:
        here = os.path.dirname(os.path.abspath(__file__))
        digest = hashlib.sha256()
        # every source of the core, its subpackages too (guidance/): a kernel compiled
        # against an old callee must not be reused
        for root, dirs, names in os.walk(here):
            dirs[:] = sorted(d for d in dirs if d != '__pycache__')
            for name in sorted(names):
                if name.endswith('.py'):
                    rel = os.path.relpath(os.path.join(root, name), here)
                    with open(os.path.join(root, name), 'rb') as fh:
                        digest.update(rel.encode() + b'\0' + fh.read())
        leaf = f'numba-{digest.hexdigest()[:16]}'
        base = os.path.join(here, '__pycache__')
        try:
            os.makedirs(base, exist_ok=True)
            writable = os.access(base, os.W_OK)
        except OSError:
            writable = False
        if not writable:
            base = os.path.join(os.path.expanduser('~'), '.cache', 'auv_afhsmc')
        _CACHE_DIR = os.path.join(base, leaf)
    return _CACHE_DIR


def prune_caches(keep: int = 2) -> List[str]:
    """Remove the caches of other digests beside :func:`cache_dir` but the ``keep`` newest
    (every edit of the core leaves one behind, some megabytes each); returns what it removed."""
    here = cache_dir()
    base = os.path.dirname(here)
    try:
        others = [os.path.join(base, n) for n in os.listdir(base)
                  if n.startswith('numba-') and os.path.join(base, n) != here]
    except OSError:
        return []
    others.sort(key=os.path.getmtime, reverse=True)
    removed = others[max(0, keep):]
    for path in removed:
        shutil.rmtree(path, ignore_errors=True)
    return removed


def njit(func: Optional[Callable[..., Any]] = None, *, allocates: bool = False) -> Any:
    """Compile ``func`` in nopython mode (cached in :func:`cache_dir`), or return it unchanged
    without numba. ``@njit`` for a kernel that allocates no array (compiled without reference
    counts, module docstring), ``@njit(allocates=True)`` for one that does."""
    if func is None:
        return functools.partial(njit, allocates=allocates)
    return func if numba is None else _compile(func, allocates=allocates)


def _compile(func: Callable[..., Any], *sig: Any, allocates: bool = False) -> Any:
    """numba.njit of ``func`` (for ``sig`` alone when given), cached in :func:`cache_dir`,
    with numba's runtime (arrays made, references counted) only when it ``allocates``."""
    # numba picks a function's cache directory when it is decorated, from config.CACHE_DIR
    old = numba.config.CACHE_DIR
    numba.config.CACHE_DIR = cache_dir()
    try:
        return numba.njit(*sig, cache=True, nogil=True, **_runtime(allocates))(func)
    finally:
        numba.config.CACHE_DIR = old


def _runtime(allocates: bool) -> dict:
    """numba's option for its runtime: off for a kernel that makes no array, where this numba
    has the option (``_nrt``, which it has had since 0.2x; requirements.txt pins 0.68.1); else
    none, and every kernel counts its references as before, only slower."""
    from numba.core.cpu import CPUTargetOptions
    return {'_nrt': allocates} if hasattr(CPUTargetOptions, '_nrt') else {}


def signature(*args: Any) -> Any:
    """The numba signature ``void(...)`` of arguments given as samples (their numba type is
    taken) or as numba types; None without numba."""
    if numba is None:
        return None
    return numba.types.void(*(a if isinstance(a, numba.types.Type) else typeof(a)
                              for a in args))


def typeof(sample: Any) -> Any:
    """numba's type of a sample value; None without numba."""
    return None if numba is None else numba.typeof(sample)


def function_type(sig: Any) -> Any:
    """The numba type of a compiled function of signature ``sig`` passed as an argument (a
    first-class function: one compiled caller for every such function, cached on disk);
    None without numba."""
    return None if numba is None else numba.types.FunctionType(sig)


class TypedKernel:
    """A kernel compiled for one signature (:func:`njit_typed`) on its first use, not when its
    module is imported: a process that never runs it (a node that only reads a parameters
    file) pays no compile, and one that does loads it from the cache."""

    def __init__(self, func: Callable[..., Any], sig: Any, allocates: bool = False) -> None:
        self.py_func = func
        self.signature = sig
        self.allocates = allocates
        self._compiled: Any = None
        functools.update_wrapper(self, func)

    @property
    def dispatcher(self) -> Any:
        """The compiled function: what a kernel taking it as a first-class function gets."""
        if self._compiled is None:
            self._compiled = _compile(self.py_func, self.signature,
                                      allocates=self.allocates)
        return self._compiled

    def __call__(self, *args: Any) -> Any:
        return self.dispatcher(*args)


def njit_typed(sig: Any, allocates: bool = False) -> Callable[[Callable[..., Any]], Any]:
    """:func:`njit` for ``sig`` alone (:func:`signature`), compiled on first use
    (:class:`TypedKernel`); a kernel passed to another as a first-class function needs it.
    Without numba the function is unchanged."""
    def wrap(func: Callable[..., Any]) -> Any:
        return func if numba is None else TypedKernel(func, sig, allocates)
    return wrap


def compiled(kernel: Any) -> Any:
    """What to pass to a compiled kernel for ``kernel``: its dispatcher, or the function
    itself without numba."""
    return getattr(kernel, 'dispatcher', kernel)


#: numba types of the kernels' float vectors: writable, and read-only (a packed model)
FLOATS = None if numba is None else numba.types.float64[::1]
FLOATS_RO = None if numba is None else numba.types.Array(numba.types.float64, 1, 'C',
                                                         readonly=True)
