"""The vehicle's navigation sensors, simulated from the plant's true state (docs/estimation.md).

Each sensor samples the truth at its rate on the control grid, adds its errors and is
delivered after its latency, stamped with the time it measured:

- AHRS/IMU (``imu``): heading with a slowly drifting bias (a random walk), yaw rate, and the
  specific force in the body frame (``sensor_msgs/Imu``);
- DVL (``dvl``): body velocity u, v, w (``geometry_msgs/TwistWithCovarianceStamped``), with
  bottom lock lost above ``max_altitude`` over the seabed, inside ``outage`` or while
  ``enabled`` is false (on demand);
- depth (``depth``): pressure from depth, p_atm + rho g (-z) (``sensor_msgs/FluidPressure``);
- GNSS (``gnss``): position fixes while the vehicle is at the surface, and USBL (``usbl``):
  position fixes under water, both (``geometry_msgs/PoseWithCovarianceStamped``) with metre-level
  noise, latency and outliers.

Every sensor also has ``latency`` [s], ``dropout`` (the probability a sample is lost [-]) and
``outlier_prob`` / ``outlier_size`` (a sample thrown off by that much [-], [units]). The draws
come from their own stream of the plant's seed, so switching the sensors on does not change
the plant's random processes. The plant node publishes what :meth:`SensorSuite.step` delivers
and the headless ``sim`` feeds the same to the estimator: both run this code.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Dict, List, Mapping, Tuple

import numpy as np

from . import schema
from .dynamics import rhs_kernel, wrap_angle

#: standard gravity [m/s^2]
G = 9.80665
#: the sensors, in the order their samples of one instant are delivered
KINDS = ('imu', 'dvl', 'depth', 'gnss', 'usbl')
#: what each sensor's vector z holds
FIELDS = {'imu': ('yaw', 'yaw_rate', 'a_x', 'a_y', 'a_z'), 'dvl': ('u', 'v', 'w'),
          'depth': ('pressure',), 'gnss': ('x', 'y', 'z'), 'usbl': ('x', 'y', 'z')}
#: the sensors that fix the position
FIXES = ('gnss', 'usbl')
#: each sensor's topic, relative to the vehicle's namespace (the plant publishes them)
TOPICS = {'imu': 'imu/data', 'dvl': 'dvl/twist', 'depth': 'depth/pressure',
          'gnss': 'gnss/pose', 'usbl': 'usbl/pose'}


def _common(kind: str, rate: float, latency: float) -> Tuple[Tuple[str, Any, str, Any], ...]:
    return (
        (f'{kind}.rate', rate, 'sample rate [Hz]', schema.positive),
        (f'{kind}.latency', latency, '... delay from the measurement to its delivery; the '
         'message is stamped with the measurement time [s]', schema.non_negative),
        (f'{kind}.dropout', 0.0, '... probability that a sample is lost [-]',
         schema.between(0.0, 1.0)),
        (f'{kind}.outlier_prob', 0.0, '... probability that a sample is an outlier [-]',
         schema.between(0.0, 1.0)),
    )


def _fix(kind: str, latency: float, std: float, z_std: float
         ) -> Tuple[Tuple[str, Any, str, Any], ...]:
    """The rows of a position-fix sensor (1 Hz, outliers 20 m off)."""
    return (*_common(kind, 1.0, latency),
            (f'{kind}.std', std, 'horizontal position noise per axis [m]', schema.non_negative),
            (f'{kind}.z_std', z_std, 'vertical position noise [m]', schema.non_negative),
            (f'{kind}.outlier_size', 20.0, 'horizontal position error of an outlier [m]',
             schema.non_negative))


#: the sensors' parameters (plant ``sensors.<name>``): (name, default, description, check).
#: The estimator's assumed noise defaults to the same numbers (``estimator.PARAMETERS``).
PARAMETERS: Tuple[Tuple[str, Any, str, Any], ...] = (
    ('enabled', False, 'simulate and publish the navigation sensors', schema.boolean),
    *_common('imu', 100.0, 0.0),
    ('imu.yaw_std', 0.00873, 'heading noise (0.5 deg) [rad]', schema.non_negative),
    ('imu.yaw_bias', 0.00873, 'std of the initial heading bias, drawn once per run [rad]',
     schema.non_negative),
    ('imu.yaw_bias_walk', 2.0e-4, 'random walk of the heading bias [rad/sqrt(s)]',
     schema.non_negative),
    ('imu.rate_std', 0.002, 'yaw-rate noise [rad/s]', schema.non_negative),
    ('imu.accel_std', 0.02, 'accelerometer noise [m/s^2]', schema.non_negative),
    ('imu.outlier_size', 0.5, 'heading error of an outlier [rad]', schema.non_negative),
    *_common('dvl', 5.0, 0.0),
    ('dvl.std', 0.01, 'velocity noise per axis [m/s]', schema.non_negative),
    ('dvl.enabled', True, 'bottom lock on demand: false, no velocity (run time)', schema.boolean),
    ('dvl.max_altitude', 80.0, 'bottom lock is lost higher than this over the seabed [m]',
     schema.positive),
    ('dvl.seabed_depth', 50.0, 'depth of the (flat) seabed [m]', schema.positive),
    ('dvl.outage', [0.0, 0.0], 'bottom lock lost from the first to the second time (equal: '
     'never) [s]', schema.vector(2, schema.non_negative)),
    ('dvl.outlier_size', 0.5, 'velocity error of an outlier [m/s]', schema.non_negative),
    *_common('depth', 10.0, 0.0),
    ('depth.std', 100.0, 'pressure noise (100 Pa is about 1 cm) [Pa]', schema.non_negative),
    ('depth.density', 1025.0, 'water density [kg/m^3]', schema.positive),
    ('depth.p_atm', 101325.0, 'atmospheric pressure at the surface [Pa]', schema.positive),
    ('depth.outlier_size', 5000.0, 'pressure error of an outlier [Pa]', schema.non_negative),
    *_fix('gnss', 0.0, 1.0, 1.5),
    ('gnss.max_depth', 0.2, 'fixes only while the antenna is this close to the surface [m]',
     schema.non_negative),
    *_fix('usbl', 0.5, 0.5, 0.5),
    ('usbl.outlier_at', 0.0, 'a fix measured at this time is an outlier (0: none) [s]',
     schema.non_negative),
)
SCHEMA: Dict[str, schema.Param] = {
    f'sensors.{name}': schema.Param(default, desc, check)
    for name, default, desc, check in PARAMETERS}


@dataclass(frozen=True)
class Measurement:
    """One sensor sample: what it measured (``z``, :data:`FIELDS`), when (``stamp``), and
    when it reaches its reader (``deliver``)."""

    kind: str
    stamp: float          # measurement time [s]
    deliver: float        # delivery time, stamp + latency [s]
    z: np.ndarray         # the sample [rad, rad/s, m/s^2 | m/s | Pa | m]
    var: np.ndarray       # the variance of each element of z, as the sensor states it


def depth_of(pressure: float, density: float, p_atm: float) -> float:
    """z [m] (up, negative under water) of a pressure [Pa]: -(p - p_atm) / (rho g)."""
    return -(pressure - p_atm) / (density * G)


class SensorSuite:
    """The sensors of one vehicle, stepped on the control grid by its plant.

    :param params: the plant's parameters (``sensors.*``, ``seed``).
    """

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.p = schema.section(schema.resolve(SCHEMA, params, strict=False), 'sensors')
        self.enabled = bool(self.p['enabled'])
        self.rng = np.random.default_rng([int(params.get('seed', 0)), 3])
        self.bias = float(self.rng.standard_normal()) * self.p['imu.yaw_bias']
        self.next = {k: 0.0 for k in KINDS}    # when each sensor samples next [s]
        self.queue: List[Measurement] = []     # measured, not yet delivered
        self.t_bias = 0.0

    def configure(self, params: Mapping[str, Any]) -> None:
        """Take run-time changes (``sensors.dvl.enabled``, for one) of the plant's values."""
        self.p.update(schema.section(params, 'sensors'))

    def _due(self, kind: str, t: float) -> bool:
        if t < self.next[kind] - 1e-9:
            return False
        period = 1.0 / self.p[f'{kind}.rate']
        # the next sample on the sensor's own grid after t
        self.next[kind] = (math.floor(t / period + 1e-6) + 1) * period
        return True

    def _walk_bias(self, t: float) -> None:
        dt = t - self.t_bias
        if dt > 0.0:
            self.bias += self.p['imu.yaw_bias_walk'] * math.sqrt(dt) * self.rng.standard_normal()
            self.t_bias = t

    def _sample(self, kind: str, t: float, x: np.ndarray, x_dot: np.ndarray) -> np.ndarray:
        p, n = self.p, self.rng.standard_normal
        outlier = p[f'{kind}.outlier_prob'] > 0.0 and self.rng.random() < p[f'{kind}.outlier_prob']
        if kind == 'imu':
            self._walk_bias(t)
            u, v, r = x[4], x[5], x[7]
            acc = np.array([x_dot[4] - r * v, x_dot[5] + r * u, x_dot[6] + G])
            yaw = x[3] + self.bias + p['imu.yaw_std'] * n()
            if outlier:
                yaw += p['imu.outlier_size'] * math.copysign(1.0, n())
            return np.array([wrap_angle(float(yaw)), x[7] + p['imu.rate_std'] * n(),
                             *(acc + p['imu.accel_std'] * n(3))])
        if kind == 'dvl':
            z = x[4:7] + p['dvl.std'] * n(3)
            if outlier:
                d = n(3)
                z = z + p['dvl.outlier_size'] * d / max(np.linalg.norm(d), 1e-12)
            return z
        if kind == 'depth':
            pr = p['depth.p_atm'] + p['depth.density'] * G * (-x[2]) + p['depth.std'] * n()
            return np.array([pr + (p['depth.outlier_size'] if outlier else 0.0)])
        z = np.array([x[0] + p[f'{kind}.std'] * n(), x[1] + p[f'{kind}.std'] * n(),
                      x[2] + p[f'{kind}.z_std'] * n()])
        at = p['usbl.outlier_at'] if kind == 'usbl' else 0.0
        if outlier or (at > 0.0 and abs(t - at) < 0.5 / p['usbl.rate']):
            a = self.rng.uniform(0.0, 2.0 * math.pi)
            z[:2] += p[f'{kind}.outlier_size'] * np.array([math.cos(a), math.sin(a)])
        return z

    def variance(self, kind: str) -> np.ndarray:
        """The variance of each element of a ``kind`` sample, as the sensor states it."""
        p = self.p
        if kind == 'imu':
            return np.array([p['imu.yaw_std'] ** 2, p['imu.rate_std'] ** 2,
                             *([p['imu.accel_std'] ** 2] * 3)])
        if kind == 'dvl':
            return np.full(3, p['dvl.std'] ** 2)
        if kind == 'depth':
            return np.array([p['depth.std'] ** 2])
        return np.array([p[f'{kind}.std'] ** 2, p[f'{kind}.std'] ** 2, p[f'{kind}.z_std'] ** 2])

    def available(self, kind: str, t: float, x: np.ndarray) -> bool:
        """Whether ``kind`` can measure at t [s] in state ``x``: the DVL needs bottom lock, the
        GNSS its antenna at the surface."""
        p = self.p
        if kind == 'dvl':
            t0, t1 = p['dvl.outage']
            return bool(p['dvl.enabled']) and not (t0 <= t < t1) and \
                p['dvl.seabed_depth'] + x[2] <= p['dvl.max_altitude']
        if kind == 'gnss':
            return x[2] >= -p['gnss.max_depth']
        return True

    def step(self, t: float, x: np.ndarray, u: np.ndarray, vp: np.ndarray
             ) -> List[Measurement]:
        """Sample what is due at t [s] from the plant state ``x`` under the held input ``u``
        (``vp``: the plant's packed vehicle, for the acceleration), and return what is
        delivered at t: in stamp order, then :data:`KINDS` order."""
        if not self.enabled:
            return []
        x_dot = np.empty_like(x)
        rhs_kernel(x, u, vp, x_dot)
        for kind in KINDS:
            if not self._due(kind, t):
                continue
            z = self._sample(kind, t, x, x_dot)
            lost = self.p[f'{kind}.dropout'] > 0.0 and self.rng.random() < \
                self.p[f'{kind}.dropout']
            if lost or not self.available(kind, t, x):
                continue
            self.queue.append(Measurement(kind, t, t + self.p[f'{kind}.latency'], z,
                                          self.variance(kind)))
        out = [m for m in self.queue if m.deliver <= t + 1e-9]
        if out:
            self.queue = [m for m in self.queue if m.deliver > t + 1e-9]
            out.sort(key=lambda m: (m.stamp, KINDS.index(m.kind)))
        return out
