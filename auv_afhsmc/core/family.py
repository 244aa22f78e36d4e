"""Seeded random vehicles from the envelope of physically consistent vehicles.

The envelope is the one of ``shared/design/vehicles.md`` (docs/controller.md, "Any vehicle"):
a vehicle of mass m has the length scale L = (m / 20 kg)^(1/3) m, and every other quantity is
drawn relative to m, L, its inertias and its actuator authority, so the draws are consistent
(M positive definite, D dissipative, the top speeds of the table held at full thrust).
:func:`random_vehicle` gives the ``vehicle.<name>`` values of one draw, which a parameters file
or :func:`auv_afhsmc.core.config.run_config`'s overrides give the plant and the nominal model.
"""
from __future__ import annotations

import math
from typing import Any, Dict, List

import numpy as np

#: the envelope: (low, high) of each drawn quantity
ENVELOPE = {
    'm': (5.0, 200.0),                  # mass [kg] (drawn log-uniform)
    'gyration': (0.15, 0.45),           # yaw radius of gyration [L]
    'x_g': (-0.1, 0.1),                 # CG offset along x [L]
    'y_g': (0.0, 0.03),                 # CG offset along y [L]
    'X_u_dot': (0.0, 0.3),              # surge added mass [m]
    'Y_v_dot': (0.2, 1.2),              # sway added mass [m]
    'Z_w_dot': (0.2, 1.2),              # heave added mass [m]
    'N_r_dot': (0.1, 1.0),              # yaw added inertia [I_z]
    'N_v_dot': (-0.02, 0.02),           # sway-yaw added mass [m L] ("small")
    'tau_u': (2.0, 60.0),               # linear damping time constants, mass / damping [s]
    'tau_v': (1.0, 300.0),
    'tau_w': (1.0, 100.0),
    'tau_r': (0.5, 30.0),
    'top_u': (0.5, 2.5),                # top speeds at full thrust [m/s, rad/s]
    'top_w': (0.3, 1.5),
    'top_r': (0.3, 2.0),
    'cross_flow': (0.3, 1.5),           # sway's quadratic drag over heave's [-]
    'acc_u': (0.15, 2.0),               # actuator authority: peak accelerations [m/s^2]
    'acc_w': (0.15, 2.0),
    'acc_r': (0.3, 5.0),                # [rad/s^2]
    'lag': (0.02, 0.3),                 # actuator lag [s]
}
#: share of the draws whose damping is quadratic only in a DOF (a zero linear term)
P_QUADRATIC_ONLY = 0.25


def _u(rng: np.random.Generator, name: str) -> float:
    lo, hi = ENVELOPE[name]
    return float(rng.uniform(lo, hi))


def _log_u(rng: np.random.Generator, name: str) -> float:
    lo, hi = ENVELOPE[name]
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _damping(rng: np.random.Generator, inertia: float, tau: str, force: float,
             top: float) -> tuple:
    """(linear, quadratic) damping magnitudes of one DOF whose full force ``force`` [N or N m]
    reaches the top speed ``top``: the linear term from a time constant (zero in a share of
    the draws), taking at most half of the force at the top speed; the quadratic term the
    rest."""
    lin = 0.0 if rng.uniform() < P_QUADRATIC_ONLY else inertia / _log_u(rng, tau)
    lin = min(lin, 0.5 * force / top)
    return lin, (force - lin * top) / (top * top)


def random_vehicle(rng: np.random.Generator) -> Dict[str, Any]:
    """One vehicle of the envelope as ``{name: value}`` in the names of ``schema.VEHICLE``
    (Fossen's signs: derivatives negative), with the default X, Z, N layout (sway unactuated).
    """
    m = _log_u(rng, 'm')
    L = (m / 20.0) ** (1.0 / 3.0)
    iz = m * (_u(rng, 'gyration') * L) ** 2
    xg, yg = _u(rng, 'x_g') * L, _u(rng, 'y_g') * L
    xud, yvd, zwd = _u(rng, 'X_u_dot') * m, _u(rng, 'Y_v_dot') * m, _u(rng, 'Z_w_dot') * m
    nrd = _u(rng, 'N_r_dot') * iz
    nvd = _u(rng, 'N_v_dot') * m * L
    m_u, m_w = m + xud, m + zwd
    i_r = iz + m * (xg * xg + yg * yg) + nrd
    x_max = _u(rng, 'acc_u') * m_u
    z_max = _u(rng, 'acc_w') * m_w
    n_max = _u(rng, 'acc_r') * i_r
    top_w = _u(rng, 'top_w')
    d_u, d_uu = _damping(rng, m, 'tau_u', x_max, _u(rng, 'top_u'))
    d_w, d_ww = _damping(rng, m, 'tau_w', z_max, top_w)
    d_r, d_rr = _damping(rng, i_r, 'tau_r', n_max, _u(rng, 'top_r'))
    d_v = 0.0 if rng.uniform() < P_QUADRATIC_ONLY else m / _log_u(rng, 'tau_v')
    d_vv = _u(rng, 'cross_flow') * d_ww
    # the sway-yaw term: any value that keeps D dissipative (4 d_v d_r > Y_r^2)
    y_r = float(rng.uniform(-0.9, 0.9)) * math.sqrt(4.0 * d_v * d_r)
    lag = [_u(rng, 'lag') for _ in range(3)]
    return {
        'm': m, 'I_z': iz, 'x_g': xg, 'y_g': yg,
        'X_u_dot': -xud, 'Y_v_dot': -yvd, 'Z_w_dot': -zwd, 'N_r_dot': -nrd,
        'Z_u_dot': 0.0, 'N_v_dot': -nvd,
        'X_u': -d_u, 'X_uu': -d_uu, 'Y_v': -d_v, 'Y_vv': -d_vv, 'Y_r': y_r,
        'Z_w': -d_w, 'Z_ww': -d_ww, 'N_r': -d_r, 'N_rr': -d_rr, 'Z_0': 0.0,
        'B': [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        'actuator_limits': [x_max, z_max, n_max], 'actuator_lag': lag,
    }


def random_setpoint(rng: np.random.Generator) -> List[float]:
    """A set-point of vehicles.md's tests: within 1-30 m of the origin, any heading, a depth
    of 1-10 m (z up) [m, m, m, rad]."""
    r, th = rng.uniform(1.0, 30.0), rng.uniform(-math.pi, math.pi)
    return [float(r * math.cos(th)), float(r * math.sin(th)), float(-rng.uniform(1.0, 10.0)),
            float(rng.uniform(-math.pi, math.pi))]


def family(n: int, seed: int) -> List[Dict[str, Any]]:
    """``n`` vehicles of the envelope, the same for the same seed."""
    rng = np.random.default_rng(seed)
    return [random_vehicle(rng) for _ in range(n)]


def as_overrides(vehicle: Dict[str, Any]) -> Dict[str, Dict[str, Any]]:
    """Run-configuration overrides that give ``vehicle`` to the plant and the nominal model."""
    return {'plant': {f'vehicle.{k}': v for k, v in vehicle.items()},
            'controller': {f'model.{k}': v for k, v in vehicle.items()}}
