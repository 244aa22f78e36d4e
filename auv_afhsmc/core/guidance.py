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

import numpy as np

from .dynamics import wrap_angle


@dataclass(frozen=True)
class GuidanceParams:
    """Gains of the thrust-direction guidance (controller parameters ``guidance.*``)."""

    k_s: float = 0.25           # along-track gain of the velocity field [1/s]
    k_s_leg: float = 0.4        # ... on the leg to a waypoint [1/s]
    k_c: float = 0.6            # cross-track gain of the velocity field [1/s]
    u_max: float = 1.2          # speed limit U of the velocity field [m/s]
    chi_max: float = 0.1        # steepest approach to the line L at full speed [rad]
    u_c_min: float = 0.1        # cross-track speed limit at low along-track speed [m/s]
    d_wp: float = 4.0           # waypoint distance on L from the target (0: no waypoint) [m]
    wp_cone: float = 0.0        # a start within this angle of L needs no waypoint [rad]
    wp_radius: float = 0.3      # the waypoint is reached this close ... [m]
    wp_speed: float = 0.1       # ... and this slow [m/s]
    k_v: float = 1.0            # velocity-error gain [1/s]
    k_i: float = 0.01           # world-frame integral gain [1/s^2 per m s]
    i_max: float = 0.15         # limit of the integral's acceleration [m/s^2]
    i_radius: float = 1.0       # the integral runs only this close to the set-point [m]
    i_speed: float = 0.1        # ... and only this slow relative to it (no wind-up) [m/s]
    a_max: float = 0.6          # limit of the demanded acceleration [m/s^2]
    f0: float = 0.5             # along force below which the small-demand lead fades [N]
    f_big: float = 2.0          # force above which the bow turns along the demand [N]
    hold_radius: float = 0.0    # the bow never turns along the demand this close (0: off) [m]
    lead_max: float = 1.5708    # limit of the small-demand lead [rad]
    k_psi: float = 3.0          # heading gain [1/s]
    r_max: float = 0.5          # yaw-rate reference limit [rad/s]
    u_band: float = 0.3         # |u_ref - u| limit (anti-windup of the surge reference) [m/s]
    hysteresis: float = 0.35    # forward/astern switching margin beyond pi/2 [rad]
    align_width: float = 0.3    # heading error that cuts the surge acceleration to 1/e [rad]
    turn_tol: float = 0.03      # a leg from rest turns on the spot, propeller off, until the
    turn_rate: float = 0.05     # ... bow is this close [rad] and turning this slowly [rad/s],
    turn_timeout: float = 20.0  # ... or for this long at most [s]
    leg_tilt: float = 0.005     # on the leg to a waypoint the bow keeps this close to the
    leg_tilt_gain: float = 0.3  # ... leg's bearing [rad], plus this much per metre off it [rad/m]
    final_tilt: float = 0.2     # the same limit on the final leg [rad] ...
    final_radius: float = 1.0   # ... until this close to the target [m]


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


class ThrustDirectionGuidance:
    """Stateful in the world-frame integral, the surge reference and the astern mode.

    :param params: the gains.
    :param mass: surge inertia of the nominal model (M[0, 0]) [kg].
    :param dt: control period [s].
    :param pivot: body position [x, y] of the point the guidance steers [m]; see
        :func:`pivot_point`.
    """

    def __init__(self, params: GuidanceParams, mass: float, dt: float,
                 pivot: tuple = (0.0, 0.0)) -> None:
        self.p = params
        self.pivot = (float(pivot[0]), float(pivot[1]))
        self.mass = float(mass)
        self.dt = float(dt)
        self.reset()

    def reset(self) -> None:
        """Forget the integral, the surge reference and the astern mode."""
        self.integral = np.zeros(2)
        self.u_ref = None
        self.reverse = False
        self.plan_key = ()
        self.waypoint = None
        self.turning = False
        self.turn_time = 0.0
        self.wp_bearing = 0.0
        self.wp_astern = False

    def _leg(self, eta: np.ndarray, eta_d: np.ndarray, eta_d_dot: np.ndarray,
             here: np.ndarray, vel: np.ndarray) -> np.ndarray:
        """The target of the present leg.

        A fixed set-point farther than d_wp / 2 is reached in legs that each start from rest
        with a turn on the spot, the propeller off (``turn_tol``), and then run straight:

        - unless the start is lined up with L (within ``wp_cone``), the first leg runs to a
          waypoint W on L, d_wp behind the target (or ahead of it, to back in, whichever is
          nearer), with the bow held on the leg's bearing (``leg_tilt``), and stops there;
        - the final leg turns onto L and runs it to the target.

        Why the turn comes first, with no thrust: a turn while thrusting, or with the surge
        channel holding the pivot's surge at zero, leaves sway that only a bow swing past the
        leg's bearing removes later; a turn with the propeller off leaves almost none.
        A closer set-point, or a moving one, is approached directly.

        :param here: the pivot's world position now [m]; ``vel``: its world velocity [m/s].
        """
        p = self.p
        static = abs(float(eta_d_dot[0])) + abs(float(eta_d_dot[1])) < 1e-12
        key = (float(eta_d[0]), float(eta_d[1]), float(eta_d[3])) if static else None
        px, py = self.pivot
        if key != self.plan_key:
            self.plan_key, self.waypoint, self.turning = key, None, False
            if static and p.d_wp > 0.0:
                psid = float(eta_d[3])
                t_d = np.array([math.cos(psid), math.sin(psid)])
                n_d = np.array([-t_d[1], t_d[0]])
                goal = _pivot_at(px, py, eta_d[0], eta_d[1], psid)
                s0, c0 = float((here - goal) @ t_d), float((here - goal) @ n_d)
                if math.hypot(s0, c0) >= 0.5 * p.d_wp:
                    self.turning = True
                    if abs(c0) >= math.tan(p.wp_cone) * abs(s0):
                        options = [goal - p.d_wp * t_d, goal + p.d_wp * t_d]
                        wp = min(options, key=lambda w: float(np.hypot(*(w - here))))
                        brg = _bearing(here, wp)
                        self.waypoint = wp
                        self.wp_astern = abs(wrap_angle(brg - eta[3])) > 0.5 * math.pi
        if self.waypoint is None:
            return eta_d
        if self.turning:
            # the leg runs from wherever the turn leaves the pivot
            brg = _bearing(here, self.waypoint)
            self.wp_bearing = wrap_angle(brg + math.pi) if self.wp_astern else brg
        if float(np.hypot(*(here - self.waypoint))) < p.wp_radius and \
                float(np.hypot(*vel)) < p.wp_speed:
            self.waypoint = None                    # on L: the final leg, from a turn again
            self.turning = True
            self.integral = np.zeros(2)
            return eta_d
        c, s = math.cos(self.wp_bearing), math.sin(self.wp_bearing)
        return np.array([self.waypoint[0] - c * px + s * py, self.waypoint[1] - s * px - c * py,
                         float(eta_d[2]), self.wp_bearing])

    def step(self, eta: np.ndarray, nu: np.ndarray, eta_d: np.ndarray,
             eta_d_dot: np.ndarray, hold: bool = False) -> GuidanceOutput:
        """References for the state (eta, nu) and the set-point (eta_d, eta_d_dot).

        :param hold: freeze the integral this period (the surge input is saturated).
        """
        p = self.p
        x, y, _, psi = eta
        u, v, _, r = nu
        cp, sp = math.cos(psi), math.sin(psi)
        bow = np.array([cp, sp])
        port = np.array([-sp, cp])
        px, py = self.pivot
        u_p = u - r * py                                 # pivot velocity, body frame [m/s]
        vel = u_p * bow + (v + r * px) * port            # pivot velocity, world frame [m/s]
        here = _pivot_at(px, py, x, y, psi)              # pivot position, world frame [m]
        eta_d = self._leg(eta, eta_d, eta_d_dot, here, vel)
        psid = float(eta_d[3])
        t_d = np.array([math.cos(psid), math.sin(psid)])
        n_d = np.array([-t_d[1], t_d[0]])
        # pivot position error against the pivot's place at the set-point pose
        e = here - _pivot_at(px, py, eta_d[0], eta_d[1], psid)
        s, c = float(e @ t_d), float(e @ n_d)
        U = p.u_max
        # the leg to a waypoint, a stop on the way, is run with its own along-track gain
        k_s = p.k_s_leg if self.waypoint is not None else p.k_s
        th_s = math.tanh(k_s * s / U)
        # the approach to L is no steeper than chi_max while the along-track speed is high
        U_c = min(U, max(p.u_c_min, math.tan(p.chi_max) * U * abs(th_s)))
        th_c = math.tanh(p.k_c * c / U_c)
        v_field = np.asarray(eta_d_dot[:2], dtype=float) - U * th_s * t_d - U_c * th_c * n_d
        # its rate along the motion (the deceleration of the approach)
        f_dot = -(k_s * (1.0 - th_s * th_s) * float(vel @ t_d) * t_d
                  + p.k_c * (1.0 - th_c * th_c) * float(vel @ n_d) * n_d)
        # 2. desired world acceleration with a bounded integral
        dist = float(np.hypot(*e))
        rel_speed = float(np.hypot(*(vel - np.asarray(eta_d_dot[:2], dtype=float))))
        if not hold and dist < p.i_radius and rel_speed < p.i_speed:
            # only the error along the bow: the thrust can act on nothing else, and a lateral
            # integral would wind up at rest and swing the bow (the heading lead grows with it)
            self.integral = self.integral + float(e @ bow) * bow * self.dt
        i_lim = p.i_max / p.k_i if p.k_i > 0 else 0.0
        n_int = float(np.hypot(*self.integral))
        if n_int > i_lim:
            self.integral = self.integral * (i_lim / n_int)
        a_d = f_dot + p.k_v * (v_field - vel) - p.k_i * self.integral
        n_a = float(np.hypot(*a_d))
        if n_a > p.a_max:
            a_d = a_d * (p.a_max / n_a)
            n_a = p.a_max
        # 3. heading. For a large demand: along a_d (the net force of a puck whose drag acts
        # along its bow too), on the bow or astern, whichever is nearer psi_d. For a small one:
        # psi_d plus the lead that turns the along-psi_d force F_a into the lateral one F_l,
        # atan(F_l F_a / (F_a^2 + f0^2)), which fades out with F_a, so near the set-point the
        # bow does not swing for a lateral demand it could only meet by turning across.
        force = self.mass * a_d
        f_a, f_l = float(force @ t_d), float(force @ n_d)
        f = math.hypot(f_a, f_l)
        lead = math.atan(f_l * f_a / (f_a * f_a + p.f0 * p.f0))
        lead = max(-p.lead_max, min(p.lead_max, lead))
        off = lead
        # in the hold, wave forces would swing the bow back and forth along the demand
        q = 0.0 if dist < p.hold_radius else (f / p.f_big) ** 4
        if q > 1e-9:
            psi_a = math.atan2(force[1], force[0])
            margin = p.hysteresis if self.reverse else -p.hysteresis
            self.reverse = abs(wrap_angle(psi_a - psid)) > 0.5 * math.pi - margin
            if self.reverse:
                psi_a = wrap_angle(psi_a + math.pi)
            w = q / (q + 1.0)
            off = (1.0 - w) * lead + w * wrap_angle(psi_a - psid)
        # The tilt of the bow off the leg's line is limited while the leg runs. A leg starts on
        # its line (the turn on the spot leaves almost no sway), so a tilt is all that would
        # take it off; without the limit, a lateral error at speed swings the bow across.
        # On the leg to a waypoint the bow keeps to the leg's bearing; on the final leg the
        # limit is wider and ends within final_radius of the target, for the endgame.
        tilt = None
        if self.waypoint is not None:
            tilt = p.leg_tilt
        elif self.plan_key and dist > p.final_radius:
            tilt = p.final_tilt
        if tilt is not None:
            tilt += p.leg_tilt_gain * abs(c)
            off = max(-tilt, min(tilt, off))
        coast = self.turning
        if coast:
            off = 0.0
            self.turn_time += self.dt
            if (abs(wrap_angle(psid - psi)) < p.turn_tol and abs(r) < p.turn_rate) or \
                    self.turn_time > p.turn_timeout:
                self.turning = coast = False
        else:
            self.turn_time = 0.0
        psi_ref = wrap_angle(psid + off)
        r_ref = float(eta_d_dot[3]) + p.k_psi * wrap_angle(psi_ref - psi)
        r_ref = max(-p.r_max, min(p.r_max, r_ref))
        # surge: the bow component of a_d as the body-frame acceleration reference
        # thrust along the bow only once the bow points where the thrust is wanted
        align = 0.0 if coast else math.exp(-(wrap_angle(psi_ref - psi) / p.align_width) ** 2)
        u_dot_ref = align * float(a_d @ bow) + r * (v + r * px)
        if self.u_ref is None or coast:
            self.u_ref = u_p
        self.u_ref = min(max(self.u_ref + u_dot_ref * self.dt, u_p - p.u_band), u_p + p.u_band)
        # the sway the field asks for; none while turning on the spot (a pure turn)
        v_ref = v if coast else float(v_field @ port) - r * px
        return GuidanceOutput(self.u_ref, u_dot_ref, r_ref, psi_ref, v_ref, dist, c,
                              self.reverse, coast)


def _bearing(a: np.ndarray, b: np.ndarray) -> float:
    """Bearing of point b seen from point a [rad]."""
    return math.atan2(float(b[1] - a[1]), float(b[0] - a[0]))


def _pivot_at(px: float, py: float, x: float, y: float, psi: float) -> np.ndarray:
    """World position of the pivot (px, py) of a body at (x, y, psi)."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([x + c * px - s * py, y + s * px + c * py])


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
