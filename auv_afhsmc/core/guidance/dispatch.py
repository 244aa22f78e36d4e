"""Which guidance steers, and the guidance object the laws hold."""
from __future__ import annotations

from typing import Tuple

import numpy as np

from ..jit import njit
from .line import line_kernel, LineConstants
from .layout import _INT_X, _INT_Y, _LINE, Geometry, N_OUT, N_STATE, _X_CMD
from .params import floats, GuidanceOutput, GuidanceParams, output_of
from .thrust import thrust_kernel


@njit
def guidance_kernel(p: GuidanceParams, geo: Tuple, gs: np.ndarray, eta: np.ndarray,
                    nu: np.ndarray, eta_d: np.ndarray, eta_d_dot: np.ndarray, hold: bool,
                    go: np.ndarray) -> None:
    """One guidance period into ``go`` (GuidanceOutput's fields in order): the line-of-sight
    guidance for a vehicle with damped sway (``geo.line``), else the thrust direction.

    :param geo: :attr:`ThrustDirectionGuidance.geo`, the nominal model's numbers; ``gs`` the
        state, updated.
    :param hold: freeze the integral this period (the surge input is saturated).
    """
    if geo.line != 0.0:
        line_kernel(geo.lc, gs[_LINE:], eta, nu, eta_d, eta_d_dot, gs[_X_CMD], go)
    else:
        thrust_kernel(p, geo, gs, eta, nu, eta_d, eta_d_dot, hold, go)


class ThrustDirectionGuidance:
    """Stateful in the world-frame integral, the surge reference and the astern mode
    (:attr:`state`, see :func:`guidance_kernel`).

    :param params: the gains.
    :param mass: surge inertia of the nominal model (M[0, 0]) [kg].
    :param dt: control period [s].
    :param pivot: body position [x, y] of the point the guidance steers [m]; see
        :func:`pivot_point`.
    :param drift: sway of the pivot per radian of turn [m/s per rad]; see :func:`turn_drift`
        (0: no station keeping through the turn drift).
    :param damping: the nominal (d_u [N s/m], d_uq [N s^2/m^2], d_v, d_vq) of surge and sway,
        for the current's estimate.
    :param sway_mass: the pivot's sway inertia [kg]; see :func:`sway_mass`.

    :param line: the constants of the line-of-sight guidance (:mod:`guidance.line`), which
        then steers instead (a vehicle with damped sway).
    :param surge_limit: the surge force limit X_max [N], the unit of the guidance's
        ``*_share`` parameters; required (positive).

    :attr:`geo` is (mass, dt, x_P, y_P, drift, d_u, d_uq, d_v, d_vq, sway_mass,
    X_max / mass, line mode (0/1), line constants), as the kernel takes it.
    """

    def __init__(self, params: GuidanceParams, mass: float, dt: float,
                 pivot: tuple = (0.0, 0.0), drift: float = 0.0,
                 damping: tuple = (1.0, 0.0, 1.0, 0.0), sway_mass: float = 1.0,
                 line: 'LineConstants | None' = None, *, surge_limit: float) -> None:
        self.p = GuidanceParams(*(float(v) for v in params))
        self.pivot = (float(pivot[0]), float(pivot[1]))
        self.mass = float(mass)
        self.dt = float(dt)
        self.drift = float(drift)
        if not surge_limit > 0.0:
            raise ValueError(f'surge_limit must be a positive force [N], got {surge_limit!r}')
        d = tuple(float(x) for x in damping)
        #: the line-of-sight guidance's constants, None: the thrust direction steers
        self.line = line
        lc = line if line is not None else LineConstants()
        self.geo = Geometry(self.mass, self.dt, self.pivot[0], self.pivot[1], self.drift,
                            d[0], d[1], d[2], d[3], float(sway_mass),
                            float(surge_limit) / self.mass,
                            0.0 if line is None else 1.0, LineConstants(*(float(v) for v in lc)))
        self.reset()

    def reset(self) -> None:
        """Forget the integral, the surge reference, the astern mode and the legs."""
        self.state = np.zeros(N_STATE)
        self.out = np.zeros(N_OUT)

    @property
    def integral(self) -> np.ndarray:
        """The world-frame integral of the position error along the bow [m s]."""
        return self.state[_INT_X:_INT_Y + 1].copy()

    def step(self, eta: np.ndarray, nu: np.ndarray, eta_d: np.ndarray,
             eta_d_dot: np.ndarray, hold: bool = False) -> GuidanceOutput:
        """References for the state (eta, nu) and the set-point (eta_d, eta_d_dot).

        :param hold: freeze the integral this period (the surge input is saturated).
        """
        guidance_kernel(self.p, self.geo, self.state, floats(eta), floats(nu),
                        floats(eta_d), floats(eta_d_dot), bool(hold), self.out)
        return output_of(self.out)
