"""The approach to a far fixed set-point in legs, each from a turn on the spot
(thrust-direction guidance)."""
from __future__ import annotations

import math

import numpy as np

from ..dynamics import wrap_kernel
from ..jit import njit
from .layout import (_CUR, _INT_X, _INT_Y, _KEPT, _KEY_KIND, _KEY_MOVING, _KEY_PSI, _KEY_STATIC,
                     _KEY_X, _KEY_Y, _TURNING, _VANE, _WP_ASTERN, _WP_BEARING, _WP_SET, _WP_X,
                     _WP_Y)
from .model import _pivot_at
from .params import GuidanceParams


@njit
def _leg_kernel(p: GuidanceParams, px: float, py: float, gs: np.ndarray, psi: float,
                eta_d: np.ndarray, eta_d_dot: np.ndarray, hx: float, hy: float, vx: float,
                vy: float, target: np.ndarray) -> None:
    """The target of the present leg into ``target``.

    A fixed set-point farther than d_wp / 2 is reached in legs that each start from rest
    with a turn on the spot, the propeller off (``turn_tol``), and then run straight:

    - the first leg runs to a
      waypoint W on L, d_wp behind the target (or ahead of it, to back in, whichever is
      nearer), with the bow held on the leg's bearing (``leg_tilt``), and stops there;
    - the final leg turns onto L and runs it to the target.

    Pushed out of station keeping farther than that (a current not yet found, or the goal's
    jump with the weathervane's turn), the legs are planned again, to the weathervaned line:
    at rest abeam of L no tilt moves the vehicle back.

    Why the turn comes first, with no thrust: a turn while thrusting, or with the surge
    channel holding the pivot's surge at zero, leaves sway that only a bow swing past the
    leg's bearing removes later; a turn with the propeller off leaves almost none.
    A closer set-point, or a moving one, is approached directly.

    (hx, hy) is the pivot's world position now [m], (vx, vy) its world velocity [m/s].
    """
    static = abs(eta_d_dot[0]) + abs(eta_d_dot[1]) < 1e-12
    kind = _KEY_STATIC if static else _KEY_MOVING
    changed = kind != gs[_KEY_KIND] or (static and (
        eta_d[0] != gs[_KEY_X] or eta_d[1] != gs[_KEY_Y] or eta_d[3] != gs[_KEY_PSI]))
    # pushed out of station keeping, farther than a leg plan starts (a current the vane has
    # not yet found, or the goal's jump with the vane's turn): plan the legs again, to the
    # weathervaned line if there is one, since at rest away from L no tilt moves it back
    psid = eta_d[3]
    pushed = False
    if not changed and static and gs[_KEPT] != 0.0 and gs[_WP_SET] == 0.0 and \
            gs[_TURNING] == 0.0 and p.d_wp > 0.0:
        if gs[_CUR] != 0.0:
            psid += gs[_VANE]
        gx, gy = _pivot_at(px, py, eta_d[0], eta_d[1], psid)
        pushed = math.hypot(hx - gx, hy - gy) >= 0.5 * min(p.d_wp, p.d_wp_min)
    if changed or pushed:
        gs[_KEY_KIND] = kind
        gs[_KEY_X], gs[_KEY_Y], gs[_KEY_PSI] = eta_d[0], eta_d[1], eta_d[3]
        gs[_WP_SET] = 0.0
        gs[_TURNING] = 0.0
        gs[_KEPT] = 0.0
        if changed:
            gs[_CUR] = gs[_VANE] = 0.0
        if static and p.d_wp > 0.0:
            tx, ty = math.cos(psid), math.sin(psid)
            gx, gy = _pivot_at(px, py, eta_d[0], eta_d[1], psid)
            s0 = (hx - gx) * tx + (hy - gy) * ty
            c0 = -(hx - gx) * ty + (hy - gy) * tx
            d = p.d_wp
            if abs(s0) > d:
                # a start far along L: a shorter final leg keeps the first near L's direction
                d = max(min(d, abs(s0) - abs(c0) / math.tan(p.wp_angle)), min(d, p.d_wp_min))
            if math.hypot(s0, c0) >= 0.5 * min(p.d_wp, p.d_wp_min):
                gs[_TURNING] = 1.0
                wx, wy = gx - d * tx, gy - d * ty
                if math.hypot(gx + d * tx - hx, gy + d * ty - hy) < math.hypot(wx - hx, wy - hy):
                    wx, wy = gx + d * tx, gy + d * ty
                brg = math.atan2(wy - hy, wx - hx)
                gs[_WP_SET], gs[_WP_X], gs[_WP_Y] = 1.0, wx, wy
                gs[_WP_ASTERN] = 1.0 if abs(wrap_kernel(brg - psi)) > 0.5 * math.pi else 0.0
    for i in range(4):
        target[i] = eta_d[i]
    if gs[_WP_SET] == 0.0:
        return
    wx, wy = gs[_WP_X], gs[_WP_Y]
    if gs[_TURNING] != 0.0:
        # the leg runs from wherever the turn leaves the pivot
        brg = math.atan2(wy - hy, wx - hx)
        gs[_WP_BEARING] = wrap_kernel(brg + math.pi) if gs[_WP_ASTERN] != 0.0 else brg
    # reached: close and slow, or at rest abreast of W (a lateral error at rest the leg
    # cannot remove, its tilt needs an along force; the final leg's field removes it)
    brg = gs[_WP_BEARING]
    along = (hx - wx) * math.cos(brg) + (hy - wy) * math.sin(brg)
    if (math.hypot(hx - wx, hy - wy) < p.wp_radius or abs(along) < p.wp_radius) and \
            math.hypot(vx, vy) < p.wp_speed:
        gs[_WP_SET] = 0.0                   # on L: the final leg, from a turn again
        gs[_TURNING] = 1.0
        gs[_INT_X] = gs[_INT_Y] = 0.0
        return
    b = gs[_WP_BEARING]
    c, s = math.cos(b), math.sin(b)
    target[0] = wx - c * px + s * py
    target[1] = wy - s * px - c * py
    target[3] = b
