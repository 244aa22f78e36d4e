"""The sliding-mode family: AFHSMC (the paper's law), HSMC, SMC (docs/controller.md).

All three sit under the same guidance (``guidance/``: the thrust direction or the line of
sight), which turns the planar pose error into references u_r (with its rate), r_r and v_r for
surge, yaw and the unactuated sway; depth is regulated directly.

First layer (paper eq. 6-7, s = k e + e_dot):
    s_u = (u - u_r) + k1 * int(u - u_r)                 surge, e = integral of the speed error
    s_z = (w - z_d_dot) + W tanh(k2 (z - z_d) / W)      depth, a saturated position term
    s_r = (r - r_r) + k1 * int(r - r_r)                 yaw
    s_v = sigma_v * (v - v_r)                           sway (unactuated), sigma_v = sgn(g_v)
Second layer (eq. 7, 14): one surface per input,
    S_X = s_u,  S_Z = s_z,  S_N = lambda s_r + beta s_v,  beta = k * lambda * c_v
with k from the fuzzy system of Table 2 (AFHSMC) or fixed (HSMC); SMC has beta = 0.
Reaching law (eq. 11-13 with a boundary layer):
    S_dot = -omega_j ((1 - sigma_s) S + sigma_s phi_j sat(S / phi_j)) - d_hat
with omega_j the channel's reaching rate (``sliding.rate``, bounded by the actuator's lag:
:func:`control.reaching_rates`) and sigma_s (``sliding.share``) the switching term's share of
it in the layer: the paper's k S + delta sat(S/phi), divided by the channel's inertia, is this
law with omega = (k + delta / phi) / m_j and sigma_s = delta / (k phi + delta), 0.5 in Table 3
(docs/controller.md, "Gains that carry over"). The equivalent control (eq. 5, 12, 13) solves
the nominal model M nu_dot + n(nu) = B a together with the three surface-rate equations for
nu_dot and a (the unactuated sway acceleration included), which generalizes eq. 13's division
by lambda g1 + beta g2: the sign sigma_v makes that denominator lambda g_r + beta |g_v| > 0.
Adaptive part: d_hat_j = theta_j . xi(S_j) (fuzzy basis on S_j), theta_dot = gamma S_j xi -
sigma theta (Lyapunov V = S^2/2 + |theta~|^2/(2 gamma), sigma-modification); frozen while the
channel is saturated. Saturation is handled in the allocation: yaw and depth keep priority and
the surge demand is reduced (never reversed) until every input is within its limit; an input
still beyond it is held at the limit and the others are solved for the force it really gives
(no wind-up: integrals, adaptation and the guidance integral stop while a channel is limited).
"""
from __future__ import annotations

import math
from typing import Any, Dict, Mapping, Tuple

import numpy as np

from .. import schema
from ..control import ControlLaw, D_ADAPTIVE_NORM, D_FUZZY_K, D_S_R, D_S_U, D_S_V, D_S_Z, \
    D_SAT_X, D_SN, D_SX, D_SZ, depth_rate, finish_kernel, L_INT_R, L_INT_U, L_KF, L_LIMITED, \
    L_PREV_E, L_PREV_R, L_PREV_SET, L_THETA, law_kernel, LawParams, rest_start_kernel, W_A, \
    W_LIMITED
from ..allocation import ACTUATOR_FIELDS, actuator_constants, allocate_kernel, wrench_kernel
from ..dynamics import _N, wrap_kernel
from ..fuzzy import basis_kernel, layer_weight_kernel
from ..guidance import guidance_kernel, GuidanceParams
from ..guidance.params import O_COAST, O_PSI_REF, O_R_REF, O_U_DOT_REF, O_U_REF, O_V_REF
from ..layout import Layout
from ..vehicle import VehicleParams

#: the sliding laws' parameters (the reaching gains k, delta, phi and their bounds are every
#: law's: ``control.CONTROLLER``)
PARAMETERS: Dict[str, schema.Param] = {
    'sliding.k1': schema.Param(0.05, 'first-layer gain k1 (Table 3) of surge and yaw [1/s]',
                               schema.non_negative),
    'sliding.k2': schema.Param(5.0, 'first-layer gain k2 (Table 3) of depth [1/s]',
                               schema.positive),
    'sliding.lambda': schema.Param(1.0, 'second-layer weight lambda of the yaw surface [-]',
                                   schema.positive),
    'sliding.c_v': schema.Param(0.2, 'scale of beta = k * lambda * c_v, the sway weight in '
                                'the yaw surface [s]', schema.non_negative),
    'sliding.k_fixed': schema.Param(2.5, 'hsmc: fixed layer weight k [-]', schema.positive),
    'sliding.w_max': schema.Param(1.5, 'depth approach speed limit W of s_z [m/s]',
                                  schema.positive),
    'fuzzy.e_scale': schema.Param(0.5, 'normalization of the fuzzy input e (bearing) [rad]',
                                  schema.positive),
    'fuzzy.edot_scale': schema.Param(0.5, 'normalization of the fuzzy input e_dot [rad/s]',
                                     schema.positive),
    'adaptive.gamma': schema.Param(2.0, 'adaptation rate gamma [1/s^2 per unit of S]',
                                   schema.non_negative),
    'adaptive.sigma': schema.Param(0.05, 'leakage (sigma-modification) [1/s]',
                                   schema.non_negative),
    'adaptive.scale': schema.Param(0.2, 'normalization of S for the fuzzy basis [unit of S]',
                                   schema.positive),
}
#: their own constants: their parameters' values (``sliding.k2`` bounded by
#: :func:`control.depth_rate`), the boundary layer phi, and from the variant and the layout
CONSTANTS = Layout('sliding-law constants', (
    *PARAMETERS, 'sliding.phi',
    'hierarchical', 'fuzzy_weight', 'adaptive', 'sgn',   # the variant's flags (0/1)
    *ACTUATOR_FIELDS,
))
_K1, _K2, _LAM, _C_V, _K_FIXED, _W_MAX, _E_SCALE, _EDOT_SCALE, _GAMMA, _SIGMA, _A_SCALE, _PHI = (
    CONSTANTS.at(f) for f in ('sliding.k1', 'sliding.k2', 'sliding.lambda', 'sliding.c_v',
                              'sliding.k_fixed', 'sliding.w_max', 'fuzzy.e_scale',
                              'fuzzy.edot_scale', 'adaptive.gamma', 'adaptive.sigma',
                              'adaptive.scale', 'sliding.phi'))
(_HIERARCHICAL, _FUZZY_WEIGHT, _ADAPTIVE, _SGN, _SWAY_ACTUATED, _SIGMA_V, _COL_X, _COL_Z, _COL_N,
 _COL_Y) = (CONSTANTS.at(f) for f in ('hierarchical', 'fuzzy_weight', 'adaptive', 'sgn',
                                      'sway_actuated', 'sigma_v', 'col_x', 'col_z', 'col_n',
                                      'col_y'))


@law_kernel
def sliding_kernel(lp: LawParams, lk: np.ndarray, ls: np.ndarray, lw: np.ndarray,
                   gp: GuidanceParams, geo: Tuple, gs: np.ndarray, vp: np.ndarray,
                   eta: np.ndarray, nu: np.ndarray,
                   eta_d: np.ndarray, eta_d_dot: np.ndarray, go: np.ndarray, wrench: np.ndarray,
                   diag: np.ndarray) -> None:
    """One period of the sliding laws (module docstring) into ``wrench`` and ``diag``.

    ``lk`` are the law's own constants (:data:`CONSTANTS`), ``ls`` the law state (layout in
    ``control.py``), ``lw`` its workspace (:data:`control.W_A`), ``vp`` the packed nominal
    model.
    """
    if rest_start_kernel(lp, ls, eta, eta_d, eta_d_dot, wrench, diag):
        return
    dt = lp.dt
    guidance_kernel(gp, geo, gs, eta, nu, eta_d, eta_d_dot, ls[L_LIMITED] != 0.0, go)
    u_ref, du_r, r_ref = go[O_U_REF], go[O_U_DOT_REF], go[O_R_REF]
    psi_ref, v_ref = go[O_PSI_REF], go[O_V_REF]
    u, v, w, r = nu[0], nu[1], nu[2], nu[3]
    # reference rates: the surge one from the guidance, the yaw one by a bounded difference
    e_psi = wrap_kernel(eta[3] - psi_ref)
    if ls[L_PREV_SET] == 0.0:
        dr_r, de_psi = 0.0, 0.0
    else:
        dr_r = max(-1.0, min(1.0, (r_ref - ls[L_PREV_R]) / dt))
        de_psi = wrap_kernel(e_psi - ls[L_PREV_E]) / dt
    ls[L_PREV_SET], ls[L_PREV_R], ls[L_PREV_E] = 1.0, r_ref, e_psi
    # first layer (eq. 7)
    e_z = eta[2] - eta_d[2]
    ez_dot = w - eta_d_dot[2]
    W = lk[_W_MAX]
    th = math.tanh(lk[_K2] * e_z / W)
    # surge of the pivot (guidance.pivot_point): a yaw moment does not accelerate it
    u_p = u - r * lp.py
    s_u = (u_p - u_ref) + lk[_K1] * ls[L_INT_U]
    s_z = ez_dot + W * th
    s_r = (r - r_ref) + lk[_K1] * ls[L_INT_R]
    s_v = lk[_SIGMA_V] * (v - v_ref)
    # second layer (eq. 7, 14) with the fuzzy weight (Table 2)
    beta = 0.0
    if lk[_HIERARCHICAL] != 0.0 and lk[_SWAY_ACTUATED] == 0.0:
        if lk[_FUZZY_WEIGHT] != 0.0:
            ls[L_KF] = layer_weight_kernel(e_psi / lk[_E_SCALE], de_psi / lk[_EDOT_SCALE])
        beta = ls[L_KF] * lk[_LAM] * lk[_C_V]
    n = int(vp[_N])
    # in the workspace: the surfaces, their basis functions and rates, and the commands
    S, S_dot, a = lw[:3], lw[12:15], lw[W_A:W_A + n]
    xi = lw[3:12]                           # row j: the basis of S_j
    S[0], S[1], S[2] = s_u, s_z, lk[_LAM] * s_r + beta * s_v
    # reaching law in force units, plus the adaptive estimate
    scale = (1.0, 1.0, lk[_LAM])
    om = (lp.om_x, lp.om_z, lp.om_n)
    for j in range(3):
        basis_kernel(S[j] / lk[_A_SCALE], xi[3 * j:3 * j + 3])
        d_hat = 0.0
        if lk[_ADAPTIVE] != 0.0:
            for i in range(3):
                d_hat += ls[L_THETA + 3 * j + i] * xi[3 * j + i]
        if lk[_SGN] != 0.0:
            sw = 1.0 if S[j] > 0.0 else (-1.0 if S[j] < 0.0 else 0.0)
        else:
            sw = min(1.0, max(-1.0, S[j] / (lk[_PHI] * scale[j])))
        S_dot[j] = -om[j] * ((1.0 - lp.share) * S[j] + lp.share * lk[_PHI] * scale[j] * sw) - d_hat
    # surface-rate equations -> desired accelerations
    acc_u = S_dot[0] + du_r - lk[_K1] * (u_p - u_ref)
    acc_w = S_dot[1] - lk[_K2] * (1.0 - th * th) * ez_dot
    acc_S = S_dot[2] + lk[_LAM] * (dr_r - lk[_K1] * (r - r_ref))
    limited = lw[W_LIMITED:W_LIMITED + 3]
    allocate_kernel(vp, nu, acc_u, acc_w, acc_S, beta, lp.py, lk[_LAM], lk[_SIGMA_V], lp.om_x,
                    lk[_SWAY_ACTUATED], (int(lk[_COL_X]), int(lk[_COL_Z]), int(lk[_COL_N]),
                                         int(lk[_COL_Y])), go[O_COAST] != 0.0, a, limited,
                    lw[W_A + n:])
    ls[L_LIMITED] = limited[0]
    # integrals and adaptation, frozen while a channel is limited (no wind-up)
    if not limited[0]:
        ls[L_INT_U] += (u_p - u_ref) * dt
    if not limited[2]:
        ls[L_INT_R] += (r - r_ref) * dt
    norm2 = 0.0
    for j in range(3):
        for i in range(3):
            k = L_THETA + 3 * j + i
            if lk[_ADAPTIVE] != 0.0 and not limited[j]:
                ls[k] += dt * (lk[_GAMMA] * S[j] * xi[3 * j + i] - lk[_SIGMA] * ls[k])
            norm2 += ls[k] * ls[k]
    wrench_kernel(vp, a, wrench)
    diag[:] = 0.0
    diag[D_S_U], diag[D_S_Z], diag[D_S_R], diag[D_S_V] = s_u, s_z, s_r, s_v
    diag[D_SX], diag[D_SZ], diag[D_SN] = S[0], S[1], S[2]
    diag[D_FUZZY_K] = ls[L_KF] if beta != 0.0 else 0.0
    diag[D_ADAPTIVE_NORM] = math.sqrt(norm2)
    for i in range(3):
        diag[D_SAT_X + i] = 1.0 if limited[i] else 0.0
    finish_kernel(lp, ls, gs, geo, vp, eta, nu, eta_d, eta_d_dot, go, wrench, diag)


class SlidingLaw(ControlLaw):
    """Hierarchical sliding-mode control; the variants differ by the flags below."""

    name = 'afhsmc'
    hierarchical = True
    fuzzy_weight = True
    adaptive = True
    switching = 'sat'     # boundary layer; 'sgn' is the paper's sign function
    kernel = staticmethod(sliding_kernel)
    PARAMETERS = PARAMETERS
    CONSTANTS = CONSTANTS

    def __init__(self, model: VehicleParams, gains: Mapping[str, Any], dt: float) -> None:
        self._layout = dict(
            hierarchical=float(self.hierarchical), fuzzy_weight=float(self.fuzzy_weight),
            adaptive=float(self.adaptive), sgn=float(self.switching == 'sgn'),
            **actuator_constants(model, 'the sliding laws'))
        super().__init__(model, gains, dt)

    def own_constants(self, lags: Tuple[float, ...], rates: Tuple[float, ...]
                      ) -> Dict[str, float]:
        """The variant's flags, the layout's columns, and k2 bounded by the heave lag and the
        depth surface's reaching rate (:func:`control.depth_rate`)."""
        return {**self._layout,
                'sliding.k2': depth_rate(self.parameter('sliding.k2'), lags[1], rates[1])}

    def reset(self) -> None:
        """Forget integrator, adaptation and guidance state; the layer weight starts fixed."""
        super().reset()
        self.state[L_KF] = self.constant('sliding.k_fixed')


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
