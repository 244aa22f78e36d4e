"""What the guidance takes from the nominal model: the pivot point, the turn drift, the pivot's
sway inertia and the lever of a turn (docs/controller.md)."""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np

from ..jit import njit

#: the largest share of its speed per radian that a turn may give a puck across its former
#: course, 1 - M_uu / M_vv, for the thrust direction to steer it (:func:`steers_by_line`)
PUCK_TURN = 0.1


@njit
def _pivot_at(px: float, py: float, x: float, y: float, psi: float) -> Tuple[float, float]:
    """World position of the pivot (px, py) of a body at (x, y, psi)."""
    c, s = math.cos(psi), math.sin(psi)
    return x + c * px - s * py, y + s * px + c * py


@njit
def _lever(px: float, py: float, c: float, s: float) -> Tuple[float, float]:
    """L = R(psi) (y_P, -x_P), cos and sin of psi given: how the body origin moves against the
    pivot per radian of turn [m/rad]."""
    return py * c + px * s, py * s - px * c


def pivot_point(M_inv: np.ndarray) -> tuple:
    """The body point [x, y] [m] whose acceleration a pure yaw moment leaves at zero.

    From nu_dot = M^-1[:, N] N the point at (x, y) accelerates by
    N (M^-1[u, r] - M^-1[r, r] y, M^-1[v, r] + M^-1[r, r] x); both vanish at
    x = -M^-1[v, r] / M^-1[r, r], y = M^-1[u, r] / M^-1[r, r] (Table 3: about the CG, (0.46,
    0.50)). Its velocity changes only by the thrust, so the guidance steers this point: the
    body origin swings by r x (x_g, y_g) whenever the vehicle turns, which a guidance of the
    origin would read as sway.
    """
    return (float(-M_inv[1, 3] / M_inv[3, 3]), float(M_inv[0, 3] / M_inv[3, 3]))


def _pivot_sway(M_inv: np.ndarray, force: np.ndarray) -> float:
    """Sideways acceleration of the pivot under a body force ``force`` at the origin: with
    nu_dot = M^-1 force, the pivot at (x_P, y_P) accelerates by nu_dot_v + x_P nu_dot_r."""
    px, _ = pivot_point(M_inv)
    a = M_inv @ force
    return float(a[1] + px * a[3])


def turn_drift(M_inv: np.ndarray, d_lin: np.ndarray, d_vr: float) -> float:
    """Sway of the pivot per radian of a slow turn [m/s per rad].

    Turning at r about the pivot (x_P, y_P) moves the body origin at nu = (r y_P, -r x_P, 0, r);
    its linear damping -D nu accelerates the pivot sideways (:func:`_pivot_sway`) by a constant
    times r. So a turn by dpsi changes the pivot's sway by that constant times dpsi, and a
    turn back returns it (the sway damping is too weak to remove it in between). Table 3:
    -0.051 m/s per rad (the plant, turning slowly: -0.048).
    """
    px, py = pivot_point(M_inv)
    nu = np.array([py, -px, 0.0, 1.0])
    f = -np.asarray(d_lin, dtype=float) * nu
    f[1] -= d_vr * nu[3]
    return _pivot_sway(M_inv, f)


def sway_mass(M_inv: np.ndarray) -> float:
    """The pivot's sway inertia [kg]: a sway force F at the body origin accelerates the pivot
    sideways by F / sway_mass (and not along the bow)."""
    return 1.0 / _pivot_sway(M_inv, np.array([0.0, 1.0, 0.0, 0.0]))


def lever_floor(M_inv: np.ndarray, psi: float) -> Tuple[float, float]:
    """What is left in world x and y of a unit sway motion of the pivot [m per m] once a turn
    has taken out all it can, at heading ``psi`` [rad].

    A turn by theta moves the body origin by theta L against the pivot, L = R(psi) (y_P, -x_P):
    of the pivot's sway e_v (the body y axis) the part along L goes, e_v - (e_v . L^) L^ stays
    (Table 3: |e_v - (e_v . L^) L^| = 0.74; at heading 0, 0.50 in x and 0.54 in y). With the
    heading held, all of it stays: (|sin psi|, |cos psi|).
    """
    px, py = pivot_point(M_inv)
    c, s = math.cos(psi), math.sin(psi)
    lx, ly = _lever(px, py, c, s)
    n = math.hypot(lx, ly)
    lx, ly = lx / n, ly / n
    vx, vy = -s, c                          # the body y axis in the world
    dot = vx * lx + vy * ly
    return abs(vx - dot * lx), abs(vy - dot * ly)


def steers_by_line(M: np.ndarray, d_lin: np.ndarray, d_quad: np.ndarray, drift: float,
                   puck_tau: float, keep_radius: float, keep_tilt: float) -> bool:
    """Whether the line-of-sight guidance steers this vehicle, not the thrust direction:
    nominal mass matrix ``M``, damping ``d_lin``/``d_quad``, its :func:`turn_drift` ``drift``
    [m/s per rad] and the guidance's ``puck_tau`` [s], ``keep_radius`` [m], ``keep_tilt`` [rad].

    The thrust direction is for a puck: it steers a world-frame thrust direction, and it holds
    a set-point through the turn drift, a held tilt theta0 moving the pivot sideways at
    drift * theta0, at most |drift| keep_tilt. So it steers only a vehicle of all three kinds
    below, the first two within the same time ``puck_tau`` [s]:

    - its sway decays slower than puck_tau at 5 cm/s, M_vv / (Y_v + 0.05 Y_vv) > puck_tau
      (its velocity does not follow the bow),
    - its station keeping, at the tilt limit, moves it across keep_radius [m] within
      puck_tau: keep_radius / (|drift| keep_tilt) <= puck_tau (Table 3: 33 s), and
    - a turn keeps its velocity in the world: with mu = M_vv / M_uu, a turn by theta at the
      surge speed u moves it across its former course at u theta (1 - 1 / mu) beside the
      lateral momentum it had (docs/controller.md, "The sway at the stop"), so
      |1 - 1 / mu| <= :data:`PUCK_TURN` (Table 3: 0.05).

    Any other vehicle gets the line: on a puck without turn drift (its pivot near its origin)
    the thrust direction's hold cannot move it sideways; and of the envelope's slow-sway
    vehicles with a turn drift (1 - 1 / mu 0.11-0.45), the line brought 13 of 13 runs in, the
    thrust direction 5 (docs/controller.md, "Which guidance steers"). puck_tau 0 keeps the
    thrust direction for every vehicle.
    """
    if puck_tau <= 0.0:
        return False
    if M[1, 1] < puck_tau * (d_lin[1] + 0.05 * d_quad[1]):
        return True
    if abs(1.0 - M[0, 0] / M[1, 1]) > PUCK_TURN:
        return True
    return keep_radius > puck_tau * abs(drift) * keep_tilt
