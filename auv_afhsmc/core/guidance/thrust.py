"""Guidance for the unactuated sway direction: a world-frame thrust-direction law.

Why not a heading law. The Table 3 sway is almost undamped (Y_v = 0.08 N s/m), so the vehicle
moves like a puck with one thruster along the bow: turning the body does not turn its velocity
(docs/controller.md). A guidance that steers a heading and expects the velocity to follow (line
of sight, polar/Aicardi steering) builds metres per second of sway. This guidance therefore
works with the world-frame velocity, which only the thrust along the bow can change.

A fixed set-point far away is reached in legs (:meth:`ThrustDirectionGuidance._leg`): each
starts from rest with a turn on the spot with the propeller off (``coast``), then runs straight,
first to a waypoint W on the line L below and then along L to the target. While a leg runs, the
tilt of the bow off the leg's line is limited (``leg_tilt``, ``final_tilt``). Each leg is
guided by three stages, all in the world frame ``odom`` (p = [x, y], V = R(psi) [u, v]):

1. Velocity field towards the set-point, tangent to the line L through it along psi_d
   (docs/model.md item 5: the final heading is reached while still moving). With
   e = p - p_d, the along-track error s = e . t and cross-track error c = e . n
   (t = [cos psi_d, sin psi_d], n = [-sin psi_d, cos psi_d]):

       V_f = p_d_dot - U sat(k_s s / U) t - U_c sat(k_c c / U_c) n,     sat = tanh
       U_c = min(U, max(u_c_min, tan(chi_max) U |sat(k_s s / U)|))

   U_c keeps the approach to L shallow while the along-track speed is high. Its only zero is
   e = 0, and W = (s^2 + c^2)/2 has W_dot = -U s sat(.) - U_c c sat(.) < 0 elsewhere (for a
   fixed set-point), so the field flows every point to p_d. With k_c > k_s the cross-track
   error dies first and the vehicle arrives along L.
2. Desired world acceleration: the field's own rate along the motion (the deceleration of the
   approach), velocity feedback, and a bounded integral (a steady current or model error),
   limited to a_share of the surge authority. The integral runs only within i_radius of the
   set-point and slower than i_speed relative to it, so it does not wind up on the approach,
   and it integrates only the error along the bow b, the direction the thrust acts in:

       a_d = dV_f/dt + k_v (V_f - V) - k_i int((e . b) b)

3. The heading. The Table 3 drag acts along the bow like the thrust, so the net force on the
   vehicle is along the bow, and a force F = m a_d is realized only with the bow along +-F (a
   quadrotor's thrust vector, in the plane). With F_a, F_l the components of F along and
   across psi_d:

       lead    = atan(F_l F_a / (F_a^2 + F0^2))            small demand: the tilt that turns
                                                           an along force into a lateral one
       psi_F   = arg(+-F), the end nearer psi_d             large demand (astern when nearer,
                                                           with hysteresis)
       w       = q / (1 + q),   q = (|F| / F_big)^4
       psi_ref = psi_d + (1 - w) lead + w wrap(psi_F - psi_d)
       r_ref   = psi_d_dot + k_psi wrap(psi_ref - psi)    (limited to r_max)

   with F0 = lead_share X_max and F_big = big_share X_max, shares of the surge authority.
   Near the set-point a demand of a few per cent of it therefore never swings the bow across: a
   lateral correction there waits for an along force to tilt, instead of turning 90 degrees.
   The surge channel gets the bow component of a_d as its acceleration reference, cut while
   the bow is still turning: u_dot_ref = align a_d . b + r v_P, the body-frame rate of the
   pivot's velocity along the bow b. u_ref (the pivot's surge) is integrated from it and kept
   within u_band of the measured value (no wind-up).

4. Station keeping (with track_keep 0; else stage 6 holds a fixed set-point), within
   keep_radius of a fixed set-point once the legs are done. At rest
   the tilt of the bow (the lead) turns no force sideways, because there is no along force to
   turn, so the stages above leave a lateral error or drift at rest in place. Two facts of the
   puck do instead (theta = wrap(psi - psi_d), drift = :func:`turn_drift`, negative):

   - a turn by theta changes the pivot's sway by drift * theta, and a turn back returns it,
     so v_k = V . n - drift * theta is the sway it keeps once the bow is back on psi_d, and
     a held tilt theta0 moves it sideways at v_k + drift * theta0:

         theta0 = sat((-keep_k_n c - v_k) / drift)      c_dot = -keep_k_n c

   - v_k itself changes only by an along force on a tilted bow. While there is drift to
     remove (|v_k| against keep_v0), an along-track dither of dither_amp moves the set-point
     along L, and the lead of stage 3 (with F0 from keep_share) tilts the bow in step with the
     dither's along force towards the demand a_n = -keep_k_m v_k, so on average it pushes
     sideways against v_k. The lateral part of a_d is that demand alone.

   psi_ref = psi_d + theta0 + lead, each limited to keep_tilt; the bow never turns along the
   demand here. As c and v_k vanish, so do theta0, the dither and the lead. On an estimate
   v_k is shrunk by the band of its velocity's uncertainty (``v_band``, rest.sigma std, from
   the law), as c is by the position's: a drift the filter cannot tell from none moves
   neither the bow nor the dither (docs/estimation.md).

5. The weathervane, in station keeping in a current (:func:`_current_kernel`). The only rest
   in a steady current has the bow along the flow, so once the estimated current exceeds
   cur_v0 the set-point line turns to the flow, bow downstream (the pivot's goal turns with
   it, so the body origin ends on the target). The estimate decides only after cur_settle of
   station keeping in a row, past cur_v0 for cur_persist or past cur_v_weak for
   cur_weak_persist (model error passes for a weak current for a while, a current stays).
   The dither and theta0 stop; the bow turns off the flow by
   b_c = sat(keep_k_b sigma (c + keep_tau_b v_n)), so the cross-flow drag pushes the pivot
   back, and the vane integrates keep_k_w sigma (c + keep_tau_w v_n) (sigma = +1 with the
   thrust astern). docs/controller.md gives why downstream.

6. Tracking, within track_radius of a set-point moving slower than track_speed (the paper's
   case 2, :func:`_track_kernel`), and within track_keep of a fixed one once the legs are
   done, instead of all the above. The bow stays near psi_d: a fast
   PD along the bow on the raw error takes out the surge wave; across it, a PID on the
   wave-filtered error asks for an acceleration that a surge-yaw dither meets (the along
   acceleration A sin(phi) on a bow tilted by Theta sin(phi) pushes sideways by A Theta / 2);
   and a turn by theta, which moves the body origin by theta R(psi) (y_P, -x_P) against the
   pivot, takes the pivot's wave motion out of the origin's as far as it lies along that
   lever. No input moves the pivot sideways, so the rest is a floor (:func:`lever_floor`).

All of this is done for the pivot point P of :func:`pivot_point` (near the CG), not the body
origin: a yaw moment does not accelerate P, so its velocity changes only by the thrust, while
the origin swings by r x (x_P, y_P) whenever the vehicle turns. At the set-point V_f = 0 and
a_d = 0 (F = 0, so lead = 0 and w = 0), and the heading reference is psi_d. The only rest point
of the closed loop is e = 0, V = 0, psi = psi_d with zero integral; docs/controller.md gives
the argument.
"""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np

from ..dynamics import nominal_accel_into, wrap_kernel
from ..jit import njit
from ..rest import dead_band
from .current import _current_kernel
from .layout import (_A_PRED, _CUR, _INT_X, _INT_Y, _KEEP, _KEEP_TH0, _KEPT, _KEY_KIND,
                     _KEY_MOVING, _KEY_STATIC, _OBS_SET, _PHASE, _REVERSE, _TRACK, _TURN_TIME,
                     _TURNING, _UREF, _UREF_SET, _V_BAND, _VANE, _W_ACCEL, _W_FORCES,
                     _W_TARGET, _WP_SET, _X_CMD, _X_LP)
from .legs import _leg_kernel
from .model import _pivot_at
from .params import GuidanceParams, set_output_kernel
from .tracking import _track_kernel


@njit
def thrust_kernel(p: GuidanceParams, geo: Tuple, gs: np.ndarray, eta: np.ndarray,
                  nu: np.ndarray, eta_d: np.ndarray, eta_d_dot: np.ndarray, hold: bool,
                  go: np.ndarray) -> None:
    """One period of the thrust-direction guidance (module docstring) into ``go``
    (GuidanceOutput's fields in order).

    :param geo: :attr:`ThrustDirectionGuidance.geo`, the nominal model's numbers; ``gs`` the
        state, updated.
    :param hold: freeze the integral this period (the surge input is saturated).
    """
    mass, dt, px, py, drift = geo.mass, geo.dt, geo.px, geo.py, geo.drift
    d_u, d_uq, d_v, d_vq, m_v = geo.d_u, geo.d_uq, geo.d_v, geo.d_vq, geo.m_v
    a_x = geo.a_x                                    # surge authority [m/s^2]
    psi = eta[3]
    u, v, r = nu[0], nu[1], nu[3]
    cp, sp = math.cos(psi), math.sin(psi)
    u_p = u - r * py                                 # pivot velocity, body frame [m/s]
    vx = u_p * cp - (v + r * px) * sp                # pivot velocity, world frame [m/s]
    vy = u_p * sp + (v + r * px) * cp
    hx, hy = _pivot_at(px, py, eta[0], eta[1], psi)  # pivot position, world frame [m]
    tgt = gs[_W_TARGET:_W_TARGET + 4]
    _leg_kernel(p, px, py, gs, psi, eta_d, eta_d_dot, hx, hy, vx, vy, tgt)
    psid = tgt[3]
    if gs[_CUR] != 0.0 and gs[_WP_SET] == 0.0:
        psid = wrap_kernel(psid + gs[_VANE])      # weathervaned: the bow downstream
    tx, ty = math.cos(psid), math.sin(psid)
    nx, ny = -ty, tx
    # pivot position error against the pivot's place at the set-point pose
    gx, gy = _pivot_at(px, py, tgt[0], tgt[1], psid)
    ex, ey = hx - gx, hy - gy
    s = ex * tx + ey * ty
    c = ex * nx + ey * ny
    U = p.u_max
    on_leg = gs[_WP_SET] != 0.0
    dist = math.hypot(ex, ey)
    reach = 1.5 if gs[_TRACK] != 0.0 else 1.0
    if gs[_KEY_KIND] == _KEY_MOVING:
        track = p.track_radius > 0.0 and dist < reach * p.track_radius and \
            math.hypot(eta_d_dot[0], eta_d_dot[1]) < p.track_speed
    else:
        track = p.track_keep > 0.0 and gs[_KEY_KIND] == _KEY_STATIC and not on_leg and \
            gs[_TURNING] == 0.0 and dist < reach * p.track_keep
    if track:
        _track_kernel(p, geo, gs, psi, nu, (ex, ey, vx, vy, dist), eta_d_dot, psid, hold, go)
        return
    gs[_TRACK] = 0.0
    # station keeping: the lateral drift the pivot keeps once the bow is back on psid
    keep = False
    v_k = 0.0
    if p.keep_radius > 0.0 and gs[_KEY_KIND] == _KEY_STATIC and not on_leg and \
            gs[_TURNING] == 0.0:
        keep = dist < (1.5 if gs[_KEEP] != 0.0 else 1.0) * p.keep_radius
    gs[_KEEP] = 1.0 if keep else 0.0
    if keep:
        gs[_KEPT] = 1.0
    s_off = s_off_dot = s_off_ddot = 0.0
    cur = False
    b_c = 0.0
    if keep and p.cur_v0 > 0.0:
        cur = _current_kernel(p, (dt, d_u, d_uq, d_v, d_vq, m_v), gs, psi, vx, vy, psid,
                              dist)
        if cur:
            sgn = 1.0 if gs[_X_LP] <= 0.0 else -1.0       # thrust astern: the bow downstream
            v_n = vx * nx + vy * ny
            b_c = max(-p.keep_tilt, min(p.keep_tilt,
                                        p.keep_k_b * (c + p.keep_tau_b * v_n) * sgn))
            gs[_VANE] = wrap_kernel(gs[_VANE] + p.keep_k_w * (c + p.keep_tau_w * v_n) * sgn
                                    * dt)
    elif not keep:
        gs[_OBS_SET] = 0.0
    if keep:
        k_dk = drift * wrap_kernel(psi - psid)
        v_k = (vx + k_dk * sp) * nx + (vy - k_dk * cp) * ny
        # on an estimate a drift within its velocity's band is none: the dither and the tilt
        # would chase the filter's noise (theta0 is 1 / drift, 20 rad per m/s, times v_k)
        v_k = dead_band(v_k, gs[_V_BAND])
        # an along-track dither while there is drift to remove: tilted in step with it
        # (the lead below), its along force pushes sideways on average
        amp = 0.0 if cur else p.dither_amp * math.tanh(abs(v_k) / p.keep_v0)
        om = 2.0 * math.pi / p.dither_period
        ph = gs[_PHASE]
        s_off = amp * math.sin(ph)
        s_off_dot = amp * om * math.cos(ph)
        s_off_ddot = -amp * om * om * math.sin(ph)
        gs[_PHASE] = ph + om * dt
    else:
        gs[_PHASE] = 0.0
    s -= s_off
    # the leg to a waypoint, a stop on the way, is run with its own along-track gain
    k_s = p.k_s_leg if on_leg else p.k_s
    th_s = math.tanh(k_s * s / U)
    # the approach to L is no steeper than chi_max while the along-track speed is high
    U_c = min(U, max(p.u_c_min, math.tan(p.chi_max) * U * abs(th_s)))
    th_c = math.tanh(p.k_c * c / U_c)
    vfx = eta_d_dot[0] + (s_off_dot - U * th_s) * tx - U_c * th_c * nx
    vfy = eta_d_dot[1] + (s_off_dot - U * th_s) * ty - U_c * th_c * ny
    # its rate along the motion (the deceleration of the approach)
    g_t = k_s * (1.0 - th_s * th_s) * (vx * tx + vy * ty - s_off_dot) - s_off_ddot
    g_n = p.k_c * (1.0 - th_c * th_c) * (vx * nx + vy * ny)
    fdx, fdy = -(g_t * tx + g_n * nx), -(g_t * ty + g_n * ny)
    # 2. desired world acceleration with a bounded integral
    rel_speed = math.hypot(vx - eta_d_dot[0], vy - eta_d_dot[1])
    if not hold and dist < p.i_radius and rel_speed < p.i_speed:
        # only the error along the bow: the thrust can act on nothing else, and a lateral
        # integral would wind up at rest and swing the bow (the heading lead grows with it)
        e_b = (ex - s_off * tx) * cp + (ey - s_off * ty) * sp
        gs[_INT_X] += e_b * cp * dt
        gs[_INT_Y] += e_b * sp * dt
    i_lim = p.i_share * a_x / p.k_i if p.k_i > 0 else 0.0
    n_int = math.hypot(gs[_INT_X], gs[_INT_Y])
    if n_int > i_lim:
        gs[_INT_X] *= i_lim / n_int
        gs[_INT_Y] *= i_lim / n_int
    adx = fdx + p.k_v * (vfx - vx) - p.k_i * gs[_INT_X]
    ady = fdy + p.k_v * (vfy - vy) - p.k_i * gs[_INT_Y]
    n_a = math.hypot(adx, ady)
    a_max = p.a_share * a_x
    if n_a > a_max:
        adx *= a_max / n_a
        ady *= a_max / n_a
    # 3. heading. For a large demand: along a_d (the net force of a puck whose drag acts
    # along its bow too), on the bow or astern, whichever is nearer psi_d. For a small one:
    # psi_d plus the lead that turns the along-psi_d force F_a into the lateral one F_l,
    # atan(F_l F_a / (F_a^2 + (m a0)^2)), which fades out with F_a, so near the set-point the
    # bow does not swing for a lateral demand it could only meet by turning across.
    if keep:
        # station keeping: the lateral demand is the decay of the drift alone; the lateral
        # error is removed through the drift a held tilt makes (theta0 below)
        a_s = adx * tx + ady * ty
        a_n = -p.keep_k_m * v_k
        adx, ady = a_s * tx + a_n * nx, a_s * ty + a_n * ny
    fx, fy = mass * adx, mass * ady
    f_a, f_l = fx * tx + fy * ty, fx * nx + fy * ny
    f = math.hypot(f_a, f_l)
    # the thresholds are shares of the surge authority: the same for any vehicle's size and
    # thrust (as forces, tuned to the paper's 18.5 kg, a 130 kg vehicle swung its bow along a
    # demand 7 times smaller)
    f0 = (p.keep_share if keep else p.lead_share) * a_x * mass
    lead = math.atan(f_l * f_a / (f_a * f_a + f0 * f0))
    lead = max(-p.lead_max, min(p.lead_max, lead))
    off = lead
    # in station keeping, wave forces would swing the bow back and forth along the demand
    q = 0.0 if keep else (f / (p.big_share * a_x * mass)) ** 4
    if q > 1e-9:
        psi_a = math.atan2(fy, fx)
        margin = p.hysteresis if gs[_REVERSE] != 0.0 else -p.hysteresis
        reverse = abs(wrap_kernel(psi_a - psid)) > 0.5 * math.pi - margin
        gs[_REVERSE] = 1.0 if reverse else 0.0
        if reverse:
            psi_a = wrap_kernel(psi_a + math.pi)
        w = q / (q + 1.0)
        off = (1.0 - w) * lead + w * wrap_kernel(psi_a - psid)
    # The tilt of the bow off the leg's line is limited while the leg runs. A leg starts on
    # its line (the turn on the spot leaves almost no sway), so a tilt is all that would
    # take it off; without the limit, a lateral error at speed swings the bow across.
    # On the leg to a waypoint the bow keeps to the leg's bearing; on the final leg the
    # limit is wider and ends within final_radius of the target, for the endgame.
    tilt = -1.0
    if on_leg:
        tilt = p.leg_tilt
    elif gs[_KEY_KIND] == _KEY_STATIC and dist > p.final_radius:
        tilt = p.final_tilt
    if tilt >= 0.0:
        tilt += p.leg_tilt_gain * abs(c)
        off = max(-tilt, min(tilt, off))
    if keep:
        # a tilt theta0 drifts the pivot sideways at drift theta0: (-k_n c - v_k) / drift
        # steers the lateral error to zero at rate k_n, whatever drift is left to remove
        lim = p.keep_tilt
        th0 = 0.0
        if drift != 0.0:
            th0 = max(-lim, min(lim, (-p.keep_k_n * c - v_k) / drift))
        # low-passed at the heading loop's bandwidth k_psi: theta0 is 1 / drift (20 rad per
        # m/s on the paper's vehicle) times v_k, and answered within the period, a plant
        # whose turn drift is not the model's rang in yaw against its limits at 1 Hz (7 of 40
        # case 1 runs of the paper's vehicle 20 % off the model)
        gs[_KEEP_TH0] += min(1.0, dt * p.k_psi) * (th0 - gs[_KEEP_TH0])
        off = (b_c if cur else gs[_KEEP_TH0]) + max(-lim, min(lim, lead))
    else:
        gs[_KEEP_TH0] = 0.0
    coast = gs[_TURNING] != 0.0
    if coast:
        off = 0.0
        gs[_TURN_TIME] += dt
        if (abs(wrap_kernel(psid - psi)) < p.turn_tol and abs(r) < p.turn_rate) or \
                gs[_TURN_TIME] > p.turn_timeout:
            gs[_TURNING] = 0.0
            coast = False
    else:
        gs[_TURN_TIME] = 0.0
    psi_ref = wrap_kernel(psid + off)
    r_ref = eta_d_dot[3] + p.k_psi * wrap_kernel(psi_ref - psi)
    r_ref = max(-p.r_max, min(p.r_max, r_ref))
    # surge: the bow component of a_d as the body-frame acceleration reference
    # thrust along the bow only once the bow points where the thrust is wanted
    align = 0.0 if coast else math.exp(-(wrap_kernel(psi_ref - psi) / p.align_width) ** 2)
    u_dot_ref = align * (adx * cp + ady * sp) + r * (v + r * px)
    if gs[_UREF_SET] == 0.0 or coast:
        gs[_UREF] = u_p
        gs[_UREF_SET] = 1.0
    gs[_UREF] = min(max(gs[_UREF] + u_dot_ref * dt, u_p - p.u_band), u_p + p.u_band)
    # the sway the field asks for; none while turning on the spot (a pure turn)
    v_ref = v if coast else (-vfx * sp + vfy * cp) - r * px
    set_output_kernel(go, gs[_UREF], u_dot_ref, r_ref, psi_ref, v_ref, dist, c, gs[_REVERSE],
                      1.0 if coast else 0.0)


@njit
def note_wrench_kernel(gs: np.ndarray, geo: Tuple, vp: np.ndarray, nu: np.ndarray,
                       wrench: np.ndarray) -> None:
    """Tell the guidance the wrench the law commanded this period [N, N, N, N m]: its surge
    force, and the pivot's sideways acceleration the law's nominal model ``vp`` expects from it
    in still water (:func:`dynamics.nominal_accel_kernel`) [m/s^2], which the current's
    estimate compares with the measured one next period."""
    gs[_X_CMD] = wrench[0]
    if gs[_KEEP] == 0.0:
        return                  # only station keeping estimates the current
    px, py = geo.px, geo.py
    nd = gs[_W_ACCEL:_W_ACCEL + 4]
    nominal_accel_into(vp, nu, wrench, nd, gs[_W_FORCES:_W_FORCES + 4])
    # the world acceleration of the pivot across the bow: its body sway rate plus r u_P
    gs[_A_PRED] = nd[1] + px * nd[3] + nu[3] * (nu[0] - nu[3] * py)


@njit
def may_rest_kernel(gs: np.ndarray) -> bool:
    """Whether the guidance's hold may come to rest (``rest.py``): not while the tracking
    holds the set-point, whose surge-yaw dither is its way of holding (resting interrupted
    it, and its return swung the heading out of the band)."""
    return gs[_TRACK] == 0.0
