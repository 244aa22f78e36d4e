"""Fixed-step integrators, kept apart from the model: ``step(f, t, x, u, dt, params) -> x``.

``f(t, x, u, params) -> x_dot`` is any pure right-hand side (python-control's convention); the
input ``u`` is held constant over the step (zero-order hold, as a digital controller applies it).
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np

Rhs = Callable[[float, np.ndarray, np.ndarray, Any], np.ndarray]


def rk4_step(f: Rhs, t: float, x: np.ndarray, u: np.ndarray, dt: float,
             params: Any) -> np.ndarray:
    """One classical 4th-order Runge-Kutta step of length ``dt`` [s]; returns a new array."""
    k1 = f(t, x, u, params)
    k2 = f(t + 0.5 * dt, x + 0.5 * dt * k1, u, params)
    k3 = f(t + 0.5 * dt, x + 0.5 * dt * k2, u, params)
    k4 = f(t + dt, x + dt * k3, u, params)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def euler_step(f: Rhs, t: float, x: np.ndarray, u: np.ndarray, dt: float,
               params: Any) -> np.ndarray:
    """One explicit Euler step (a reference for tests and benchmarks only)."""
    return x + dt * f(t, x, u, params)


def integrate(f: Rhs, t0: float, x0: np.ndarray, u: np.ndarray, duration: float, dt: float,
              params: Any, step: Callable = rk4_step) -> np.ndarray:
    """Integrate with a constant input over ``duration`` in steps of at most ``dt``."""
    n = max(1, int(round(duration / dt)))
    h = duration / n
    x = np.asarray(x0, dtype=float)
    for i in range(n):
        x = step(f, t0 + i * h, x, u, h, params)
    return x
