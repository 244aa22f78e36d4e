"""The controller interface, the diagnostics layout and the PID baseline.

A control law is an object with ``step(t, eta, nu, eta_d, eta_d_dot) -> ControlOutput`` and
``reset()``. Its output is the commanded generalized force [X, Y, Z, N] (body frame) and a fixed
vector of diagnostics (:data:`STATE_FIELDS`), which the controller node publishes on
``/auv/controller/state`` and the simulator records.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Mapping, NamedTuple, Optional, Tuple

import numpy as np

from . import schema
from .dynamics import pack_vehicle
from .guidance import floats, guidance_kernel, GuidanceParams, note_wrench_kernel, \
    PARAMETERS as GUIDANCE_PARAMETERS, pivot_point, sway_mass, ThrustDirectionGuidance, \
    turn_drift
from .jit import njit
from .vehicle import VehicleParams

#: Layout of ``/auv/controller/state`` (std_msgs/Float64MultiArray, one dimension labelled with
#: these names joined by commas). Entries a law does not have are 0.
STATE_FIELDS = (
    's_u', 's_z', 's_r', 's_v',          # first-layer sliding surfaces (eq. 7)
    'S_X', 'S_Z', 'S_N',                 # second-layer surfaces, one per input (eq. 7, 14)
    'fuzzy_k',                           # fuzzy layer weight k, beta = k * lambda (eq. 14)
    'adaptive_norm',                     # norm of the adaptive weight vector
    'sat_X', 'sat_Z', 'sat_N',           # 1 when that input was limited this period
    'u_ref', 'r_ref',                    # guidance references [m/s, rad/s]
    'psi_ref', 'dist', 'cross_track',    # guidance: heading reference, distance to the set-point,
    'reverse',                           # cross-track error [rad, m, m]; 1 when thrusting astern
    'status',                            # 0 ok, 1 no set-point, 2 bad state, 3 stale state
)
FIELD_INDEX = {n: i for i, n in enumerate(STATE_FIELDS)}
STATUS_OK, STATUS_NO_SETPOINT, STATUS_BAD_STATE, STATUS_STALE = 0, 1, 2, 3


#: STATE_FIELDS positions, for the kernels
(D_S_U, D_S_Z, D_S_R, D_S_V, D_SX, D_SZ, D_SN, D_FUZZY_K, D_ADAPTIVE_NORM, D_SAT_X, D_SAT_Z,
 D_SAT_N, D_U_REF, D_R_REF, D_PSI_REF, D_DIST, D_CROSS_TRACK, D_REVERSE,
 D_STATUS) = range(len(STATE_FIELDS))
#: Layout of a law's state vector (``ControlLaw.state``): the sliding laws' integrals, the
#: previous period's yaw reference and heading error, the surge-limited flag, the fuzzy weight
#: and the adaptive weights (3 x 3, one row per channel X, Z, N); the PID's integrals and
#: saturation flags (surge, depth, yaw)
(L_INT_U, L_INT_R, L_PREV_SET, L_PREV_R, L_PREV_E, L_LIMITED, L_KF) = range(7)
L_THETA = 7
L_PID_INT = 16
L_PID_SAT = 19
L_PID_RREF = 22              # the last yaw-rate reference [rad/s] and whether it is set (0/1)
N_LAW_STATE = 24
KIND_SLIDING, KIND_PID = 0.0, 1.0


class LawParams(NamedTuple):
    """Every constant a law's kernel reads, as floats (flags 0/1); built by :class:`ControlLaw`
    from the controller parameters and the nominal model."""

    kind: float = KIND_SLIDING   # which kernel: sliding (0) or PID (1)
    dt: float = 0.01             # control period [s]
    py: float = 0.0              # pivot's body y [m] (guidance.pivot_point)
    k: float = 100.0             # reaching gain [N per unit of S]
    delta: float = 5.0           # switching gain [N]
    phi: float = 0.05            # boundary-layer width [unit of S]
    k1: float = 0.05             # first-layer gain of surge and yaw [1/s]
    k2: float = 5.0              # first-layer gain of depth [1/s]
    lam: float = 1.0             # second-layer weight lambda [-]
    c_v: float = 0.2             # scale of beta [s]
    k_fixed: float = 2.5         # fixed layer weight [-]
    w_max: float = 1.5           # depth approach speed limit [m/s]
    e_scale: float = 0.5         # fuzzy e normalization [rad]
    edot_scale: float = 0.5      # fuzzy e_dot normalization [rad/s]
    gamma: float = 2.0           # adaptation rate
    sigma: float = 0.05          # leakage [1/s]
    a_scale: float = 0.2         # adaptive basis normalization [unit of S]
    hierarchical: float = 0.0    # flags of the sliding variants
    fuzzy_weight: float = 0.0
    adaptive: float = 0.0
    sgn: float = 0.0
    sway_actuated: float = 0.0
    sigma_v: float = 1.0         # sign of the sway's response to the yaw input
    m_eff_x: float = 1.0         # effective inertia of X, Z, N [kg, kg m^2]
    m_eff_z: float = 1.0
    m_eff_n: float = 1.0
    col_x: float = 0.0           # actuator column of X, Z, N, Y
    col_z: float = 1.0
    col_n: float = 2.0
    col_y: float = 0.0
    kp_u: float = 40.0           # PID gains (pid.*)
    kp_z: float = 30.0
    kp_r: float = 20.0
    ki_u: float = 4.0
    ki_z: float = 1.0
    ki_r: float = 10.0
    kd_z: float = 40.0
    lim_x: float = 0.0           # per-DOF force limits of the layout [N, N m]
    lim_z: float = 0.0
    lim_n: float = 0.0


@dataclass(frozen=True)
class ControlOutput:
    """One control period's result."""

    wrench: np.ndarray        # commanded [X, Y, Z, N] [N, N m]
    diagnostics: np.ndarray   # values in STATE_FIELDS order


def diagnostics(**values: float) -> np.ndarray:
    """A diagnostics vector with the given named entries set."""
    d = np.zeros(len(STATE_FIELDS))
    for k, v in values.items():
        d[FIELD_INDEX[k]] = v
    return d


def safe_output(status: int) -> ControlOutput:
    """Zero wrench with a status: what the controller sends when it cannot control."""
    return ControlOutput(np.zeros(4), diagnostics(status=float(status)))


@njit
def guidance_diagnostics_kernel(go: np.ndarray, diag: np.ndarray) -> None:
    """The guidance entries of :data:`STATE_FIELDS` from a guidance output vector."""
    diag[D_U_REF], diag[D_R_REF], diag[D_PSI_REF] = go[0], go[2], go[3]
    diag[D_DIST], diag[D_CROSS_TRACK], diag[D_REVERSE] = go[5], go[6], go[7]


@njit
def pid_kernel(lp: LawParams, ls: np.ndarray, gp: GuidanceParams, geo: Tuple, gs: np.ndarray,
               vp: np.ndarray, eta: np.ndarray, nu: np.ndarray, eta_d: np.ndarray,
               eta_d_dot: np.ndarray, go: np.ndarray, wrench: np.ndarray,
               diag: np.ndarray) -> None:
    """One period of the PID baseline (:class:`PidLaw`) into ``wrench`` and ``diag``."""
    guidance_kernel(gp, geo, gs, eta, nu, eta_d, eta_d_dot, ls[L_PID_SAT] != 0.0, go)
    # the origin's surge reference: the pivot's plus the swing r y_P of the origin
    u_ref = go[0] + nu[3] * lp.py
    err = (u_ref - nu[0], eta_d[2] - eta[2], go[2] - nu[3])
    derr = (0.0, lp.kd_z * (eta_d_dot[2] - nu[2]), 0.0)
    # the accelerations fed forward: the guidance's surge rate, and the yaw reference's
    r_dot = (go[2] - ls[L_PID_RREF]) / lp.dt if ls[L_PID_RREF + 1] != 0.0 else 0.0
    ls[L_PID_RREF], ls[L_PID_RREF + 1] = go[2], 1.0
    ff = (lp.m_eff_x * go[1], 0.0, lp.m_eff_n * r_dot)
    kp, ki = (lp.kp_u, lp.kp_z, lp.kp_r), (lp.ki_u, lp.ki_z, lp.ki_r)
    lim = (lp.lim_x, lp.lim_z, lp.lim_n)
    out = np.empty(3)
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
    if go[8] != 0.0:
        out[0] = 0.0                        # turning on the spot: the propeller off
    wrench[0], wrench[1], wrench[2], wrench[3] = out[0], 0.0, out[1], out[2]
    note_wrench_kernel(gs, geo, vp, nu, wrench)
    guidance_diagnostics_kernel(go, diag)


class ControlLaw:
    """Base class of the laws: the nominal model, the guidance, the period, and the kernel
    (``kernel(params, state, guidance..., model, eta, nu, eta_d, eta_d_dot, ...)``) that
    computes one period from the law's constants :attr:`params` and its state :attr:`state`.
    """

    name = 'base'
    kind = KIND_SLIDING
    kernel: Any = None

    def __init__(self, model: VehicleParams, gains: Mapping[str, Any], dt: float,
                 extra: Optional[Mapping[str, float]] = None) -> None:
        self.model = model
        self.gains = dict(gains)
        self.dt = float(dt)
        self.guidance = ThrustDirectionGuidance(
            GuidanceParams(**{k: float(v) for k, v in schema.section(gains, 'guidance').items()}),
            mass=model.M[0, 0], dt=dt,
            pivot=pivot_point(model.M_inv),
            drift=turn_drift(model.M_inv, model.d_lin, model.d_vr),
            damping=(model.d_lin[0], model.d_quad[0], model.d_lin[1], model.d_quad[1]),
            sway_mass=sway_mass(model.M_inv))
        self.limits = model.B @ model.limits  # per-DOF force limit of the layout [N, N m]
        self.model_packed = pack_vehicle(model)
        g = self.gains
        values = {'kind': self.kind, 'dt': self.dt, 'py': self.guidance.pivot[1],
                  'm_eff_x': model.M[0, 0], 'm_eff_z': model.M[2, 2], 'm_eff_n': model.M[3, 3],
                  'lim_x': self.limits[0], 'lim_z': self.limits[2], 'lim_n': self.limits[3]}
        for name, key in (('k', 'sliding.k'), ('delta', 'sliding.delta'),
                          ('phi', 'sliding.phi'), ('k1', 'sliding.k1'), ('k2', 'sliding.k2'),
                          ('lam', 'sliding.lambda'), ('c_v', 'sliding.c_v'),
                          ('k_fixed', 'sliding.k_fixed'), ('w_max', 'sliding.w_max'),
                          ('e_scale', 'fuzzy.e_scale'), ('edot_scale', 'fuzzy.edot_scale'),
                          ('gamma', 'adaptive.gamma'), ('sigma', 'adaptive.sigma'),
                          ('a_scale', 'adaptive.scale'), ('kp_u', 'pid.kp_u'),
                          ('kp_z', 'pid.kp_z'), ('kp_r', 'pid.kp_r'), ('ki_u', 'pid.ki_u'),
                          ('ki_z', 'pid.ki_z'), ('ki_r', 'pid.ki_r'), ('kd_z', 'pid.kd_z')):
            if key in g:
                values[name] = g[key]
        values.update(extra or {})
        self.params = LawParams(**{k: float(v) for k, v in values.items()})
        self._wrench = np.zeros(4)
        self._diag = np.zeros(len(STATE_FIELDS))
        self.reset()

    def reset(self) -> None:
        """Forget integrator, adaptation and guidance state."""
        self.guidance.reset()
        self.state = np.zeros(N_LAW_STATE)
        self.state[L_KF] = self.params.k_fixed

    def step(self, t: float, eta: np.ndarray, nu: np.ndarray, eta_d: np.ndarray,
             eta_d_dot: np.ndarray) -> ControlOutput:
        """The command for the state (eta, nu) and the reference (eta_d, eta_d_dot)."""
        g = self.guidance
        self.kernel(self.params, self.state, g.p, g.geo, g.state, self.model_packed,
                    floats(eta), floats(nu), floats(eta_d), floats(eta_d_dot), g.out,
                    self._wrench, self._diag)
        return ControlOutput(self._wrench.copy(), self._diag.copy())

    @property
    def theta(self) -> np.ndarray:
        """The adaptive weights, one row per channel X, Z, N (sliding laws)."""
        return self.state[L_THETA:L_THETA + 9].reshape(3, 3).copy()


class PidLaw(ControlLaw):
    """PID baseline: surge speed and yaw rate follow the guidance, depth by a position PID.

    Of the model only the inertias of surge and yaw: the guidance's surge acceleration and the
    rate of its yaw-rate reference are fed forward (M_11 u_dot_ref, M_44 r_dot_ref), which
    its tracking needs (a fast along-track loop and a 4 rad/s dither, above the bandwidths of
    the speed and yaw-rate loops, kp_u / M_11 and kp_r / M_44, about 2 rad/s). The surge-yaw
    coupling through the CG offset is left to the yaw loop.
    """

    name = 'pid'
    kind = KIND_PID
    kernel = staticmethod(pid_kernel)


#: Controller parameters (besides ``model.*``). Gains in the units of the channel they act on.
CONTROLLER: Dict[str, schema.Param] = {
    'law': schema.Param('afhsmc', 'control law: afhsmc, hsmc, smc or pid',
                        schema.one_of('afhsmc', 'hsmc', 'smc', 'pid')),
    'rate': schema.Param(100.0, 'control rate on the node clock [Hz]', schema.positive),
    'state_timeout': schema.Param(0.5, 'state older than this is stale: safe wrench [s]',
                                  schema.positive),
    'min_subscribers': schema.Param(0, 'send no command until cmd_wrench has this many '
                                    'subscribers (bringup: plant and recorder) [-]',
                                    schema.integer),
}
for _key, _default, _desc, _check in GUIDANCE_PARAMETERS:
    CONTROLLER[f'guidance.{_key}'] = schema.Param(_default, 'guidance: ' + _desc, _check)
CONTROLLER.update({
    'pid.kp_u': schema.Param(40.0, 'PID surge-speed gain [N s/m]', schema.non_negative),
    'pid.ki_u': schema.Param(4.0, 'PID surge-speed integral gain [N/m]', schema.non_negative),
    'pid.kp_z': schema.Param(30.0, 'PID depth gain [N/m]', schema.non_negative),
    'pid.ki_z': schema.Param(1.0, 'PID depth integral gain [N/(m s)]', schema.non_negative),
    'pid.kd_z': schema.Param(40.0, 'PID depth derivative gain [N s/m]', schema.non_negative),
    'pid.kp_r': schema.Param(20.0, 'PID yaw-rate gain [N m s/rad]', schema.non_negative),
    'pid.ki_r': schema.Param(10.0, 'PID yaw-rate integral gain [N m/rad]', schema.non_negative),
    'sliding.k': schema.Param(100.0, 'reaching gain k of Table 3 in force units [N per unit '
                              'of S]', schema.positive),
    'sliding.delta': schema.Param(5.0, 'switching gain delta of Table 3 [N]',
                                  schema.non_negative),
    'sliding.phi': schema.Param(0.05, 'boundary-layer width of sat(S/phi) [unit of S]',
                                schema.positive),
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
})


def laws() -> Dict[str, type]:
    """The available laws by name (the sliding laws import this module, hence the late import)."""
    from .sliding import HsmcLaw, SlidingLaw, SmcLaw
    return {'pid': PidLaw, 'afhsmc': SlidingLaw, 'hsmc': HsmcLaw, 'smc': SmcLaw}


def controller_schema() -> Dict[str, schema.Param]:
    """All controller parameters: the gains above and the nominal model ``model.*``."""
    out = dict(CONTROLLER)
    out.update({f'model.{k}': v for k, v in schema.VEHICLE.items()})
    return out


def make_law(params: Optional[Mapping[str, Any]] = None) -> ControlLaw:
    """Build the law named by ``law`` from controller parameters (defaults for the rest).

    :raises ValueError: on a bad or unknown parameter.
    """
    p = schema.resolve(controller_schema(), params or {})
    model = VehicleParams.from_dict(schema.section(p, 'model'))
    available = laws()
    if p['law'] not in available:
        raise ValueError(f"parameter law: {p['law']!r} is not available")
    return available[p['law']](model, p, 1.0 / p['rate'])
