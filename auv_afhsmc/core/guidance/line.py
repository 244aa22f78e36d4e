"""Line-of-sight guidance for vehicles whose sway is damped (docs/controller.md, "Any vehicle").

A vehicle whose sway dies out within seconds moves where its bow points, like a car: a tilt
theta of the bow off a line, at speed u, moves it across the line at about u sin(theta). So a
fixed set-point (p_d, psi_d) is reached along the line L through p_d along psi_d, and the
final heading comes with the arrival (docs/model.md item 5). Like the thrust-direction
guidance it steers the pivot point, which a yaw moment does not accelerate (through a CG
offset a yaw moment pushes the body origin sideways).

0. *The plan*: a target farther than the lookahead whose heading lies more than 90 degrees
   off the bearing to it (``TURN_AT``) is reached along the bearing (L through the target
   along the bearing, the final leg from here), and the bow turns at the target, where a
   turn moves the pivot no more. Running past the target to the far end of L and back, as
   before, cost a REMUS 100 two half-turns at 0.12 rad/s and 2 D of travel. Otherwise L runs
   through the target along its heading psi_d, and the phases below follow.
1. *Approach* (phase ``APPROACH``): to the waypoint W = p_d - D t on L, D behind the target
   (t = [cos psi_d, sin psi_d]), with the course on the bearing to W (the bow less the
   sideslip, as on the final leg: a vehicle whose M_vv is near M_uu keeps the sway of every
   turn at speed, and with the bow on W it slid 0.1-0.3 m/s sideways past it). A bearing more than
   ``STOP_ANGLE`` off L stops at W before the bow turns onto L. The lateral momentum
   zeta = m_v v + m_u u theta (below) changes by no turn: turned onto L at speed from a
   steep theta, the bow left m_u U sin(theta) of it, which a vehicle with little sway damping
   carried metres across L as sway (a final leg begun 1.6-5.5 m off L, then 3-6
   re-approaches). Stopped, the vehicle has none to carry.
2. *Final leg* (phase ``FINAL``), once within the lookahead of W (a steep approach: within
   s_0 of it), or from a start already on L behind the target, or from anywhere within
   ``NEAR`` D_re of the target: a heading step at the target, or a set-point moved by
   centimetres, is taken there and by the re-approach below, where the way by W turned the
   bow about and ran 2 D (a REMUS 100, given 0.015 rad of heading, went 17 m round and
   settled at 108 s). With the along-track error
   s = e . t to the leg's goal and the cross-track error c = e . n:

       u_ref   = sat(-k_s s, U), |u_ref| <= sqrt(2 a |s|)           (brakes to the goal)
       sigma   = tanh(-s / s_0)                                    (+1 ahead, -1 astern)
       psi_ref = psi_d - sigma atan(c / Delta') - slip,  Delta' = max(Delta, |s| / 2)
       slip    = min(1, (u / U)^2) atan(v u / (u^2 + u_0^2)),  |slip| <= 0.05 rad

   This is LOS in either direction on the course: the sideslip held at cruise is taken out
   (u_0 = U / 10). Not while braking, where the turns it asks for would leave a sway the
   vehicle then drifts on; and at most 0.05 rad, since more fed a turn's or a start's sway
   back into it (0.1 rad took a BlueROV2's case 1 heading 0.15 rad past psi_d).
   c decays at |u| / Delta' per metre run, and the correction fades with sigma as the vehicle
   stops, so the heading ends on psi_d. The lookahead grows with the distance to go, so a
   start off L does not turn steeply far out (the heading's overshoot). Where the course
   follows the bow through a long sway lag (``_sway_lag``), the lateral speed counts with c
   (``_lag_damping`` to ``FIRST_ZETA``): undamped, an envelope vehicle whose sway decays
   in 130 s swung from 0.28 m on one side of L to 0.55 m on the other over a 3.5 m leg.
3. *Re-approach*: stopped at the target with |c| past ``c_tol`` (or, once it had arrived
   within that, past twice it: hysteresis), the vehicle backs off astern along L to ``D_re``
   behind the target and runs in again, at most ``n_re`` times; the LOS takes the error out
   both ways. A plan that came along the bearing turns at the target first, whatever c is:
   the turn moves the pivot by more than ``c_tol`` anyway, and a re-approach along the
   bearing before it cost 20 s a time (3 of 50 envelope vehicles lost their settling time
   to it). The re-approach's LOS looks half the distance to go ahead (at least s_0), and it
   counts the lateral speed with the lateral error (``_lag_damping``): a leg of 2.5 vehicle
   lengths against the final leg's lookahead of 3 took out only half the error, and a short
   lookahead alone rings on the lag of the course behind the bow. A re-approach that does
   not halve the error it set out to take out (``PROGRESS``) is carried by a current past
   half cur_v0. The first time the vehicle is still at the target (surge and yaw rate
   under ``u_still``), the lateral error it is judged by includes the distance its sway
   still coasts across L in ``STILL_T``: a turn on the spot and the end of the braking leave
   a few tenths of a millimetre per second of sway, which quadratic-only damping hardly
   slows, and it carried the vehicle out of the tolerance a minute or two later; found at
   once, the re-approach comes that much earlier.

4. *Current*: holding still near the target, the current is estimated from the drag model
   (:func:`_current`); past ``cur_v0`` the hold's line turns upstream through the target (the
   only rest in a steady current has the bow into the flow) and the LOS acts at full
   strength, the flow past the bow being its speed: a tilt theta moves the vehicle across
   at U_c theta. Position comes first, the heading where physics allows (docs/model.md
   item 4). The hold's line follows the estimate through a lag of ``SLOW`` of its time
   constants. A current under cur_v0 that carries a vehicle, stopped with its
   re-approaches spent, ``CARRIED`` tolerances across L is held upstream too.

A moving set-point is pursued directly: the bow on its bearing, the speed its own plus k_s
times the distance.

The sway at the stop. With theta = psi - psi_d, theta_dot = r and the pivot's sway equation
m_v v_dot = -m_u u r + m_v k r - D v, where k is the turn drift (``guidance.turn_drift``: the
sway a turn's own damping force, Y_r r among it, gives the pivot per radian), the lateral
momentum zeta = m_v (v - k theta) + m_u u theta has zeta_dot = -D v + m_u u_dot theta: no
turn changes it, only the damping and a surge acceleration on a tilted bow. What is left of it
at the stop is sway once the bow is back on L, which quadratic sway damping hardly removes
(0.2 mm/s carries a BlueROV2 2 cm in 100 s). So while the final leg brakes the bow is tilted
by zeta / (m_u u), at most ``tilt_max``: zeta then falls with u, and the vehicle stops
without sway. The tilt is taken back at rest, where the turn takes out the k theta it holds.
Without k (zeta = m_v v + m_u u theta), a vehicle of the envelope with k = 0.21 m/s per rad
(Y_r = 14.5 N s) fed the tilt's own sway back into the tilt, stopped on ``tilt_max`` and took
it back into 1 cm/s of sway: six re-approaches, none closer than 2 cm. Counted for k > 0
only: with zeta = m_v (v - a theta) + m_u u theta, the tilt loop (r = k_psi (zeta / (m_u u) -
theta), sway time constant tau) has the determinant k_psi (m_v / m_u) a / (u tau), so a < 0
is unstable wherever the sway is damped (docs/controller.md, "The turn drift in the
braking"), and a = k stays stable for k >= 0 where a = 0 does not, roughly once
k m_v > m_u u. For k < 0 the turn back at rest gives the vehicle |k| theta of sway in the
direction the tilt took out, where braking on the tilt from u took out u theta m_u / m_v; so
the tilt is limited to its net share, ``tilt_max`` (1 - |k| m_v / (m_u u)), none below
u = |k| m_v / m_u.

Braking is the vehicle's speed past the final leg's profile (below cruise), and it ends once
the speed falls ``BRAKE_OFF`` U under it. It is decided on the speed, not on the surge
reference, and the tilt does not cut the speed: the cut moves the reference, and a decision
on the reference switched the tilt on and off every period (N at 50 Hz and full authority),
or fed the tilt that caused it (a BlueROV2's bow held 0.05 rad off L for 100 s).

The cruise U (``line_munk_share``) holds where the LOS turns; in transit, farther than
D + Delta from the goal on the approach to W or on a final leg along the bearing, and not
turning, the speed may rise to U_far, where the Munk moment of ``line_beta`` takes the whole
yaw authority (``TRANSIT_MUNK``): a REMUS 100 then runs 26-27 m set-points at 0.85 m/s, not
0.47, and settles in 107-111 s instead of 120-124.

In every phase the speed waits for the bow (``align``, ``guidance.line_align`` 0.1 rad: the
line guidance has no turn on the spot, so this is what keeps a start from accelerating
through its first turn and drifting off L), and it is cut in a spin (|r| past 1.5 r_max: at
speed the Munk moment can beat the yaw authority).

The output has the thrust-direction guidance's layout (``guidance.N_OUT``), so the laws take
it as they are; the sway is left to the plant (v_ref = v). Every constant
(:class:`LineConstants`) is derived at start-up from the nominal model, the actuator limits
and the law's yaw rate (:func:`line_constants`).
"""
from __future__ import annotations

import math
from typing import NamedTuple, Tuple

import numpy as np

from ..dynamics import wrap_kernel
from ..jit import njit
from ..layout import Layout
from ..metrics import band as settling_band
from ..rest import coast_kernel, dead_band
from .model import _pivot_at
from .params import set_output_kernel

#: the guidance state's fields, in order (a float vector): the plan's key set-point (set flag,
#: x, y, psi), the phase, the waypoint, the surge reference (and whether it is set), the
#: re-approaches made, the final leg's goal on L (along-track; 0 the target, < 0 backing off),
#: whether it stopped at the target within c_tol (0, ``ARRIVING``, or ``STILL``: found still
#: there, its coasting sway counted); the low-passed surge command [N], the
#: current's world estimate [m/s], whether the hold weathervanes (0/1), how long the
#: estimate has run [s], the last surge [m/s] and its low-passed rate [m/s^2], the direction
#: of the final leg's line L [rad] (the bearing to the target, or its heading), whether the
#: final leg brakes (0/1), the std of the surge speed given (0 for the truth) [m/s], where
#: the body origin was when the step began (the fixed set-point came, or the motion that
#: ended at it began) [m], the current the hold weathervaned at (it ends under half it)
#: [m/s], the estimate the upstream hold's line follows (``SLOW``) [m/s], and the lateral
#: error the last re-approach set out to take out [m], the last sway [m/s] and its low-passed
#: rate [m/s^2]
FIELDS = ('key_set', 'key_x', 'key_y', 'key_psi', 'phase', 'wp_x', 'wp_y', 'u_ref',
          'u_ref_set', 'n_re', 'goal_s', 'arrived', 'x_lp', 'cur_x', 'cur_y', 'cur_on',
          'cur_t', 'u_prev', 'udot_lp', 'line_psi', 'braking', 'sd_u', 'from_x', 'from_y',
          'cur_thr', 'hold_x', 'hold_y', 'c_last', 'v_prev', 'vdot_lp')
#: and a working field, nothing carried over: the set-point moved upstream for a re-approach
#: into the current [m, m, m, rad]
STATE = Layout('line guidance state', FIELDS + (('upstream', 4),))
(KEY_SET, KEY_X, KEY_Y, KEY_PSI, PHASE, WP_X, WP_Y, UREF, UREF_SET, N_RE,
 GOAL_S, ARRIVED, X_LP, CUR_X, CUR_Y, CUR_ON, CUR_T, U_PREV, UDOT_LP,
 LINE_PSI, BRAKING, SD_U, FROM_X, FROM_Y, CUR_THR, HOLD_X,
 HOLD_Y, C_LAST, V_PREV, VDOT_LP, UPSTREAM) = (STATE.at(f) for f in STATE.names)
N_STATE = STATE.size
#: phases
APPROACH, FINAL, PURSUIT = 0.0, 1.0, 2.0
#: ``arrived``: stopped at the target within the tolerance, and found still there too
ARRIVING, STILL = 1.0, 2.0
#: the sway speed whose damping gives the sway's time constant ``tau_v`` of the upstream
#: hold's lateral damping: its lateral speeds are millimetres to a centimetre per second
#: (2 and 5 cm/s measured alike at 0.1 m/s, worse at 0.03 and 0.2; docs/controller.md) [m/s]
SWAY_V = 0.01
#: the upstream hold's lateral damping time T_d at most, in its time constants T: uncapped,
#: a vehicle whose sway decays in 160 s and whose hold was still lost it [-]
TD_MAX = 1.0
#: a re-approach's LOS lookahead at least, in fade distances s_0: the default lookahead
#: (``line_look``, 3 vehicle lengths, six s_0) took out only half a lateral error per leg of
#: 2.5 lengths, and a re-approach came back with the error it left with; 0.6 and 1.2 measured
#: alike (docs/controller.md) [-]
RE_LOOK = 1.0
#: the first final leg's damping ratio of its lateral motion: the critical 1 of the hold and
#: the re-approach slowed the legs that start at rest with the course on the bow (a BlueROV2's
#: far set-points settled after 120 s); 1 / sqrt(2) is the usual fastest without ringing
#: (docs/controller.md, "The first leg's lag") [-]
FIRST_ZETA = 1.0 / math.sqrt(2.0)
#: a re-approach whose lateral error at the target is still past this share of the one it
#: set out to take out made no progress: a current its estimate puts past half cur_v0 is
#: held upstream (docs/controller.md) [-]
PROGRESS = 0.5
#: a plan whose final heading is more than this off the bearing to the target turns at the
#: target instead of running past it to the far end of L and back [rad]
TURN_AT = 0.5 * math.pi
#: an approach whose bearing to W lies more than this off L stops at W (within s_0, creeping
#: the last of it at ``CREEP`` U) and turns onto L there; a shallower one runs onto the final
#: leg within the lookahead of W, at speed [rad]
STOP_ANGLE = 0.5
#: the speed of that creep, as a share of the cruise speed [-]
CREEP = 0.05
#: a set-point nearer than this share of the re-approach's back-off D_re (from any side)
#: is run in by the final leg at once (:func:`_plan`) [-]
NEAR = 0.5
#: the time over which a vehicle stopped at the target must not coast across L out of the
#: re-approach's tolerance: a turn on the spot, or the end of the braking, leaves a sway of
#: some tenths of a millimetre per second, which quadratic-only sway damping hardly slows,
#: and envelope vehicles coasted 2 cm off the target in 60-80 s and re-approached once
#: past 100 s. The rest's horizon (``rest.horizon``, 120 s): over 60 s, a sway that 97 s of
#: linear damping ends passed the check and coasted out of the tolerance at 150 s [s]
STILL_T = 120.0
#: on an estimate, what lies within this many of its surge speed's standard deviations of zero
#: cannot be told from none: a current's force, a cross speed still coasting at the target [-]
N_SIGMA = 3.0
#: in transit the speed may rise to where the Munk moment of a sideslip ``line_beta`` takes
#: this share of the yaw authority (all of it), where the cruise U lets it take
#: ``line_munk_share``. Transit: on the approach to W (the course on the bearing to W) and on a
#: final leg along the bearing (begun on L), not turning (|r| under 0.1 r_max), farther than
#: the final leg and a lookahead (D + Delta) from the goal; the speed comes down to U there at
#: the acceleration limit. Not on a final leg along psi_d: there the LOS holds the bow tilted
#: by theta to take out the start's lateral error, and slowing by du on a tilted bow leaves
#: m_u du theta of lateral momentum, sway at the stop (case 1 of small envelope vehicles
#: then re-approached with the bow swinging, heading overshoot 0.15-0.43 rad) [-]
TRANSIT_MUNK = 1.0
#: the sideslip taken out of the course at most, on the approach and the final leg: 0.1 rad
#: took a BlueROV2's case 1 heading 0.15 rad past psi_d [rad]
SLIP_MAX = 0.05
#: the braking ends once the vehicle's speed falls this share of the cruise speed below the
#: final leg's speed profile (the hysteresis of the braking decision) [-]
BRAKE_OFF = 0.05
#: a vehicle stopped at the target with its re-approaches spent, carried past this many
#: re-approach tolerances across L by a current its estimate puts past ``WEAK`` cur_v0, holds
#: upstream of it (the weathervane) however weak: left alone it drifted off with the flow
#: (a REMUS 100 3.6 m in 200 s of a 0.02 m/s current) [-]
CARRIED = 4.0
#: ... the share of cur_v0 its estimate must be past for that [-]
WEAK = 0.1
#: the upstream hold's line follows the current's estimate through a further lag of this many
#: of its time constants: in a weak flow the vehicle's own motion moves the estimate's
#: direction, and a line that followed it at once swung the bow by +-0.7 rad with a period of
#: 80 s (0.023 m/s, weak_currents run 11); 2-5 measured alike, 10 and 20 worse [-]
SLOW = 3.0


class LineConstants(NamedTuple):
    """What :func:`line_kernel` reads, derived by :func:`line_constants` [SI units]."""

    dt: float = 0.01            # control period [s]
    U: float = 0.5              # cruise speed [m/s]
    U_far: float = 0.0          # transit speed far from the goal, at least U [m/s]
    a: float = 0.2              # surge acceleration and braking limit [m/s^2]
    r_max: float = 0.3          # yaw-rate reference limit [rad/s]
    k_psi: float = 1.0          # heading gain [1/s]
    k_s: float = 0.3            # along-track gain of the final leg [1/s]
    look: float = 1.0           # LOS lookahead Delta [m]
    D: float = 6.0              # final leg length [m]
    D_re: float = 3.0           # re-approach leg length [m]
    s_0: float = 0.2            # distance over which the LOS direction fades [m]
    c_tol: float = 0.01         # lateral error that calls for a re-approach [m]
    n_re: float = 3.0           # re-approaches at most [-]
    align: float = 0.1          # heading error that cuts the speed to 1/e [rad]
    u_band: float = 0.3         # anti-windup band of the surge reference [m/s]
    px: float = 0.0             # the pivot point in the body (guidance.pivot_point) [m]
    py: float = 0.0
    mass_ratio: float = 1.0     # the pivot's sway over surge inertia, m_v / m_u [-]
    tilt_max: float = 0.05      # limit of the braking tilt [rad]
    d_u: float = 1.0            # nominal surge damping [N s/m, N s^2/m^2], for the current
    q_u: float = 0.0
    m_u: float = 1.0            # nominal surge inertia [kg]
    cur_v0: float = 0.025       # a current past this turns the hold upstream [m/s]
    k_cur: float = 0.001        # the current estimate's low-pass step, dt / tau [-]
    tau_v: float = 0.0          # the sway's time constant, M_vv / (Y_v + SWAY_V Y_vv) [s]
    m_v: float = 1.0            # the pivot's sway inertia [kg]
    d_v: float = 1.0            # nominal sway damping [N s/m, N s^2/m^2]
    q_v: float = 0.0
    # a surge this slow is still: turned into sway, its momentum would coast c_tol in
    # STILL_T [m/s]
    u_still: float = 1e-4
    drift: float = 0.0          # the pivot's sway per radian of turn (turn_drift) [m/s/rad]
    alpha_r: float = 0.0        # the yaw acceleration of the full yaw moment, none if 0
    #                             [rad/s^2]
    t_r: float = 0.0            # the yaw moment's delay behind the yaw-rate reference [s]


@njit
def drag_speed(f: float, d: float, dq: float) -> float:
    """The speed v [m/s or rad/s] whose drag (d + dq |v|) v is the force ``f`` [N or N m]: the
    root 2 f / (d + sqrt(d^2 + 4 dq |f|)), 0 for no force (quadratic-only damping included)."""
    den = d + math.sqrt(d * d + 4.0 * dq * abs(f))
    return 2.0 * f / den if den > 0.0 else 0.0


def line_constants(M: np.ndarray, d_lin: np.ndarray, d_quad: np.ndarray,
                   limits: np.ndarray, dt: float, yaw_rate: float, p,
                   pivot: Tuple[float, float] = (0.0, 0.0),
                   drift: float = 0.0, yaw_lag: float = 0.0) -> LineConstants:
    """The constants of a vehicle: nominal mass matrix ``M``, damping ``d_lin``/``d_quad``,
    per-DOF force limits ``limits`` [X, Y, Z, N] of the layout, control period ``dt`` [s], the
    law's yaw reaching rate [1/s], the guidance parameters ``p`` (``line_*`` fields), the
    pivot point [m] (``guidance.pivot_point``), the point steered, its sway per radian of
    turn [m/s per rad] (``guidance.turn_drift``), which the braking's lateral momentum counts,
    and the yaw actuator's lag [s].

    - scale L = (M_uu / 20 kg)^(1/3) m, the envelope's length scale (vehicles.md, there of
      the mass alone; the surge inertia includes its added mass); the lookahead,
      the final leg and the fade distance are multiples of it;
    - cruise U: at most ``u_max``, a share ``line_u_share`` of the top speed at full surge
      thrust, and the speed at which the Munk moment (M_vv - M_uu) u^2 beta of a sideslip
      ``line_beta`` takes a share ``line_munk_share`` of the yaw authority;
    - acceleration a: a share ``line_a_share`` of the surge authority X_max / M_uu;
    - r_max: a share ``line_r_share`` of the top yaw rate at full yaw moment (and r_max);
    - the yaw-rate reference at most what the full yaw moment N_max (M^-1)_rr stops within the
      heading error, after the actuator's lag and the law's reaching time 1 / omega_N
      (:func:`_stop_rate`);
    - k_psi: a quarter of the law's yaw reaching rate (the outer loop well inside the inner),
      at most k_psi;
    - cur_v0: a share ``line_cur_share`` of U. The estimate's error in still water grows with
      the vehicle's own manoeuvres (its sway after a turn, read as a cross-flow), and 1 cm/s
      fixed turned 4 of 50 envelope vehicles (seed 21) to a current that was not there.
    """
    m_u, m_v = M[0, 0], M[1, 1]
    L = (M[0, 0] / 20.0) ** (1.0 / 3.0)
    munk = abs(m_v - m_u)
    U = U_far = min(p.u_max, p.line_u_share * drag_speed(limits[0], d_lin[0], d_quad[0]))
    if munk > 0.0:
        U = min(U, math.sqrt(p.line_munk_share * limits[3] / (munk * p.line_beta)))
        U_far = min(U_far, math.sqrt(TRANSIT_MUNK * limits[3] / (munk * p.line_beta)))
    U_far = max(U, U_far)
    r_max = min(p.r_max, p.line_r_share * drag_speed(limits[3], d_lin[3], d_quad[3]))
    return LineConstants(
        dt=dt, U=U, U_far=U_far, a=p.line_a_share * limits[0] / m_u, r_max=r_max,
        k_psi=min(p.k_psi, 0.25 * yaw_rate), k_s=p.line_k_s,
        look=p.line_look * L,
        D=p.line_leg * L, D_re=0.5 * p.line_leg * L, s_0=p.line_fade * L, c_tol=p.line_c_tol,
        n_re=p.line_n_re, align=p.line_align, u_band=p.u_band, px=pivot[0], py=pivot[1],
        mass_ratio=m_v / m_u, tilt_max=p.line_tilt, d_u=d_lin[0], q_u=d_quad[0], m_u=m_u,
        cur_v0=p.line_cur_share * U, k_cur=min(1.0, dt / p.line_cur_tau),
        tau_v=_sway_lag(m_v, d_lin[1], d_quad[1], SWAY_V), m_v=m_v, d_v=d_lin[1],
        q_v=d_quad[1], u_still=m_v / m_u * p.line_c_tol / STILL_T, drift=drift,
        alpha_r=limits[3] * float(np.linalg.inv(M)[3, 3]),
        t_r=yaw_lag + (1.0 / yaw_rate if yaw_rate > 0.0 else 0.0))


@njit
def _plan(lc: LineConstants, gs: np.ndarray, x: float, y: float, eta_d: np.ndarray,
          bearing: bool) -> None:
    """A new plan to the fixed set-point from the pivot's place (x, y). Farther than the
    lookahead (and ``bearing``), the final leg runs from here along the bearing to the target,
    and the heading turns at the target, where a turn moves the pivot no more. Else L runs
    through the target along its heading: the final leg at once from behind the target on L
    within the lookahead, or from anywhere within ``NEAR`` D_re of the target (a heading
    step, a reposition of centimetres), else an approach to W, D behind it."""
    tx, ty = math.cos(eta_d[3]), math.sin(eta_d[3])
    gx, gy = _pivot_at(lc.px, lc.py, eta_d[0], eta_d[1], eta_d[3])
    ex, ey = x - gx, y - gy
    gs[GOAL_S] = gs[ARRIVED] = 0.0
    gs[LINE_PSI] = eta_d[3]
    chi = math.atan2(-ey, -ex)
    dist = math.hypot(ex, ey)
    if bearing and dist > lc.look and abs(wrap_kernel(chi - eta_d[3])) > TURN_AT:
        gs[LINE_PSI] = chi
        gs[PHASE] = FINAL
        return
    s, c = ex * tx + ey * ty, -ex * ty + ey * tx
    gs[WP_X], gs[WP_Y] = gx - lc.D * tx, gy - lc.D * ty
    on_line = s <= 0.0 and abs(c) < lc.look and -s >= 2.0 * abs(c)
    # near the target (within half the re-approach's back-off, ``NEAR``) the final leg
    # begins at once, astern or abeam: the re-approach, backing off D_re along L, reaches
    # that cone from any side, where a way round by W turned the bow about and ran 2 D
    gs[PHASE] = FINAL if on_line or dist < NEAR * lc.D_re else APPROACH


@njit
def _settled(lc: LineConstants, gs: np.ndarray) -> bool:
    """Whether the current's estimate has run three time constants (before, it may still
    hold what the arrival left in it)."""
    return gs[CUR_T] * lc.k_cur >= 3.0 * lc.dt


@njit
def _current(lc: LineConstants, gs: np.ndarray, psi: float, u: float, v: float,
             x_cmd: float, steady: bool) -> None:
    """The current's estimate while the vehicle moves steadily near the target (``steady``,
    and its surge not accelerating): the speed through the water u_r whose drag meets the
    low-passed surge command less the inertia's share, and no
    relative sway (damped), so the current in the body frame is (u - u_r, v); low-passed in
    the world frame. It decides once it has run three time constants: past cur_v0 the hold
    weathervanes; under half of it, no more.

    On an estimate whose surge speed has the std sigma_u (``SD_U``), a force F left unopposed
    changes the speed by F tau / m_u within the time constant tau, which is seen only past
    the speed's uncertainty: forces within 3 sigma_u m_u / tau of zero tell no current from
    none and count as none. (On a REMUS 100, whose quadratic-only drag puts 5.6 cm/s of flow
    behind 5 mN, the commands' own 5 mN at rest turned the hold to a current that was not
    there.)

    "No relative sway" holds once the sway is steady. A sway that slows towards zero at the
    rate its own damping gives it (m_v |v_dot| within a factor 2 of (d_v + q_v |v|) |v|) is
    the vehicle's, coasting after a turn, and no cross-flow: until a current is held, such
    samples are left out. (``family200`` run 187 read its coasting sway of 0.10-0.16 m/s as
    3.7 cm/s of current in still water, turned upstream and settled at 130 s, not 103 s.)
    In a current the relative sway decays towards the flow's, so the ground sway slows
    more slowly than that, and is taken in."""
    k = min(1.0, 50.0 * lc.k_cur)
    gs[X_LP] += (x_cmd - gs[X_LP]) * k
    gs[UDOT_LP] += ((u - gs[U_PREV]) / lc.dt - gs[UDOT_LP]) * k
    gs[U_PREV] = u
    gs[VDOT_LP] += ((v - gs[V_PREV]) / lc.dt - gs[VDOT_LP]) * k
    gs[V_PREV] = v
    if not steady or abs(gs[UDOT_LP]) > 0.01:
        return
    # a sway that slows as its own damping slows it is the vehicle's, coasting (after a
    # turn); a cross-flow holds it
    decel = (lc.d_v + lc.q_v * abs(v)) * abs(v) / lc.m_v      # the damping's, at v [m/s^2]
    if gs[CUR_ON] == 0.0 and v * gs[VDOT_LP] < 0.0 and \
            0.5 * decel < abs(gs[VDOT_LP]) < 2.0 * decel:
        return
    # the drag: the force less the inertia's share, and the speed through the water it meets
    f = gs[X_LP] - lc.m_u * gs[UDOT_LP]
    hidden = N_SIGMA * gs[SD_U] * lc.m_u * lc.k_cur / lc.dt   # 3 sigma_u m_u / tau [N]
    u_r = drag_speed(dead_band(f, hidden), lc.d_u, lc.q_u)
    bx, by = u - u_r, v
    cp, sp = math.cos(psi), math.sin(psi)
    gs[CUR_X] += (cp * bx - sp * by - gs[CUR_X]) * lc.k_cur
    gs[CUR_Y] += (sp * bx + cp * by - gs[CUR_Y]) * lc.k_cur
    gs[CUR_T] += lc.dt
    speed = math.hypot(gs[CUR_X], gs[CUR_Y])
    if not _settled(lc, gs):
        return
    if gs[CUR_ON] == 0.0 and speed > lc.cur_v0:
        gs[CUR_ON], gs[CUR_THR] = 1.0, lc.cur_v0
    elif gs[CUR_ON] != 0.0 and speed < 0.5 * gs[CUR_THR]:
        gs[CUR_ON] = 0.0


@njit
def _transit(lc: LineConstants, d: float, r: float) -> float:
    """The speed limit [m/s] at ``d`` [m] past the point where the cruise U must be reached,
    turning at ``r`` [rad/s]: U_far, coming down to U at the acceleration limit, and U in a
    turn (``TRANSIT_MUNK``)."""
    if abs(r) > 0.1 * lc.r_max:
        return lc.U
    return min(max(lc.U, lc.U_far), math.sqrt(lc.U * lc.U + 2.0 * lc.a * max(d, 0.0)))


@njit
def _slip(lc: LineConstants, u: float, v: float) -> float:
    """The sideslip [rad] of a body moving at (u, v) [m/s] that the course takes out:
    atan(v u / (u^2 + u_0^2)), u_0 = U / 10, fading as (u / U)^2 under the cruise speed and
    at most ``SLIP_MAX``."""
    q = min(1.0, (u / lc.U) ** 2)
    return max(-SLIP_MAX, min(SLIP_MAX, q * math.atan(v * u / (u * u + (0.1 * lc.U) ** 2))))


@njit
def _stop_rate(lc: LineConstants, e_psi: float) -> float:
    """The yaw rate [rad/s] that the full yaw moment, acting ``t_r`` after it is asked, stops
    within the heading error ``e_psi`` [rad]: r t_r + r^2 / (2 alpha_r) = |e_psi|, so
    r = alpha_r (sqrt(t_r^2 + 2 |e_psi| / alpha_r) - t_r); no limit where ``alpha_r`` is 0."""
    if lc.alpha_r <= 0.0:
        return math.inf
    t = lc.t_r
    return lc.alpha_r * (math.sqrt(t * t + 2.0 * abs(e_psi) / lc.alpha_r) - t)


@njit
def _lag_damping(t_c: float, tau_v: float, zeta: float) -> float:
    """The time T_d [s] that the lateral speed is counted with the lateral error in an LOS
    whose error decays with the time constant ``t_c`` [s] (lookahead over speed), when the
    course follows the bow through the sway's lag ``tau_v`` [s]: tau_v c'' + c' + c / T = 0
    rings once tau_v > T / 4, and c + T_d c' gives it the damping ratio ``zeta`` with
    T_d = 2 zeta sqrt(T tau_v) - T (1 critical), at most ``TD_MAX`` T (docs/controller.md)."""
    return min(TD_MAX * t_c, max(0.0, 2.0 * zeta * math.sqrt(t_c * tau_v) - t_c))


@njit
def _sway_lag(m_v: float, d_v: float, q_v: float, v: float) -> float:
    """The sway's time constant [s] at the sway ``v`` [m/s] it has (at least ``SWAY_V``): the
    sway inertia ``m_v`` [kg] over its damping there, ``d_v`` + ``q_v`` |v| [N s/m]; quadratic
    damping is quick at a large sway. ``tau_v`` is this at ``SWAY_V``."""
    return m_v / max(d_v + q_v * max(abs(v), SWAY_V), 1e-9)


@njit
def _cross_speed(psi: float, u: float, v: float, tx: float, ty: float) -> float:
    """The speed [m/s] across the line along (tx, ty) of a body moving at (u, v) [m/s] with
    the heading ``psi`` [rad], positive to the line's left (the sign of c)."""
    cq, sq = math.cos(psi), math.sin(psi)
    return -(u * cq - v * sq) * ty + (u * sq + v * cq) * tx


@njit
def _lateral_tol(lc: LineConstants, gs: np.ndarray, eta_d: np.ndarray, chi: float) -> float:
    """The lateral error [m] that calls for a re-approach: ``c_tol``, and at most what keeps
    x and y within half their settling band, 5 % of the step at least 1 mm (``metrics.band``;
    the other half is the hysteresis once arrived). Across L along ``chi`` a lateral error c
    is -c sin(chi) in x and c cos(chi) in y."""
    tol = lc.c_tol
    sx, sy = abs(math.sin(chi)), abs(math.cos(chi))
    for step, share in ((eta_d[0] - gs[FROM_X], sx), (eta_d[1] - gs[FROM_Y], sy)):
        half = 0.5 * settling_band(step)
        if share * tol > half:
            tol = half / share
    return tol


@njit
def line_kernel(lc: LineConstants, gs: np.ndarray, eta: np.ndarray, nu: np.ndarray,
                eta_d: np.ndarray, eta_d_dot: np.ndarray, x_cmd: float,
                go: np.ndarray) -> None:
    """One period (module docstring) into ``go`` (``guidance.GuidanceOutput``'s fields);
    ``x_cmd`` is the surge force the law commanded last period [N]."""
    # the pivot, which a yaw moment does not accelerate: its place and body velocity
    psi = eta[3]
    x, y = _pivot_at(lc.px, lc.py, eta[0], eta[1], psi)
    u, v = nu[0] - nu[3] * lc.py, nu[1] + nu[3] * lc.px
    static = abs(eta_d_dot[0]) + abs(eta_d_dot[1]) < 1e-12
    if not static:
        if gs[PHASE] != PURSUIT:
            gs[FROM_X], gs[FROM_Y] = eta[0], eta[1]     # the step begins with the motion
        gs[PHASE] = PURSUIT
        gs[KEY_SET] = 0.0
    elif gs[KEY_SET] == 0.0 or eta_d[0] != gs[KEY_X] or eta_d[1] != gs[KEY_Y] or \
            eta_d[3] != gs[KEY_PSI]:
        gs[KEY_SET], gs[KEY_X], gs[KEY_Y], gs[KEY_PSI] = 1.0, eta_d[0], eta_d[1], eta_d[3]
        gs[N_RE] = 0.0
        if gs[PHASE] != PURSUIT:
            # a new fixed set-point's step begins here; one where a motion stopped keeps the
            # step that motion began
            gs[FROM_X], gs[FROM_Y] = eta[0], eta[1]
        _plan(lc, gs, x, y, eta_d, True)
    psid = eta_d[3]
    near = math.hypot(x - eta_d[0], y - eta_d[1]) < 2.0 * lc.look
    if gs[PHASE] == FINAL:
        # the drag balance holds at any steady speed: near the target, on the final leg or
        # backing off, not turning (and, in _current, not accelerating)
        steady = near and \
            abs(nu[3]) < 0.1 * lc.r_max
        _current(lc, gs, psi, u, v, x_cmd, steady)
    weathervane = gs[CUR_ON] != 0.0 and gs[PHASE] == FINAL
    if gs[CUR_ON] == 0.0:
        gs[HOLD_X] = gs[HOLD_Y] = 0.0
    if weathervane:
        # in a current the only rest has the bow into the flow: the hold's line turns
        # upstream through the target, and the flow past the bow is the LOS's speed
        if gs[HOLD_X] == 0.0 and gs[HOLD_Y] == 0.0:
            gs[HOLD_X], gs[HOLD_Y] = gs[CUR_X], gs[CUR_Y]
        k_h = lc.k_cur / SLOW
        gs[HOLD_X] += (gs[CUR_X] - gs[HOLD_X]) * k_h
        gs[HOLD_Y] += (gs[CUR_Y] - gs[HOLD_Y]) * k_h
        psid = math.atan2(-gs[HOLD_Y], -gs[HOLD_X])
        gs[GOAL_S] = 0.0
        if not near:
            # pushed away: approach again, into the current along the upstream line
            up = gs[UPSTREAM:UPSTREAM + 4]
            up[0], up[1], up[2], up[3] = eta_d[0], eta_d[1], eta_d[2], psid
            _plan(lc, gs, x, y, up, False)
            weathervane = gs[PHASE] == FINAL
    # the line L: along the final heading, or the bearing the plan took
    chi = psid if weathervane else gs[LINE_PSI]
    tx, ty = math.cos(chi), math.sin(chi)
    gx, gy = _pivot_at(lc.px, lc.py, eta_d[0], eta_d[1], psid)   # its place at the set-point
    ex, ey = x - gx, y - gy
    s, c = ex * tx + ey * ty, -ex * ty + ey * tx
    dist = math.hypot(ex, ey)
    reverse = False
    psi_ref, u_t = psi, 0.0
    if gs[PHASE] == PURSUIT:
        psi_ref = math.atan2(-ey, -ex) if dist > 1e-6 else psi
        u_t = min(lc.U, math.hypot(eta_d_dot[0], eta_d_dot[1]) + lc.k_s * dist)
    elif gs[PHASE] == APPROACH:
        wx, wy = gs[WP_X] - x, gs[WP_Y] - y
        d_w = math.hypot(wx, wy)
        # the course, not the bow, on W: a sway the vehicle carries (a turn at speed leaves
        # it, most where M_vv is near M_uu) is taken out as on the final leg
        bearing = math.atan2(wy, wx)
        psi_ref = bearing - _slip(lc, u, v)
        u_far = _transit(lc, d_w - lc.look, nu[3])
        if abs(wrap_kernel(bearing - chi)) > STOP_ANGLE:
            # a steep entry onto L stops at W: turned there at speed, the bow would leave the
            # vehicle's lateral momentum m_u u sin(theta) to carry it across L
            if d_w < lc.s_0:
                gs[PHASE] = FINAL
            u_t = min(u_far, math.sqrt(2.0 * lc.a * max(d_w - lc.s_0, 0.0)) + CREEP * lc.U)
        else:
            if d_w < lc.look:
                gs[PHASE] = FINAL
            u_t = min(u_far, math.sqrt(2.0 * lc.a * max(d_w, 0.0)) + 0.5 * lc.U)
    if gs[PHASE] == FINAL:
        # along L to the goal: the target, or a point behind it while backing off
        e_s = s - gs[GOAL_S]
        if gs[GOAL_S] != 0.0 and abs(e_s) < lc.s_0:
            gs[GOAL_S] = 0.0                          # backed off: run in again
            e_s = s
        sigma = 1.0 if weathervane else math.tanh(-e_s / lc.s_0)
        # the course, not the heading: the sideslip v / u the vehicle holds (a yaw moment
        # through a CG offset, a turn) is taken out, fading at low speed
        slip = _slip(lc, u, v)
        # the lookahead grows with the distance to go: no steep correction far from the goal;
        # in the upstream hold the flow's speed U_c moves the vehicle across, so there it is
        # U_c times 15 s (the lateral error's time constant), within 0.2 .. 1 lookaheads; in
        # a re-approach, half the distance to go, at least s_0 (``RE_LOOK``)
        look = max(lc.look, 0.5 * abs(e_s))
        # the course follows the bow through the sway's lag tau: tau c'' + c' + c / T = 0,
        # T the lookahead over the speed that moves the vehicle across. The lateral speed
        # counted with c, times T_d, damps it (:func:`_lag_damping`)
        cross = _cross_speed(psi, u, v, tx, ty)
        if weathervane:
            # the flow carries the vehicle across at U_c sin(course - chi): T = look / U_c,
            # damped critically on tau_v
            u_c = math.hypot(gs[CUR_X], gs[CUR_Y])
            look = max(0.2 * lc.look, min(lc.look, 15.0 * u_c))
            t_c, tau, zeta = look / max(u_c, 1e-6), lc.tau_v, 1.0
        elif gs[N_RE] > 0.0:
            # a re-approach: the lateral error left is centimetres, and the legs are short,
            # so the lookahead is short too, and the lag, which then rings, is damped
            # critically as in the upstream hold (T = look / |u|)
            look = max(RE_LOOK * lc.s_0, 0.5 * abs(e_s))
            t_c, tau, zeta = look / max(abs(u), 0.1 * lc.U), lc.tau_v, 1.0
        else:
            # the first final leg: its course lags the bow too once it turns at speed (the
            # start's turn at W, the LOS's own); damped to FIRST_ZETA, the lag taken at the
            # sway the vehicle has, since a quadratic sway damping is quicker at cruise
            t_c = look / max(abs(u), 0.1 * lc.U)
            tau, zeta = _sway_lag(lc.m_v, lc.d_v, lc.q_v, v), FIRST_ZETA
        c_los = c + _lag_damping(t_c, tau, zeta) * cross
        psi_ref = wrap_kernel(chi - sigma * math.atan(c_los / look) - slip)
        u_max = _transit(lc, abs(e_s) - lc.D - lc.look, nu[3]) if chi != psid else lc.U
        u_t = max(-u_max, min(u_max, -lc.k_s * e_s))
        brake = math.sqrt(2.0 * lc.a * abs(e_s))
        u_t = max(-brake, min(brake, u_t))
        reverse = u_t < 0.0
        # stopped at the target with a lateral error left (past c_tol, or past twice that
        # once it had arrived within it): back off along L, astern, and run in again, the
        # LOS taking the error out both ways
        if gs[GOAL_S] == 0.0 and abs(s) < lc.c_tol and abs(u) < 0.01 and not weathervane:
            tol = _lateral_tol(lc, gs, eta_d, chi)
            tol = 2.0 * tol if gs[ARRIVED] != 0.0 else tol
            # the first time the vehicle is still at the target, the sway it still coasts
            # on across L counts (``STILL_T``); on an estimate, a cross speed within
            # ``N_SIGMA`` of its surge speed's std counts as none (as the current's force does)
            still = abs(u) < lc.u_still and abs(nu[3]) < lc.u_still / lc.s_0
            coast = 0.0
            if gs[ARRIVED] != STILL and still:
                coast = coast_kernel(dead_band(cross, N_SIGMA * gs[SD_U]), lc.m_v, lc.d_v,
                                     lc.q_v, STILL_T)
            speed = math.hypot(gs[CUR_X], gs[CUR_Y])      # the current's estimate [m/s]
            if chi != psid:
                # at the target along the bearing: turn there. The turn moves the pivot by
                # more than c_tol anyway; the hold along psi_d that follows takes out what
                # is left (a re-approach along the bearing first cost 20 s a time)
                gs[LINE_PSI] = psid
            elif abs(c) + coast <= tol:
                # within the tolerance; the first time still, staying there
                gs[ARRIVED] = STILL if gs[ARRIVED] == STILL or still else ARRIVING
            elif gs[N_RE] > 0.0 and gs[ARRIVED] == 0.0 and abs(c) > PROGRESS * gs[C_LAST] \
                    and speed > 0.5 * lc.cur_v0:
                # a re-approach that did not halve the lateral error it set out to take
                # out: something carries the vehicle across L, and a current its estimate
                # puts past half cur_v0 (where a weathervane ends) is held upstream. The
                # estimate need not have run three time constants: a re-approach gives it
                # seconds of steady motion, and in a 0.1 m/s current six of them came back
                # 0.16 m off. Not once arrived, nor on WEAK cur_v0: a sway that coasts on
                # after the stop reads as a cross-flow, and in still water that turned 12
                # more runs of the three families of 200 and short_steps away from psi_d
                gs[CUR_ON], gs[CUR_THR] = 1.0, speed
            elif gs[N_RE] < lc.n_re:
                gs[C_LAST] = abs(c)
                gs[N_RE] += 1.0
                gs[GOAL_S] = -lc.D_re
                gs[ARRIVED] = 0.0
            elif abs(c) > CARRIED * tol:
                # spent, and carried on: a current past WEAK cur_v0 is held upstream
                if speed > WEAK * lc.cur_v0 and _settled(lc, gs):
                    gs[CUR_ON], gs[CUR_THR] = 1.0, speed
    if gs[UREF_SET] == 0.0:
        gs[UREF], gs[UREF_SET] = u, 1.0
    # braking: the vehicle's own speed past the final leg's profile (below cruise), off again
    # BRAKE_OFF U under it. On the speed, not on the reference: the bow's cut below moves the
    # reference, and a decision on it switched the tilt on and off every period
    over = (u - u_t) if u > 0.0 else (u_t - u)          # the speed past the profile [m/s]
    if gs[PHASE] != FINAL or weathervane or abs(u) <= 0.02 * lc.U:
        gs[BRAKING] = 0.0
    elif gs[BRAKING] == 0.0 and over > 0.0 and abs(u_t) < lc.U:
        gs[BRAKING] = 1.0
    elif gs[BRAKING] != 0.0 and over < -BRAKE_OFF * lc.U:
        gs[BRAKING] = 0.0
    braking = gs[BRAKING] != 0.0
    if braking:
        # the lateral momentum zeta = m_v v + m_u u theta (theta = psi - psi_d) changes by no
        # turn, only by m_u u_dot theta, and what is left of it at the stop is sway. The tilt
        # zeta / (m_u u) brings it to zero with the speed (docs/controller.md)
        # (the sway k theta the turn drift k gave the tilt is the turn's: zeta leaves it out,
        # for k > 0 only; with k < 0 the sway damping makes that feedback unstable)
        theta = wrap_kernel(psi - chi)
        zeta = lc.mass_ratio * (v - max(lc.drift, 0.0) * theta) + u * theta  # / m_u [m/s]
        # for k < 0 the turn back at rest gives |k| theta of the sway back, of the u theta /
        # mu (mu = m_v / m_u) the tilt takes out: the tilt's limit is its net share,
        # 1 - |k| mu / u, none under u = |k| mu (docs/controller.md)
        lim = lc.tilt_max * max(0.0, 1.0 - max(-lc.drift, 0.0) * lc.mass_ratio / abs(u))
        psi_ref = wrap_kernel(chi + max(-lim, min(lim, zeta / u)))
    e_psi = wrap_kernel(psi_ref - psi)
    # the speed waits for the bow (not for the braking tilt, which the profile's braking
    # asks for), and stops in a spin (a Munk moment past the yaw authority)
    if not braking:
        u_t *= math.exp(-(e_psi / lc.align) ** 2)
    if abs(nu[3]) > 1.5 * lc.r_max:
        u_t = 0.0
    step = max(-lc.a * lc.dt, min(lc.a * lc.dt, u_t - gs[UREF]))
    u_ref = min(max(gs[UREF] + step, u - lc.u_band), u + lc.u_band)
    u_dot = (u_ref - gs[UREF]) / lc.dt
    gs[UREF] = u_ref
    r_lim = min(lc.r_max, _stop_rate(lc, e_psi))
    r_ref = max(-r_lim, min(r_lim, lc.k_psi * e_psi))
    set_output_kernel(go, u_ref, u_dot, r_ref, psi_ref, nu[1], dist, c,
                      1.0 if reverse else 0.0, 0.0)
