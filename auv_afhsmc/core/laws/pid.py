"""The PID baseline: surge speed and yaw rate follow the guidance, depth by a position PID."""
from __future__ import annotations

from typing import Dict, Tuple

import numpy as np

from .. import schema
from ..control import ControlLaw, D_SAT_X, finish_kernel, L_PID_INT, L_PID_RREF, L_PID_SAT, \
    law_kernel, LawParams, rest_start_kernel
from ..guidance import guidance_kernel, GuidanceParams
from ..guidance.params import O_COAST, O_R_REF, O_U_DOT_REF, O_U_REF
from ..layout import Layout

#: the PID's parameters (the controller's ``pid.*``)
PARAMETERS: Dict[str, schema.Param] = {
    'pid.lag_ratio': schema.Param(0.25, 'PID: bandwidth of the surge-speed and yaw-rate loops '
                                  'times their actuator lag [-]', schema.positive),
    'pid.i_u': schema.Param(0.1, 'PID: surge integral rate, ki_u / kp_u [1/s]',
                            schema.non_negative),
    'pid.i_z': schema.Param(0.033, 'PID: depth integral rate, ki_z / kp_z [1/s]',
                            schema.non_negative),
    'pid.i_r': schema.Param(0.5, 'PID: yaw-rate integral rate, ki_r / kp_r [1/s]',
                            schema.non_negative),
    'pid.zeta_z': schema.Param(0.85, 'PID: damping ratio of the depth loop, whose natural '
                               'frequency is half the speed loops\' bandwidth [-]',
                               schema.positive),
}
#: its own constants: the gains in force units (:meth:`PidLaw.own_constants`)
CONSTANTS = Layout('PID constants', ('kp_u', 'kp_z', 'kp_r', 'ki_u', 'ki_z', 'ki_r', 'kd_z'))
_KP_U, _KP_Z, _KP_R, _KI_U, _KI_Z, _KI_R, _KD_Z = (CONSTANTS.at(f) for f in CONSTANTS.names)


@law_kernel
def pid_kernel(lp: LawParams, lk: np.ndarray, ls: np.ndarray, lw: np.ndarray,
               gp: GuidanceParams, geo: Tuple, gs: np.ndarray, vp: np.ndarray, eta: np.ndarray,
               nu: np.ndarray, eta_d: np.ndarray,
               eta_d_dot: np.ndarray, go: np.ndarray, wrench: np.ndarray,
               diag: np.ndarray) -> None:
    """One period of the PID baseline (:class:`PidLaw`) into ``wrench`` and ``diag``."""
    if rest_start_kernel(lp, ls, eta, eta_d, eta_d_dot, wrench, diag):
        return
    guidance_kernel(gp, geo, gs, eta, nu, eta_d, eta_d_dot, ls[L_PID_SAT] != 0.0, go)
    # the origin's surge reference: the pivot's plus the swing r y_P of the origin
    u_ref = go[O_U_REF] + nu[3] * lp.py
    err = (u_ref - nu[0], eta_d[2] - eta[2], go[O_R_REF] - nu[3])
    derr = (0.0, lk[_KD_Z] * (eta_d_dot[2] - nu[2]), 0.0)
    # the accelerations fed forward: the guidance's surge rate, and the yaw reference's
    r_dot = (go[O_R_REF] - ls[L_PID_RREF]) / lp.dt if ls[L_PID_RREF + 1] != 0.0 else 0.0
    ls[L_PID_RREF], ls[L_PID_RREF + 1] = go[O_R_REF], 1.0
    ff = (lp.m_u * go[O_U_DOT_REF], 0.0, lp.m_r * r_dot)         # the nominal M_11, M_44
    kp, ki = (lk[_KP_U], lk[_KP_Z], lk[_KP_R]), (lk[_KI_U], lk[_KI_Z], lk[_KI_R])
    lim = (lp.lim_x, lp.lim_z, lp.lim_n)
    out = lw[0:3]                   # the workspace's (control.W_A)
    diag[:] = 0.0
    for i in range(3):
        raw = kp[i] * err[i] + ki[i] * ls[L_PID_INT + i] + derr[i] + ff[i]
        out[i] = min(max(raw, -lim[i]), lim[i])
        sat = abs(raw) > lim[i]
        ls[L_PID_SAT + i] = 1.0 if sat else 0.0
        diag[D_SAT_X + i] = ls[L_PID_SAT + i]
        # conditional integration: no wind-up while an input is saturated
        if not sat:
            ls[L_PID_INT + i] += err[i] * lp.dt
    if go[O_COAST] != 0.0:
        out[0] = 0.0                        # turning on the spot: the propeller off
    wrench[0], wrench[1], wrench[2], wrench[3] = out[0], 0.0, out[1], out[2]
    finish_kernel(lp, ls, gs, geo, vp, eta, nu, eta_d, eta_d_dot, go, wrench, diag)


class PidLaw(ControlLaw):
    """PID baseline: surge speed and yaw rate follow the guidance, depth by a position PID.

    Of the model only the inertias of surge and yaw: the guidance's surge acceleration and the
    rate of its yaw-rate reference are fed forward (M_11 u_dot_ref, M_44 r_dot_ref), which
    its tracking needs (a fast along-track loop and a 4 rad/s dither, above the bandwidths of
    the speed and yaw-rate loops, kp_u / M_11 and kp_r / M_44, about 2 rad/s). The surge-yaw
    coupling through the CG offset is left to the yaw loop.
    """

    name = 'pid'
    kernel = staticmethod(pid_kernel)
    PARAMETERS = PARAMETERS
    CONSTANTS = CONSTANTS

    def own_constants(self, lags: Tuple[float, ...], rates: Tuple[float, ...]
                      ) -> Dict[str, float]:
        """The gains in force units from rates and the nominal inertias.

        The speed loops (surge, yaw rate) get the bandwidth pid.lag_ratio / T_j (at most
        sliding.rate_max / dt), kp = M_jj omega_j; depth a PD of natural frequency half the
        surge's loop and damping pid.zeta_z, kp_z = M_33 omega_z^2, kd_z = 2 zeta M_33 omega_z;
        the integral gains are kp times their rates pid.i_*. On the paper's vehicle this gives
        the gains it had as forces (kp_u 46, kp_r 21, kp_z 29, kd_z 39, within 15 %).
        """
        p = self.parameter
        cap = p('sliding.rate_max') / self.dt
        w_u, w_z, w_r = (min(p('pid.lag_ratio') / t, cap) if t > 0 else cap for t in lags)
        w_n = 0.5 * min(w_u, w_z)
        M = self.model.M
        kp_u, kp_z, kp_r = M[0, 0] * w_u, M[2, 2] * w_n * w_n, M[3, 3] * w_r
        return {'kp_u': kp_u, 'kp_z': kp_z, 'kp_r': kp_r,
                'kd_z': 2.0 * p('pid.zeta_z') * M[2, 2] * w_n,
                'ki_u': kp_u * p('pid.i_u'), 'ki_z': kp_z * p('pid.i_z'),
                'ki_r': kp_r * p('pid.i_r')}
