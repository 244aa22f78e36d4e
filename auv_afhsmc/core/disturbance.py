"""Seeded environment: ocean current (mean plus first-order Gauss-Markov variation), a wave-like
force/moment (sum of sinusoids) and sensor noise. Deterministic for a given seed.

The current enters the dynamics through the relative velocity (see ``dynamics.plant_rhs``); the
wave force adds to the generalized force in the body frame.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Mapping, Tuple

import numpy as np

from . import schema


@dataclass(frozen=True)
class EnvironmentParams:
    """Environment settings (names as the plant's ``current.*``, ``waves.*``, ``noise.*``)."""

    current_speed: float = 0.0       # mean current speed [m/s]
    current_direction: float = 0.0   # direction the water flows towards (world) [rad]
    current_vertical: float = 0.0    # vertical current, z up [m/s]
    gm_sigma: float = 0.0            # Gauss-Markov stationary std of the speed [m/s]
    gm_tau: float = 60.0             # Gauss-Markov correlation time [s]
    wave_amplitude: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # [N, N, N, N m]
    wave_period: float = 8.0         # mean wave period [s]
    wave_components: int = 5         # sinusoids per DOF [-]
    position_std: float = 0.0        # published position noise [m]
    yaw_std: float = 0.0             # published yaw noise [rad]
    velocity_std: float = 0.0        # published velocity noise [m/s, rad/s]
    seed: int = 0

    @classmethod
    def from_plant(cls, p: Mapping[str, Any]) -> 'EnvironmentParams':
        """From resolved plant parameters (``schema.PLANT`` names)."""
        return cls(current_speed=p['current.speed'], current_direction=p['current.direction'],
                   current_vertical=p['current.vertical'], gm_sigma=p['current.gm_sigma'],
                   gm_tau=p['current.gm_tau'],
                   wave_amplitude=tuple(schema.as_float_list(p['waves.amplitude'])),
                   wave_period=p['waves.period'], wave_components=p['waves.components'],
                   position_std=p['noise.position_std'], yaw_std=p['noise.yaw_std'],
                   velocity_std=p['noise.velocity_std'], seed=p['seed'])


class Environment:
    """Samples the environment at successive times; one instance per run.

    :meth:`advance` must be called with non-decreasing times; the Gauss-Markov process is
    updated with the exact discretisation of ``dv = -v/tau dt + sigma sqrt(2/tau) dW``.
    """

    def __init__(self, params: EnvironmentParams) -> None:
        self.params = params
        rng = np.random.default_rng(params.seed)
        k = max(1, params.wave_components)
        # wave spectrum: periods spread +-40 % around the mean, random phases, equal energy
        self._omega = 2.0 * math.pi / (params.wave_period * rng.uniform(0.6, 1.4, (4, k)))
        self._phase = rng.uniform(0.0, 2.0 * math.pi, (4, k))
        self._amp = np.asarray(params.wave_amplitude, dtype=float)[:, None] / math.sqrt(k)
        self._rng_current = np.random.default_rng([params.seed, 1])
        self._rng_noise = np.random.default_rng([params.seed, 2])
        self._gm = 0.0
        self._t = 0.0

    def advance(self, t: float) -> None:
        """Move the Gauss-Markov current variation to time ``t`` [s]."""
        p = self.params
        dt = t - self._t
        if dt > 0.0 and p.gm_sigma > 0.0:
            phi = math.exp(-dt / p.gm_tau)
            self._gm = phi * self._gm + p.gm_sigma * math.sqrt(1.0 - phi * phi) * \
                self._rng_current.standard_normal()
        self._t = max(self._t, t)

    def current(self) -> np.ndarray:
        """Current velocity in the world frame [Vx, Vy, Vz] [m/s] at the last advanced time."""
        p = self.params
        speed = max(0.0, p.current_speed + self._gm)
        return np.array([speed * math.cos(p.current_direction),
                         speed * math.sin(p.current_direction), p.current_vertical])

    def waves(self, t: float) -> np.ndarray:
        """Wave force/moment in the body frame [X, Y, Z, N] at time ``t`` [N, N m]."""
        return np.sum(self._amp * np.sin(self._omega * t + self._phase), axis=1)

    def noise(self) -> Tuple[np.ndarray, np.ndarray]:
        """Measurement noise for (eta, nu): position/yaw and velocities."""
        p = self.params
        if p.position_std == 0.0 and p.yaw_std == 0.0 and p.velocity_std == 0.0:
            return np.zeros(4), np.zeros(4)
        g = self._rng_noise.standard_normal(8)
        std_eta = np.array([p.position_std] * 3 + [p.yaw_std])
        return g[:4] * std_eta, g[4:] * p.velocity_std
