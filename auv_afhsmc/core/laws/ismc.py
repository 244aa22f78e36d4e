"""``ismc``: Fossen's integral sliding-mode control, for heading as Fossen gives it and extended
here to surge and depth (docs/controller.md, "The integral SMC").

Fossen, T. I. (2021). *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.,
Wiley, ch. 16: the heading autopilot by integral SMC (eq. 16.479), which PythonVehicleSimulator
(``lib/control.py``, ``integralSMC``) implements for a Nomoto model.

Each channel's sliding surface is Fossen's,
    sigma = e_dot + 2 lambda e + lambda^2 int(e),
and its reaching law sigma_dot = -K_d sigma - K_sigma sat(sigma / phi). Fossen's two gains are
here the reaching rate omega every law has (bounded by the actuator's lag,
:func:`control.reaching_rates`) and its switching share: K_d = omega (1 - share),
K_sigma = omega share phi. The channels:
- yaw and surge follow the guidance's rate and speed references, so e is the integral of the
  yaw-rate (the pivot's surge) error: the heading (the distance) the reference would have
  given, and e_dot = r - r_ref (u_P - u_ref);
- depth: e = z - z_d, with 2 lambda e bounded to W tanh(2 lambda e / W) so the approach speed
  stays within W (Fossen bounds it by v_max in his reference model).
The accelerations that make sigma follow its reaching law go through the nominal model
(:func:`allocation.allocate_kernel`): the model's inverse is the equivalent control (Fossen's
T v_r_dot + v_r over K). The integrals of e are conditional (Seshagiri and Khalil, 2005,
Automatica 41(1)): they run while the channel is inside its boundary layer and not limited, so
a large step does not wind them up.
"""
from __future__ import annotations

import math
from typing import Any, Dict, Mapping, Tuple

import numpy as np

from .. import schema
from ..allocation import ACTUATOR_FIELDS, actuator_constants, allocate_kernel, wrench_kernel
from ..control import ControlLaw, D_S_R, D_S_U, D_S_Z, D_SAT_X, D_SN, D_SX, D_SZ, depth_rate, \
    finish_kernel, L_INT_R, L_INT_U, L_LIMITED, L_PREV_R, L_PREV_SET, law_kernel, LawParams, \
    N_LAW_STATE, rest_start_kernel, W_A, W_LIMITED
from ..dynamics import _N
from ..guidance import guidance_kernel, GuidanceParams
from ..guidance.params import O_COAST, O_R_REF, O_U_DOT_REF, O_U_REF
from ..layout import Layout
from ..vehicle import VehicleParams

#: the integral SMC's parameters
PARAMETERS: Dict[str, schema.Param] = {
    'ismc.lambda': schema.Param(0.05, 'ismc: lambda of the surge and yaw surfaces, on the '
                                'integrals of their speed errors [1/s]', schema.positive),
    'ismc.lambda_z': schema.Param(1.0, 'ismc: lambda of the depth surface; 2 lambda at most '
                                  'the depth bound of control.depth_rate [1/s]',
                                  schema.positive),
    'ismc.w_max': schema.Param(1.5, 'ismc: depth approach speed limit W [m/s]',
                               schema.positive),
}
#: its own constants: the parameters (``ismc.lambda_z`` bounded), the boundary layer, and the
#: actuator layout's
CONSTANTS = Layout('ismc constants', (
    *PARAMETERS, 'sliding.phi', *ACTUATOR_FIELDS))
_LAM, _LAM_Z, _W, _PHI, _SWAY, _SIGMA_V, _COL_X, _COL_Z, _COL_N, _COL_Y = (
    CONSTANTS.at(f) for f in CONSTANTS.names)
#: its own state, after the shared law state: the integrals of e (surge, yaw, depth)
STATE = Layout('ismc state', ('int_e_u', 'int_e_r', 'int_e_z'))
_IE_U, _IE_R, _IE_Z = (N_LAW_STATE + STATE.at(f) for f in STATE.names)


@law_kernel
def ismc_kernel(lp: LawParams, lk: np.ndarray, ls: np.ndarray, lw: np.ndarray,
                gp: GuidanceParams, geo: Tuple, gs: np.ndarray, vp: np.ndarray,
                eta: np.ndarray, nu: np.ndarray,
                eta_d: np.ndarray, eta_d_dot: np.ndarray, go: np.ndarray, wrench: np.ndarray,
                diag: np.ndarray) -> None:
    """One period of the integral SMC (module docstring) into ``wrench`` and ``diag``."""
    if rest_start_kernel(lp, ls, eta, eta_d, eta_d_dot, wrench, diag):
        return
    dt = lp.dt
    guidance_kernel(gp, geo, gs, eta, nu, eta_d, eta_d_dot, ls[L_LIMITED] != 0.0, go)
    u_ref, du_r, r_ref = go[O_U_REF], go[O_U_DOT_REF], go[O_R_REF]
    w, r = nu[2], nu[3]
    # the yaw-rate reference's rate, by a bounded difference (as the sliding laws take it)
    dr_r = 0.0 if ls[L_PREV_SET] == 0.0 else max(-1.0, min(1.0, (r_ref - ls[L_PREV_R]) / dt))
    ls[L_PREV_SET], ls[L_PREV_R] = 1.0, r_ref
    lam, lam_z, W, phi = lk[_LAM], lk[_LAM_Z], lk[_W], lk[_PHI]
    # the errors e and their rates: surge of the pivot (a yaw moment does not move it), yaw
    # rate, depth
    de_u, de_r = (nu[0] - r * lp.py) - u_ref, r - r_ref
    e_u, e_r = ls[L_INT_U], ls[L_INT_R]
    e_z, de_z = eta[2] - eta_d[2], w - eta_d_dot[2]
    th = math.tanh(2.0 * lam_z * e_z / W)
    # in the workspace (control.W_A): sigma, its rate and whether inside the layer
    sig, sdot, inside = lw[0:3], lw[3:6], lw[6:9]
    sig[0] = de_u + 2.0 * lam * e_u + lam * lam * ls[_IE_U]
    sig[1] = de_z + W * th + lam_z * lam_z * ls[_IE_Z]
    sig[2] = de_r + 2.0 * lam * e_r + lam * lam * ls[_IE_R]
    om = (lp.om_x, lp.om_z, lp.om_n)
    for j in range(3):
        sw = min(1.0, max(-1.0, sig[j] / phi))
        inside[j] = 1.0 if abs(sig[j]) < phi else 0.0
        sdot[j] = -om[j] * ((1.0 - lp.share) * sig[j] + lp.share * phi * sw)
    # the accelerations for which sigma_dot is that: e_ddot = sigma_dot - 2 lam e_dot - lam^2 e
    acc_u = du_r + sdot[0] - 2.0 * lam * de_u - lam * lam * e_u
    acc_w = sdot[1] - 2.0 * lam_z * (1.0 - th * th) * de_z - lam_z * lam_z * e_z
    acc_r = dr_r + sdot[2] - 2.0 * lam * de_r - lam * lam * e_r
    n = int(vp[_N])
    a, limited = lw[W_A:W_A + n], lw[W_LIMITED:W_LIMITED + 3]
    allocate_kernel(vp, nu, acc_u, acc_w, acc_r, 0.0, lp.py, 1.0, lk[_SIGMA_V], lp.om_x,
                    lk[_SWAY], (int(lk[_COL_X]), int(lk[_COL_Z]), int(lk[_COL_N]),
                                int(lk[_COL_Y])), go[O_COAST] != 0.0, a, limited, lw[W_A + n:])
    ls[L_LIMITED] = limited[0]
    # the integrals, frozen while a channel is limited; those of e only inside the layer
    if not limited[0]:
        ls[L_INT_U] += de_u * dt
        if inside[0]:
            ls[_IE_U] += e_u * dt
    if not limited[2]:
        ls[L_INT_R] += de_r * dt
        if inside[2]:
            ls[_IE_R] += e_r * dt
    if not limited[1] and inside[1]:
        ls[_IE_Z] += e_z * dt
    wrench_kernel(vp, a, wrench)
    diag[:] = 0.0
    diag[D_S_U], diag[D_S_Z], diag[D_S_R] = sig[0], sig[1], sig[2]
    diag[D_SX], diag[D_SZ], diag[D_SN] = sig[0], sig[1], sig[2]
    for i in range(3):
        diag[D_SAT_X + i] = 1.0 if limited[i] else 0.0
    finish_kernel(lp, ls, gs, geo, vp, eta, nu, eta_d, eta_d_dot, go, wrench, diag)


class IsmcLaw(ControlLaw):
    """Fossen's integral sliding-mode control (module docstring)."""

    name = 'ismc'
    kernel = staticmethod(ismc_kernel)
    PARAMETERS = PARAMETERS
    CONSTANTS = CONSTANTS
    STATE = STATE

    def __init__(self, model: VehicleParams, gains: Mapping[str, Any], dt: float) -> None:
        self._layout = actuator_constants(model, 'ismc')
        super().__init__(model, gains, dt)

    def own_constants(self, lags: Tuple[float, ...], rates: Tuple[float, ...]
                      ) -> Dict[str, float]:
        """The layout's columns, and the depth lambda bounded as the sliding laws' k2 is (the
        surface's position rate 2 lambda by the heave lag and its reaching rate)."""
        lam_z = 0.5 * depth_rate(2.0 * self.parameter('ismc.lambda_z'), lags[1], rates[1])
        return {**self._layout, 'ismc.lambda_z': lam_z}
