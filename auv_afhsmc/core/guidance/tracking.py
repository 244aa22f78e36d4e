"""Tracking a slowly moving set-point nearby, and holding a fixed one that way with
``track_keep`` (thrust-direction guidance)."""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np

from ..dynamics import wrap_kernel
from ..jit import njit
from .layout import (_T_AR_TAU, _T_ARX, _T_ARY, _T_IC, _T_IS, _T_PH, _T_TIME, _T_VDX, _T_VDY,
                     _TF_VX, _TF_VY, _TF_X, _TF_Y, _TRACK, _UREF, _UREF_SET)
from .model import _lever
from .params import GuidanceParams, set_output_kernel


@njit
def _track_kernel(p: GuidanceParams, geo: Tuple, gs: np.ndarray, psi: float, nu: np.ndarray,
                  err: Tuple, eta_d_dot: np.ndarray, psid: float, hold: bool,
                  go: np.ndarray) -> None:
    """Tracking a slowly moving set-point nearby (``track_radius``) into ``go``.

    The bow stays near psi_d and three parts share the work (docs/controller.md, "Tracking"):

    - *A wave filter.* The pivot's error, low-passed at track_w_f (second order), is its
      low-frequency part; the rest is wave motion.
    - *The pivot, along the bow:* a fast PD on the raw error (track_w_s) takes out the surge
      wave. *Across it:* a PID (a triple pole at track_w_c) on the low-passed error asks for an
      acceleration a_n, and a dither meets it: the along-track acceleration A sin(phi) with the
      bow tilted by Theta sin(phi) pushes sideways by A Theta / 2 on average, so A = 2 a_n /
      Theta. Its frequency track_w_d lies above the waves', or their beat with the turn below
      would push at random.
    - *The body origin:* no input moves the pivot sideways, but a turn by theta moves the
      origin by theta L, L = R(psi_d) (y_P, -x_P). The turn -(w . L) / |L|^2 takes the wave
      motion w of the pivot out along L (model floors: scripts/case2_floor.py).

    ``err`` is (ex, ey, vx, vy, dist): the pivot's error to its goal [m], its world velocity
    [m/s] and the distance [m].
    """
    dt, px, py = geo.dt, geo.px, geo.py
    ex, ey, vx, vy, dist = err
    v, r = nu[1], nu[3]
    tx, ty = math.cos(psid), math.sin(psid)
    nx, ny = -ty, tx
    rvx, rvy = vx - eta_d_dot[0], vy - eta_d_dot[1]       # velocity to the set-point's [m/s]
    if gs[_TRACK] == 0.0:
        gs[_TRACK] = 1.0
        gs[_TF_X], gs[_TF_Y], gs[_TF_VX], gs[_TF_VY] = ex, ey, rvx, rvy
        gs[_T_IC] = gs[_T_IS] = gs[_T_TIME] = gs[_T_ARX] = gs[_T_ARY] = 0.0
        gs[_T_VDX], gs[_T_VDY] = eta_d_dot[0], eta_d_dot[1]
    gs[_T_TIME] += dt
    # the set-point's acceleration (the feed-forward of both loops), low-passed
    k_a = min(1.0, dt / _T_AR_TAU)
    gs[_T_ARX] += ((eta_d_dot[0] - gs[_T_VDX]) / dt - gs[_T_ARX]) * k_a
    gs[_T_ARY] += ((eta_d_dot[1] - gs[_T_VDY]) / dt - gs[_T_ARY]) * k_a
    arx, ary = gs[_T_ARX], gs[_T_ARY]
    gs[_T_VDX], gs[_T_VDY] = eta_d_dot[0], eta_d_dot[1]
    # lateral: the PID on the low-passed error; far off, on the raw error and harder
    c_l = gs[_TF_X] * nx + gs[_TF_Y] * ny
    v_l = gs[_TF_VX] * nx + gs[_TF_VY] * ny
    w, th_d, w_d = p.track_w_c, p.track_tilt, p.track_w_d
    far = 0.0
    if p.track_far > 0.0:
        far = min(1.0, abs(c_l) / p.track_far) ** 2
        c_l += far * (ex * nx + ey * ny - c_l)
        v_l += far * (rvx * nx + rvy * ny - v_l)
        w += far * (p.track_w_c_far - w)
        th_far = th_d + far * (p.track_tilt_far - th_d)
        w_d *= math.sqrt(th_d / th_far)             # the same yaw acceleration, th w_d^2
        th_d = th_far
    if not hold and far < 0.5:
        gs[_T_IC] += c_l * dt
    a_n = arx * nx + ary * ny - 3.0 * w * w * c_l - 3.0 * w * v_l - w * w * w * gs[_T_IC]
    if p.track_ref_share > 0.0:
        # a small demand tilts less (and accelerates as much): at rest the dither stops
        th_d *= min(1.0, abs(a_n) / (p.track_ref_share * geo.a_x))
    a_lim = p.track_a_share * geo.a_x
    amp = max(-a_lim, min(a_lim, 2.0 * a_n / th_d)) if th_d > 0.0 else 0.0
    ph = gs[_T_PH]
    gs[_T_PH] = ph + w_d * dt
    a_dith = amp * math.sin(ph)
    # the dither moves the set-point along L by s_off, so the PD drives it: the errors below
    # are to the dithered set-point, and the lever does not turn the bow in step with the
    # dither (that would push sideways too)
    s_off = -a_dith / (w_d * w_d)
    s_off_dot = -amp * math.cos(ph) / w_d
    ex -= s_off * tx
    ey -= s_off * ty
    rvx -= s_off_dot * tx
    rvy -= s_off_dot * ty
    # the wave filter: a critically damped second-order low-pass of that error
    wf = p.track_w_f
    ax_f = wf * wf * (ex - gs[_TF_X]) - 2.0 * wf * gs[_TF_VX]
    ay_f = wf * wf * (ey - gs[_TF_Y]) - 2.0 * wf * gs[_TF_VY]
    gs[_TF_X] += gs[_TF_VX] * dt
    gs[_TF_Y] += gs[_TF_VY] * dt
    gs[_TF_VX] += ax_f * dt
    gs[_TF_VY] += ay_f * dt
    # along: the fast PD and a slow integral on the raw error
    ws = p.track_w_s
    s_e = ex * tx + ey * ty
    if not hold:
        gs[_T_IS] += s_e * dt
    a_s = arx * tx + ary * ty + a_dith - ws * ws * s_e - 1.4 * ws * (rvx * tx + rvy * ty) \
        - 0.05 * ws * ws * gs[_T_IS]
    # heading: the dither's tilt and the lever's turn, and their rates as the feed-forward
    lx, ly = _lever(px, py, tx, ty)
    l2 = px * px + py * py
    k_l = -p.track_lever / l2 if l2 > 0.0 else 0.0     # no lever with the pivot at the origin
    if p.track_lever_ramp > 0.0:
        k_l *= min(1.0, gs[_T_TIME] / p.track_lever_ramp)
    th_l = k_l * ((ex - gs[_TF_X]) * lx + (ey - gs[_TF_Y]) * ly)
    th_l_dot = k_l * ((rvx - gs[_TF_VX]) * lx + (rvy - gs[_TF_VY]) * ly)
    if abs(th_l) > p.track_lever_max:
        th_l = math.copysign(p.track_lever_max, th_l)
        th_l_dot = 0.0
    off = th_d * math.sin(ph) + th_l
    off_dot = th_d * w_d * math.cos(ph) + th_l_dot
    if abs(off) > p.track_off_max:
        off = math.copysign(p.track_off_max, off)
        off_dot = 0.0
    psi_ref = wrap_kernel(psid + off)
    r_ref = max(-p.r_max, min(p.r_max, off_dot + p.k_psi * wrap_kernel(psi_ref - psi)))
    align = math.exp(-(wrap_kernel(psi_ref - psi) / p.align_width) ** 2)
    u_dot_ref = align * a_s * (tx * math.cos(psi) + ty * math.sin(psi)) + r * (v + r * px)
    u_p = nu[0] - r * py
    if gs[_UREF_SET] == 0.0:
        gs[_UREF] = u_p
        gs[_UREF_SET] = 1.0
    gs[_UREF] = min(max(gs[_UREF] + u_dot_ref * dt, u_p - p.u_band), u_p + p.u_band)
    # no sway shaping: the yaw surface tracks the heading alone
    set_output_kernel(go, gs[_UREF], u_dot_ref, r_ref, psi_ref, v, dist, c_l, 0.0, 0.0)
