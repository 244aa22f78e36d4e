"""An extended Kalman filter over the 4-DOF state, fusing the navigation sensors
(docs/estimation.md).

State s = [x, y, z, psi, u, v, w, r, b, c_x, c_y]: position [m] in ``odom`` (z up), yaw
[rad], body velocities over the ground [m/s, rad/s], the heading sensor's bias b [rad] and
the horizontal current in ``odom`` [m/s]. The process is the nominal model (``model.*``,
paper eq. 1 as ``core.dynamics``, whose damping and added mass act on the velocity through
the water) in the estimated current, driven by the commanded wrench through the actuators'
nominal lags, whose outputs the filter carries alongside the state (they are known from the
commands, so they hold no uncertainty of their own); without commands for
``command_timeout`` it falls back to constant velocity (``process: kinematic`` always). The
current is a random walk: without it the model's still-water speed under the thrust that
holds a vehicle in a current contradicts the DVL, and the filter, trusting its model, drifted
13 m in 200 s of a 0.1 m/s current while its covariance claimed 7 cm. The Jacobian of one
step is taken by finite differences of the same RK4 step.

Time is the control grid (``period``): a measurement is fused at the grid step of its stamp.
The filter keeps ``history`` seconds of its prior at every step with the measurements and the
commands of each, so a measurement that comes late (a USBL fix some hundreds of ms old) is
fused at its stamp and the steps since are run again. A measurement whose innovation lies
beyond the ``gate`` quantile of the chi-square distribution (Mahalanobis) is rejected, unless
``gate_reset`` in a row of its sensor were (the filter, not the sensor, is then wrong); one
with NaN/Inf is refused before it reaches the filter.

Written on numpy (the state has 11 elements; the model's RK4 kernel is the plant's): no filter
library is taken, docs/estimation.md says why.
"""
from __future__ import annotations

import math
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from . import schema
from .dynamics import _N, command_kernel, pack_vehicle, rk4_kernel, wrap_angle, wrap_kernel
from .jit import njit
from .layout import Layout
from .sensors import KINDS, Measurement, SCHEMA as SENSORS, depth_of, G
from .vehicle import VehicleParams

#: the estimator's odometry topic (nav_msgs/Odometry), relative to the vehicle's namespace;
#: a controller whose ``state_topic`` it is runs on the estimate
TOPIC = 'estimate/odom'
#: the filter's state: eta [m, rad] (``odom``, z up), nu [m/s, rad/s] (body, over the
#: ground), the heading sensor's bias [rad], the current's x and y in ``odom`` [m/s]; eta and
#: nu in the plant's order (``dynamics``: x = [eta, nu, ...])
STATE = Layout('estimator state', ('x', 'y', 'z', 'psi', 'u', 'v', 'w', 'r', 'b', 'c_x', 'c_y'))
N = STATE.size
_PSI, _R, _B, _CX = (STATE.at(f) for f in ('psi', 'r', 'b', 'c_x'))


#: the estimator's parameters: name -> Param. The heading bias's prior and walk default to
#: the simulated sensor's (``sensors.SCHEMA``); every other noise comes with each
#: measurement (the covariance of its message).
SCHEMA: Dict[str, schema.Param] = {
    'period': schema.Param(0.01, "the filter's step: the control period [s]",
                           schema.between(1e-4, 1.0)),
    'process': schema.Param('nominal', 'process model: nominal (the model driven by the '
                            'commands) or kinematic (constant velocity)',
                            schema.one_of('nominal', 'kinematic')),
    'q_velocity': schema.Param(0.0002, 'process noise of u, v, w: the nominal model\'s error '
                               '[m/s per sqrt(s)]', schema.positive),
    'q_yaw_rate': schema.Param(0.0002, 'process noise of r [rad/s per sqrt(s)]',
                               schema.positive),
    'q_current': schema.Param(0.002, 'random walk of the current [m/s per sqrt(s)]: about '
                              '0.1 m/s in an hour (case 2\'s current varies by 0.02 m/s '
                              'over 60 s, 0.004)', schema.positive),
    'q_kinematic': schema.Param(0.05, 'process noise of u, v, w and r in the kinematic '
                                'process [m/s, rad/s per sqrt(s)]', schema.positive),
    'command_timeout': schema.Param(0.5, 'without a command for this long the process is '
                                    'kinematic [s]', schema.positive),
    'yaw_bias': schema.Param(SENSORS['sensors.imu.yaw_bias'].default, 'prior std of the heading '
                             'sensor\'s bias [rad]', schema.non_negative),
    'yaw_bias_walk': schema.Param(SENSORS['sensors.imu.yaw_bias_walk'].default, 'random walk of '
                                  'that bias [rad/sqrt(s)]', schema.non_negative),
    'initial_pose': schema.Param([0.0, 0.0, 0.0, 0.0], 'prior of x, y, z [m], psi [rad] '
                                 'before the first measurements', schema.vector(4)),
    'initial_position_std': schema.Param(10.0, 'its std in x, y and z [m]', schema.positive),
    'initial_yaw_std': schema.Param(3.0, 'its std in psi [rad]', schema.positive),
    'initial_speed_std': schema.Param(0.5, 'prior std of u, v, w [m/s] and r [rad/s] (prior '
                                      'mean 0)', schema.positive),
    'initial_current_std': schema.Param(0.3, 'prior std of the current\'s x and y [m/s] '
                                        '(prior mean 0)', schema.positive),
    'gate': schema.Param(0.999, 'a measurement whose Mahalanobis distance lies beyond this '
                         'chi-square quantile is rejected [-]', schema.between(0.5, 1.0)),
    'gate_reset': schema.Param(5, '... unless this many in a row of its sensor were (0: '
                               'never) [-]', schema.integer),
    'output_tau': schema.Param(2.0, 'the published estimate takes in each correction over '
                               'this time constant, so a fix moves it smoothly (0: at once) [s]',
                               schema.non_negative),
    'history': schema.Param(3.0, 'how late a measurement may come and still be fused at its '
                            'stamp [s]', schema.positive),
    'depth.density': schema.Param(SENSORS['sensors.depth.density'].default,
                                  'water density for the depth from pressure [kg/m^3]',
                                  schema.positive),
    'depth.p_atm': schema.Param(SENSORS['sensors.depth.p_atm'].default,
                                'atmospheric pressure [Pa]', schema.positive),
}
SCHEMA.update({f'model.{k}': v for k, v in schema.VEHICLE.items()})

#: what :meth:`Estimator.measure` answers
FUSED, HELD, LATE, REJECTED, REFUSED, TOO_LATE = (
    'fused', 'held', 'late', 'rejected', 'refused', 'too late')


@njit(allocates=True)
def predict_kernel(s: np.ndarray, P: np.ndarray, a: np.ndarray, cmd: np.ndarray,
                   nominal: bool, vp: np.ndarray, dt: float, q: np.ndarray,
                   s1: np.ndarray, P1: np.ndarray, a1: np.ndarray) -> None:
    """One step of dt [s]: the prior (s1, P1, a1) from the posterior (s, P, a).

    ``nominal``: the nominal model (``vp``, packed) under the command ``cmd`` [N, N m]
    through the nominal actuator lags, by the plant's RK4 step, its Jacobian by finite
    differences, in the current (c_x, c_y); else constant velocity. ``q``: the process noise
    intensities of u, v, w, r, b, c_x and c_y [per sqrt(s)].
    """
    n = int(vp[_N])
    F = np.eye(N)
    for i in range(N):
        s1[i] = s[i]
    if nominal:
        u = np.zeros(n + 7)
        command_kernel(cmd, vp, u)
        u[n], u[n + 1] = s[_CX], s[_CX + 1]
        x = np.empty(8 + n)
        x[:8] = s[:8]
        x[8:] = a
        x1 = rk4_kernel(x, u, dt, vp)
        # one column per perturbed value: the 8 of eta and nu, then the current (c_x, c_y),
        # an input of the model
        for i in range(10):
            xp = x.copy()
            up = u.copy()
            if i < 8:
                h = 1e-6 * max(1.0, abs(x[i]))
                xp[i] += h
                col = i
            else:
                h = 1e-6 * max(1.0, abs(u[n + i - 8]))
                up[n + i - 8] += h
                col = _CX + i - 8
            xi = rk4_kernel(xp, up, dt, vp)
            for j in range(8):
                F[j, col] = (xi[j] - x1[j]) / h
        s1[:8] = x1[:8]
        a1[:] = x1[8:]
    else:
        c, sn = math.cos(s[_PSI]), math.sin(s[_PSI])
        F[0, 4], F[0, 5], F[1, 4], F[1, 5] = c * dt, -sn * dt, sn * dt, c * dt
        F[0, 3] = (-sn * s[4] - c * s[5]) * dt
        F[1, 3] = (c * s[4] - sn * s[5]) * dt
        F[2, 6], F[3, 7] = dt, dt
        s1[0] += (c * s[4] - sn * s[5]) * dt
        s1[1] += (sn * s[4] + c * s[5]) * dt
        s1[2] += s[6] * dt
        s1[3] += s[7] * dt
        a1[:] = a
    s1[_PSI] = wrap_kernel(s1[_PSI])
    FP = F @ P
    P1[:, :] = FP @ F.T
    for i in range(7):
        P1[4 + i, 4 + i] += q[i] * q[i] * dt
    for i in range(N):
        for j in range(i):
            m = 0.5 * (P1[i, j] + P1[j, i])
            P1[i, j] = m
            P1[j, i] = m


@njit(allocates=True)
def gate_kernel(P: np.ndarray, H: np.ndarray, R: np.ndarray, y: np.ndarray, ng: int) -> float:
    """The squared Mahalanobis distance of the innovation's first ``ng`` rows [-]."""
    S = H[:ng] @ P @ H[:ng].T + R[:ng, :ng]
    return float(y[:ng] @ np.linalg.solve(S, y[:ng]))


@njit(allocates=True)
def update_kernel(s: np.ndarray, P: np.ndarray, H: np.ndarray, R: np.ndarray, y: np.ndarray,
                  s1: np.ndarray, P1: np.ndarray) -> None:
    """The Kalman update of (s, P) by innovation y (Joseph form), into (s1, P1)."""
    PHt = P @ H.T
    S = H @ PHt + R
    K = np.linalg.solve(S, PHt.T).T          # P H^T S^-1 (S is symmetric)
    s1[:] = s + K @ y
    s1[_PSI] = wrap_kernel(s1[_PSI])
    IKH = np.eye(N) - K @ H
    P1[:, :] = IKH @ P @ IKH.T + K @ R @ K.T
    for i in range(N):
        for j in range(i):
            m = 0.5 * (P1[i, j] + P1[j, i])
            P1[i, j] = m
            P1[j, i] = m


def _chi2_quantile(p: float, dof: int) -> float:
    from scipy.stats import chi2
    return float(chi2.ppf(p, dof))


class Estimator:
    """The EKF. Feed it :meth:`measure` and :meth:`command`, move it with :meth:`advance`.

    :param params: the estimator's parameters (:data:`SCHEMA` names; defaults for the rest).
    :raises ValueError: on a bad parameter.
    """

    def __init__(self, params: Optional[Mapping[str, Any]] = None) -> None:
        p = schema.resolve(SCHEMA, params or {})
        self.p = p
        self.model = VehicleParams.from_dict(schema.section(p, 'model'))
        self.vp = pack_vehicle(self.model)
        self.n_act = self.model.n_act
        self.dt = float(p['period'])
        self.gates = {d: _chi2_quantile(p['gate'], d) for d in (1, 2, 3)}
        self.q_nominal = np.array([p['q_velocity']] * 3 + [p['q_yaw_rate'], p['yaw_bias_walk']] +
                                  [p['q_current']] * 2)
        self.q_kinematic = np.array([p['q_kinematic']] * 4 + [p['yaw_bias_walk']] +
                                    [p['q_current']] * 2)
        self._zero = np.zeros(4)
        #: the corrections the published estimate has still to take in, and their decay a step
        self.offset = np.zeros(N)
        self.decay = math.exp(-self.dt / p['output_tau']) if p['output_tau'] > 0.0 else 0.0
        self.k: Optional[int] = None        # the step the estimate is at
        self.k0 = 0                         # ... and the step it started at
        self.s = np.zeros(N)                # posterior at step k
        self.P = np.eye(N)
        self.a = np.zeros(self.n_act)       # actuator outputs of the nominal lags [N, N m]
        self.priors: Dict[int, Tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self.meas: Dict[int, List[Measurement]] = {}
        self.cmds: Dict[int, np.ndarray] = {}    # the command held from step k on
        self.rewind: Optional[int] = None
        self.streak = {k: 0 for k in KINDS}
        self.counts = {k: {c: 0 for c in (FUSED, LATE, REJECTED, REFUSED, TOO_LATE)}
                       for k in KINDS}
        self.nis: Dict[str, float] = {}      # the last normalized innovation of each sensor
        self.verdicts: Dict[int, str] = {}   # the gate's first verdict on each measurement

    # -- inputs ----------------------------------------------------------------------------
    def step_of(self, t: float) -> int:
        """The grid step of a time [s]."""
        return int(math.floor(t / self.dt + 0.5))

    @property
    def t(self) -> Optional[float]:
        """The time of the estimate [s], None before the first :meth:`advance`."""
        return None if self.k is None else self.k * self.dt

    def measure(self, m: Measurement) -> str:
        """Take a measurement: refused (NaN/Inf), held (ahead of the estimate, fused when it
        gets there), late (fused at its stamp at the next :meth:`advance`) or too late
        (older than ``history``). Gating happens when it is fused."""
        if m.kind not in KINDS:
            raise ValueError(f'unknown sensor {m.kind!r}')
        # a NaN or Inf anywhere makes the sum non-finite (inf - inf is NaN too)
        if not math.isfinite(float(np.sum(m.z)) + float(np.sum(m.var)) + m.stamp) or \
                float(np.min(m.var)) < 0.0:
            self.counts[m.kind][REFUSED] += 1
            return REFUSED
        j = self.step_of(m.stamp)
        if self.k is not None and j <= self.k:
            if self.k - j > self.p['history'] / self.dt or j not in self.priors:
                self.counts[m.kind][TOO_LATE] += 1
                return TOO_LATE
            self.meas.setdefault(j, []).append(m)
            self.rewind = j if self.rewind is None else min(self.rewind, j)
            self.counts[m.kind][LATE] += 1
            return LATE
        self.meas.setdefault(j, []).append(m)
        return HELD

    def command(self, t: float, wrench: np.ndarray) -> None:
        """The wrench commanded at t [s], held until the next one [N, N m]."""
        j = self.step_of(t)
        w = np.asarray(wrench, dtype=float)
        if w.shape != (4,) or not np.all(np.isfinite(w)):
            return
        self.cmds[j] = w.copy()
        if self.k is not None and j < self.k and j in self.priors:
            # a command for a step already predicted through: run it again with it
            self.rewind = j if self.rewind is None else min(self.rewind, j)

    # -- the filter ------------------------------------------------------------------------
    def _initial(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        p = self.p
        s = np.zeros(N)
        s[:4] = p['initial_pose']
        sd = np.array([p['initial_position_std']] * 3 + [p['initial_yaw_std']] +
                      [p['initial_speed_std']] * 4 + [p['yaw_bias'],
                                                      p['initial_current_std'],
                                                      p['initial_current_std']])
        return s, np.diag(sd ** 2), np.zeros(self.n_act)

    def _cmd_for(self, k: int) -> Optional[np.ndarray]:
        """The command held over step k -> k + 1 (the newest at or before k), or None when
        there is none within ``command_timeout``."""
        limit = int(round(self.p['command_timeout'] / self.dt))
        for j in range(k, k - limit - 1, -1):
            c = self.cmds.get(j)
            if c is not None:
                return c
        return None

    def _predict(self, s: np.ndarray, P: np.ndarray, a: np.ndarray, k: int
                 ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Prior at step k + 1 from the posterior at step k (:func:`predict_kernel`)."""
        p = self.p
        cmd = self._cmd_for(k) if p['process'] == 'nominal' else None
        if cmd is None:
            q = self.q_kinematic
        else:
            q = self.q_nominal
        s1, P1, a1 = np.empty(N), np.empty((N, N)), np.empty(self.n_act)
        predict_kernel(s, P, a, self._zero if cmd is None else cmd, cmd is not None, self.vp,
                       self.dt, q, s1, P1, a1)
        return s1, P1, a1

    def _model(self, m: Measurement, s: np.ndarray
               ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """(innovation, H, R) of a measurement against state s, and how many of its first
        rows are gated."""
        if m.kind == 'imu':
            H = np.zeros((2, N))
            H[0, _PSI], H[0, _B], H[1, _R] = 1.0, 1.0, 1.0
            y = np.array([wrap_angle(float(m.z[0] - s[_PSI] - s[_B])), m.z[1] - s[_R]])
            return y, H, np.diag(m.var[:2]), 1
        if m.kind == 'dvl':
            H = np.zeros((3, N))
            H[0, 4], H[1, 5], H[2, 6] = 1.0, 1.0, 1.0
            return m.z[:3] - s[4:7], H, np.diag(m.var[:3]), 3
        if m.kind == 'depth':
            rg = self.p['depth.density'] * G
            H = np.zeros((1, N))
            H[0, 2] = 1.0
            z = depth_of(float(m.z[0]), self.p['depth.density'], self.p['depth.p_atm'])
            return np.array([z - s[2]]), H, np.array([[m.var[0] / rg ** 2]]), 1
        H = np.zeros((3, N))
        H[0, 0], H[1, 1], H[2, 2] = 1.0, 1.0, 1.0
        return m.z[:3] - s[:3], H, np.diag(m.var[:3]), 2

    def _update(self, s: np.ndarray, P: np.ndarray, m: Measurement
                ) -> Tuple[np.ndarray, np.ndarray]:
        y, H, R, ng = self._model(m, s)
        d2 = gate_kernel(P, H, R, y, ng)
        accept = d2 <= self.gates[ng]
        verdict = self.verdicts.get(id(m))
        if verdict is None:                 # its first fusion: the counts and the streak
            self.nis[m.kind] = d2
            if not accept and self.p['gate_reset'] and \
                    self.streak[m.kind] >= self.p['gate_reset']:
                accept, verdict = True, 'forced'
            else:
                verdict = FUSED if accept else REJECTED
            self.verdicts[id(m)] = verdict
            self.streak[m.kind] = 0 if accept else self.streak[m.kind] + 1
            self.counts[m.kind][FUSED if accept else REJECTED] += 1
        elif verdict == 'forced':           # run again: as it was decided the first time
            accept = True
        if not accept:
            return s, P
        s1, P1 = np.empty(N), np.empty((N, N))
        update_kernel(s, P, H, R, y, s1, P1)
        return s1, P1

    def _fuse(self, s: np.ndarray, P: np.ndarray, k: int) -> Tuple[np.ndarray, np.ndarray]:
        for m in sorted(self.meas.get(k, ()), key=lambda m: (m.stamp, KINDS.index(m.kind))):
            s, P = self._update(s, P, m)
        return s, P

    def advance(self, t: float) -> None:
        """Move the estimate to t [s] (a grid step at or after its present one), fusing what
        has come, late measurements at their stamps. What each update (and each re-run of
        the steps since a late measurement) moves the estimate by is taken into the
        published estimate over ``output_tau`` (:meth:`estimate`)."""
        K = self.step_of(t)
        if self.k is None:
            self.priors[K] = self._initial()
            s, P, a = self.priors[K]
            self.s, self.P = self._fuse(s, P, K)
            self.a, self.k, self.k0 = a, K, K
            return
        if self.rewind is not None:
            j, self.rewind = self.rewind, None
            before = self.s
            s, P, a = self.priors[j]
            s, P = self._fuse(s, P, j)
            for i in range(j, self.k):
                _, s, P, a = self._step(s, P, a, i)
            self.s, self.P, self.a = s, P, a
            if j > self.k0:         # a sample of the first step is part of the start
                self._correction(before, s)
        for i in range(self.k, K):
            prior, self.s, self.P, self.a = self._step(self.s, self.P, self.a, i)
            self._correction(prior, self.s)
            self.offset *= self.decay
            self.k = i + 1
        if len(self.priors) > 1.5 * self.p['history'] / self.dt + 100:
            self._prune()

    def _step(self, s: np.ndarray, P: np.ndarray, a: np.ndarray, i: int
              ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Step i -> i + 1 from the posterior (s, P, a) at i: the prior at i + 1, kept for a
        re-run, and (prior state, posterior state, its covariance, actuator outputs)."""
        prior = self._predict(s, P, a, i)
        self.priors[i + 1] = prior
        s1, P1 = self._fuse(prior[0], prior[1], i + 1)
        return prior[0], s1, P1, prior[2]

    def _correction(self, before: np.ndarray, after: np.ndarray) -> None:
        """An update moved the estimate from ``before`` to ``after``: the published one takes
        the move in over ``output_tau``."""
        if self.decay > 0.0:
            d = after - before
            d[_PSI] = math.remainder(float(d[_PSI]), 2.0 * math.pi)
            self.offset += d

    def _prune(self) -> None:
        keep = self.k - int(math.ceil(self.p['history'] / self.dt)) - 1
        for j in [j for j in self.meas if j < keep]:
            for m in self.meas.pop(j):
                self.verdicts.pop(id(m), None)
        for d in (self.priors, self.cmds):
            for j in [j for j in d if j < keep]:
                del d[j]

    # -- outputs ---------------------------------------------------------------------------
    @property
    def current(self) -> Tuple[np.ndarray, np.ndarray]:
        """The current's estimate: (c_x, c_y) in ``odom`` [m/s] and their std [m/s]."""
        i = _CX
        return self.s[i:i + 2].copy(), np.sqrt(np.diag(self.P)[i:i + 2])

    def estimate(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The published estimate: (eta [x, y, z, psi], nu [u, v, w, r], the filter's
        covariance of its 11 states). It is the filter's state less the part of its recent
        corrections not yet taken in (``output_tau``)."""
        out = self.s - self.offset
        out[_PSI] = wrap_angle(float(out[_PSI]))
        return out[:4].copy(), out[4:8].copy(), self.P.copy()
