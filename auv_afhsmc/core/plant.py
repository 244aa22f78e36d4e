"""The simulated vehicle: model + actuators + environment + RK4, stepped by the caller.

The plant node and the headless simulator both drive this class, so they run the same physics.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from . import schema
from .disturbance import env_advance_kernel, env_input_kernel, Environment, EnvironmentParams
from .dynamics import _N, command_kernel, M_APPLIED, M_DISTURBANCE, M_ETA, M_ETA_TRUE, M_NU, \
    measure_kernel, N_MEASUREMENT, pack_vehicle, rk4_step_kernel, rk4_work, state_vector, \
    wrap_angle, wrap_kernel
from .jit import njit
from .sensors import Measurement, SCHEMA as SENSORS, SensorSuite
from .vehicle import VehicleParams

#: the plant's parameters: the simulator's (``schema.PLANT``) and its sensors' (``sensors.*``)
SCHEMA: Dict[str, schema.Param] = {**schema.PLANT, **SENSORS}


@dataclass(frozen=True)
class PlantOutput:
    """What the plant publishes at one instant (arrays are fresh copies)."""

    t: float                  # simulation time [s]
    eta: np.ndarray           # measured [x, y, z, psi] [m, rad] (sensor noise included)
    nu: np.ndarray            # measured [u, v, w, r] [m/s, rad/s]
    applied: np.ndarray       # wrench the actuators produce [X, Y, Z, N] [N, N m]
    disturbance: np.ndarray   # environmental wrench [X, Y, Z, N] [N, N m]
    eta_true: np.ndarray      # noise-free eta


@njit(allocates=True)
def advance_kernel(x: np.ndarray, u: np.ndarray, t: float, n: int, h: float, vp: np.ndarray,
                   ep: np.ndarray, es: np.ndarray, z: np.ndarray) -> Tuple[np.ndarray, float]:
    """n RK4 steps of h [s] from (x, t) with the command ``u[:n_act]`` held; returns (x, t).

    The environment (state ``es``, normal draws ``z``, one per step) is sampled at the start of
    each step and at the end, into ``u[n_act:]``. ``x`` is not modified.
    """
    x = x.copy()
    t = advance_into_kernel(x, u, t, n, h, vp, ep, es, z, rk4_work(x.shape[0]))
    return x, t


@njit
def advance_into_kernel(x: np.ndarray, u: np.ndarray, t: float, n: int, h: float,
                        vp: np.ndarray, ep: np.ndarray, es: np.ndarray, z: np.ndarray,
                        work: np.ndarray) -> float:
    """:func:`advance_kernel` in place: ``x`` advanced, with the scratch ``work``
    (:func:`dynamics.rk4_work`); returns t [s]. The compiled loop's, which allocates nothing
    per period."""
    na = int(vp[_N])
    for i in range(n):
        if i > 0:
            env_advance_kernel(ep, es, t, z[i - 1])
        env_input_kernel(ep, es, t, u, na)
        rk4_step_kernel(x, u, h, vp, work, x)
        t += h
    x[3] = wrap_kernel(x[3])
    env_advance_kernel(ep, es, t, z[n - 1])
    env_input_kernel(ep, es, t, u, na)
    return t


class Plant:
    """A 4-DOF AUV simulated with fixed-step RK4 (``physics_dt``) and a ZOH command.

    :param params: plant parameters (names of :data:`SCHEMA`; missing ones take defaults).
    :raises ValueError: on a bad or unknown parameter.
    """

    def __init__(self, params: Optional[Mapping[str, Any]] = None) -> None:
        p = schema.resolve(SCHEMA, params or {})
        self.params = p
        #: the navigation sensors (``sensors.*``), sampled by :meth:`measure`
        self.sensors = SensorSuite(p)
        self.vehicle = VehicleParams.from_dict(schema.section(p, 'vehicle'))
        self.packed = pack_vehicle(self.vehicle)
        self.dt = float(p['physics_dt'])
        self.t = 0.0
        self.reset()

    def reset(self) -> None:
        """Back to the initial pose and twist, the actuators idle, and the disturbance drawn
        again from its seed (the run's random processes replay). Time goes on: ``t`` is kept,
        so a clock driven by it never runs backwards."""
        p = self.params
        self.env = Environment(EnvironmentParams.from_plant(p))
        self.x = state_vector(p['initial_pose'], p['initial_twist'], n_act=self.vehicle.n_act)
        self.x[3] = wrap_angle(self.x[3])
        n = self.vehicle.n_act
        # the held input: [actuator commands (n), current (3), waves (4)]
        self._u = np.zeros(n + 7)
        self.env.advance(self.t)
        env_input_kernel(self.env.packed, self.env.state, self.t, self._u, n)

    @property
    def a_cmd(self) -> np.ndarray:
        """The held actuator commands [N, N m]."""
        return self._u[:self.vehicle.n_act].copy()

    def set_command(self, wrench: np.ndarray) -> None:
        """Hold a commanded generalized force [X, Y, Z, N] until the next call.

        It is mapped to actuator commands through the least-squares inverse of B (a component
        the layout cannot produce, such as Y for the default layout, is dropped).
        """
        w = np.asarray(wrench, dtype=float)
        if w.shape != (4,) or not np.all(np.isfinite(w)):
            raise ValueError(f'wrench must be 4 finite numbers, got {wrench!r}')
        command_kernel(w, self.packed, self._u)

    def substeps(self, duration: float) -> Tuple[int, float]:
        """How :meth:`advance` splits ``duration``: n steps of h <= ``physics_dt`` [s]."""
        n = max(1, int(round(duration / self.dt)))
        return n, duration / n

    def advance(self, duration: float) -> None:
        """Integrate ``duration`` seconds in steps of at most ``physics_dt``."""
        n, h = self.substeps(duration)
        self.x, self.t = advance_kernel(self.x, self._u, self.t, n, h, self.packed,
                                        self.env.packed, self.env.state, self.env.draws(n))

    def measure(self) -> List[Measurement]:
        """The sensor samples delivered now (none unless ``sensors.enabled``): each sensor
        samples the present state when due and is delivered after its latency."""
        return self.sensors.step(self.t, self.x, self._u, self.packed)

    def output(self) -> PlantOutput:
        """The state and forces at the current time."""
        out = np.empty((N_MEASUREMENT, 4))
        measure_kernel(self.x, self._u, self.packed, self.env.noise_draws(1)[0], out)
        return PlantOutput(t=self.t, eta=out[M_ETA], nu=out[M_NU], applied=out[M_APPLIED],
                           disturbance=out[M_DISTURBANCE], eta_true=out[M_ETA_TRUE])
