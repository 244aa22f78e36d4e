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
   limited to a_max. The integral runs only within i_radius of the set-point and slower than
   i_speed relative to it, so it does not wind up on the approach, and it integrates only the
   error along the bow b, the direction the thrust acts in:

       a_d = dV_f/dt + k_v (V_f - V) - k_i int((e . b) b)

3. The heading. The Table 3 drag acts along the bow like the thrust, so the net force on the
   vehicle is along the bow, and a force F = m a_d is realized only with the bow along +-F (a
   quadrotor's thrust vector, in the plane). With F_a, F_l the components of F along and
   across psi_d:

       lead    = atan(F_l F_a / (F_a^2 + f0^2))            small demand: the tilt that turns
                                                           an along force into a lateral one
       psi_F   = arg(+-F), the end nearer psi_d             large demand (astern when nearer,
                                                           with hysteresis)
       w       = q / (1 + q),   q = (|F| / f_big)^4
       psi_ref = psi_d + (1 - w) lead + w wrap(psi_F - psi_d)
       r_ref   = psi_d_dot + k_psi wrap(psi_ref - psi)    (limited to r_max)

   Near the set-point a demand of a few newtons therefore never swings the bow across: a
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
     along L, and the lead of stage 3 (with f0 = keep_f0) tilts the bow in step with the
     dither's along force towards the demand a_n = -keep_k_m v_k, so on average it pushes
     sideways against v_k. The lateral part of a_d is that demand alone.

   psi_ref = psi_d + theta0 + lead, each limited to keep_tilt; the bow never turns along the
   demand here. As c and v_k vanish, so do theta0, the dither and the lead.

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

from dataclasses import dataclass
import math
from collections import namedtuple
from typing import Any, Callable, Tuple

import numpy as np

from . import line_guidance, schema
from .dynamics import nominal_accel_kernel, wrap_kernel
from .jit import njit


#: The guidance's gains, the controller parameters ``guidance.<name>``: (name, default,
#: description with its unit, check of a value). A description that starts with "..." goes on
#: from the row above it. This table is their only description: :class:`GuidanceParams` and
#: the parameter schema are both made from it.
PARAMETERS: Tuple[Tuple[str, float, str, Callable[[Any], Any]], ...] = (
    ('k_s', 0.25, 'along-track gain of the velocity field [1/s]', schema.positive),
    ('k_s_leg', 0.4, 'along-track gain on the leg to a waypoint [1/s]', schema.positive),
    ('k_c', 0.6, 'cross-track gain of the velocity field [1/s]', schema.positive),
    ('u_max', 1.2, 'speed limit of the velocity field [m/s]', schema.positive),
    ('chi_max', 0.1, 'steepest approach to the set-point line at full speed [rad]',
     schema.positive),
    ('u_c_min', 0.1, 'cross-track speed limit at low along-track speed [m/s]', schema.positive),
    ('d_wp', 10.0, 'waypoint distance on the set-point line from the target (0: none) [m]',
     schema.non_negative),
    ('d_wp_min', 4.0, 'the waypoint distance at least, when a start far along the line '
     'shortens it [m]', schema.non_negative),
    ('wp_angle', 0.03, "... so that the first leg runs within this of the line's direction [rad]",
     schema.positive),
    ('wp_cone', 0.0, 'a start within this angle of the set-point line needs no waypoint '
     '(0: every far start gets one) [rad]', schema.non_negative),
    ('wp_radius', 0.15, 'the waypoint counts as reached this close [m]', schema.positive),
    ('wp_speed', 0.05, 'the waypoint counts as reached this slow [m/s]', schema.positive),
    ('k_v', 1.0, 'velocity-error gain [1/s]', schema.positive),
    ('k_i', 0.01, 'world-frame integral gain [1/s^2 per m s]', schema.non_negative),
    ('i_max', 0.15, 'limit of the integral acceleration [m/s^2]', schema.non_negative),
    ('i_radius', 1.0, 'the integral runs only this close to the set-point [m]', schema.positive),
    ('i_speed', 0.1, 'the integral runs only this slow relative to the set-point [m/s]',
     schema.positive),
    ('a_max', 0.6, 'limit of the demanded acceleration [m/s^2]', schema.positive),
    ('f0', 0.5, 'along force below which the small-demand heading lead fades out [N]',
     schema.positive),
    ('f_big', 2.0, 'demanded force above which the bow turns along it [N]', schema.positive),
    ('hold_radius', 0.0, 'within this of the set-point the bow never turns along the demand '
     '(0: off) [m]', schema.non_negative),
    ('lead_max', 1.5708, 'limit of the small-demand heading lead [rad]', schema.positive),
    ('k_psi', 3.0, 'heading gain [1/s]', schema.positive),
    ('r_max', 0.5, 'yaw-rate reference limit [rad/s]', schema.positive),
    ('u_band', 0.3, 'anti-windup band of the surge reference |u_ref - u| [m/s]', schema.positive),
    ('hysteresis', 0.35, 'forward/astern switching margin beyond pi/2 [rad]', schema.non_negative),
    ('align_width', 0.3, 'heading error that cuts the surge acceleration to 1/e [rad]',
     schema.positive),
    ('turn_tol', 0.03, 'a leg from rest turns on the spot, propeller off, until the bow is '
     'this close to its bearing [rad]', schema.positive),
    ('turn_rate', 0.05, '... and turns slower than this [rad/s]', schema.positive),
    ('turn_timeout', 20.0, '... or for this long at most [s]', schema.positive),
    ('leg_tilt', 0.005, 'on the leg to the waypoint the bow keeps this close to the leg '
     'bearing [rad]', schema.non_negative),
    ('leg_tilt_gain', 0.3, '... plus this much per metre of cross-track error [rad/m]',
     schema.non_negative),
    ('final_tilt', 0.2, 'the same limit on the final leg [rad]', schema.non_negative),
    ('final_radius', 1.0, '... until this close to the target [m]', schema.non_negative),
    ('keep_radius', 0.5, 'station keeping within this of a fixed set-point (0: off) [m]',
     schema.non_negative),
    ('keep_k_n', 0.1, '... rate of its lateral error through the turn drift [1/s]',
     schema.positive),
    ('keep_tilt', 0.3, '... limit of each of its two heading offsets [rad]', schema.positive),
    ('keep_k_m', 0.2, '... decay rate of the lateral drift it demands [1/s]', schema.positive),
    ('keep_v0', 0.002, '... drift at which its dither has 3/4 of its amplitude [m/s]',
     schema.positive),
    ('keep_f0', 0.1, '... along force below which its lead fades [N]', schema.positive),
    ('dither_amp', 0.1, '... amplitude of its along-track dither [m]', schema.non_negative),
    ('dither_period', 20.0, '... period of its dither [s]', schema.positive),
    ('cur_v0', 0.03, 'a current estimated this fast turns station keeping downstream '
     '(0: never) [m/s]', schema.non_negative),
    ('cur_tau', 30.0, '... time constant of that estimate [s]', schema.positive),
    ('cur_settle', 30.0, '... which decides only after running this long in a row [s]',
     schema.non_negative),
    ('cur_persist', 30.0, '... and once past its threshold this long in a row [s]',
     schema.non_negative),
    ('cur_v_weak', 0.008, '... or past this weaker threshold (0: none) [m/s]',
     schema.non_negative),
    ('cur_weak_persist', 120.0, '... this long in a row [s]', schema.non_negative),
    ('keep_k_b', 0.5, '... bow turn off the flow per metre of lateral error [rad/m]',
     schema.non_negative),
    ('keep_tau_b', 10.0, '... lateral speed counted with that error, times this [s]',
     schema.non_negative),
    ('keep_k_w', 0.03, '... weathervane rate per metre of that error [rad/s per m]',
     schema.non_negative),
    ('keep_tau_w', 10.0, '... lateral speed counted there, times this [s]', schema.non_negative),
    ('track_radius', 5.0, 'tracking: within this of a slowly moving set-point the bow stays '
     'near psi_d, a surge-yaw dither steers the pivot and a turn the body origin (0: off) [m]',
     schema.non_negative),
    ('track_speed', 0.1, '... while the set-point moves slower than this [m/s]',
     schema.positive),
    ('track_w_f', 0.3, '... wave filter: bandwidth of the low-passed pivot error [rad/s]',
     schema.positive),
    ('track_w_c', 0.06, '... bandwidth of the lateral loop on that error [rad/s]',
     schema.positive),
    ('track_far', 1.0, '... lateral error from which that loop takes the raw error, and '
     'harder (0: never) [m]', schema.non_negative),
    ('track_w_c_far', 0.12, '... the lateral bandwidth there [rad/s]', schema.positive),
    ('track_tilt_far', 0.12, '... the dither\'s tilt there [rad]', schema.positive),
    ('track_w_s', 2.0, '... bandwidth of the along-track loop on the raw error [rad/s]',
     schema.positive),
    ('track_tilt', 0.04, '... tilt amplitude of the dither [rad]', schema.positive),
    ('track_w_d', 4.0, '... dither frequency, above the waves\' [rad/s]', schema.positive),
    ('track_a_max', 0.5, '... limit of the dither\'s acceleration amplitude [m/s^2]',
     schema.positive),
    ('track_lever', 1.0, '... share of the pivot\'s wave motion the turn takes out of the body '
     'origin\'s (0: none) [-]', schema.non_negative),
    ('track_lever_max', 0.3, '... limit of that turn [rad]', schema.positive),
    ('track_lever_ramp', 60.0, '... which fades in over this once tracking begins [s]',
     schema.non_negative),
    ('track_off_max', 0.4, '... limit of the heading offset in all [rad]', schema.positive),
    ('track_a_ref', 0.001, '... lateral demand below which the dither\'s tilt shrinks with it, '
     'so at rest it stops (0: a fixed tilt) [m/s^2]', schema.non_negative),
    ('track_keep', 0.0, 'tracking also holds a fixed set-point within this once the legs are '
     'done, the heading held in a current, instead of station keeping, which weathervanes but '
     'comes to rest (0: off) [m]',
     schema.non_negative),
    ('puck_tau', 60.0, 'a vehicle whose sway decays slower than this at 5 cm/s is steered by '
     'the thrust direction; a faster one by the line-of-sight guidance (0: always the '
     'thrust direction) [s]', schema.non_negative),
    ('line_u_share', 0.75, 'line guidance: cruise speed as a share of the top speed [-]',
     schema.positive),
    ('line_munk_share', 0.3, "... and at most where the Munk moment of a sideslip line_beta "
     "takes this share of the yaw authority [-]", schema.positive),
    ('line_beta', 0.2, '... that sideslip [rad]', schema.positive),
    ('line_r_share', 0.5, '... yaw-rate limit as a share of the top yaw rate [-]',
     schema.positive),
    ('line_a_share', 0.25, '... acceleration limit as a share of the surge authority [-]',
     schema.positive),
    ('line_k_s', 0.6, '... along-track gain of the final leg [1/s]', schema.positive),
    ('line_look', 3.0, '... LOS lookahead [vehicle lengths (m / 20 kg)^(1/3) m]',
     schema.positive),
    ('line_leg', 5.0, '... final leg length [vehicle lengths]', schema.positive),
    ('line_fade', 0.5, '... distance over which the LOS direction fades at the target '
     '[vehicle lengths]', schema.positive),
    ('line_c_tol', 0.01, '... lateral error at the target that calls for a re-approach [m]',
     schema.positive),
    ('line_n_re', 6.0, '... re-approaches at most [-]', schema.non_negative),
    ('line_tilt', 0.05, '... limit of the tilt of the bow that brakes the sway out [rad]',
     schema.non_negative),
    ('line_cur_v0', 0.01, '... a current estimated past this turns the hold upstream [m/s]',
     schema.positive),
    ('line_cur_tau', 10.0, '... time constant of that estimate [s]', schema.positive),
)

GuidanceParams = namedtuple('GuidanceParams', [row[0] for row in PARAMETERS],  # type: ignore
                            defaults=[row[1] for row in PARAMETERS])
GuidanceParams.__doc__ = """Gains of the thrust-direction guidance: the fields of
:data:`PARAMETERS`, with its defaults and units. A named tuple of floats, so the compiled kernel
reads it directly."""


@dataclass(frozen=True)
class GuidanceOutput:
    """References for the actuated surge and yaw channels and the guidance errors."""

    u_ref: float        # surge speed reference of the pivot, u - r y_P [m/s]
    u_dot_ref: float    # its rate (surge acceleration reference) [m/s^2]
    r_ref: float        # yaw-rate reference [rad/s]
    psi_ref: float      # heading reference [rad]
    v_ref: float        # sway the velocity field asks for (bow-frame) [m/s]
    dist: float         # distance to the set-point [m]
    cross_track: float  # signed distance from the line through the set-point along psi_d [m]
    reverse: bool       # thrusting astern
    coast: bool = False  # turning on the spot before a leg: the surge input is zero


#: Layout of the guidance state vector (``ThrustDirectionGuidance.state``)
(_INT_X, _INT_Y, _UREF, _UREF_SET, _REVERSE, _KEY_KIND, _KEY_X, _KEY_Y, _KEY_PSI, _WP_SET,
 _WP_X, _WP_Y, _TURNING, _TURN_TIME, _WP_BEARING, _WP_ASTERN, _PHASE, _KEEP, _X_CMD, _X_LP,
 _EPS_LP, _VX_PREV, _VY_PREV, _OBS_SET, _CUR, _VANE, _OBS_T, _A_PRED, _DET_T, _WEAK_T, _THR,
 _KEPT, _TRACK, _TF_X, _TF_VX, _TF_Y, _TF_VY, _T_IC, _T_IS, _T_PH, _T_VDX, _T_VDY,
 _T_TIME, _T_ARX, _T_ARY) = range(45)
#: the line-of-sight guidance's state follows (line_guidance.FIELDS)
_LINE = 45
N_STATE = _LINE + line_guidance.N_STATE
#: time constant of the tracked set-point's acceleration estimate [s]: a generator's rate held
#: between its messages (20 Hz) makes the difference of two periods a spike every fourth
_T_AR_TAU = 0.5
#: plan key kinds: none yet, a moving set-point, a fixed one (KEY_X.. hold it)
_KEY_NONE, _KEY_MOVING, _KEY_STATIC = 0.0, 1.0, 2.0
#: Layout of the guidance output vector: GuidanceOutput's fields in order
N_OUT = 9


@njit
def _pivot_at(px: float, py: float, x: float, y: float, psi: float) -> Tuple[float, float]:
    """World position of the pivot (px, py) of a body at (x, y, psi)."""
    c, s = math.cos(psi), math.sin(psi)
    return x + c * px - s * py, y + s * px + c * py


@njit
def _leg_kernel(p: GuidanceParams, px: float, py: float, gs: np.ndarray, psi: float,
                eta_d: np.ndarray, eta_d_dot: np.ndarray, hx: float, hy: float, vx: float,
                vy: float, target: np.ndarray) -> None:
    """The target of the present leg into ``target``.

    A fixed set-point farther than d_wp / 2 is reached in legs that each start from rest
    with a turn on the spot, the propeller off (``turn_tol``), and then run straight:

    - unless the start is lined up with L (within ``wp_cone``), the first leg runs to a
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
                if abs(c0) >= math.tan(p.wp_cone) * abs(s0):
                    wx, wy = gx - d * tx, gy - d * ty
                    if math.hypot(gx + d * tx - hx, gy + d * ty - hy) < \
                            math.hypot(wx - hx, wy - hy):
                        wx, wy = gx + d * tx, gy + d * ty
                    brg = math.atan2(wy - hy, wx - hx)
                    gs[_WP_SET], gs[_WP_X], gs[_WP_Y] = 1.0, wx, wy
                    gs[_WP_ASTERN] = 1.0 if abs(wrap_kernel(brg - psi)) > 0.5 * math.pi \
                        else 0.0
    target[:] = eta_d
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


@njit
def _current_kernel(p: GuidanceParams, mod: Tuple, gs: np.ndarray, psi: float, vx: float,
                    vy: float, psid: float) -> bool:
    """Estimate the current at rest in station keeping; whether it calls for the weathervane.

    ``mod`` is (dt [s], the nominal d_u [N s/m], d_uq [N s^2/m^2], d_v, d_vq, the pivot's sway
    inertia m_v [kg]); (vx, vy) the pivot's world velocity [m/s].

    Along the bow, the law's steady surge force x balances the drag of the along-bow current
    u_c: (d_u + d_uq |u_c|) u_c = -x. Across it, the pivot's sideways acceleration that the
    law's still-water model does not expect from its wrench (:func:`note_wrench_kernel`) is
    the cross-flow drag: (d_v + d_vq |v_c|) v_c = m_v eps. Entering, the vane turns the bow
    downstream at once.

    The estimate decides only once it has run cur_settle in a row. It enters once it has
    stood above cur_v0 for cur_persist in a row, or above cur_v_weak for cur_weak_persist,
    and leaves once it has stood below half the threshold it entered by for cur_persist.
    Without the first wait, the turn downstream moved the pivot's goal by up to 2 |r_P|
    (1.4 m), station keeping ended, and on its return the estimate, still full of the way back,
    fell under cur_v0 / 2 and turned the vane off again: a cycle of about 45 s. The others
    keep the swings of a hard arrival, and the model's error in them, from passing for a
    current: they pass, a current stays.
    """
    dt, d_u, d_uq, d_v, d_vq, m_v = mod
    k = min(1.0, dt / p.cur_tau)
    gs[_X_LP] += (gs[_X_CMD] - gs[_X_LP]) * k
    cp, sp = math.cos(psi), math.sin(psi)
    if gs[_OBS_SET] != 0.0:
        a_n = ((vx - gs[_VX_PREV]) * -sp + (vy - gs[_VY_PREV]) * cp) / dt
        eps = a_n - gs[_A_PRED]
        gs[_EPS_LP] += (eps - gs[_EPS_LP]) * k
    else:
        gs[_OBS_T] = 0.0
    gs[_OBS_SET] = 1.0
    gs[_OBS_T] += dt
    gs[_VX_PREV], gs[_VY_PREV] = vx, vy
    x, f_v = gs[_X_LP], m_v * gs[_EPS_LP]
    u_c = -line_guidance.drag_speed(x, d_u, d_uq)
    v_c = line_guidance.drag_speed(f_v, d_v, d_vq)
    speed = math.hypot(u_c, v_c)
    # how long the estimate has stood on the other side of its thresholds: cur_v0, or the
    # weak one for longer (model error passes for a current for a while, a current stays)
    if gs[_CUR] == 0.0:
        gs[_DET_T] = gs[_DET_T] + dt if speed > p.cur_v0 else 0.0
        w_on = p.cur_v_weak > 0.0 and speed > p.cur_v_weak
        gs[_WEAK_T] = gs[_WEAK_T] + dt if w_on else 0.0
    else:
        gs[_DET_T] = gs[_DET_T] + dt if speed < 0.5 * gs[_THR] else 0.0
    if gs[_OBS_T] < p.cur_settle:
        # not yet: the low-pass still holds what the arrival or a turn left in it
        pass
    elif gs[_CUR] == 0.0 and (gs[_DET_T] >= p.cur_persist or
                              gs[_WEAK_T] >= p.cur_weak_persist):
        gs[_CUR] = 1.0
        gs[_THR] = p.cur_v0 if gs[_DET_T] >= p.cur_persist else p.cur_v_weak
        gs[_DET_T] = gs[_WEAK_T] = 0.0
        # the bow downstream: along the flow's body direction from the bow now
        gs[_VANE] = wrap_kernel(psi + math.atan2(v_c, u_c) - (psid - gs[_VANE]))
    elif gs[_CUR] != 0.0 and gs[_DET_T] >= p.cur_persist:
        gs[_CUR] = 0.0
        gs[_VANE] = 0.0
        gs[_DET_T] = 0.0
    return gs[_CUR] != 0.0


@njit
def _lever(px: float, py: float, c: float, s: float) -> Tuple[float, float]:
    """L = R(psi) (y_P, -x_P), cos and sin of psi given: how the body origin moves against the
    pivot per radian of turn [m/rad]."""
    return py * c + px * s, py * s - px * c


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
    dt, px, py = geo[1], geo[2], geo[3]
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
    if p.track_a_ref > 0.0:
        # a small demand tilts less (and accelerates as much): at rest the dither stops
        th_d *= min(1.0, abs(a_n) / p.track_a_ref)
    amp = max(-p.track_a_max, min(p.track_a_max, 2.0 * a_n / th_d)) if th_d > 0.0 else 0.0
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
    go[0], go[1], go[2], go[3], go[4] = gs[_UREF], u_dot_ref, r_ref, psi_ref, v
    go[5], go[6], go[7], go[8] = dist, c_l, 0.0, 0.0


@njit
def guidance_kernel(p: GuidanceParams, geo: Tuple, gs: np.ndarray, eta: np.ndarray,
                    nu: np.ndarray, eta_d: np.ndarray, eta_d_dot: np.ndarray, hold: bool,
                    go: np.ndarray) -> None:
    """One guidance period (module docstring) into ``go`` (GuidanceOutput's fields in order).

    :param geo: :attr:`ThrustDirectionGuidance.geo`, the nominal model's numbers; ``gs`` the
        state, updated.
    :param hold: freeze the integral this period (the surge input is saturated).
    """
    if geo[10] != 0.0:
        line_guidance.line_kernel(geo[11], gs[_LINE:], eta, nu, eta_d, eta_d_dot, gs[_X_CMD],
                                  go)
        return
    mass, dt, px, py, drift = geo[0], geo[1], geo[2], geo[3], geo[4]
    d_u, d_uq, d_v, d_vq, m_v = geo[5], geo[6], geo[7], geo[8], geo[9]
    psi = eta[3]
    u, v, r = nu[0], nu[1], nu[3]
    cp, sp = math.cos(psi), math.sin(psi)
    u_p = u - r * py                                 # pivot velocity, body frame [m/s]
    vx = u_p * cp - (v + r * px) * sp                # pivot velocity, world frame [m/s]
    vy = u_p * sp + (v + r * px) * cp
    hx, hy = _pivot_at(px, py, eta[0], eta[1], psi)  # pivot position, world frame [m]
    tgt = np.empty(4)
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
        cur = _current_kernel(p, (dt, d_u, d_uq, d_v, d_vq, m_v), gs, psi, vx, vy, psid)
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
    i_lim = p.i_max / p.k_i if p.k_i > 0 else 0.0
    n_int = math.hypot(gs[_INT_X], gs[_INT_Y])
    if n_int > i_lim:
        gs[_INT_X] *= i_lim / n_int
        gs[_INT_Y] *= i_lim / n_int
    adx = fdx + p.k_v * (vfx - vx) - p.k_i * gs[_INT_X]
    ady = fdy + p.k_v * (vfy - vy) - p.k_i * gs[_INT_Y]
    n_a = math.hypot(adx, ady)
    if n_a > p.a_max:
        adx *= p.a_max / n_a
        ady *= p.a_max / n_a
    # 3. heading. For a large demand: along a_d (the net force of a puck whose drag acts
    # along its bow too), on the bow or astern, whichever is nearer psi_d. For a small one:
    # psi_d plus the lead that turns the along-psi_d force F_a into the lateral one F_l,
    # atan(F_l F_a / (F_a^2 + f0^2)), which fades out with F_a, so near the set-point the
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
    f0 = p.keep_f0 if keep else p.f0
    lead = math.atan(f_l * f_a / (f_a * f_a + f0 * f0))
    lead = max(-p.lead_max, min(p.lead_max, lead))
    off = lead
    # in the hold, wave forces would swing the bow back and forth along the demand
    q = 0.0 if (keep or dist < p.hold_radius) else (f / p.f_big) ** 4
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
        off = (b_c if cur else th0) + max(-lim, min(lim, lead))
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
    go[0], go[1], go[2], go[3], go[4] = gs[_UREF], u_dot_ref, r_ref, psi_ref, v_ref
    go[5], go[6], go[7], go[8] = dist, c, gs[_REVERSE], 1.0 if coast else 0.0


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
    px, py = geo[2], geo[3]
    nd = np.empty(4)
    nominal_accel_kernel(vp, nu, wrench, nd)
    # the world acceleration of the pivot across the bow: its body sway rate plus r u_P
    gs[_A_PRED] = nd[1] + px * nd[3] + nu[3] * (nu[0] - nu[3] * py)


@njit
def may_rest_kernel(gs: np.ndarray) -> bool:
    """Whether the guidance's hold may come to rest (``rest.py``): not while the tracking
    holds the set-point, whose surge-yaw dither is its way of holding (resting interrupted
    it, and its return swung the heading out of the band)."""
    return gs[_TRACK] == 0.0


def output_of(go: np.ndarray) -> GuidanceOutput:
    """The :class:`GuidanceOutput` of a kernel output vector."""
    return GuidanceOutput(float(go[0]), float(go[1]), float(go[2]), float(go[3]), float(go[4]),
                          float(go[5]), float(go[6]), bool(go[7]), bool(go[8]))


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

    :param line: the constants of the line-of-sight guidance (:mod:`line_guidance`), which
        then steers instead (a vehicle with damped sway).

    :attr:`geo` is (mass, dt, x_P, y_P, drift, d_u, d_uq, d_v, d_vq, sway_mass, line mode
    (0/1), line constants), as the kernel takes it.
    """

    def __init__(self, params: GuidanceParams, mass: float, dt: float,
                 pivot: tuple = (0.0, 0.0), drift: float = 0.0,
                 damping: tuple = (1.0, 0.0, 1.0, 0.0), sway_mass: float = 1.0,
                 line: 'line_guidance.LineConstants | None' = None) -> None:
        self.p = GuidanceParams(*(float(v) for v in params))
        self.pivot = (float(pivot[0]), float(pivot[1]))
        self.mass = float(mass)
        self.dt = float(dt)
        self.drift = float(drift)
        d = tuple(float(x) for x in damping)
        #: the line-of-sight guidance's constants, None: the thrust direction steers
        self.line = line
        lc = line if line is not None else line_guidance.LineConstants()
        self.geo = (self.mass, self.dt, self.pivot[0], self.pivot[1], self.drift,
                    d[0], d[1], d[2], d[3], float(sway_mass), 0.0 if line is None else 1.0,
                    line_guidance.LineConstants(*(float(v) for v in lc)))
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


def floats(a) -> np.ndarray:
    """A float64 array of ``a`` (no copy when it already is one), as the kernels take it."""
    return np.asarray(a, dtype=np.float64)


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
