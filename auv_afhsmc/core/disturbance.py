"""Seeded environment: ocean current (mean plus first-order Gauss-Markov variation), a wave-like
force/moment (sum of sinusoids) and sensor noise. Deterministic for a given seed.

The current enters the dynamics through the relative velocity (see ``dynamics.plant_rhs``); the
wave force adds to the generalized force in the body frame.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Mapping, Optional, Tuple

import numpy as np

from . import schema
from .jit import njit
from .layout import Layout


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


#: Layout of :meth:`Environment.packed`: the current [m/s, rad, m/s], its Gauss-Markov
#: variation [m/s, s], k (the sinusoids per DOF) and the amplitudes [N, N m], then the
#: frequencies (4 k) [rad/s] and the phases (4 k) [rad]
ENV_PACK = Layout('packed environment', (
    'speed', 'direction', 'vertical', 'gm_sigma', 'gm_tau', 'k', ('amp', 4), ('waves', -1)))
_SPEED, _DIRECTION, _VERTICAL, _GM_SIGMA, _GM_TAU, _K, _AMP, _OMEGA = (
    ENV_PACK.at(f) for f in ENV_PACK.names)
#: Layout of :attr:`Environment.state`: the variation v [m/s] and its time t_v [s]
ENV_STATE = Layout('environment state', ('v', 't_v'))
_V, _T_V = (ENV_STATE.at(f) for f in ENV_STATE.names)


@njit
def env_advance_kernel(ep: np.ndarray, es: np.ndarray, t: float, z: float) -> None:
    """Move the Gauss-Markov variation ``es = [v, t_v]`` to time ``t`` with the normal draw z.

    The exact discretisation of ``dv = -v/tau dt + sigma sqrt(2/tau) dW``.
    """
    dt = t - es[_T_V]
    if dt > 0.0 and ep[_GM_SIGMA] > 0.0:
        phi = math.exp(-dt / ep[_GM_TAU])
        es[_V] = phi * es[_V] + ep[_GM_SIGMA] * math.sqrt(1.0 - phi * phi) * z
    es[_T_V] = max(es[_T_V], t)


@njit
def env_input_kernel(ep: np.ndarray, es: np.ndarray, t: float, u: np.ndarray, n: int) -> None:
    """The environment part of the plant input at time ``t``: ``u[n:n + 3]`` the current in the
    world frame [m/s], ``u[n + 3:n + 7]`` the wave force in the body frame [N, N m]."""
    speed = max(0.0, ep[_SPEED] + es[_V])
    u[n] = speed * math.cos(ep[_DIRECTION])
    u[n + 1] = speed * math.sin(ep[_DIRECTION])
    u[n + 2] = ep[_VERTICAL]
    k = int(ep[_K])
    phase0 = _OMEGA + 4 * k
    for i in range(4):
        w = 0.0
        if ep[_AMP + i] == 0.0:             # a calm DOF: the sum is 0 without its sines
            u[n + 3 + i] = w
            continue
        for j in range(k):
            w += ep[_AMP + i] * math.sin(ep[_OMEGA + i * k + j] * t + ep[phase0 + i * k + j])
        u[n + 3 + i] = w


class Environment:
    """Samples the environment at successive times; one instance per run.

    :meth:`advance` must be called with non-decreasing times. The state (the Gauss-Markov
    variation and its time) is the array :attr:`state`; the plant's kernels advance it too,
    with normal draws taken from :attr:`rng_current` in the same order as :meth:`advance`.
    """

    def __init__(self, params: EnvironmentParams) -> None:
        self.params = params
        rng = np.random.default_rng(params.seed)
        k = max(1, params.wave_components)
        # wave spectrum: periods spread +-40 % around the mean, random phases, equal energy
        omega = 2.0 * math.pi / (params.wave_period * rng.uniform(0.6, 1.4, (4, k)))
        phase = rng.uniform(0.0, 2.0 * math.pi, (4, k))
        amp = np.asarray(params.wave_amplitude, dtype=float) / math.sqrt(k)
        self.packed = ENV_PACK.pack({
            'speed': params.current_speed, 'direction': params.current_direction,
            'vertical': params.current_vertical, 'gm_sigma': params.gm_sigma,
            'gm_tau': params.gm_tau, 'k': k, 'amp': amp,
            'waves': np.concatenate((omega.ravel(), phase.ravel()))})
        self.packed.setflags(write=False)
        self.rng_current = np.random.default_rng([params.seed, 1])
        self._rng_noise = np.random.default_rng([params.seed, 2])
        self.state = np.zeros(ENV_STATE.size)
        self._u = np.zeros(7)
        p = params
        self._noisy = not (p.position_std == 0.0 and p.yaw_std == 0.0 and p.velocity_std == 0.0)
        self._std = np.array([p.position_std] * 3 + [p.yaw_std] + [p.velocity_std] * 4)

    def draws(self, n: int) -> np.ndarray:
        """The next n normal draws of the current's variation (zeros when it has none)."""
        if self.params.gm_sigma > 0.0:
            return self.rng_current.standard_normal(n)
        return np.zeros(n)

    def advance(self, t: float) -> None:
        """Move the Gauss-Markov current variation to time ``t`` [s]."""
        z = self.draws(1)[0] if t > self.state[_T_V] else 0.0
        env_advance_kernel(self.packed, self.state, float(t), z)

    def current(self) -> np.ndarray:
        """Current velocity in the world frame [Vx, Vy, Vz] [m/s] at the last advanced time."""
        env_input_kernel(self.packed, self.state, self.state[_T_V], self._u, 0)
        return self._u[:3].copy()

    def waves(self, t: float) -> np.ndarray:
        """Wave force/moment in the body frame [X, Y, Z, N] at time ``t`` [N, N m]."""
        env_input_kernel(self.packed, self.state, float(t), self._u, 0)
        return self._u[3:].copy()

    def wave_free_response_rms(self, dof: int, inertia: float,
                               window: Optional[Tuple[float, float]] = None) -> float:
        """RMS motion a free inertia would make under the wave force of one DOF [m or rad].

        Each sinusoid a sin(w t + phi) moves an undamped, unforced inertia m by
        -a / (m w^2) sin(w t + phi). Over all time, with distinct frequencies, their mean
        squares add; over a ``window`` (t0, t1) [s] the sum is sampled there (components of
        nearly equal period may cancel or add within it). For the pivot's sway (``dof`` 1, the
        sway inertia of :func:`guidance.sway_mass`), which no input accelerates, this is the
        wave motion no control law removes (docs/controller.md, "Tracking").

        :param dof: 0..3 for X, Y, Z, N.
        :param inertia: the inertia that force moves [kg or kg m^2].
        """
        ep = self.packed
        k = int(ep[_K])
        omega = ep[_OMEGA + dof * k:_OMEGA + (dof + 1) * k]
        phase = ep[_OMEGA + 4 * k + dof * k:_OMEGA + 4 * k + (dof + 1) * k]
        amp = ep[_AMP + dof] / (inertia * omega * omega)
        if window is None:
            return float(np.sqrt(np.sum(amp * amp) / 2.0))
        t = np.arange(window[0], window[1], 0.05)
        x = np.sin(np.outer(t, omega) + phase) @ amp
        return float(np.sqrt(np.mean(x * x)))

    def noise_draws(self, n: int) -> np.ndarray:
        """The measurement noise of the next n outputs, (n, 8): eta then nu (zeros if none)."""
        if not self._noisy:
            return np.zeros((n, 8))
        return self._rng_noise.standard_normal((n, 8)) * self._std

    def noise(self) -> Tuple[np.ndarray, np.ndarray]:
        """Measurement noise for (eta, nu): position/yaw and velocities."""
        g = self.noise_draws(1)[0]
        return g[:4], g[4:]
