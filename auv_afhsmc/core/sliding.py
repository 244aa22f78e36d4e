"""The sliding-mode family: AFHSMC (the paper's law), HSMC, SMC (docs/controller.md).

All three sit under the same thrust-direction guidance (``guidance.py``), which turns the planar
pose error into references u_r (with its rate), r_r and v_r for surge, yaw and the unactuated
sway; depth is regulated directly.

First layer (paper eq. 6-7, s = k e + e_dot):
    s_u = (u - u_r) + k1 * int(u - u_r)                 surge, e = integral of the speed error
    s_z = (w - z_d_dot) + W tanh(k2 (z - z_d) / W)      depth, a saturated position term
    s_r = (r - r_r) + k1 * int(r - r_r)                 yaw
    s_v = sigma_v * (v - v_r)                           sway (unactuated), sigma_v = sgn(g_v)
Second layer (eq. 7, 14): one surface per input,
    S_X = s_u,  S_Z = s_z,  S_N = lambda s_r + beta s_v,  beta = k * lambda * c_v
with k from the fuzzy system of Table 2 (AFHSMC) or fixed (HSMC); SMC has beta = 0.
Reaching law (eq. 11-13 with a boundary layer): S_dot = -(k S + delta sat(S/phi)) / m_j - d_hat
with m_j the channel's effective inertia from the nominal model, so the paper's k and delta act
in force units. The equivalent control (eq. 5, 12, 13) solves the nominal model
M nu_dot + n(nu) = B a together with the three surface-rate equations for nu_dot and a (the
unactuated sway acceleration included), which generalizes eq. 13's division by
lambda g1 + beta g2: the sign sigma_v makes that denominator lambda g_r + beta |g_v| > 0.
Adaptive part: d_hat_j = theta_j . xi(S_j) (fuzzy basis on S_j), theta_dot = gamma S_j xi -
sigma theta (Lyapunov V = S^2/2 + |theta~|^2/(2 gamma), sigma-modification); frozen while the
channel is saturated. Saturation is handled in the allocation: yaw and depth keep priority and
the surge demand is reduced (never reversed) until every input is within its limit; an input
still beyond it is held at the limit and the others are solved for the force it really gives
(no wind-up: integrals, adaptation and the guidance integral stop while a channel is limited).
"""
from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from . import fuzzy
from .control import ControlLaw, ControlOutput, diagnostics
from .dynamics import coriolis, damping, restoring, wrap_angle
from .vehicle import VehicleParams


class SlidingLaw(ControlLaw):
    """Hierarchical sliding-mode control; the variants differ by the flags below."""

    name = 'afhsmc'
    hierarchical = True
    fuzzy_weight = True
    adaptive = True
    switching = 'sat'     # boundary layer; 'sgn' is the paper's sign function

    def __init__(self, model: VehicleParams, gains: Mapping[str, Any], dt: float) -> None:
        super().__init__(model, gains, dt)
        g = self.gains
        self.k = float(g['sliding.k'])
        self.delta = float(g['sliding.delta'])
        self.phi = float(g['sliding.phi'])
        self.k1 = float(g['sliding.k1'])
        self.k2 = float(g['sliding.k2'])
        self.lam = float(g['sliding.lambda'])
        self.c_v = float(g['sliding.c_v'])
        self.k_fixed = float(g['sliding.k_fixed'])
        self.w_max = float(g['sliding.w_max'])
        self.e_scale = float(g['fuzzy.e_scale'])
        self.edot_scale = float(g['fuzzy.edot_scale'])
        self.gamma = float(g['adaptive.gamma'])
        self.sigma = float(g['adaptive.sigma'])
        self.a_scale = float(g['adaptive.scale'])
        B = model.B
        cols = {dof: int(np.argmax(np.abs(B[dof]))) for dof in (0, 2, 3)
                if np.any(np.abs(B[dof]) > 1e-9)}
        if len(cols) != 3:
            raise ValueError('the sliding laws need an actuator layout with surge (X), heave '
                             '(Z) and yaw (N) inputs')
        self.sway_actuated = bool(np.any(np.abs(B[1]) > 1e-9))
        n = model.n_act
        if n != 3 + int(self.sway_actuated):
            raise ValueError(f'the sliding laws support 3 (X, Z, N) or 4 (X, Y, Z, N) '
                             f'actuators, got {n}')
        # effective inertia of each channel [kg, kg m^2] for the force-unit gains
        self.m_eff = np.array([model.M[0, 0], model.M[2, 2], model.M[3, 3]])
        # sign of the unactuated sway's response to the yaw input: keeps lambda g1 + beta g2
        # away from zero (eq. 12-13)
        self.cols = [cols[0], cols[2], cols[3]]   # actuator column of X, Z, N
        g_v = model.M_inv[1] @ B[:, cols[3]]
        self.sigma_v = -1.0 if g_v < 0 else 1.0
        self.py = self.guidance.pivot[1]
        self.reset()

    def reset(self) -> None:
        super().reset()
        self.int_u = 0.0
        self.int_r = 0.0
        self.theta = np.zeros((3, 3))     # adaptive weights, one row per channel X, Z, N
        self.prev = None                  # (r_ref, heading error) of the previous period
        self.limited = False              # the surge input was limited last period
        self.k_f = self.k_fixed

    # -- the law ---------------------------------------------------------------------------
    def _switch(self, S: np.ndarray) -> np.ndarray:
        if self.switching == 'sgn':
            return np.sign(S)
        return np.clip(S / self.phi, -1.0, 1.0)

    def _nominal(self, eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
        """n(nu) of M nu_dot = B a + n(nu) for the nominal model (no current knowledge)."""
        m = self.model
        # C_RB(nu) nu + C_A(nu) nu = C(nu) nu of M = M_RB + M_A (C is linear in M)
        return -(coriolis(m.M, nu) + damping(nu, m) + restoring(eta, m))

    def step(self, t, eta, nu, eta_d, eta_d_dot) -> ControlOutput:
        dt = self.dt
        gd = self.guide(eta, nu, eta_d, eta_d_dot, hold=self.limited)
        u, v, w, r = nu
        # reference rates: the surge one from the guidance, the yaw one by a bounded difference
        du_r = gd.u_dot_ref
        e_psi = wrap_angle(eta[3] - gd.psi_ref)
        if self.prev is None:
            dr_r, de_psi = 0.0, 0.0
        else:
            dr_r = max(-1.0, min(1.0, (gd.r_ref - self.prev[0]) / dt))
            de_psi = wrap_angle(e_psi - self.prev[1]) / dt
        self.prev = (gd.r_ref, e_psi)
        # first layer (eq. 7)
        e_z = eta[2] - eta_d[2]
        ez_dot = w - eta_d_dot[2]
        W = self.w_max
        th = math.tanh(self.k2 * e_z / W)
        # surge of the pivot (guidance.pivot_point): a yaw moment does not accelerate it
        u_p = u - r * self.py
        s_u = (u_p - gd.u_ref) + self.k1 * self.int_u
        s_z = ez_dot + W * th
        s_r = (r - gd.r_ref) + self.k1 * self.int_r
        s_v = self.sigma_v * (v - gd.v_ref)
        # second layer (eq. 7, 14) with the fuzzy weight (Table 2)
        if self.hierarchical and not self.sway_actuated:
            if self.fuzzy_weight:
                self.k_f = fuzzy.layer_weight(e_psi / self.e_scale, de_psi / self.edot_scale)
            beta = self.k_f * self.lam * self.c_v
        else:
            beta = 0.0
        S = np.array([s_u, s_z, self.lam * s_r + beta * s_v])
        # reaching law in force units, plus the adaptive estimate
        xi = np.array([fuzzy.basis(s / self.a_scale) for s in S])
        d_hat = np.sum(self.theta * xi, axis=1) if self.adaptive else np.zeros(3)
        scale = np.array([1.0, 1.0, self.lam])
        S_dot = -(self.k * S + self.delta * self._switch(S)) * scale / self.m_eff - d_hat
        # surface-rate equations -> desired accelerations
        acc_u = S_dot[0] + du_r - self.k1 * (u_p - gd.u_ref)
        acc_w = S_dot[1] - self.k2 * (1.0 - th * th) * ez_dot
        acc_S = S_dot[2] + self.lam * (dr_r - self.k1 * (r - gd.r_ref))
        a, limited = self._allocate(eta, nu, acc_u, acc_w, acc_S, beta, gd.coast)
        self.limited = limited[0]
        # integrals and adaptation, frozen while a channel is limited (no wind-up)
        if not limited[0]:
            self.int_u += (u_p - gd.u_ref) * dt
        if not limited[2]:
            self.int_r += (r - gd.r_ref) * dt
        if self.adaptive:
            for j in range(3):
                if not limited[j]:
                    self.theta[j] += dt * (self.gamma * S[j] * xi[j] - self.sigma * self.theta[j])
        wrench = self.model.B @ a
        d = diagnostics(s_u=s_u, s_z=s_z, s_r=s_r, s_v=s_v, S_X=S[0], S_Z=S[1], S_N=S[2],
                        fuzzy_k=self.k_f if beta else 0.0,
                        adaptive_norm=float(np.linalg.norm(self.theta)),
                        sat_X=float(limited[0]), sat_Z=float(limited[1]),
                        sat_N=float(limited[2]), **self.guidance_diagnostics(gd))
        return ControlOutput(wrench, d)

    def _allocate(self, eta, nu, acc_u, acc_w, acc_S, beta, coast=False):
        """Solve the nominal model and the surface-rate equations for the actuator commands.

        Unknowns z = [nu_dot (4), a (n)]: M nu_dot - B a = n(nu) and one equation per channel.
        The commands are affine in the surge demand; when an input would exceed its limit the
        surge demand is moved to the nearest value that keeps every input feasible. ``coast``
        (the guidance turns on the spot) replaces the surge equation by X = 0.
        Returns (a, limited flags for X, Z, N).
        """
        m = self.model
        n = m.n_act
        A = np.zeros((4 + n, 4 + n))
        A[:4, :4] = m.M
        A[:4, 4:] = -m.B
        A[4, 0] = 1.0                                  # u_p_dot = u_dot - y_P r_dot
        A[4, 3] = -self.py
        A[5, 2] = 1.0                                  # w_dot
        A[6, 3] = self.lam                             # lambda r_dot + beta sigma v_dot
        A[6, 1] = beta * self.sigma_v
        rhs = np.zeros((4 + n, 2))
        rhs[:4, 0] = self._nominal(eta, nu)
        rhs[4:7, 0] = [0.0, acc_w, acc_S]
        rhs[4, 1] = 1.0                                # sensitivity to the surge demand
        if self.sway_actuated:
            A[7, 1] = 1.0
            rhs[7, 0] = -(self.k / m.M[1, 1]) * nu[1]  # sway: damp it (v_ref = 0)
        if coast:
            A[4, :] = 0.0
            A[4, 4 + self.cols[0]] = 1.0                # the propeller off
            rhs[4, :] = 0.0
        sol = np.linalg.solve(A, rhs)
        a0, a1 = sol[4:, 0], sol[4:, 1]
        lim = m.limits
        lo, hi = -math.inf, math.inf
        for j in range(n):
            if abs(a1[j]) > 1e-12:
                b1 = (-lim[j] - a0[j]) / a1[j]
                b2 = (lim[j] - a0[j]) / a1[j]
                lo, hi = max(lo, min(b1, b2)), min(hi, max(b1, b2))
        au = acc_u
        if lo <= hi:
            au = min(max(acc_u, lo), hi)
        # the surge demand may be reduced to zero for the other channels, never reversed
        au = min(max(au, min(0.0, acc_u)), max(0.0, acc_u))
        a = a0 + a1 * au
        # an input still beyond its limit is held there and its channel equation dropped, so
        # the other inputs are solved for the force it really gives (no hidden cancellation)
        rows = {c: 4 + i for i, c in enumerate(self.cols)}
        if self.sway_actuated:
            rows[int(np.argmax(np.abs(m.B[1])))] = 7
        fixed = set()
        for _ in range(n):
            over = [j for j in range(n) if abs(a[j]) > lim[j] + 1e-9 and j not in fixed]
            if not over:
                break
            j = max(over, key=lambda k: abs(a[k]) / lim[k])
            fixed.add(j)
            row = rows[j]
            A[row, :] = 0.0
            A[row, 4 + j] = 1.0
            rhs[row, 0] = math.copysign(lim[j], a[j])
            rhs[row, 1] = 0.0
            if row == 4:
                rhs[4, 1] = 0.0
            sol = np.linalg.solve(A, rhs)
            a = sol[4:, 0] + sol[4:, 1] * au
        a_sat = np.clip(a, -lim, lim)
        limited = [c in fixed or abs(a[c] - a_sat[c]) > 1e-9 for c in self.cols]
        limited[0] = limited[0] or abs(au - acc_u) > 1e-9
        return a_sat, limited


class HsmcLaw(SlidingLaw):
    """The same hierarchy with a fixed layer weight, no fuzzy system and no adaptation."""

    name = 'hsmc'
    fuzzy_weight = False
    adaptive = False


class SmcLaw(SlidingLaw):
    """Conventional single-layer SMC with the paper's sgn switching (the chattering reference)."""

    name = 'smc'
    hierarchical = False
    fuzzy_weight = False
    adaptive = False
    switching = 'sgn'
