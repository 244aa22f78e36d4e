"""Set-point and trajectory generators: the paper's cases, a fixed set-point and waypoints.

A generator returns (eta_d, eta_d_dot) at time t: eta_d = [x, y, z, psi] in ``odom`` [m, rad]
and its world-frame rate [m/s, rad/s] (the feed-forward; zero for set-points).
"""
from __future__ import annotations

from collections import deque
import math
from typing import Any, Deque, Dict, Mapping, Optional, Tuple

import numpy as np

from . import schema
from .dynamics import wrap_kernel
from .jit import njit

TRAJECTORY: Dict[str, schema.Param] = {
    'case': schema.Param('case1', 'reference: case1 (paper case 1), case2 (paper case 2), '
                         'setpoint or waypoints',
                         schema.one_of('case1', 'case2', 'setpoint', 'waypoints')),
    'setpoint': schema.Param([0.0, 0.0, 0.0, 0.0], 'set-point x, y, z [m] (z up), psi [rad] '
                             'for case setpoint', schema.vector(4)),
    'waypoints': schema.Param([0.0, 0.0, 0.0, 0.0], 'waypoints x, y, z, psi, ... (4 per '
                              'waypoint) for case waypoints [m, rad]', schema.vector()),
    'waypoint_radius': schema.Param(0.5, 'distance at which the next waypoint is taken [m]',
                                    schema.positive),
    'route_radius': schema.Param(0.25, 'a route (nav_msgs/Path on the trajectory node): '
                                 'distance at which its next waypoint is taken [m]',
                                 schema.positive),
    'rate': schema.Param(20.0, 'publication rate [Hz]', schema.positive),
}

#: The paper's case 1: eta_1d = [11, 8], eta_2d = [-5, 0.6] (z up: -5 m is 5 m deep)
CASE1 = (11.0, 8.0, -5.0, 0.6)
#: The paper's case 2 angular frequency of eta_1d = [3 sin(wt), 2 cos(wt)] [rad/s]
CASE2_OMEGA = 0.01

Reference = Tuple[np.ndarray, np.ndarray]
#: references the compiled loop computes itself (``reference_kernel``)
KIND_FIXED, KIND_CASE2 = 0, 1


@njit
def reference_kernel(kind: int, fixed: np.ndarray, t: float, eta_d: np.ndarray,
                     eta_d_dot: np.ndarray) -> None:
    """eta_d and eta_d_dot at time t of a fixed set-point or of the paper's case 2."""
    if kind == KIND_CASE2:
        w = CASE2_OMEGA
        eta_d[0], eta_d[1], eta_d[2], eta_d[3] = 3.0 * math.sin(w * t), 2.0 * math.cos(w * t), \
            -10.0, 0.0
        eta_d_dot[0], eta_d_dot[1] = 3.0 * w * math.cos(w * t), -2.0 * w * math.sin(w * t)
        eta_d_dot[2] = eta_d_dot[3] = 0.0
    else:
        for i in range(4):
            eta_d[i] = fixed[i]
            eta_d_dot[i] = 0.0


#: how far a set-point message is carried forward by its rate at most [s] (a set-point this much
#: older than the state is held as it is)
HOLD_HORIZON = 1.0


@njit
def extrapolate_kernel(eta_d: np.ndarray, eta_d_dot: np.ndarray, age: float,
                       out: np.ndarray) -> None:
    """:func:`extrapolate` into ``out``."""
    for i in range(4):
        out[i] = eta_d[i]
    if age != 0.0 and abs(age) <= HOLD_HORIZON:
        for i in range(4):
            out[i] += eta_d_dot[i] * age
        # wrapped only when it left [-pi, pi]: a fixed set-point stays bit for bit what it
        # was (the guidance plans its legs again when the set-point changes)
        if abs(out[3]) > math.pi:
            out[3] = wrap_kernel(out[3])


def extrapolate(eta_d: np.ndarray, eta_d_dot: np.ndarray, age: float) -> np.ndarray:
    """The set-point ``age`` seconds after its stamp (before it, for a negative age), carried by
    its rate: eta_d + eta_d_dot age, psi wrapped [m, rad] (a first-order hold; within
    HOLD_HORIZON, else held as it is).

    A generator publishes at its own rate (20 Hz), and its message for a time may arrive before
    or after the state of that time. A moving set-point held as it came would be off by up to
    a period (1.5 mm at case 2's 0.03 m/s), and by as much as the timer's jitter in sim time
    between the graph and the headless run. The controller node and both headless loops
    carry it forward so.
    """
    if age == 0.0 or not np.any(eta_d_dot):
        return eta_d                        # nothing to carry (a fixed set-point: as it is)
    out = np.empty(4)
    extrapolate_kernel(np.asarray(eta_d, dtype=float), np.asarray(eta_d_dot, dtype=float),
                       float(age), out)
    return out


#: a route waypoint farther than this from the origin or from the one before is absurd [m]
ROUTE_LIMIT = 1.0e4


def check_route(waypoints: np.ndarray) -> Optional[str]:
    """Why a route (n x 4 waypoints x, y, z [m], psi [rad]) must be refused, or None."""
    wp = np.asarray(waypoints, dtype=float)
    if wp.ndim != 2 or wp.shape[1] != 4:
        return f'waypoints must be n x 4, got shape {wp.shape}'
    if not np.all(np.isfinite(wp)):
        bad = int(np.argmax(~np.all(np.isfinite(wp), axis=1)))
        return f'waypoint {bad} has NaN/Inf'
    far = np.abs(wp[:, :3]) > ROUTE_LIMIT
    if np.any(far):
        return f'waypoint {int(np.argmax(np.any(far, axis=1)))} lies beyond {ROUTE_LIMIT:g} m'
    if len(wp) > 1:
        legs = np.linalg.norm(np.diff(wp[:, :3], axis=0), axis=1)
        if np.any(legs > ROUTE_LIMIT):
            return f'leg {int(np.argmax(legs))} is longer than {ROUTE_LIMIT:g} m'
    return None


class Trajectory:
    """The reference of one run (see the module docstring).

    :raises ValueError: on bad parameters (for example waypoints not a multiple of 4).
    """

    def __init__(self, params: Optional[Mapping[str, Any]] = None) -> None:
        p = schema.resolve(TRAJECTORY, params or {})
        self.params = p
        self.case = p['case']
        wp = np.asarray(p['waypoints'], dtype=float)
        if self.case == 'waypoints' and (wp.size == 0 or wp.size % 4):
            raise ValueError(f'parameter waypoints: needs 4 values per waypoint, got {wp.size}')
        self.waypoints = wp.reshape(-1, 4) if wp.size % 4 == 0 else wp.reshape(1, -1)
        self.index = 0

    def reference(self, t: float, eta: Optional[np.ndarray] = None) -> Reference:
        """eta_d and eta_d_dot at time ``t`` [s]; waypoints advance when ``eta`` is near."""
        zero = np.zeros(4)
        if self.case == 'case1':
            return np.array(CASE1), zero
        if self.case == 'case2':
            eta_d, eta_d_dot = np.empty(4), np.empty(4)
            reference_kernel(KIND_CASE2, zero, float(t), eta_d, eta_d_dot)
            return eta_d, eta_d_dot
        if self.case == 'setpoint':
            return np.array(self.params['setpoint'], dtype=float), zero
        target = self.waypoints[self.index]
        if eta is not None and self.index < len(self.waypoints) - 1 and \
                np.linalg.norm(np.asarray(eta[:3]) - target[:3]) < self.params['waypoint_radius']:
            self.index += 1
            target = self.waypoints[self.index]
        return target.copy(), zero

    def compiled_kind(self) -> Optional[Tuple[int, np.ndarray]]:
        """(kind, fixed set-point) for ``reference_kernel``, or None (waypoints depend on the
        state, so they stay with :meth:`reference`)."""
        if self.case == 'case2':
            return KIND_CASE2, np.zeros(4)
        if self.case in ('case1', 'setpoint'):
            return KIND_FIXED, self.reference(0.0)[0]
        return None


#: stamps this close are one sample's [s]
SAME_STAMP = 1.0e-6
#: how far ahead the trajectory node sends a reference of time alone [s]: a lockstep graph's
#: controller has each sample before the state of its time even when the node lags behind
#: the clock (measured: up to 0.22 s behind on a loaded machine)
PREVIEW = 0.5


class ReferenceBuffer:
    """The last set-points (``setpoint``) and rates (``setpoint_twist``) a controller received,
    and the one due at a state's time.

    A generator may send a sample ahead of its time: the trajectory node sends each one up to
    :data:`PREVIEW` early, so that in a lockstep graph it is there before the state of its
    time, and which sample a period uses does not hang on DDS timing. A sample is due once the
    state's time reaches its stamp, or at once when stamped more than :data:`HOLD_HORIZON` ahead (a
    clock of its own: a user's wall-clock stamp on a sim-time graph). The newest due sample to
    arrive is used (a sample that arrives is meant to replace what came before), with the rate
    of the same stamp if one came, else the newest due rate; with none due, the newest.
    """

    SIZE = 64

    def __init__(self) -> None:
        self.poses: Deque[Tuple[float, np.ndarray]] = deque(maxlen=self.SIZE)
        self.rates: Deque[Tuple[float, np.ndarray]] = deque(maxlen=self.SIZE)

    def __bool__(self) -> bool:
        """Whether any set-point came."""
        return bool(self.poses)

    @property
    def has_rate(self) -> bool:
        """Whether any set-point rate came."""
        return bool(self.rates)

    def add_pose(self, stamp: float, eta_d: np.ndarray) -> None:
        """A set-point eta_d [m, rad] stamped ``stamp`` [s]."""
        self.poses.append((float(stamp), np.array(eta_d, dtype=float)))

    def add_rate(self, stamp: float, eta_d_dot: np.ndarray) -> None:
        """A set-point rate eta_d_dot (world frame) [m/s, rad/s] stamped ``stamp`` [s]."""
        self.rates.append((float(stamp), np.array(eta_d_dot, dtype=float)))

    @staticmethod
    def _due(items: Deque[Tuple[float, np.ndarray]], t: float
             ) -> Optional[Tuple[float, np.ndarray]]:
        for stamp, v in reversed(items):
            if stamp <= t + SAME_STAMP or stamp > t + HOLD_HORIZON:
                return stamp, v
        return items[-1] if items else None

    def due(self, t: float) -> Tuple[float, np.ndarray, np.ndarray]:
        """(stamp [s], eta_d [m, rad], eta_d_dot [m/s, rad/s]) of the set-point due at ``t``
        [s]; a set-point must have come (``bool(buffer)``)."""
        stamp, eta_d = self._due(self.poses, t)
        for s, v in reversed(self.rates):
            if abs(s - stamp) <= SAME_STAMP:
                return stamp, eta_d, v
        rate = self._due(self.rates, t)
        return stamp, eta_d, (rate[1] if rate is not None else np.zeros(4))

    def restart(self, t: float, t_last: float) -> None:
        """The time went back from ``t_last`` to ``t`` [s] (a new run): the samples of the new
        timeline (stamped within :data:`HOLD_HORIZON` of ``t``) are kept; with none, the
        set-point and rate in use at ``t_last``, stamped no later than ``t``."""
        if not self.poses:
            return
        near = [(s, v) for s, v in self.poses if abs(s - t) <= HOLD_HORIZON]
        if near:
            rates = [(s, v) for s, v in self.rates if abs(s - t) <= HOLD_HORIZON]
            self.poses.clear()
            self.rates.clear()
            self.poses.extend(near)
            self.rates.extend(rates)
            return
        stamp, eta_d, eta_d_dot = self.due(t_last)
        self.poses.clear()
        self.rates.clear()
        self.add_pose(min(stamp, t), eta_d)
        self.add_rate(min(stamp, t), eta_d_dot)
