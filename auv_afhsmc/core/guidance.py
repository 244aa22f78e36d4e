"""Guidance for the unactuated sway direction: polar-coordinate (Aicardi-type) steering.

The vehicle has no sway input, so x, y and psi cannot all be regulated by smooth static
feedback (Brockett; docs/model.md "Why the literal equations cannot be used"). The guidance
turns the planar pose error into a surge-speed and yaw-rate reference for the actuated channels
(backstepping: the dynamic layer below tracks them). In the set-point frame (x axis along the
set-point heading psi_d):

    e     = distance to the set-point [m]
    theta = direction from the vehicle to the set-point              [rad]
    alpha = theta - (psi - psi_d): bearing of the set-point from the bow [rad]

    e_dot = -u cos(alpha),  alpha_dot = -r + u sin(alpha)/e,  theta_dot = u sin(alpha)/e

    u_r = gamma * sat_U(e) * cos(alpha)
    r_r = k_alpha * alpha + gamma * sat_U(e)/e * cos(alpha) sin(alpha)/alpha * (alpha + h theta)

With V = (e^2 + alpha^2 + h theta^2)/2 this gives V_dot = -gamma sat_U(e) e cos^2(alpha)
- k_alpha alpha^2 <= 0, and LaSalle's principle leaves e = alpha = theta = 0 as the only rest
point: the vehicle arrives on the line through the set-point along psi_d with the set-point
heading, so the final heading is reached while still moving (docs/model.md, item 5). When the
set-point lies behind (|alpha| > pi/2 + hysteresis) the same law runs in reverse (the frame turned
by pi, speed negative), so the vehicle backs onto the set-point instead of looping round. The
feed-forward velocity of a moving set-point is added along the bow. Position errors are always
measured, so a lateral drift of the unactuated sway reappears as alpha and theta and is steered
out; it is not assumed to stay zero.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

from .dynamics import wrap_angle


@dataclass(frozen=True)
class GuidanceParams:
    """Gains of the polar guidance."""

    gamma: float = 0.25         # position gain [1/s]
    k_alpha: float = 1.2        # bearing gain [1/s]
    h: float = 1.5              # weight of the final-heading angle theta [-]
    u_max: float = 1.5          # surge speed limit [m/s]
    r_max: float = 0.5          # yaw rate limit [rad/s]
    e_align: float = 0.05       # closer than this the guidance only aligns the heading [m]
    hysteresis: float = 0.35    # forward/reverse switching margin beyond pi/2 [rad]


@dataclass(frozen=True)
class GuidanceOutput:
    """The references for the actuated surge and yaw channels, and the polar errors."""

    u_ref: float      # surge speed reference [m/s]
    r_ref: float      # yaw-rate reference [rad/s]
    e: float          # distance to the set-point [m]
    alpha: float      # bearing of the set-point from the bow (reverse-mode frame) [rad]
    theta: float      # direction of approach relative to the set-point heading [rad]
    reverse: bool     # driving astern


def _sinc_ratio(alpha: float) -> float:
    """cos(alpha) sin(alpha) / alpha, continuous at 0."""
    return math.cos(alpha) * (math.sin(alpha) / alpha if abs(alpha) > 1e-9 else 1.0)


class PolarGuidance:
    """Stateful only in its forward/reverse mode (hysteresis)."""

    def __init__(self, params: GuidanceParams = GuidanceParams()) -> None:
        self.p = params
        self.reverse = False

    def reset(self) -> None:
        """Forget the forward/reverse mode."""
        self.reverse = False

    def step(self, x: float, y: float, psi: float, xd: float, yd: float, psid: float,
             ff_speed: float = 0.0, ff_rate: float = 0.0) -> GuidanceOutput:
        """References for the pose (x, y, psi) and the set-point (xd, yd, psid) [m, rad].

        :param ff_speed: feed-forward speed of the set-point along the bow [m/s].
        :param ff_rate: feed-forward yaw rate of the set-point [rad/s].
        """
        p = self.p
        c, s = math.cos(psid), math.sin(psid)
        dx, dy = x - xd, y - yd
        gx, gy = c * dx + s * dy, -s * dx + c * dy       # vehicle in the set-point frame
        e = math.hypot(gx, gy)
        phi = wrap_angle(psi - psid)
        if e < p.e_align:
            # on the set-point: only the heading is left (a pure turn of at most a few mm)
            r_ref = max(-p.r_max, min(p.r_max, -p.k_alpha * phi)) + ff_rate
            return GuidanceOutput(ff_speed, r_ref, e, 0.0, 0.0, self.reverse)
        theta = math.atan2(-gy, -gx)
        alpha = wrap_angle(theta - phi)
        limit = 0.5 * math.pi + (p.hysteresis if self.reverse is False else -p.hysteresis)
        if self.reverse:
            # stay astern unless the set-point is well ahead
            if abs(alpha) < 0.5 * math.pi - p.hysteresis:
                self.reverse = False
        elif abs(alpha) > limit:
            self.reverse = True
        sign = 1.0
        if self.reverse:
            theta = wrap_angle(theta + math.pi)
            alpha = wrap_angle(alpha + math.pi)
            sign = -1.0
        e_sat = min(e, p.u_max / p.gamma)
        u_ref = sign * p.gamma * e_sat * math.cos(alpha)
        r_ref = p.k_alpha * alpha + p.gamma * (e_sat / e) * _sinc_ratio(alpha) * \
            (alpha + p.h * theta)
        r_ref = max(-p.r_max, min(p.r_max, r_ref)) + ff_rate
        return GuidanceOutput(u_ref + ff_speed, r_ref, e, alpha, theta, self.reverse)
