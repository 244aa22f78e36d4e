"""The simulated vehicle: model + actuators + environment + RK4, stepped by the caller.

The plant node and the headless simulator both drive this class, so they run the same physics.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Optional

import numpy as np

from . import schema
from .disturbance import Environment, EnvironmentParams
from .dynamics import actuator_output, disturbance_wrench, plant_rhs, state_vector, wrap_angle
from .integrators import rk4_step
from .vehicle import VehicleParams


@dataclass(frozen=True)
class PlantOutput:
    """What the plant publishes at one instant (arrays are fresh copies)."""

    t: float                  # simulation time [s]
    eta: np.ndarray           # measured [x, y, z, psi] [m, rad] (sensor noise included)
    nu: np.ndarray            # measured [u, v, w, r] [m/s, rad/s]
    applied: np.ndarray       # wrench the actuators produce [X, Y, Z, N] [N, N m]
    disturbance: np.ndarray   # environmental wrench [X, Y, Z, N] [N, N m]
    eta_true: np.ndarray      # noise-free eta


class Plant:
    """A 4-DOF AUV simulated with fixed-step RK4 (``physics_dt``) and a ZOH command.

    :param params: plant parameters (names of ``schema.PLANT``; missing ones take defaults).
    :raises ValueError: on a bad or unknown parameter.
    """

    def __init__(self, params: Optional[Mapping[str, Any]] = None) -> None:
        p = schema.resolve(schema.PLANT, params or {})
        self.params = p
        self.vehicle = VehicleParams.from_dict(schema.section(p, 'vehicle'))
        self.env = Environment(EnvironmentParams.from_plant(p))
        self.dt = float(p['physics_dt'])
        self.t = 0.0
        self.x = state_vector(p['initial_pose'], p['initial_twist'], n_act=self.vehicle.n_act)
        self.x[3] = wrap_angle(self.x[3])
        self.a_cmd = np.zeros(self.vehicle.n_act)
        self._u = self._input(0.0)

    def _input(self, t: float) -> np.ndarray:
        self.env.advance(t)
        return np.concatenate((self.a_cmd, self.env.current(), self.env.waves(t)))

    def set_command(self, wrench: np.ndarray) -> None:
        """Hold a commanded generalized force [X, Y, Z, N] until the next call.

        It is mapped to actuator commands through the least-squares inverse of B (a component
        the layout cannot produce, such as Y for the default layout, is dropped).
        """
        w = np.asarray(wrench, dtype=float)
        if w.shape != (4,) or not np.all(np.isfinite(w)):
            raise ValueError(f'wrench must be 4 finite numbers, got {wrench!r}')
        self.a_cmd = self.vehicle.B_pinv @ w
        self._u = np.concatenate((self.a_cmd, self._u[self.vehicle.n_act:]))

    def advance(self, duration: float) -> None:
        """Integrate ``duration`` seconds in steps of at most ``physics_dt``."""
        n = max(1, int(round(duration / self.dt)))
        h = duration / n
        x = self.x
        for _ in range(n):
            self._u = self._input(self.t)
            x = rk4_step(plant_rhs, self.t, x, self._u, h, self.vehicle)
            self.t += h
        x[3] = wrap_angle(x[3])
        self.x = x
        self._u = self._input(self.t)

    def output(self) -> PlantOutput:
        """The state and forces at the current time."""
        n = self.vehicle.n_act
        eta, nu = self.x[:4].copy(), self.x[4:8].copy()
        d_eta, d_nu = self.env.noise()
        applied = self.vehicle.B @ actuator_output(self.x[8:8 + n], self.a_cmd, self.vehicle)
        meas = eta + d_eta
        meas[3] = wrap_angle(meas[3])
        return PlantOutput(t=self.t, eta=meas, nu=nu + d_nu, applied=applied,
                           disturbance=disturbance_wrench(self.x, self._u, self.vehicle),
                           eta_true=eta)
