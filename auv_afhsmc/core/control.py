"""The controller interface, the diagnostics layout and the PID baseline.

A control law is an object with ``step(t, eta, nu, eta_d, eta_d_dot) -> ControlOutput`` and
``reset()``. Its output is the commanded generalized force [X, Y, Z, N] (body frame) and a fixed
vector of diagnostics (:data:`STATE_FIELDS`), which the controller node publishes on
``/auv/controller/state`` and the simulator records.
"""
from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass
import math
from typing import Any, Dict, Mapping, NamedTuple, Optional, Tuple

import numpy as np

from . import schema
from .dynamics import pack_vehicle
from .guidance import floats, guidance_kernel, GuidanceParams, may_rest_kernel, \
    note_wrench_kernel, \
    PARAMETERS as GUIDANCE_PARAMETERS, pivot_point, sway_mass, ThrustDirectionGuidance, \
    turn_drift
from .jit import FLOATS, FLOATS_RO, function_type, njit, njit_typed, signature
from .layout import Layout
from .guidance import line_constants, LineConstants
from .guidance.layout import Geometry
from .guidance.params import O_COAST, O_CROSS_TRACK, O_DIST, O_PSI_REF, O_R_REF, O_REVERSE, \
    O_U_DOT_REF, O_U_REF
from .rest import N_REST_STATE, PARAMETERS as REST_PARAMETERS, rest_kernel, rest_params, \
    RestParams, resting_kernel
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
    'status',                            # 0 ok, 1 no set-point, 2 bad state, 3 stale state,
                                         # 4 disabled (the controller node's ~/enable)
    'resting',                           # 1 in the dead band at a fixed set-point (rest.py)
)
DIAGNOSTICS = Layout('controller/state', STATE_FIELDS)
FIELD_INDEX = dict(DIAGNOSTICS.offsets)
STATUS_OK, STATUS_NO_SETPOINT, STATUS_BAD_STATE, STATUS_STALE, STATUS_DISABLED = 0, 1, 2, 3, 4


#: STATE_FIELDS positions, for the kernels
(D_S_U, D_S_Z, D_S_R, D_S_V, D_SX, D_SZ, D_SN, D_FUZZY_K, D_ADAPTIVE_NORM, D_SAT_X, D_SAT_Z,
 D_SAT_N, D_U_REF, D_R_REF, D_PSI_REF, D_DIST, D_CROSS_TRACK, D_REVERSE,
 D_STATUS, D_RESTING) = (DIAGNOSTICS.at(f) for f in DIAGNOSTICS.names)
#: Layout of a law's state vector (``ControlLaw.state``)
LAW_STATE = Layout('law state', (
    'int_u', 'int_r',        # sliding laws: integrals of the surge and yaw-rate errors
    'prev_set',              # whether the previous period's values below are set (0/1)
    'prev_r', 'prev_e',      # the previous period's yaw reference and heading error
    'limited',               # the surge was limited last period (0/1)
    'kf',                    # the fuzzy layer weight k
    ('theta', 9),            # adaptive weights, 3 x 3, one row per channel X, Z, N
    ('pid_int', 3),          # PID: integrals of surge, depth and yaw-rate errors
    ('pid_sat', 3),          # PID: saturation flags of the same
    ('pid_rref', 2),         # PID: the last yaw-rate reference [rad/s], whether it is set
    ('rest', N_REST_STATE),  # the rest state (rest.py)
))
(L_INT_U, L_INT_R, L_PREV_SET, L_PREV_R, L_PREV_E, L_LIMITED, L_KF, L_THETA, L_PID_INT,
 L_PID_SAT, L_PID_RREF, L_REST) = (LAW_STATE.at(f) for f in LAW_STATE.names)
N_LAW_STATE = LAW_STATE.size


class _LawFields(NamedTuple):
    """The law's own constants (:data:`LawParams` adds the dead band's, among them the per-DOF
    force limits of the layout ``lim_x``, ``lim_z``, ``lim_n`` [N, N m])."""

    dt: float = 0.01             # control period [s]
    py: float = 0.0              # pivot's body y [m] (guidance.pivot_point)
    om_x: float = 5.0            # reaching rate of the X, Z, N surfaces [1/s] (reaching_rates)
    om_z: float = 5.0
    om_n: float = 5.0
    share: float = 0.5           # share of that rate from the switching term, delta/(k phi+delta)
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
    col_x: float = 0.0           # actuator column of X, Z, N, Y
    col_z: float = 1.0
    col_n: float = 2.0
    col_y: float = 0.0
    kp_u: float = 40.0           # PID gains from pid.* and the model (pid_gains)
    kp_z: float = 30.0
    kp_r: float = 20.0
    ki_u: float = 4.0
    ki_z: float = 1.0
    ki_r: float = 10.0
    kd_z: float = 40.0


#: Every constant a law's kernel reads, as floats (flags 0/1): the law's own
#: (:class:`_LawFields`) and the dead band's (:class:`rest.RestParams`, which
#: :func:`rest.rest_kernel` reads from it); built by :class:`ControlLaw` from the controller
#: parameters and the nominal model.
LawParams = namedtuple('LawParams', _LawFields._fields + RestParams._fields,  # type: ignore
                       defaults=tuple(_LawFields._field_defaults.values())
                       + tuple(RestParams._field_defaults.values()))


#: The signature every law's kernel has: ``kernel(lp, ls, gp, geo, gs, vp, eta, nu, eta_d,
#: eta_d_dot, go, wrench, diag)`` - the law's constants and state, the guidance's gains,
#: geometry and state, the packed nominal model (read only), the state and reference, and out
#: the guidance output, the wrench and the diagnostics. A law's kernel is compiled for it alone
#: (:data:`law_kernel`), so the compiled loop takes any law's as an argument (:data:`LAW_KERNEL`)
LAW_SIGNATURE = signature(
    LawParams(*(float(v) for v in LawParams())), FLOATS,
    GuidanceParams(*(float(v) for v in GuidanceParams())),
    Geometry(*([0.0] * (len(Geometry._fields) - 1)),
             LineConstants(*(float(v) for v in LineConstants()))),
    FLOATS, FLOATS_RO, FLOATS, FLOATS, FLOATS, FLOATS, FLOATS, FLOATS, FLOATS)
LAW_KERNEL = function_type(LAW_SIGNATURE)
law_kernel = njit_typed(LAW_SIGNATURE)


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
    diag[D_U_REF], diag[D_R_REF], diag[D_PSI_REF] = go[O_U_REF], go[O_R_REF], go[O_PSI_REF]
    diag[D_DIST], diag[D_CROSS_TRACK] = go[O_DIST], go[O_CROSS_TRACK]
    diag[D_REVERSE] = go[O_REVERSE]


@njit
def rest_start_kernel(lp: LawParams, ls: np.ndarray, eta: np.ndarray, eta_d: np.ndarray,
                      eta_d_dot: np.ndarray, wrench: np.ndarray, diag: np.ndarray) -> bool:
    """What every law does first: while at rest (:func:`rest.resting_kernel`) the command is
    zero and the law is not stepped; returns whether it rests."""
    if not resting_kernel(lp, ls[L_REST:L_REST + N_REST_STATE], eta, eta_d, eta_d_dot):
        return False
    wrench[:] = 0.0
    diag[:] = 0.0
    diag[D_RESTING] = 1.0
    # at rest the reference is the set-point itself
    diag[D_PSI_REF] = eta_d[3]
    diag[D_DIST] = math.hypot(eta[0] - eta_d[0], eta[1] - eta_d[1])
    return True


@njit
def finish_kernel(lp: LawParams, ls: np.ndarray, gs: np.ndarray, geo: Tuple, vp: np.ndarray,
                  eta: np.ndarray, nu: np.ndarray, eta_d: np.ndarray, eta_d_dot: np.ndarray,
                  go: np.ndarray, wrench: np.ndarray, diag: np.ndarray) -> None:
    """What every law does with its command last: whether it comes to rest now
    (:func:`rest.rest_kernel`, where the guidance's hold may rest), the guidance told the
    final wrench, and the guidance's diagnostics."""
    st = ls[L_REST:L_REST + N_REST_STATE]
    resting = rest_kernel(lp, st, vp, eta, nu, eta_d, eta_d_dot, wrench, may_rest_kernel(gs))
    note_wrench_kernel(gs, geo, vp, nu, wrench)
    guidance_diagnostics_kernel(go, diag)
    diag[D_RESTING] = 1.0 if resting else 0.0


@law_kernel
def pid_kernel(lp: LawParams, ls: np.ndarray, gp: GuidanceParams, geo: Tuple, gs: np.ndarray,
               vp: np.ndarray, eta: np.ndarray, nu: np.ndarray, eta_d: np.ndarray,
               eta_d_dot: np.ndarray, go: np.ndarray, wrench: np.ndarray,
               diag: np.ndarray) -> None:
    """One period of the PID baseline (:class:`PidLaw`) into ``wrench`` and ``diag``."""
    if rest_start_kernel(lp, ls, eta, eta_d, eta_d_dot, wrench, diag):
        return
    guidance_kernel(gp, geo, gs, eta, nu, eta_d, eta_d_dot, ls[L_PID_SAT] != 0.0, go)
    # the origin's surge reference: the pivot's plus the swing r y_P of the origin
    u_ref = go[O_U_REF] + nu[3] * lp.py
    err = (u_ref - nu[0], eta_d[2] - eta[2], go[O_R_REF] - nu[3])
    derr = (0.0, lp.kd_z * (eta_d_dot[2] - nu[2]), 0.0)
    # the accelerations fed forward: the guidance's surge rate, and the yaw reference's
    r_dot = (go[O_R_REF] - ls[L_PID_RREF]) / lp.dt if ls[L_PID_RREF + 1] != 0.0 else 0.0
    ls[L_PID_RREF], ls[L_PID_RREF + 1] = go[O_R_REF], 1.0
    ff = (lp.m_u * go[O_U_DOT_REF], 0.0, lp.m_r * r_dot)         # the nominal M_11, M_44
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
    if go[O_COAST] != 0.0:
        out[0] = 0.0                        # turning on the spot: the propeller off
    wrench[0], wrench[1], wrench[2], wrench[3] = out[0], 0.0, out[1], out[2]
    finish_kernel(lp, ls, gs, geo, vp, eta, nu, eta_d, eta_d_dot, go, wrench, diag)


def gain(g: Mapping[str, Any], name: str) -> float:
    """A controller parameter from ``g``, or its default (:data:`CONTROLLER`)."""
    return float(g.get(name, CONTROLLER[name].default))


def channel_lags(model: VehicleParams) -> Tuple[float, float, float]:
    """The actuator lag [s] behind the X, Z and N channels: of the actuator that gives most
    of each (the largest |B| entry in its row)."""
    B = np.abs(model.B)
    return tuple(float(model.lag[int(np.argmax(B[dof]))]) for dof in (0, 2, 3))


def reaching_rates(rates: Tuple[float, ...], lags: Tuple[float, ...], lag_ratio: float,
                   rate_max: float) -> Tuple[float, ...]:
    """The reaching rate of each surface [1/s]: ``rates`` (the paper's k and delta over the
    channel's inertia, (k + delta / phi) / m_j) bounded by lag_ratio / T_j and rate_max.

    Why: a surface S_dot = -omega S acting through a first-order actuator lag T has the
    characteristic polynomial T s^2 + s + omega, of damping ratio 1 / (2 sqrt(omega T)). On the
    paper's vehicle (M_11 = 18.5 kg, M_44 = 8.3 kg m^2, 0.1 s lags) the paper's constants give
    11 /s and 24 /s (omega T 1.1 and 2.4); on a BlueROV2's yaw (0.59 kg m^2) 340 /s, omega T 34,
    which went bang-bang against the lag (docs/controller.md, "Gains that carry over").
    """
    return tuple(min(w, lag_ratio / t, rate_max) if t > 0.0 else min(w, rate_max)
                 for w, t in zip(rates, lags))


#: the depth surface's position rate k2 at most this over the heave actuator's lag [-]
DEPTH_LAG_SHARE = 0.5


def depth_rate(k2: float, lag: float, omega: float) -> float:
    """The depth surface's position rate [1/s]: k2 (Table 3's 5 /s), at most
    :data:`DEPTH_LAG_SHARE` / T_z and at most the surface's reaching rate omega [1/s].

    Why: with s_z = e_dot + k2 e, the reaching S_dot = -omega S and a first-order lag T the
    depth loop is T s^3 + s^2 + omega s + omega k2, stable only while k2 T < 1 (Routh). The
    paper's vehicle has k2 T = 0.5 (least damping ratio 0.2); with 0.27 s lags Table 3's
    k2 = 5 gave k2 T = 1.36 and a full-authority heave limit cycle of +-2 mm at rest. Without
    the lag the loop is s^2 + omega s + omega k2, of damping ratio sqrt(omega / k2) / 2: the
    position loop must not outrun the surface's (a heavy vehicle's omega is 0.5 /s). Bounded
    both ways the least damping ratio stays at 0.14 or more across the envelope.
    """
    bound = min(k2, omega)
    return min(bound, DEPTH_LAG_SHARE / lag) if lag > 0.0 else bound


def pid_gains(model: VehicleParams, lags: Tuple[float, ...], g: Mapping[str, Any],
              dt: float) -> Dict[str, float]:
    """The PID baseline's gains in force units from rates and the nominal inertias.

    The speed loops (surge, yaw rate) get the bandwidth pid.lag_ratio / T_j (at most
    sliding.rate_max / dt), kp = M_jj omega_j; depth a PD of natural frequency half the surge's
    loop and damping pid.zeta_z, kp_z = M_33 omega_z^2, kd_z = 2 zeta M_33 omega_z; the
    integral gains are kp times their rates pid.i_*. On the paper's vehicle this gives the
    gains it had as forces (kp_u 46, kp_r 21, kp_z 29, kd_z 39, within 15 %).
    """
    cap = gain(g, 'sliding.rate_max') / dt
    w_u, w_z, w_r = (min(gain(g, 'pid.lag_ratio') / t, cap) if t > 0 else cap for t in lags)
    w_n = 0.5 * min(w_u, w_z)
    m_u, m_z, m_r = model.M[0, 0], model.M[2, 2], model.M[3, 3]
    kp_u, kp_z, kp_r = m_u * w_u, m_z * w_n * w_n, m_r * w_r
    return {'kp_u': kp_u, 'kp_z': kp_z, 'kp_r': kp_r,
            'kd_z': 2.0 * gain(g, 'pid.zeta_z') * m_z * w_n,
            'ki_u': kp_u * gain(g, 'pid.i_u'), 'ki_z': kp_z * gain(g, 'pid.i_z'),
            'ki_r': kp_r * gain(g, 'pid.i_r')}


class ControlLaw:
    """Base class of the laws: the nominal model, the guidance, the period, and the kernel
    (:data:`LAW_SIGNATURE`, compiled by :data:`law_kernel`) that computes one period from the
    law's constants :attr:`params` and its state :attr:`state`.
    """

    name = 'base'
    kernel: Any = None

    def __init__(self, model: VehicleParams, gains: Mapping[str, Any], dt: float,
                 extra: Optional[Mapping[str, float]] = None) -> None:
        self.model = model
        self.gains = dict(gains)
        self.dt = float(dt)
        g = self.gains
        self.limits = model.B @ model.limits  # per-DOF force limit of the layout [N, N m]
        lags = channel_lags(model)
        k, delta, phi = (gain(g, n) for n in ('sliding.k', 'sliding.delta', 'sliding.phi'))
        inertia = (model.M[0, 0], model.M[2, 2], model.M[3, 3])
        rates = reaching_rates(tuple((k + delta / phi) / m for m in inertia), lags,
                               gain(g, 'sliding.lag_ratio'),
                               gain(g, 'sliding.rate_max') / self.dt)
        gp = GuidanceParams(**{k: float(v) for k, v in schema.section(gains, 'guidance').items()})
        line = None
        if gp.puck_tau > 0.0 and \
                model.M[1, 1] < gp.puck_tau * (model.d_lin[1] + 0.05 * model.d_quad[1]):
            line = line_constants(model.M, model.d_lin, model.d_quad, self.limits, dt,
                                  rates[2], gp, pivot_point(model.M_inv))
        self.guidance = ThrustDirectionGuidance(
            gp, mass=model.M[0, 0], dt=dt,
            pivot=pivot_point(model.M_inv),
            drift=turn_drift(model.M_inv, model.d_lin, model.d_vr),
            damping=(model.d_lin[0], model.d_quad[0], model.d_lin[1], model.d_quad[1]),
            sway_mass=sway_mass(model.M_inv), line=line)
        self.model_packed = pack_vehicle(model)
        values = {'dt': self.dt, 'py': self.guidance.pivot[1],
                  'lim_x': self.limits[0], 'lim_z': self.limits[2], 'lim_n': self.limits[3]}
        for name, key in (('phi', 'sliding.phi'), ('k1', 'sliding.k1'), ('k2', 'sliding.k2'),
                          ('lam', 'sliding.lambda'), ('c_v', 'sliding.c_v'),
                          ('k_fixed', 'sliding.k_fixed'), ('w_max', 'sliding.w_max'),
                          ('e_scale', 'fuzzy.e_scale'), ('edot_scale', 'fuzzy.edot_scale'),
                          ('gamma', 'adaptive.gamma'), ('sigma', 'adaptive.sigma'),
                          ('a_scale', 'adaptive.scale')):
            if key in g:
                values[name] = g[key]
        values.update(om_x=rates[0], om_z=rates[1], om_n=rates[2],
                      share=delta / (k * phi + delta),
                      k2=depth_rate(gain(g, 'sliding.k2'), lags[1], rates[1]))
        values.update(pid_gains(model, lags, g, self.dt))
        values.update(rest_params(model, self.limits, lags, g, self.dt))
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
    'state_topic': schema.Param('odom', 'nav_msgs/Odometry topic of the state (the node): pose '
                                'in its frame (odom), twist in its child frame (base_link), '
                                "as REP-105 has it; '' takes the pose and twist topics",
                                schema.text),
}
for _key, _default, _desc, _check in GUIDANCE_PARAMETERS:
    CONTROLLER[f'guidance.{_key}'] = schema.Param(_default, 'guidance: ' + _desc, _check)
CONTROLLER.update({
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
    **REST_PARAMETERS,
    'sliding.k': schema.Param(100.0, 'reaching gain k of Table 3 in force units [N per unit '
                              'of S]; over each channel\'s inertia a rate, bounded by the lag',
                              schema.positive),
    'sliding.delta': schema.Param(5.0, 'switching gain delta of Table 3 [N]',
                                  schema.non_negative),
    'sliding.lag_ratio': schema.Param(2.5, 'reaching rate of each surface at most this over '
                                      'its actuator\'s lag (damping ratio 1 / (2 sqrt(ratio)) '
                                      'against the lag; Table 3\'s yaw runs at 2.4) [-]',
                                      schema.positive),
    'sliding.rate_max': schema.Param(0.3, 'reaching rate at most, times the control period '
                                     '(a lag-free actuator) [-]', schema.positive),
    'sliding.phi': schema.Param(0.05, 'boundary-layer width of sat(S/phi) [unit of S: m/s, '
                                'rad/s]', schema.positive),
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


def controller_schema() -> Dict[str, schema.Param]:
    """All controller parameters: the gains above and the nominal model ``model.*``."""
    out = dict(CONTROLLER)
    out.update({f'model.{k}': v for k, v in schema.VEHICLE.items()})
    return out
